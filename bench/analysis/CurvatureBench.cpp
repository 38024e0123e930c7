// Curvature over a whole 1000 x 1000 mesh: from the lsq surface (batch at the knots) and from the
// mesh quadric fit; target < 0.3 s each (docs/benchmarks.md). One thread and two. The *Reused
// variants write into a field kept across iterations; the others allocate a fresh 53 MB field per
// call (what a user computing curvature once on a new mesh gets): its first touch costs page faults
// and zeroing, in 2 MB transparent huge pages where the kernel grants them (CurvatureField::reshape).

#include "core/analysis/CurvatureField.h"
#include "core/analysis/MeshCurvature.h"
#include "core/nurbs/LeastSquaresFit.h"

#include <benchmark/benchmark.h>

#include <cmath>

namespace {

using namespace qs;

const QuadGrid& grid() {
    static const QuadGrid g = [] {
        QuadGrid q(1000, 1000);
        for (int r = 0; r < 1000; ++r)
            for (int c = 0; c < 1000; ++c) {
                const double x = r * 0.1, y = c * 0.1;
                q.setKnot(r, c, Eigen::Vector3f(float(x), float(y), float(5.0 * std::sin(x / 10.0) * std::cos(y / 13.0))));
            }
        return q;
    }();
    return g;
}

void BM_SurfaceCurvatureAtKnots1000x1000(benchmark::State& state) {
    LsqFitParams p;
    p.ctrlU = p.ctrlV = 100;
    static const SurfaceFit fit = fitLeastSquares(grid(), p);
    SurfaceCurvatureParams cp;
    cp.threads = int(state.range(0));
    for (auto _ : state) {
        const CurvatureField f = surfaceCurvatureAtKnots(fit, cp);
        benchmark::DoNotOptimize(f.mean.data());
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_SurfaceCurvatureAtKnots1000x1000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same into one CurvatureField kept across calls (a GUI recomputing after each refit): no
// allocation and no first touch of the 53 MB of fresh pages.
void BM_SurfaceCurvatureAtKnotsReused1000x1000(benchmark::State& state) {
    LsqFitParams p;
    p.ctrlU = p.ctrlV = 100;
    static const SurfaceFit fit = fitLeastSquares(grid(), p);
    SurfaceCurvatureParams cp;
    cp.threads = int(state.range(0));
    CurvatureField f;
    for (auto _ : state) {
        surfaceCurvatureAtKnots(fit, cp, false, f);
        benchmark::DoNotOptimize(f.mean.data());
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_SurfaceCurvatureAtKnotsReused1000x1000)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MeshQuadricCurvature1000x1000(benchmark::State& state) {
    MeshCurvatureParams p;
    p.radius = int(state.range(0));
    p.threads = int(state.range(1));
    for (auto _ : state) {
        const CurvatureField f = meshCurvature(grid(), p);
        benchmark::DoNotOptimize(f.mean.data());
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_MeshQuadricCurvature1000x1000)
    ->Args({1, 1})->Args({1, 2})->Args({2, 1})->Args({2, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// Into one field kept across calls (no allocation / first touch of fresh pages).
void BM_MeshQuadricCurvatureReused1000x1000(benchmark::State& state) {
    MeshCurvatureParams p;
    p.radius = int(state.range(0));
    p.threads = int(state.range(1));
    CurvatureField f;
    for (auto _ : state) {
        meshCurvature(grid(), p, f);
        benchmark::DoNotOptimize(f.mean.data());
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_MeshQuadricCurvatureReused1000x1000)
    ->Args({1, 1})->Args({2, 1})->Args({2, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

// The strided window (radius 2, every s-th row and column: the span of radius 2 s knots with 25
// samples), one thread, reused field: what a window in millimetres costs against s = 1.
void BM_MeshQuadricCurvatureStrided1000x1000(benchmark::State& state) {
    MeshCurvatureParams p;
    p.rowStride = p.colStride = int(state.range(0));
    CurvatureField f;
    for (auto _ : state) {
        meshCurvature(grid(), p, f);
        benchmark::DoNotOptimize(f.mean.data());
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_MeshQuadricCurvatureStrided1000x1000)->Arg(1)->Arg(4)->Arg(12)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
