// mesh_push_probe: the streaming push of BM_StreamingPush2048 (StreamingScene.h, pre-touched
// grid) in a plain loop, for instruction counts per push under valgrind, which are repeatable on
// a shared machine where timings are not:
//   mesh_push_probe --cache /tmp/stream.qscan          (first run simulates and writes the cache)
//   valgrind --tool=callgrind --toggle-collect='qs::QuadMesher::push(*'
//            build/bench/mesh/mesh_push_probe --cache /tmp/stream.qscan
// Instructions per push = the collected Ir / the printed push count. It also prints thread-CPU
// and wall p50/p99/p99.9 per push (us), for A/B runs alternating two builds (--streams N).
// The cache keeps the simulation (slow under valgrind) out of the run; without --cache the
// stream is simulated. --lines N pushes only the first N lines (a quicker callgrind run).
// --warm-line reads each line's points before its push (outside the timing): the push without
// the cache misses of its input, to tell memory stalls from work.
// --warm-row prefetches the row the push will write (its reserved, pre-touched storage in all four
// knot arrays) into the cache before the push (outside the timing): the push without the cache
// misses of its output row.
// --checksum prints an FNV-1a hash of each stream's final grid (positions, weights, validity, gap
// ids: bytes), to compare two builds' grids bit for bit.
// --cols N meshes into N columns instead of 2048 (columns no longer on the points' rays: the
// single-run kernel's walked blocks).
// --reverse reverses every line's points (theta decreasing along the line).
// --scalar runs the scalar projection kernels on an AVX2 machine (ProjectionKernels.h), for A/B.
#include "bench/mesh/StreamingScene.h"
#include "core/io/QscanReader.h"
#include "core/io/QscanWriter.h"
#include "core/mesh/ProjectionKernels.h"
#include "core/mesh/QuadMesher.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <sys/stat.h>
#include <time.h>
#include <vector>

namespace {

double threadCpuUs() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e6 * double(ts.tv_sec) + 1e-3 * double(ts.tv_nsec);
}

double pct(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

}  // namespace

