// bench_mesh: the grid-projection mesher on an in-memory ScanPass of a smooth free-form
// surface (core/sim castingPart), single thread.
//   BM_BatchMeshPass        batch projection + gap report + quad faces, items = input points
//                           (warm heap: freed memory stays mapped, as in a long-running app)
//   BM_BatchMeshPassReused  the same through meshPass(pass, params, result) reusing the previous
//                           run's grid and face storage (no allocation, no page faults)
//   BM_BatchMeshPassCold    the same with the heap returned to the OS after every run: every run
//                           pays first-touch page faults for its ~75 MB of output
// main() sets M_MMAP_THRESHOLD/M_TRIM_THRESHOLD so that the glibc heap keeps freed blocks.
//   BM_StreamingPush2048    one 2048-point scanline push incl. the gap update and report, over a
//                           2400-line stream with gaps; p50/p99/p99.9 wall and thread CPU, in us,
//                           and what the pushes do (page faults, allocations, gap completions)
//   BM_StreamingPush2048NoPretouch  the same with rows reserved but not pre-touched, fresh pages
//                           for each stream (what core/session does): first-touch faults
//   BM_StreamingPush2048ReusedGrid  reserved, not pre-touched, into the previous stream's grid
//   BM_StreamingPush2048Prefaulted  reserved, not pre-touched, fresh pages faulted in by a helper
//                           thread while the stream runs (core/session's GridPrefault)
//   BM_GridMemory           grid bytes per knot
//   BM_OrganizedMeshPass    organized 2000 x 1000 cloud mapped directly + quad faces
//   BM_PclOrganizedFastMesh pcl::OrganizedFastMesh QUAD_MESH on the same cloud (if PCL found)
//   BM_PclVsOurs            both in the same run; counter pcl_over_ours = pcl_time / our_time
#include "bench/mesh/PclCompare.h"
#include "core/common/MemoryAdvice.h"
#include "bench/mesh/StreamingScene.h"
#include "core/mesh/GridTriangulation.h"
#include "core/mesh/MeshPass.h"
#include "core/mesh/QuadMesher.h"
#include "core/session/GridPrefault.h"
#include "core/sim/ScanSimulator.h"

#include <benchmark/benchmark.h>

#include <malloc.h>
#include <linux/perf_event.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

// GCC 12 flags free() in the replaced operator delete as mismatched with operator new once both
// are inlined into vector code (a false positive: this operator new allocates with malloc).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

/// Counts operator new calls (the streaming benchmarks report pushes that allocate).
std::atomic<std::uint64_t> g_allocs{0};

