// bench_mesh: the grid-projection mesher on an in-memory ScanPass of a smooth free-form
// surface (core/sim castingPart), single thread.
//   BM_BatchMeshPass        batch projection + gap report + quad faces, items = input points
//                           (warm heap: freed memory stays mapped, as in a long-running app)
//   BM_BatchMeshPassReused  the same through meshPass(pass, params, result) reusing the previous
//                           run's grid and face storage (no allocation, no page faults)
//   BM_BatchMeshPassCold    the same with the heap returned to the OS after every run: every run
//                           pays first-touch page faults for its ~75 MB of output
// main() sets M_MMAP_THRESHOLD/M_TRIM_THRESHOLD so that the glibc heap keeps freed blocks.
//   BM_StreamingPush2048    one 2048-point scanline push incl. the gap update; p50/p99 in us
//   BM_GridMemory           grid bytes per knot
//   BM_OrganizedMeshPass    organized 2000 x 1000 cloud mapped directly + quad faces
//   BM_PclOrganizedFastMesh pcl::OrganizedFastMesh QUAD_MESH on the same cloud (if PCL found)
//   BM_PclVsOurs            both in the same run; counter pcl_over_ours = pcl_time / our_time
#include "bench/mesh/PclCompare.h"
#include "core/mesh/GridTriangulation.h"
#include "core/mesh/MeshPass.h"
#include "core/mesh/QuadMesher.h"
#include "core/sim/ScanSimulator.h"

#include <benchmark/benchmark.h>

#include <malloc.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

/// CPU time of this thread (the machine is shared; wall time includes other processes).
double threadCpuS() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

qs::ScanPass makeFreeform(int points, int lines) {
    qs::SimSensorParams s;
    s.laserOriginMm = {0.0, 0.0, 300.0};
    s.fanMinDeg = -20.0;
    s.fanMaxDeg = 20.0;
    s.pointsPerLine = points;
    s.noiseSigmaMm = 0.01;
    qs::SimScanParams p;
    p.lines = lines;
    p.stepMm = {0.0, 100.0 / lines, 0.0};
    p.startOffsetMm = {0.0, -50.0, 0.0};
    return qs::simulateScan(qs::SyntheticSurface::castingPart(), s, p);
}

const qs::ScanPass& freeform2000x1000() {
    static const qs::ScanPass pass = makeFreeform(2000, 1000);
    return pass;
}

const qs::ScanPass& freeform2048() {
    static const qs::ScanPass pass = makeFreeform(2048, 1000);
    return pass;
}

/// The organized 2000 x 1000 cloud: the batch grid of the free-form pass, NaN where invalid.
const qs::ScanPass& organized2000x1000() {
    static const qs::ScanPass pass = [] {
        qs::MesherParams mp;
        mp.cols = 2000;
        mp.buildQuads = false;
        const qs::MeshResult r = qs::meshPass(freeform2000x1000(), mp);
        qs::ScanPass o;
        o.gridCols = r.grid.cols();
        o.lines.resize(std::size_t(r.grid.rows()));
        const float nan = std::numeric_limits<float>::quiet_NaN();
        for (int row = 0; row < r.grid.rows(); ++row) {
            auto& l = o.lines[std::size_t(row)];
            l.id = row;
            l.laserOrigin = r.grid.rowInfo(row).laserOrigin;
            l.points.resize(std::size_t(r.grid.cols()));
            for (int c = 0; c < r.grid.cols(); ++c)
                l.points[std::size_t(c)] = r.grid.valid(row, c) ? r.grid.position(row, c) : Eigen::Vector3f(nan, nan, nan);
        }
        return o;
    }();
    return pass;
}

void BM_BatchMeshPass(benchmark::State& state) {
    const qs::ScanPass& pass = freeform2000x1000();
    qs::MesherParams params;
    params.cols = 2000;
    std::size_t quads = 0;
    for (auto _ : state) {
        qs::MeshResult r = qs::meshPass(pass, params);
        quads = r.quads.size();
        benchmark::DoNotOptimize(r.grid.positions().data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pass.pointCount()));
    state.counters["quads"] = double(quads);
    state.counters["points"] = double(pass.pointCount());
}
BENCHMARK(BM_BatchMeshPass)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_BatchMeshPassReused(benchmark::State& state) {
    const qs::ScanPass& pass = freeform2000x1000();
    qs::MesherParams params;
    params.cols = 2000;
    qs::MeshResult r;  // grid and face storage reused from run to run (meshPass overload)
    for (auto _ : state) {
        qs::meshPass(pass, params, r);
        benchmark::DoNotOptimize(r.grid.positions().data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pass.pointCount()));
    state.counters["quads"] = double(r.quads.size());
}
BENCHMARK(BM_BatchMeshPassReused)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_BatchMeshPassCold(benchmark::State& state) {
    const qs::ScanPass& pass = freeform2000x1000();
    qs::MesherParams params;
    params.cols = 2000;
    for (auto _ : state) {
        {
            qs::MeshResult r = qs::meshPass(pass, params);
            benchmark::DoNotOptimize(r.grid.positions().data());
            state.PauseTiming();
        }
        malloc_trim(0);
        state.ResumeTiming();
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pass.pointCount()));
}
BENCHMARK(BM_BatchMeshPassCold)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_StreamingPush2048(benchmark::State& state) {
    const qs::ScanPass& pass = freeform2048();
    qs::MesherParams params;
    params.cols = 2048;
    params.reserveRows = int(pass.lines.size());
    std::vector<double> us, cpuUs;  // wall and thread-CPU latency of each push
    us.reserve(1 << 20);
    cpuUs.reserve(1 << 20);
    auto mesher = std::make_unique<qs::QuadMesher>(params, pass.sensor);
    std::size_t next = 0;
    for (auto _ : state) {
        if (next == pass.lines.size()) {
            state.PauseTiming();
            mesher = std::make_unique<qs::QuadMesher>(params, pass.sensor);
            next = 0;
            state.ResumeTiming();
        }
        const auto t0 = Clock::now();
        const double c0 = threadCpuS();
        const qs::ChangedRegion ch = mesher->push(pass.lines[next++]);
        const double c1 = threadCpuS();
        const auto t1 = Clock::now();
        benchmark::DoNotOptimize(ch);
        us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
        cpuUs.push_back(1e6 * (c1 - c0));
    }
    std::sort(us.begin(), us.end());
    std::sort(cpuUs.begin(), cpuUs.end());
    auto pct = [](const std::vector<double>& v, double q) {
        return v.empty() ? 0.0 : v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
    };
    state.counters["p50_us"] = pct(us, 0.50);
    state.counters["p99_us"] = pct(us, 0.99);
    state.counters["max_us"] = us.empty() ? 0.0 : us.back();
    // Thread CPU time excludes preemption by other processes on this shared machine.
    state.counters["cpu_p50_us"] = pct(cpuUs, 0.50);
    state.counters["cpu_p99_us"] = pct(cpuUs, 0.99);
    state.counters["pushes"] = double(us.size());
}
BENCHMARK(BM_StreamingPush2048)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

