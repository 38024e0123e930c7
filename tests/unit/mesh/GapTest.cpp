// Gap finding (incremental, union-find over rows) and gap closing.
#include "core/common/Error.h"
#include "core/mesh/GapClosing.h"
#include "core/mesh/GapTracker.h"
#include "core/mesh/MeshPass.h"
#include "core/mesh/QuadMesher.h"
#include "tests/unit/mesh/MeshTestScenes.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

using namespace qs;
using namespace qs::test;

namespace {

/// A grid from a picture: '#' valid knot at (c, r, 0), '.' invalid.
QuadGrid gridFromPicture(const std::vector<std::string>& rows) {
    QuadGrid g(int(rows.size()), int(rows[0].size()));
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c)
            if (rows[std::size_t(r)][std::size_t(c)] == '#') g.setKnot(r, c, Eigen::Vector3f(float(c), float(r), 0.0f));
    return g;
}

/// Per-row spacing figures of the plane scan used below (laser 300 mm above z = 0, +-20 deg,
/// 600 points per line): the point spacing on the floor grows as 1/cos^2(theta) from the
/// centre, 0.35 mm at theta = 0 to 0.40 mm at 20 deg.
constexpr double kPointSpacingMaxMm = 0.40;

struct PlaneScan {
    SyntheticSurface surface = SyntheticSurface::plane({0, 0, 0}, {0, 0, 1});
    SimSensorParams sensor = downSensor(600);
    SimScanParams scan = alongY(150, 0.4, 0.0);
};

/// Discretisation tolerance of a planted disc of radius R found as a gap (derivation in
/// docs/mesher.md, "Gap area"): per row, the invalid knots span the missing chord L plus at most
/// one point spacing hp on each side (the bracketing points lie outside the disc), give or take
/// one column hc: an area error in [-hc, 2 hp + hc] * hr per row over the 2R/hr + 1 rows crossing
/// the disc; rows where the chord is shorter than (f - 1) hp are bridged, losing at most
/// 2 (f - 1) hp * hr near each pole.
double discAreaTolerance(double R, double hp, double hc, double hr, double f) {
    return (2.0 * R + hr) * (2.0 * hp + hc) + 4.0 * (f - 1.0) * hp * hr;
}

}  // namespace

TEST(GapTracker, MergingRunsBecomeOneGapOnceClosedFromBelow) {
    QuadGrid g = gridFromPicture({
        "#######",
        "#.#.#.#",
        "#.#.#.#",
        "#.....#",
        "#######",
        "#######",
    });
    GapTracker t;
    std::vector<int> provisional;
    for (int r = 0; r < g.rows(); ++r) {
        ChangedRegion ch;
        t.addRow(g, r, ch);
        provisional.push_back(t.provisionalComponents());
        if (r == 4) {
            EXPECT_EQ(ch.gapsCompleted, 1);
            EXPECT_EQ(ch.rowMin, 1);
            EXPECT_EQ(ch.rowMax, 3);
        }
    }
    t.finish();
    EXPECT_EQ(provisional, (std::vector<int>{0, 3, 3, 1, 0, 0}));
    ASSERT_EQ(t.gaps().size(), 1u);
    const Gap& gap = t.gaps()[0];
    EXPECT_EQ(gap.knots, 11u);
    EXPECT_EQ(gap.rowMin, 1);
    EXPECT_EQ(gap.rowMax, 3);
    EXPECT_EQ(gap.colMin, 1);
    EXPECT_EQ(gap.colMax, 5);
    EXPECT_NEAR(gap.areaMm2, 11.0, 1e-9);  // unit cells
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) EXPECT_EQ(g.gapId(r, c), g.valid(r, c) ? -1 : 0);
    EXPECT_EQ(t.outsideKnots(), 0u);
}

TEST(GapTracker, ComponentsReachingTheBorderAreOutside) {
    QuadGrid g = gridFromPicture({
        "##.####",  // touches row 0
        "##.####",
        "#######",
        "#..##.#",  // left one touches column 0 later
        "...##.#",
        "#######",
        "####..#",  // touches the last row: outside at finish()
        "####..#",
    });
    GapTracker t(4);
    for (int r = 0; r < g.rows(); ++r) {
        ChangedRegion ch;
        t.addRow(g, r, ch);
    }
    EXPECT_EQ(t.provisionalComponents(), 1);
    t.finish();
    ASSERT_EQ(t.gaps().size(), 1u);
    EXPECT_EQ(t.gaps()[0].knots, 2u);  // the column-5 pair of rows 3-4
    EXPECT_EQ(t.gaps()[0].colMin, 5);
    EXPECT_TRUE(t.gaps()[0].closable);
    EXPECT_EQ(t.outsideKnots(), 2u + 5u + 4u);
    EXPECT_EQ(g.gapId(0, 2), -1);
    EXPECT_EQ(g.gapId(3, 1), -1);
    EXPECT_EQ(g.gapId(4, 5), 0);
    ChangedRegion again;
    EXPECT_THROW(t.addRow(g, 0, again), InvalidArgument);
}