int main(int argc, char** argv) {
    try {
        std::string cache;
        int streams = 1;
        int lines = 0;  // 0 = all
        bool warmLine = false;
        bool warmRow = false;
        bool checksum = false;
        int columns = 2048;
        bool reverse = false;
        for (int i = 1; i < argc; ++i) {
            if (!std::strcmp(argv[i], "--cache") && i + 1 < argc) cache = argv[++i];
            else if (!std::strcmp(argv[i], "--streams") && i + 1 < argc) streams = std::atoi(argv[++i]);
            else if (!std::strcmp(argv[i], "--lines") && i + 1 < argc) lines = std::atoi(argv[++i]);
            else if (!std::strcmp(argv[i], "--warm-line")) warmLine = true;
            else if (!std::strcmp(argv[i], "--warm-row")) warmRow = true;
            else if (!std::strcmp(argv[i], "--checksum")) checksum = true;
            else if (!std::strcmp(argv[i], "--cols") && i + 1 < argc) columns = std::atoi(argv[++i]);
            else if (!std::strcmp(argv[i], "--reverse")) reverse = true;
            else if (!std::strcmp(argv[i], "--scalar")) qs::projection::simdKernelsAllowed() = false;
            else {
                std::fprintf(stderr,
                             "usage: mesh_push_probe [--cache FILE.qscan] [--streams N] [--lines N] [--warm-line]\n"
                             "                       [--warm-row] [--checksum] [--cols N] [--reverse] [--scalar]\n");
                return 2;
            }
        }
        qs::ScanPass pass;
        struct stat st{};
        if (!cache.empty() && stat(cache.c_str(), &st) == 0) {
            qs::QscanReadResult r = qs::readQscan(cache);
            if (r.passes.size() != 1) throw std::runtime_error(cache + ": expected one pass");
            pass = std::move(r.passes.front());
        } else {
            pass = qs::bench::makeStreamingScene();
            if (!cache.empty()) {
                qs::QscanWriter w(cache);
                w.writePass(pass);
                w.close();
            }
        }
        if (lines > 0 && std::size_t(lines) < pass.lines.size()) pass.lines.resize(std::size_t(lines));
        if (reverse) {
            for (auto& line : pass.lines) {
                std::reverse(line.points.begin(), line.points.end());
                std::reverse(line.quality.begin(), line.quality.end());
            }
        }
        qs::MesherParams params;
        params.cols = columns;
        params.reserveRows = int(pass.lines.size());
        std::size_t pushes = 0, gaps = 0;
        volatile float warmSink = 0.0f;
        std::vector<double> cpu, wall;  // per push, us (timing outside the push)
        cpu.reserve(pass.lines.size() * std::size_t(std::max(streams, 1)));
        wall.reserve(cpu.capacity());
        for (int s = 0; s < streams; ++s) {
            qs::QuadMesher mesher(params, pass.sensor);
            for (const auto& line : pass.lines) {
                if (warmLine) {
                    float sum = 0.0f;
                    for (const auto& p : line.points) sum += p.x();
                    warmSink += sum;
                }
                if (warmRow) {
                    // Prefetching reserved capacity is no access: the row's pages exist (reserveRows).
                    const qs::QuadGrid& g = mesher.grid();
                    const std::size_t k = g.knotCount(), cols = std::size_t(g.cols());
                    const auto warm = [](const void* p, std::size_t bytes) {
                        for (std::size_t o = 0; o < bytes; o += 64)
                            __builtin_prefetch(static_cast<const char*>(p) + o, 1, 3);
                    };
                    warm(g.positions().data() + k, cols * sizeof(Eigen::Vector3f));
                    warm(g.weights().data() + k, cols * sizeof(float));
                    warm(g.validity().data() + k, cols);
                    warm(g.gapIds().data() + k, cols * sizeof(std::int32_t));
                    for (volatile int spin = 0; spin < 20000; ++spin) {  // let the prefetches land
                    }
                }
                const auto w0 = std::chrono::steady_clock::now();
                const double c0 = threadCpuUs();
                const qs::ChangedRegion ch = mesher.push(line);
                const double c1 = threadCpuUs();
                const auto w1 = std::chrono::steady_clock::now();
                cpu.push_back(c1 - c0);
                wall.push_back(std::chrono::duration<double, std::micro>(w1 - w0).count());
                gaps += std::size_t(ch.gapsCompleted);
                ++pushes;
            }
            mesher.finish();
            if (checksum) {
                std::uint64_t h = 1469598103934665603ull;
                const auto hash = [&h](const void* p, std::size_t bytes) {
                    const auto* b = static_cast<const unsigned char*>(p);
                    for (std::size_t k = 0; k < bytes; ++k) h = (h ^ b[k]) * 1099511628211ull;
                };
                const qs::QuadGrid& g = mesher.grid();
                hash(g.positions().data(), g.positions().size() * sizeof(Eigen::Vector3f));
                hash(g.weights().data(), g.weights().size() * sizeof(float));
                hash(g.validity().data(), g.validity().size());
                hash(g.gapIds().data(), g.gapIds().size() * sizeof(std::int32_t));
                std::printf("stream %d: grid_fnv1a %016llx\n", s, static_cast<unsigned long long>(h));
            }
            std::printf("stream %d: %d rows, %zu valid knots, %zu gaps\n", s, mesher.grid().rows(),
                        mesher.grid().validCount(), mesher.gaps().size());
        }
        std::printf("pushes %zu gaps_completed %zu kernels %s\n", pushes, gaps,
                    qs::projection::haveAvx2() ? "avx2" : "scalar");
        std::printf("cpu_us p50 %.2f p99 %.2f p999 %.2f  wall_us p50 %.2f p99 %.2f p999 %.2f\n", pct(cpu, 0.5),
                    pct(cpu, 0.99), pct(cpu, 0.999), pct(wall, 0.5), pct(wall, 0.99), pct(wall, 0.999));
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mesh_push_probe: %s\n", e.what());
        return 1;
    }
}