void BM_GridMemory(benchmark::State& state) {
    const qs::ScanPass& pass = freeform2000x1000();
    qs::MesherParams params;
    params.cols = 2000;
    params.buildQuads = false;
    qs::MeshResult r;
    for (auto _ : state) {
        r = qs::meshPass(pass, params);
        benchmark::DoNotOptimize(r.grid.positions().data());
    }
    state.counters["bytes_per_knot"] = double(r.grid.memoryBytes()) / double(r.grid.knotCount());
    state.counters["knots"] = double(r.grid.knotCount());
}
BENCHMARK(BM_GridMemory)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_OrganizedMeshPass(benchmark::State& state) {
    const qs::ScanPass& pass = organized2000x1000();
    qs::MesherParams params;
    for (auto _ : state) {
        qs::MeshResult r = qs::meshPass(pass, params);
        benchmark::DoNotOptimize(r.quads.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pass.pointCount()));
}
BENCHMARK(BM_OrganizedMeshPass)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_Triangulate(benchmark::State& state) {
    qs::MesherParams params;
    params.cols = 2000;
    params.buildQuads = false;
    const qs::MeshResult r = qs::meshPass(freeform2000x1000(), params);
    for (auto _ : state) {
        auto tris = qs::triangulateGrid(r.grid);
        benchmark::DoNotOptimize(tris.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(r.grid.knotCount()));
}
BENCHMARK(BM_Triangulate)->Unit(benchmark::kMillisecond);

void BM_Smoothing1Iteration(benchmark::State& state) {
    qs::MesherParams params;
    params.cols = 2000;
    params.buildQuads = false;
    const qs::MeshResult r = qs::meshPass(freeform2000x1000(), params);
    qs::SmoothingParams sp;
    sp.iterations = 1;
    for (auto _ : state) {
        qs::QuadGrid g = r.grid;
        qs::smoothGrid(g, sp);
        benchmark::DoNotOptimize(g.positions().data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(r.grid.knotCount()));
}
BENCHMARK(BM_Smoothing1Iteration)->Unit(benchmark::kMillisecond);

#if QS_HAVE_PCL
std::vector<float> organizedXyz() {
    const qs::ScanPass& pass = organized2000x1000();
    std::vector<float> xyz;
    xyz.reserve(pass.pointCount() * 3);
    for (const auto& l : pass.lines)
        for (const auto& p : l.points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    return xyz;
}

void BM_PclOrganizedFastMesh(benchmark::State& state) {
    const std::vector<float> xyz = organizedXyz();
    qs::bench::PclCloud cloud(xyz, 2000, 1000);
    std::size_t polys = 0;
    for (auto _ : state) polys = cloud.quadMesh();
    state.SetItemsProcessed(std::int64_t(state.iterations()) * 2000 * 1000);
    state.counters["polygons"] = double(polys);
}
BENCHMARK(BM_PclOrganizedFastMesh)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_PclVsOurs(benchmark::State& state) {
    const std::vector<float> xyz = organizedXyz();
    qs::bench::PclCloud cloud(xyz, 2000, 1000);
    const qs::ScanPass& pass = organized2000x1000();
    std::vector<double> pclS, oursS;
    std::size_t ourQuads = 0, pclPolys = 0;
    for (auto _ : state) {
        const double t0 = threadCpuS();
        pclPolys = cloud.quadMesh();
        const double t1 = threadCpuS();
        const qs::MeshResult r = qs::meshPass(pass, qs::MesherParams{});
        const double t2 = threadCpuS();
        ourQuads = r.quads.size();
        pclS.push_back(t1 - t0);
        oursS.push_back(t2 - t1);
    }
    std::sort(pclS.begin(), pclS.end());
    std::sort(oursS.begin(), oursS.end());
    const double pclMed = pclS[pclS.size() / 2], oursMed = oursS[oursS.size() / 2];
    state.counters["pcl_ms"] = pclMed * 1e3;
    state.counters["ours_ms"] = oursMed * 1e3;
    state.counters["pcl_over_ours"] = pclMed / oursMed;
    state.counters["pcl_polygons"] = double(pclPolys);
    state.counters["our_quads"] = double(ourQuads);
}
BENCHMARK(BM_PclVsOurs)->Unit(benchmark::kMillisecond)->Iterations(9);
#endif

}  // namespace

int main(int argc, char** argv) {
    // Keep freed memory in the heap (no munmap/trim between iterations), see the header comment.
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