TEST(GapTracker, RejectsSkippedRows) {
    QuadGrid g(3, 3);
    GapTracker t;
    ChangedRegion ch;
    EXPECT_THROW(t.addRow(g, 1, ch), InvalidArgument);
}

TEST(PlantedHoles, DiscOnAPlaneIsOneGapWithItsArea) {
    PlaneScan s;
    const double R = 6.0;
    s.scan.holes.push_back({{10.0, 30.0, 0.0}, {0, 0, 1}, R});
    const ScanPass pass = simulateScan(s.surface, s.sensor, s.scan);
    MesherParams params;
    params.cols = 600;
    const MeshResult r = meshPass(pass, params);
    ASSERT_EQ(r.gaps.size(), 1u);
    const Gap& g = r.gaps[0];
    const double hc = (r.grid.position(75, 301) - r.grid.position(75, 300)).norm();
    const double hr = 0.4;
    const double tol = discAreaTolerance(R, kPointSpacingMaxMm, hc, hr, params.maxGapFactor);
    EXPECT_NEAR(g.areaMm2, kPi * R * R, tol) << "tolerance " << tol;
    // The rim's centroid is the disc centre up to a spacing; its bbox encloses the disc.
    EXPECT_NEAR(g.centroidMm.x(), 10.0, kPointSpacingMaxMm);
    EXPECT_NEAR(g.centroidMm.y(), 30.0, hr);
    EXPECT_NEAR(g.centroidMm.z(), 0.0, 1e-4);
    EXPECT_LE(g.bboxMinMm.x(), 10.0 - R);
    EXPECT_GE(g.bboxMaxMm.x(), 10.0 + R);
    EXPECT_NEAR(g.bboxMinMm.y(), 30.0 - R, 2 * hr);
    EXPECT_NEAR(g.bboxMaxMm.y(), 30.0 + R, 2 * hr);
    // The knots carrying the gap id are exactly the gap's knots, all invalid.
    std::size_t n = 0;
    for (std::size_t i = 0; i < r.grid.knotCount(); ++i)
        if (r.grid.gapIds()[i] == 0) {
            ++n;
            EXPECT_EQ(r.grid.validity()[i], 0);
        }
    EXPECT_EQ(n, g.knots);
    EXPECT_FALSE(g.closable);  // no fill limit given
}

TEST(PlantedHoles, FoundUnderNoiseAndDropoutWhileSingleDropoutsAreBridged) {
    PlaneScan s;
    s.sensor.noiseSigmaMm = 0.02;
    s.sensor.dropoutProbability = 0.01;
    s.sensor.seed = 42;
    const double R1 = 5.0, R2 = 3.0;
    s.scan.holes.push_back({{-30.0, 25.0, 0.0}, {0, 0, 1}, R1});
    s.scan.holes.push_back({{35.0, 40.0, 0.0}, {0, 0, 1}, R2});
    const ScanPass pass = simulateScan(s.surface, s.sensor, s.scan);
    MesherParams params;
    params.cols = 600;
    const MeshResult r = meshPass(pass, params);
    std::vector<const Gap*> big;
    for (const Gap& g : r.gaps) {
        if (g.knots > 20) {
            big.push_back(&g);
            continue;
        }
        // A single dropped point (gap 2h < 3h) is bridged; only the rare runs of 2-3 dropped
        // points (p^2, p^3 per point) leave a one-row gap of the knots between their neighbours.
        EXPECT_LE(g.knots, 4u);
        EXPECT_EQ(g.rowMin, g.rowMax);
    }
    ASSERT_EQ(big.size(), 2u);
    const double hr = 0.4, hc = 0.4;
    // Ordered by completion row: the R1 disc ends at y = 30, the R2 disc at y = 43.
    EXPECT_NEAR(big[0]->areaMm2, kPi * R1 * R1, discAreaTolerance(R1, kPointSpacingMaxMm, hc, hr, 3.0));
    EXPECT_NEAR(big[1]->areaMm2, kPi * R2 * R2, discAreaTolerance(R2, kPointSpacingMaxMm, hc, hr, 3.0));
    EXPECT_NEAR(big[0]->centroidMm.x(), -30.0, 0.5);
    EXPECT_NEAR(big[1]->centroidMm.x(), 35.0, 0.5);
}

