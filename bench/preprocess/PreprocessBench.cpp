// bench_preprocess: the scanline pre-processing chain (core/preprocess), single thread, on
// simulated lines of a sphere cap with 0.02 mm range noise.
//   BM_Chain2048/<steps>   one 2048-point scanline with its two neighbours; items = points.
//                          steps: 0 weights, 1 outliers, 2 smoothing, 3 resampling, 4 all
//   BM_Chain2048_FreeFunction  the same through preprocessScanline (allocating per call)
//   BM_Pass2M              a 1024-line x 2048-point pass through preprocessPass (all steps)
//   BM_PassAB/<v>          the same A/B for the 2 M-point pass
//   BM_ChainAB/<steps>/<v> same-process A/B: v = 0 the reference code before round 3
//                          (tests/unit/preprocess/ReferencePreprocess.cpp), v = 1 the current
//                          code; run with --benchmark_enable_random_interleaving=true
#include "core/preprocess/ScanlinePreprocess.h"
#include "core/sim/ScanSimulator.h"
#include "tests/unit/preprocess/ReferencePreprocess.h"

#include <benchmark/benchmark.h>

#include <utility>
#include <vector>

namespace {

qs::ScanPass makePass(int lines) {
    qs::SimSensorParams sp;
    sp.pointsPerLine = 2048;
    sp.noiseSigmaMm = 0.02;
    qs::SimScanParams sc;
    sc.lines = lines;
    sc.stepMm = {0.0, 0.1, 0.0};
    return qs::simulateScan(qs::SyntheticSurface::sphere({0, 0, -150}, 200), sp, sc);
}

qs::PreprocessParams params(int steps) {
    qs::PreprocessParams p;
    p.weights.enabled = steps == 0 || steps == 4;
    p.outliers.enabled = steps == 1 || steps == 4;
    p.smoothing.enabled = steps == 2 || steps == 4;
    p.resample.enabled = steps == 3 || steps == 4;
    p.smoothing.toleranceMm = 0.08;
    p.resample.maxDeviationMm = 0.1;  // 5 sigma of the range noise
    return p;
}

/// The streaming use: one ScanlinePreprocessor reused line after line (no allocation per line).
void BM_Chain2048(benchmark::State& state) {
    const qs::ScanPass pass = makePass(3);
    qs::ScanlinePreprocessor pre(params(int(state.range(0))));
    for (auto _ : state) {
        const qs::PreprocessResult& r = pre.process(pass.lines[1], &pass.lines[0], &pass.lines[2]);
        benchmark::DoNotOptimize(r.line.points.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pass.lines[1].size()));
}
BENCHMARK(BM_Chain2048)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

/// A/B of the reference (before round 3) and the current code on the same line, same process.
void BM_ChainAB(benchmark::State& state) {
    const qs::ScanPass pass = makePass(3);
    const qs::PreprocessParams p = params(int(state.range(0)));
    qs::ScanlinePreprocessor pre(p);
    qs::ref::ReferencePreprocessor refPre(p);
    const bool current = state.range(1) != 0;
    for (auto _ : state) {
        const qs::PreprocessResult& r = current ? pre.process(pass.lines[1], &pass.lines[0], &pass.lines[2])
                                                : refPre.process(pass.lines[1], &pass.lines[0], &pass.lines[2], false);
        benchmark::DoNotOptimize(r.line.points.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pass.lines[1].size()));
}
BENCHMARK(BM_ChainAB)->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})->Unit(benchmark::kMicrosecond);

/// Weights from the line alone (no neighbour lines: no across-line normal search).
void BM_Weights2048_NoNeighbours(benchmark::State& state) {
    const qs::ScanPass pass = makePass(3);
    qs::ScanlinePreprocessor pre(params(0));
    for (auto _ : state) {
        const qs::PreprocessResult& r = pre.process(pass.lines[1]);
        benchmark::DoNotOptimize(r.line.points.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pass.lines[1].size()));
}
BENCHMARK(BM_Weights2048_NoNeighbours)->Unit(benchmark::kMicrosecond);

/// The free function (validates and allocates its buffers per call), whole chain.
void BM_Chain2048_FreeFunction(benchmark::State& state) {
    const qs::ScanPass pass = makePass(3);
    const qs::PreprocessParams p = params(4);
    for (auto _ : state) {
        qs::PreprocessResult r = qs::preprocessScanline(pass.lines[1], p, &pass.lines[0], &pass.lines[2]);
        benchmark::DoNotOptimize(r.line.points.data());
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(pass.lines[1].size()));
}
BENCHMARK(BM_Chain2048_FreeFunction)->Unit(benchmark::kMicrosecond);

void BM_Pass2M(benchmark::State& state) {
    const qs::ScanPass src = makePass(1024);
    const qs::PreprocessParams p = params(4);
    for (auto _ : state) {
        state.PauseTiming();
        qs::ScanPass pass = src;
        state.ResumeTiming();
        const qs::PassPreprocessResult r = qs::preprocessPass(pass, p);
        benchmark::DoNotOptimize(r.outputPoints);
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(src.pointCount()));
}
BENCHMARK(BM_Pass2M)->Unit(benchmark::kMillisecond)->Iterations(3);

/// Same-process A/B of the 2 M-point pass: v = 0 the reference code line by line (neighbours and
/// the copy of every result line as in preprocessPass), v = 1 preprocessPass.
void BM_PassAB(benchmark::State& state) {
    const qs::ScanPass src = makePass(1024);
    const qs::PreprocessParams p = params(4);
    const bool current = state.range(0) != 0;
    for (auto _ : state) {
        state.PauseTiming();
        qs::ScanPass pass = src;
        state.ResumeTiming();
        if (current) {
            const qs::PassPreprocessResult r = qs::preprocessPass(pass, p);
            benchmark::DoNotOptimize(r.outputPoints);
        } else {
            qs::ref::ReferencePreprocessor pre(p);
            std::vector<qs::Scanline> out;
            out.reserve(pass.lines.size());
            const std::size_t n = pass.lines.size();
            for (std::size_t i = 0; i < n; ++i)
                out.push_back(pre.process(pass.lines[i], i > 0 ? &pass.lines[i - 1] : nullptr,
                                          i + 1 < n ? &pass.lines[i + 1] : nullptr, false)
                                  .line);
            pass.lines = std::move(out);
            benchmark::DoNotOptimize(pass.lines.data());
        }
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(src.pointCount()));
}
BENCHMARK(BM_PassAB)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