void* operator new(std::size_t n) {
    g_allocs.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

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

/// Per-push record of the streaming benchmarks.
struct PushSample {
    double wallUs, cpuUs;
    long faults;           ///< minor + major page faults during the push (getrusage)
    std::uint64_t allocs;  ///< operator new calls during the push
    double instructions;   ///< user-space instructions of the push (-1: no perf events)
    int row, gapsCompleted;
};

double pct(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

long pageFaults() {
    rusage ru{};
    getrusage(RUSAGE_THREAD, &ru);  // this thread: not the helper of Storage::Prefaulted
    return ru.ru_minflt + ru.ru_majflt;
}

/// User-space instructions retired by this thread (perf_event_open; load-independent, unlike
/// time). Unavailable (read() = -1) when perf events are not permitted.
class InstructionCounter {
public:
    InstructionCounter() {
        perf_event_attr attr{};
        attr.type = PERF_TYPE_HARDWARE;
        attr.size = sizeof(attr);
        attr.config = PERF_COUNT_HW_INSTRUCTIONS;
        attr.exclude_kernel = 1;
        attr.exclude_hv = 1;
        m_fd = int(syscall(SYS_perf_event_open, &attr, 0, -1, -1, 0));
    }
    ~InstructionCounter() {
        if (m_fd >= 0) close(m_fd);
    }
    InstructionCounter(const InstructionCounter&) = delete;
    InstructionCounter& operator=(const InstructionCounter&) = delete;
    long long read() const {
        long long v = -1;
        if (m_fd < 0 || ::read(m_fd, &v, sizeof(v)) != ssize_t(sizeof(v))) return -1;
        return v;
    }

private:
    int m_fd = -1;
};

/// A long stream (2400 lines of 2048 points, 240 mm of the free-form part) with planted holes
/// and random dropouts, so that gaps complete all along the stream (StreamingScene.h).
const qs::ScanPass& freeform2048Long() {
    static const qs::ScanPass pass = qs::bench::makeStreamingScene();
    return pass;
}

/// How the streaming benchmark prepares the mesher of each stream (each pass of a session).
enum class Storage {
    Pretouched,  ///< MesherParams::reserveRows: reserved and pre-touched before the stream
    Untouched,   ///< reserve(rows, false), fresh memory (core/session before GridPrefault)
    Reused,      ///< reserve(rows, false) into the previous stream's grid (QuadGrid&& overload)
    Prefaulted,  ///< reserve(rows, false), fresh memory, huge-page advice and GridPrefault from the
                 ///< first push on (core/session's ensureMesh)
};

/// One push as a session does it: push, then the changed region and the gap report are read.
/// Storage::Untouched reserves the rows without touching them and returns the previous stream's
/// pages to the OS, so that the pushes pay the first-touch page faults of their rows.
void streamingPush(benchmark::State& state, Storage storage) {
    const qs::ScanPass& pass = freeform2048Long();
    qs::MesherParams params;
    params.cols = 2048;
    params.reserveRows = storage == Storage::Pretouched ? int(pass.lines.size()) : 0;
    std::vector<PushSample> samples;
    samples.reserve(1 << 20);
    std::unique_ptr<qs::QuadMesher> mesher;
    std::unique_ptr<qs::GridPrefault> prefault;
    auto makeMesher = [&] {
        prefault.reset();  // before its grid goes
        std::unique_ptr<qs::QuadMesher> m;
        if (storage == Storage::Reused && mesher) {
            m = std::make_unique<qs::QuadMesher>(params, pass.sensor, mesher->takeGrid());
        } else {
            mesher.reset();
            // A session's next pass gets fresh memory from the OS, not the previous pass's
            // pages: return them, so that untouched pushes pay their first-touch faults.
            malloc_trim(0);
            m = std::make_unique<qs::QuadMesher>(params, pass.sensor);
        }
        // The first Reused stream stands for the session's previous pass: its pages are touched.
        const bool touch = storage == Storage::Reused && !mesher;
        if (storage != Storage::Pretouched) m->reserve(int(pass.lines.size()), touch);
        if (storage == Storage::Prefaulted) {
            // As core/session's ensureMesh: huge-page advice, then the helper.
            const qs::QuadGrid& g = m->grid();
            qs::adviseHugePages(g.positions().data(), g.positions().capacity() * sizeof(Eigen::Vector3f));
            qs::adviseHugePages(g.weights().data(), g.weights().capacity() * sizeof(float));
            qs::adviseHugePages(g.validity().data(), g.validity().capacity());
            qs::adviseHugePages(g.gapIds().data(), g.gapIds().capacity() * sizeof(std::int32_t));
            prefault = std::make_unique<qs::GridPrefault>(g);
        }
        return m;
    };
    mesher = makeMesher();
    const InstructionCounter instr;
    std::size_t next = 0, gapsSeen = 0;
    for (auto _ : state) {
        if (next == pass.lines.size()) {
            state.PauseTiming();
            mesher = makeMesher();
            next = 0;
            state.ResumeTiming();
        }
        const long f0 = pageFaults();
        const long long i0 = instr.read();
        const std::uint64_t a0 = g_allocs.load(std::memory_order_relaxed);
        const auto t0 = Clock::now();
        const double c0 = threadCpuS();
        const qs::ChangedRegion ch = mesher->push(pass.lines[next]);
        const std::vector<qs::Gap>& gaps = mesher->gaps();
        gapsSeen += gaps.size();
        const double c1 = threadCpuS();
        const auto t1 = Clock::now();
        const std::uint64_t a1 = g_allocs.load(std::memory_order_relaxed);
        const long long i1 = instr.read();
        const long f1 = pageFaults();
        benchmark::DoNotOptimize(ch);
        samples.push_back(PushSample{std::chrono::duration<double, std::micro>(t1 - t0).count(), 1e6 * (c1 - c0),
                                     f1 - f0, a1 - a0, i0 >= 0 && i1 >= 0 ? double(i1 - i0) : -1.0, int(next),
                                     ch.gapsCompleted});
        ++next;
    }
    benchmark::DoNotOptimize(gapsSeen);
    std::vector<double> wall, cpu, ins;
    wall.reserve(samples.size());
    cpu.reserve(samples.size());
    for (const auto& s : samples) {
        wall.push_back(s.wallUs);
        cpu.push_back(s.cpuUs);
        if (s.instructions >= 0.0) ins.push_back(s.instructions);
    }
    // Instructions per push (load-independent): a flat distribution means the slow pushes do
    // no more work than the others (the tail is the machine), a long one means they do.
    if (!ins.empty()) {
        state.counters["kinstr_p50"] = pct(ins, 0.50) * 1e-3;
        state.counters["kinstr_p99"] = pct(ins, 0.99) * 1e-3;
        state.counters["kinstr_p999"] = pct(ins, 0.999) * 1e-3;
    }
    const double p50 = pct(wall, 0.50), cpuP50 = pct(cpu, 0.50), cpuP99 = pct(cpu, 0.99);
    state.counters["p50_us"] = p50;
    state.counters["p99_us"] = pct(wall, 0.99);
    state.counters["p999_us"] = pct(wall, 0.999);
    state.counters["max_us"] = pct(wall, 1.0);
    // Thread CPU time excludes preemption by other processes on this shared machine.
    state.counters["cpu_p50_us"] = cpuP50;
    state.counters["cpu_p99_us"] = cpuP99;
    state.counters["cpu_p999_us"] = pct(cpu, 0.999);
    state.counters["pushes"] = double(samples.size());
    // What the pushes do: share of pushes that page-faulted / allocated / completed a gap, over
    // all pushes and over the slow ones (CPU time above the CPU p99).
    std::size_t faulted = 0, allocated = 0, slow = 0, slowFaulted = 0, slowAllocated = 0, slowGaps = 0;
    double faults = 0.0;
    for (const auto& s : samples) {
        faulted += s.faults > 0 ? 1 : 0;
        allocated += s.allocs > 0 ? 1 : 0;
        faults += double(s.faults);
        if (s.cpuUs > cpuP99) {
            ++slow;
            slowFaulted += s.faults > 0 ? 1 : 0;
            slowAllocated += s.allocs > 0 ? 1 : 0;
            slowGaps += s.gapsCompleted > 0 ? 1 : 0;
        }
    }
    const double nS = double(std::max<std::size_t>(samples.size(), 1)), nSlow = double(std::max<std::size_t>(slow, 1));
    state.counters["faults_per_push"] = faults / nS;
    state.counters["pct_faulting"] = 100.0 * double(faulted) / nS;
    state.counters["pct_allocating"] = 100.0 * double(allocated) / nS;
    state.counters["slow_pct_faulting"] = 100.0 * double(slowFaulted) / nSlow;
    state.counters["slow_pct_allocating"] = 100.0 * double(slowAllocated) / nSlow;
    state.counters["slow_pct_gap"] = 100.0 * double(slowGaps) / nSlow;
    if (const char* dump = std::getenv("QS_BENCH_PUSH_DUMP")) {
        if (std::FILE* f = std::fopen(dump, "w")) {
            std::fprintf(f, "row wall_us cpu_us faults allocs gaps instructions\n");
            for (const auto& s : samples)
                std::fprintf(f, "%d %.3f %.3f %ld %llu %d %.0f\n", s.row, s.wallUs, s.cpuUs, s.faults,
                             static_cast<unsigned long long>(s.allocs), s.gapsCompleted, s.instructions);
            std::fclose(f);
        }
    }
}

void BM_StreamingPush2048(benchmark::State& state) { streamingPush(state, Storage::Pretouched); }
BENCHMARK(BM_StreamingPush2048)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

void BM_StreamingPush2048NoPretouch(benchmark::State& state) { streamingPush(state, Storage::Untouched); }
BENCHMARK(BM_StreamingPush2048NoPretouch)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

void BM_StreamingPush2048ReusedGrid(benchmark::State& state) { streamingPush(state, Storage::Reused); }
BENCHMARK(BM_StreamingPush2048ReusedGrid)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

void BM_StreamingPush2048Prefaulted(benchmark::State& state) { streamingPush(state, Storage::Prefaulted); }
BENCHMARK(BM_StreamingPush2048Prefaulted)->Unit(benchmark::kMicrosecond)->MinTime(3.0);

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