TEST(PlantedHoles, HoleCutByTheScanBorderIsNotAGap) {
    PlaneScan s;
    s.scan.holes.push_back({{0.0, 1.0, 0.0}, {0, 0, 1}, 4.0});  // first rows at y = 0
    const ScanPass pass = simulateScan(s.surface, s.sensor, s.scan);
    MesherParams params;
    params.cols = 600;
    const MeshResult r = meshPass(pass, params);
    EXPECT_TRUE(r.gaps.empty());
    EXPECT_LT(r.grid.validCount(), r.grid.knotCount());
}

TEST(StreamingGaps, ReportDuringStreamingIsTheFinalReportOfCompletedRows) {
    const ScanPass pass = sampleScan("freeform");
    MesherParams params;
    params.cols = 640;
    params.thetaRange = ThetaRange::FromSensor;
    params.fillGapsMaxKnots = 30;  // sets the closable flags; the batch then also closes them
    const MeshResult batch = meshPass(pass, params);
    ASSERT_GE(batch.gaps.size(), 2u);  // the planted hole and occlusion shadows
    QuadMesher m(params, pass.sensor);
    for (std::size_t i = 0; i < pass.lines.size(); ++i) {
        m.push(pass.lines[i]);
        const int newest = int(i);
        std::size_t expected = 0;
        for (const Gap& g : batch.gaps) expected += g.rowMax < newest ? 1 : 0;
        ASSERT_EQ(m.gaps().size(), expected) << "after row " << newest;
        for (std::size_t k = 0; k < m.gaps().size(); ++k) {
            const Gap& a = m.gaps()[k];
            const Gap& b = batch.gaps[k];
            ASSERT_EQ(a.id, b.id);
            ASSERT_EQ(a.knots, b.knots);
            ASSERT_EQ(a.areaMm2, b.areaMm2);
            ASSERT_EQ(a.rowMin, b.rowMin);
            ASSERT_EQ(a.rowMax, b.rowMax);
            ASSERT_EQ(a.colMin, b.colMin);
            ASSERT_EQ(a.colMax, b.colMax);
            ASSERT_EQ(a.centroidMm, b.centroidMm);
            ASSERT_EQ(a.closable, b.closable);
            ASSERT_FALSE(a.closed);
        }
    }
    m.finish();
    EXPECT_EQ(m.gaps().size(), batch.gaps.size());
}

TEST(GapClosing, SmallHoleOnAPlaneIsFilledOnThePlaneLargeOneStaysOpen) {
    PlaneScan s;
    const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.2, 1.0).normalized();
    s.surface = SyntheticSurface::plane({0, 0, 0}, n);
    // Hole centres on the plane n . p = 0 (n is proportional to (0.1, 0.2, 1)).
    s.scan.holes.push_back({Eigen::Vector3d(-20.0, 20.0, -(0.1 * -20.0 + 0.2 * 20.0)), n, 1.5});
    s.scan.holes.push_back({Eigen::Vector3d(20.0, 40.0, -(0.1 * 20.0 + 0.2 * 40.0)), n, 5.0});
    const ScanPass pass = simulateScan(s.surface, s.sensor, s.scan);
    MesherParams params;
    params.cols = 600;
    params.fillGapsMaxKnots = 200;
    params.buildQuads = false;
    const MeshResult r = meshPass(pass, params);
    ASSERT_EQ(r.gaps.size(), 2u);
    const Gap& small = r.gaps[0].knots < r.gaps[1].knots ? r.gaps[0] : r.gaps[1];
    const Gap& large = r.gaps[0].knots < r.gaps[1].knots ? r.gaps[1] : r.gaps[0];
    EXPECT_TRUE(small.closable);
    EXPECT_TRUE(small.closed);
    EXPECT_FALSE(large.closable);
    EXPECT_FALSE(large.closed);
    EXPECT_EQ(r.gapsClosed, 1);
    EXPECT_EQ(r.knotsFilled, small.knots);
    const double eps = floatEps(100.0);
    for (int row = small.rowMin; row <= small.rowMax; ++row)
        for (int c = small.colMin; c <= small.colMax; ++c) {
            if (r.grid.gapId(row, c) != small.id) continue;
            ASSERT_TRUE(r.grid.valid(row, c));
            EXPECT_FLOAT_EQ(r.grid.weight(row, c), params.filledKnotWeight);
            EXPECT_LT(s.surface.distanceMm(r.grid.position(row, c).cast<double>()), eps);
        }
    for (int row = large.rowMin; row <= large.rowMax; ++row)
        for (int c = large.colMin; c <= large.colMax; ++c)
            if (r.grid.gapId(row, c) == large.id) {
                EXPECT_FALSE(r.grid.valid(row, c));
            }
    std::vector<Gap> gaps = r.gaps;
    QuadGrid grid = r.grid;
    EXPECT_THROW(closeGaps(grid, gaps, -1), InvalidArgument);
    EXPECT_THROW(closeGaps(grid, gaps, 5, 2.0f), InvalidArgument);
}

