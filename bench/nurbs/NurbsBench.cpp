// Benchmarks of the NURBS kernel and the surface-from-grid methods (targets in docs/benchmarks.md):
//  - point + D1 + D2 + K, H, k1, k2 at 1 M (u, v) samples of a bicubic 100 x 100 surface: < 0.1 s
//    (grid batch) on one core; also scattered samples (one full evaluation each);
//  - lsq fit of a 1000 x 1000 grid with a 100 x 100 net to 0.01 mm RMS: < 2 s;
//  - control-net approximation of a 2000 x 1000 grid: < 0.5 s.
// With OpenCASCADE (find_package(OpenCASCADE) in CMake): Geom_BSplineSurface + GeomLProp_SLProps
// on the same surface and samples, and the ratio.

#include "core/analysis/Curvature.h"
#include "core/nurbs/ControlNetApproximation.h"
#include "core/nurbs/GridEvaluator.h"
#include "core/nurbs/LeastSquaresFit.h"

#include <benchmark/benchmark.h>

#ifdef QS_HAVE_OCCT
#include <GeomLProp_SLProps.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColStd_Array2OfReal.hxx>
#include <TColgp_Array2OfPnt.hxx>
#endif

#include <cmath>
#include <random>

namespace {

using namespace qs;

/// Bicubic 100 x 100 rational surface with non-uniform knots over ~100 x 100 mm.
const NurbsSurface& benchSurface() {
    static const NurbsSurface s = [] {
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> d(0.5, 1.5), z(-2.0, 2.0), w(0.8, 1.2);
        auto knots = [&] {
            std::vector<double> k(4, 0.0);
            double t = 0;
            for (int i = 0; i < 96; ++i) k.push_back(t += d(rng));
            t += d(rng);
            for (double& x : k) x /= t;
            for (int i = 0; i < 4; ++i) k.push_back(1.0);
            return KnotVector(3, k);
        };
        std::vector<Eigen::Vector3d> poles;
        std::vector<double> weights;
        for (int i = 0; i < 100; ++i)
            for (int j = 0; j < 100; ++j) {
                poles.emplace_back(i, j, z(rng) + 5.0 * std::sin(i / 9.0) * std::cos(j / 7.0));
                weights.push_back(w(rng));
            }
        return NurbsSurface(knots(), knots(), poles, weights);
    }();
    return s;
}

std::vector<double> params(int n) {
    std::vector<double> p(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) p[std::size_t(i)] = (i + 0.5) / n;
    return p;
}

void BM_CurvatureGridBatch1M(benchmark::State& state) {
    const NurbsSurface& s = benchSurface();
    const GridEvaluator ev(s, params(1000), params(1000), 2);
    for (auto _ : state) {
        double acc = 0.0;
        ev.forEach([&](int, int, const SurfaceDerivatives& d) {
            const CurvatureValues c = curvatureValues(d);
            acc += c.gaussian + c.mean + c.k1 + c.k2;
        });
        benchmark::DoNotOptimize(acc);
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
}
void BM_CurvatureFullSampleGridBatch1M(benchmark::State& state) {
    // Everything of CurvatureSample: also principal directions, shape index, curvedness.
    const NurbsSurface& s = benchSurface();
    const GridEvaluator ev(s, params(1000), params(1000), 2);
    for (auto _ : state) {
        double acc = 0.0;
        ev.forEach([&](int, int, const SurfaceDerivatives& d) {
            const CurvatureSample c = curvatureFromDerivatives(d);
            acc += c.gaussian + c.mean + c.k1 + c.k2 + c.dir1.x() + c.shapeIndex;
        });
        benchmark::DoNotOptimize(acc);
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_CurvatureFullSampleGridBatch1M)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(BM_CurvatureGridBatch1M)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CurvatureScattered1M(benchmark::State& state) {
    const NurbsSurface& s = benchSurface();
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Eigen::Vector2d> uv(1000000);
    for (auto& x : uv) x = {u(rng), u(rng)};
    for (auto _ : state) {
        double acc = 0.0;
        SurfaceDerivatives d;
        for (const auto& x : uv) {
            s.evaluate(x[0], x[1], d, 2);
            const CurvatureValues c = curvatureValues(d);
            acc += c.gaussian + c.mean + c.k1 + c.k2;
        }
        benchmark::DoNotOptimize(acc);
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_CurvatureScattered1M)->Unit(benchmark::kMillisecond)->UseRealTime();

#ifdef QS_HAVE_OCCT
void BM_OcctCurvatureGrid1M(benchmark::State& state) {
    const NurbsSurface& s = benchSurface();
    auto distinct = [](const KnotVector& k, TColStd_Array1OfReal*& knots, TColStd_Array1OfInteger*& mults) {
        std::vector<double> v;
        std::vector<int> m;
        for (double x : k.knots()) {
            if (!v.empty() && v.back() == x) ++m.back();
            else v.push_back(x), m.push_back(1);
        }
        knots = new TColStd_Array1OfReal(1, int(v.size()));
        mults = new TColStd_Array1OfInteger(1, int(v.size()));
        for (std::size_t i = 0; i < v.size(); ++i) knots->SetValue(int(i) + 1, v[i]), mults->SetValue(int(i) + 1, m[i]);
    };
    TColgp_Array2OfPnt poles(1, 100, 1, 100);
    TColStd_Array2OfReal weights(1, 100, 1, 100);
    for (int i = 0; i < 100; ++i)
        for (int j = 0; j < 100; ++j) {
            const auto& p = s.pole(i, j);
            poles.SetValue(i + 1, j + 1, gp_Pnt(p.x(), p.y(), p.z()));
            weights.SetValue(i + 1, j + 1, s.weight(i, j));
        }
    TColStd_Array1OfReal *ku, *kv;
    TColStd_Array1OfInteger *mu, *mv;
    distinct(s.knotsU(), ku, mu);
    distinct(s.knotsV(), kv, mv);
    Handle(Geom_BSplineSurface) occ = new Geom_BSplineSurface(poles, weights, *ku, *kv, *mu, *mv, 3, 3);
    const auto us = params(1000), vs = params(1000);
    for (auto _ : state) {
        double acc = 0.0;
        GeomLProp_SLProps props(occ, 2, 1e-9);
        for (double u : us)
            for (double v : vs) {
                props.SetParameters(u, v);
                if (!props.IsCurvatureDefined()) continue;
                acc += props.GaussianCurvature() + props.MeanCurvature() + props.MaxCurvature() + props.MinCurvature();
            }
        benchmark::DoNotOptimize(acc);
    }
    state.SetItemsProcessed(state.iterations() * 1000000);
    delete ku, delete kv, delete mu, delete mv;
}
BENCHMARK(BM_OcctCurvatureGrid1M)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

QuadGrid smoothGrid(int rows, int cols, double h) {
    QuadGrid g(rows, cols);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            const double x = r * h, y = c * h;
            g.setKnot(r, c, Eigen::Vector3f(float(x), float(y), float(5.0 * std::sin(x / 10.0) * std::cos(y / 13.0))));
        }
    return g;
}

void BM_LsqFit1000x1000Net100(benchmark::State& state) {
    const QuadGrid g = smoothGrid(1000, 1000, 0.1);
    LsqFitParams p;
    p.ctrlU = p.ctrlV = 100;
    double rms = 0.0;
    for (auto _ : state) {
        const SurfaceFit fit = fitLeastSquares(g, p);
        rms = fit.rmsDevMm;
        benchmark::DoNotOptimize(fit.maxDevMm);
    }
    state.counters["rms_dev_mm"] = rms;
}
BENCHMARK(BM_LsqFit1000x1000Net100)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_LsqFit2000x2000Net200Tiled(benchmark::State& state) {
    const QuadGrid g = smoothGrid(2000, 2000, 0.05);
    LsqFitParams p;
    p.ctrlU = p.ctrlV = 200;
    p.tileSize = int(state.range(0));
    double rms = 0.0;
    for (auto _ : state) {
        const SurfaceFit fit = fitLeastSquares(g, p);
        rms = fit.rmsDevMm;
    }
    state.counters["rms_dev_mm"] = rms;
}
BENCHMARK(BM_LsqFit2000x2000Net200Tiled)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_ControlNet2000x1000(benchmark::State& state) {
    const QuadGrid g = smoothGrid(2000, 1000, 0.1);
    for (auto _ : state) {
        const SurfaceFit fit = approximateControlNet(g);
        benchmark::DoNotOptimize(fit.rmsDevMm);
    }
}
BENCHMARK(BM_ControlNet2000x1000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
// The same with the CPU time of the whole process: the deviation pass runs a second worker thread
// on grids of more than 200 000 knots, whose time the main-thread CPU column above leaves out.
BENCHMARK(BM_ControlNet2000x1000)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
