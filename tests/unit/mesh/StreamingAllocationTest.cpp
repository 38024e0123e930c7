// test_mesh_alloc: a steady-state QuadMesher::push() performs no heap allocation (own binary:
// it replaces the global operator new with a counting one), and the reserved, pre-touched
// streaming path gives the same grid and gap report, bit for bit, as a mesher that grows on
// demand.
#include "core/common/Error.h"
#include "core/mesh/QuadMesher.h"
#include "core/sim/ScanSimulator.h"
#include "core/sim/SyntheticSurface.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>

namespace {
/// Counts operator new calls while g_counting is set (this test binary is single-threaded
/// while counting).
std::atomic<bool> g_counting{false};
std::atomic<std::uint64_t> g_allocs{0};
}  // namespace

void* operator new(std::size_t n) {
    if (g_counting.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace qs {
namespace {

/// Free-form part, 1024 points x 500 lines, with planted holes (gaps that complete all along the
/// stream, several per push near the end) and random dropouts (small gaps, extra runs).
const ScanPass& streamWithGaps() {
    static const ScanPass pass = [] {
        SimSensorParams s;
        s.laserOriginMm = {0.0, 0.0, 300.0};
        s.fanMinDeg = -20.0;
        s.fanMaxDeg = 20.0;
        s.pointsPerLine = 1024;
        s.noiseSigmaMm = 0.01;
        s.dropoutProbability = 0.003;
        SimScanParams p;
        p.lines = 500;
        p.stepMm = {0.0, 0.1, 0.0};
        p.startOffsetMm = {0.0, -30.0, 0.0};
        const SyntheticSurface part = SyntheticSurface::castingPart();
        for (int i = 0; i < 12; ++i) {
            PlantedHole h;
            h.centerMm = {-60.0 + 10.0 * double(i), -27.0 + 4.5 * double(i), 0.0};
            h.centerMm.z() = part.heightAt(h.centerMm.x(), h.centerMm.y());
            h.radiusMm = 0.4 + 0.3 * double(i % 4);
            p.holes.push_back(h);
        }
        return simulateScan(part, s, p);
    }();
    return pass;
}

struct PushCounts {
    std::uint64_t allocs = 0;
    std::size_t allocatingPushes = 0;
    std::size_t gapsCompleted = 0;
};

PushCounts pushAll(QuadMesher& m, const ScanPass& pass) {
    PushCounts out;
    for (const Scanline& l : pass.lines) {
        const std::uint64_t a0 = g_allocs.load();
        g_counting = true;
        const ChangedRegion ch = m.push(l);
        g_counting = false;
        const std::uint64_t a = g_allocs.load() - a0;
        out.allocs += a;
        out.allocatingPushes += a > 0 ? 1 : 0;
        out.gapsCompleted += std::size_t(ch.gapsCompleted);
    }
    return out;
}

void expectSameGrids(const QuadGrid& a, const QuadGrid& b) {
    ASSERT_EQ(a.rows(), b.rows());
    ASSERT_EQ(a.cols(), b.cols());
    const std::size_t n = a.knotCount();
    EXPECT_EQ(0, std::memcmp(a.positions().data(), b.positions().data(), n * sizeof(Eigen::Vector3f)));
    EXPECT_EQ(0, std::memcmp(a.weights().data(), b.weights().data(), n * sizeof(float)));
    EXPECT_EQ(0, std::memcmp(a.validity().data(), b.validity().data(), n));
    EXPECT_EQ(0, std::memcmp(a.gapIds().data(), b.gapIds().data(), n * sizeof(std::int32_t)));
}

void expectSameGaps(const std::vector<Gap>& a, const std::vector<Gap>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].id, b[i].id);
        EXPECT_EQ(a[i].knots, b[i].knots);
        EXPECT_EQ(a[i].rimKnots, b[i].rimKnots);
        EXPECT_EQ(a[i].rowMin, b[i].rowMin);
        EXPECT_EQ(a[i].rowMax, b[i].rowMax);
        EXPECT_EQ(a[i].colMin, b[i].colMin);
        EXPECT_EQ(a[i].colMax, b[i].colMax);
        EXPECT_EQ(0, std::memcmp(&a[i].areaMm2, &b[i].areaMm2, sizeof(double)));
        EXPECT_EQ(0, std::memcmp(a[i].centroidMm.data(), b[i].centroidMm.data(), 3 * sizeof(double)));
        EXPECT_EQ(0, std::memcmp(a[i].bboxMinMm.data(), b[i].bboxMinMm.data(), 3 * sizeof(double)));
        EXPECT_EQ(0, std::memcmp(a[i].bboxMaxMm.data(), b[i].bboxMaxMm.data(), 3 * sizeof(double)));
    }
}

TEST(StreamingAllocation, ReservedPushesNeverAllocate) {
    const ScanPass& pass = streamWithGaps();
    MesherParams params;
    params.cols = 1024;
    params.reserveRows = int(pass.lines.size());
    QuadMesher m(params, pass.sensor);
    const PushCounts c = pushAll(m, pass);
    EXPECT_EQ(0u, c.allocs) << c.allocatingPushes << " of " << pass.lines.size() << " pushes allocated";
    // The stream exercises the gap report: planted holes and dropouts complete gaps.
    EXPECT_GE(m.gaps().size(), 12u);
    EXPECT_EQ(m.gaps().size(), c.gapsCompleted);
    EXPECT_EQ(int(pass.lines.size()), m.grid().rows());
}

TEST(StreamingAllocation, ReserveWithoutPretouchNeverAllocates) {
    // What the session does: address space for the planned rows, pages touched as rows arrive.
    const ScanPass& pass = streamWithGaps();
    MesherParams params;
    params.cols = 1024;
    QuadMesher m(params, pass.sensor);
    m.reserve(int(pass.lines.size()), false);
    const PushCounts c = pushAll(m, pass);
    EXPECT_EQ(0u, c.allocs) << c.allocatingPushes << " of " << pass.lines.size() << " pushes allocated";
}

TEST(StreamingAllocation, ReservedStreamEqualsGrowOnDemand) {
    const ScanPass& pass = streamWithGaps();
    MesherParams params;
    params.cols = 1024;
    QuadMesher grown(params, pass.sensor);
    pushAll(grown, pass);
    params.reserveRows = int(pass.lines.size());
    QuadMesher reserved(params, pass.sensor);
    pushAll(reserved, pass);
    grown.finish();
    reserved.finish();
    expectSameGrids(grown.grid(), reserved.grid());
    expectSameGaps(grown.gaps(), reserved.gaps());
    EXPECT_EQ(grown.gapTracker().outsideKnots(), reserved.gapTracker().outsideKnots());
}

TEST(StreamingAllocation, ReusedStorageNeverAllocatesAndEqualsFresh) {
    // A session handing the previous pass's grid to the next pass's mesher: no reservation, no
    // pre-touch, yet no push allocates (the old grid's capacity is kept), and the result is the
    // fresh mesher's bit for bit.
    const ScanPass& pass = streamWithGaps();
    MesherParams params;
    params.cols = 1024;
    QuadMesher first(params, pass.sensor);
    first.reserve(int(pass.lines.size()), false);
    pushAll(first, pass);
    QuadMesher second(params, pass.sensor, first.takeGrid());
    second.reserve(int(pass.lines.size()), false);  // the gap tables (the grid has the capacity)
    const PushCounts c = pushAll(second, pass);
    EXPECT_EQ(0u, c.allocs) << c.allocatingPushes << " of " << pass.lines.size() << " pushes allocated";
    QuadMesher fresh(params, pass.sensor);
    pushAll(fresh, pass);
    second.finish();
    fresh.finish();
    expectSameGrids(fresh.grid(), second.grid());
    expectSameGaps(fresh.gaps(), second.gaps());
}

TEST(StreamingAllocation, GrowOnDemandAllocatesOnlyToGrow) {
    // Without a reservation the grid grows geometrically: allocating pushes are O(log rows),
    // never a steady per-push allocation.
    const ScanPass& pass = streamWithGaps();
    MesherParams params;
    params.cols = 1024;
    QuadMesher m(params, pass.sensor);
    const PushCounts c = pushAll(m, pass);
    EXPECT_LE(c.allocatingPushes, 40u);
}

TEST(StreamingAllocation, ReserveRejectsNegativeRows) {
    const ScanPass& pass = streamWithGaps();
    QuadMesher m(MesherParams{}, pass.sensor);
    EXPECT_THROW(m.reserve(-1), InvalidArgument);
}

}  // namespace
}  // namespace qs