TEST(GapClosing, InterpolationIsExactForAnAffineGrid) {
    QuadGrid g = gridFromPicture({
        "######",
        "##..##",
        "#...##",
        "######",
    });
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c)
            if (g.valid(r, c)) g.setKnot(r, c, Eigen::Vector3f(float(2 * c + r), float(3 * r), float(c - r)));
    GapTracker t(10);
    for (int r = 0; r < g.rows(); ++r) {
        ChangedRegion ch;
        t.addRow(g, r, ch);
    }
    t.finish();
    ASSERT_EQ(t.gaps().size(), 1u);
    std::vector<Gap> gaps = t.gaps();
    const GapClosingResult res = closeGaps(g, gaps, 10, 0.25f);
    EXPECT_EQ(res.knotsFilled, 5u);
    for (int r = 1; r <= 2; ++r)
        for (int c = 1; c <= 3; ++c) {
            ASSERT_TRUE(g.valid(r, c));
            EXPECT_LT((g.position(r, c) - Eigen::Vector3f(float(2 * c + r), float(3 * r), float(c - r))).norm(), 1e-5f);
        }
}

TEST(PlantedHoles, HoleOnANoisySphereHasTheAreaOfItsCap) {
    const double R = 40.0, r = 5.0;
    const auto sphere = SyntheticSurface::sphere({0, 0, 0}, R);
    auto sensor = downSensor(500);
    sensor.fanMinDeg = -9.0;
    sensor.fanMaxDeg = 9.0;
    sensor.noiseSigmaMm = 0.01;
    sensor.seed = 5;
    SimScanParams scan = alongY(100, 0.3, -15.0);
    // Removes the points within 5 mm of the z axis near the pole: a spherical cap.
    scan.holes.push_back({{0.0, 0.0, R}, {0, 0, 1}, r});
    const ScanPass pass = simulateScan(sphere, sensor, scan);
    MesherParams params;
    params.cols = 500;
    const MeshResult res = meshPass(pass, params);
    // Besides the cap, only a few dummy knots at grazing incidence near the silhouette, where the
    // spacing grows faster than the line's median allows.
    const Gap* cap = nullptr;
    for (const Gap& g : res.gaps) {
        if (g.knots > 100) {
            ASSERT_EQ(cap, nullptr);
            cap = &g;
        } else {
            EXPECT_LE(g.knots, 4u);
            EXPECT_TRUE(g.colMax < 40 || g.colMin > 460) << "col " << g.colMin;
        }
    }
    ASSERT_NE(cap, nullptr);
    const double capArea = 2.0 * kPi * R * (R - std::sqrt(R * R - r * r));
    // Point and column spacing near the pole: 260 mm * (18 deg / 499) = 0.16 mm (<= 0.2 mm
    // within the cap's rim); rows 0.3 mm apart.
    const double tol = discAreaTolerance(r, 0.2, 0.2, 0.3, params.maxGapFactor);
    EXPECT_NEAR(cap->areaMm2, capArea, tol) << "tolerance " << tol;
    EXPECT_NEAR(cap->centroidMm.x(), 0.0, 0.3);
    EXPECT_NEAR(cap->centroidMm.y(), 0.0, 0.3);
}

