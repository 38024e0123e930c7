#include "core/analysis/CurvatureField.h"

#include "core/nurbs/GridEvaluator.h"

#include <algorithm>
#include <thread>

namespace qs {

void CurvatureField::resize(int rowCount, int colCount) {
    rows = rowCount;
    cols = colCount;
    const std::size_t n = size();
    valid.assign(n, 0);
    point.assign(n, Eigen::Vector3f::Zero());
    normal.assign(n, Eigen::Vector3f::Zero());
    gaussian.assign(n, 0.0f);
    mean.assign(n, 0.0f);
    k1.assign(n, 0.0f);
    k2.assign(n, 0.0f);
    dir1.assign(n, Eigen::Vector3f::Zero());
    dir2.assign(n, Eigen::Vector3f::Zero());
    shapeIndex.assign(n, 0.0f);
    curvedness.assign(n, 0.0f);
}

void CurvatureField::set(std::size_t i, const CurvatureSample& s) {
    valid[i] = s.valid ? 1 : 0;
    point[i] = s.point.cast<float>();
    normal[i] = s.normal.cast<float>();
    gaussian[i] = float(s.gaussian);
    mean[i] = float(s.mean);
    k1[i] = float(s.k1);
    k2[i] = float(s.k2);
    dir1[i] = s.dir1.cast<float>();
    dir2[i] = s.dir2.cast<float>();
    shapeIndex[i] = float(s.shapeIndex);
    curvedness[i] = float(s.curvedness);
}

std::size_t CurvatureField::validCount() const noexcept {
    return std::size_t(std::count(valid.begin(), valid.end(), std::uint8_t(1)));
}

void CurvatureField::reshape(int rowCount, int colCount) {
    rows = rowCount;
    cols = colCount;
    const std::size_t n = size();
    // resize() keeps the existing storage (and values) when the size is unchanged.
    valid.resize(n);
    point.resize(n);
    normal.resize(n);
    gaussian.resize(n);
    mean.resize(n);
    k1.resize(n);
    k2.resize(n);
    dir1.resize(n);
    dir2.resize(n);
    shapeIndex.resize(n);
    curvedness.resize(n);
}

void surfaceCurvatureOnGrid(const NurbsSurface& surface, const std::vector<double>& us, const std::vector<double>& vs,
                            const SurfaceCurvatureParams& params, CurvatureField& out, ProgressSink* progress) {
    const GridEvaluator ev(surface, us, vs, 2);
    CurvatureField& f = out;
    f.reshape(int(us.size()), int(vs.size()));
    int threads = params.threads > 0 ? params.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::max(1, std::min(threads, f.rows));
    const CurvatureOptions opt = params.options;
    // Every sample is written (invalid ones as zeros), so reshape() needs not clear the arrays.
    auto work = [&](int begin, int end) {
        ev.forEach(
            [&](int iu, int iv, const SurfaceDerivatives& d) { f.set(f.index(iu, iv), curvatureFromDerivatives(d, opt)); },
            begin, end);
    };
    reportProgress(progress, 0.0, "curvature");
    if (threads == 1) {
        work(0, f.rows);
    } else {
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t) pool.emplace_back(work, f.rows * t / threads, f.rows * (t + 1) / threads);
        for (auto& th : pool) th.join();
    }
    reportProgress(progress, 1.0, "curvature");
}

CurvatureField surfaceCurvatureOnGrid(const NurbsSurface& surface, const std::vector<double>& us,
                                      const std::vector<double>& vs, const SurfaceCurvatureParams& params,
                                      ProgressSink* progress) {
    CurvatureField f;
    surfaceCurvatureOnGrid(surface, us, vs, params, f, progress);
    return f;
}

void surfaceCurvatureAtKnots(const SurfaceFit& fit, const SurfaceCurvatureParams& params, bool includeBridged,
                             CurvatureField& out, ProgressSink* progress) {
    surfaceCurvatureOnGrid(fit.surface, fit.rowParams, fit.colParams, params, out, progress);
    CurvatureField& f = out;
    for (int r = 0; r < f.rows; ++r)
        for (int c = 0; c < f.cols; ++c) {
            const std::size_t i = f.index(r, c);
            if (!f.valid[i] || fit.knotMask[i]) continue;
            if (!includeBridged || !fit.spanValidAt(fit.rowParams[std::size_t(r)], fit.colParams[std::size_t(c)]))
                f.valid[i] = 0;
        }
}

CurvatureField surfaceCurvatureAtKnots(const SurfaceFit& fit, const SurfaceCurvatureParams& params, bool includeBridged,
                                       ProgressSink* progress) {
    CurvatureField f;
    surfaceCurvatureAtKnots(fit, params, includeBridged, f, progress);
    return f;
}

}  // namespace qs