namespace {

/// Reference gap statistics from a finished grid, independent of the tracker's run order: every
/// valid 4-neighbour of every knot with this gap id is one rim sample (so a rim knot next to
/// several gap knots counts once per adjacency, as documented in GapTracker). The tracker
/// computes a gap when the row after its last one arrives, so the reference sees only the rows
/// up to rowMax + 1 of the gap (a rim knot of that row has no forward row difference yet).
struct RefGap {
    std::size_t knots = 0, rim = 0;
    int rowMin = 1 << 30, rowMax = -1;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
    double areaSum = 0.0;
    std::size_t areaSamples = 0;
};

std::vector<RefGap> referenceGaps(const QuadGrid& g, std::size_t count) {
    std::vector<RefGap> out(count);
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c)
            if (const std::int32_t id = g.gapId(r, c); id >= 0) {
                RefGap& ref = out[std::size_t(id)];
                ++ref.knots;
                ref.rowMin = std::min(ref.rowMin, r);
                ref.rowMax = std::max(ref.rowMax, r);
            }
    int rowLimit = g.rows();
    auto ok = [&](int r, int c) { return r < rowLimit && g.inside(r, c) && g.valid(r, c); };
    auto p = [&](int r, int c) { return g.position(r, c).cast<double>(); };
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
            const std::int32_t id = g.gapId(r, c);
            if (id < 0) continue;
            RefGap& ref = out[std::size_t(id)];
            rowLimit = ref.rowMax + 2;
            const int nb[4][2] = {{r, c - 1}, {r, c + 1}, {r - 1, c}, {r + 1, c}};
            for (const auto& n : nb) {
                const int rr = n[0], cc = n[1];
                if (!ok(rr, cc)) continue;
                const Eigen::Vector3d q = p(rr, cc);
                ref.sum += q;
                ref.lo = ref.lo.cwiseMin(q);
                ref.hi = ref.hi.cwiseMax(q);
                ++ref.rim;
                Eigen::Vector3d ec, er;
                bool hasC = true, hasR = true;
                if (ok(rr, cc + 1)) ec = p(rr, cc + 1) - q;
                else if (ok(rr, cc - 1)) ec = q - p(rr, cc - 1);
                else hasC = false;
                if (ok(rr + 1, cc)) er = p(rr + 1, cc) - q;
                else if (ok(rr - 1, cc)) er = q - p(rr - 1, cc);
                else hasR = false;
                if (hasC && hasR) {
                    ref.areaSum += ec.cross(er).norm();
                    ++ref.areaSamples;
                }
            }
        }
    return out;
}

}  // namespace

TEST(StreamingGaps, GapStatisticsEqualAReferenceFromTheFinalGrid) {
    // Free-form part with planted holes of several sizes and random dropouts: many gaps, large
    // and small, completed while streaming. The tracker's statistics (summed in its run order)
    // must equal the reference (row-major order): counts and boxes exactly, sums to 1e-9.
    SimSensorParams s = downSensor(600);
    s.noiseSigmaMm = 0.01;
    s.dropoutProbability = 0.004;
    SimScanParams p = alongY(300, 0.2, -30.0);
    const SyntheticSurface part = SyntheticSurface::castingPart();
    for (int i = 0; i < 8; ++i) {
        PlantedHole h;
        h.centerMm = {-40.0 + 11.0 * double(i), -26.0 + 7.0 * double(i), 0.0};
        h.centerMm.z() = part.heightAt(h.centerMm.x(), h.centerMm.y());
        h.radiusMm = 0.8 + 0.6 * double(i % 4);
        p.holes.push_back(h);
    }
    const ScanPass pass = simulateScan(part, s, p);
    MesherParams mp;
    mp.reserveRows = p.lines;
    QuadMesher m(mp, pass.sensor);
    for (const auto& l : pass.lines) m.push(l);
    m.finish();
    const std::vector<Gap>& gaps = m.gaps();
    ASSERT_GE(gaps.size(), 8u);
    const std::vector<RefGap> ref = referenceGaps(m.grid(), gaps.size());
    std::size_t large = 0;
    for (std::size_t i = 0; i < gaps.size(); ++i) {
        const Gap& g = gaps[i];
        const RefGap& r = ref[i];
        SCOPED_TRACE("gap " + std::to_string(i));
        EXPECT_EQ(g.knots, r.knots);
        EXPECT_EQ(g.rowMin, r.rowMin);
        EXPECT_EQ(g.rowMax, r.rowMax);
        EXPECT_EQ(g.rimKnots, r.rim);
        ASSERT_GT(r.rim, 0u);
        large += g.knots >= 100 ? 1 : 0;
        EXPECT_EQ(g.bboxMinMm, r.lo);
        EXPECT_EQ(g.bboxMaxMm, r.hi);
        const Eigen::Vector3d c = r.sum / double(r.rim);
        EXPECT_LE((g.centroidMm - c).norm(), 1e-9 * (1.0 + c.norm()));
        ASSERT_GT(r.areaSamples, 0u);
        const double area = double(r.knots) * r.areaSum / double(r.areaSamples);
        EXPECT_NEAR(g.areaMm2, area, 1e-9 * area);
    }
    EXPECT_GE(large, 4u);  // the planted holes
}
