#include "core/analysis/CurvatureField.h"

#include "core/common/MemoryAdvice.h"
#include "core/nurbs/GridEvaluator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>
#include <thread>

namespace qs {

namespace {

/// Samples between two polls of the cancel flag (some 30 ms of evaluation on one core; each
/// block restarts the evaluator's pole-row cache, about 1 % extra work at this size).
constexpr std::size_t kPollSamples = 262144;

/// Sizes v to n elements. Storage that already holds n elements is kept as it is; otherwise a
/// large array is reserved first and advised for huge pages before resize() touches it.
template <class T>
void sizeArray(std::vector<T>& v, std::size_t n) {
    if (v.capacity() >= n) {
        v.resize(n);
        return;
    }
    std::vector<T>().swap(v);  // release the old storage before the new one is faulted in
    if (n * sizeof(T) >= (std::size_t(2) << 20)) {
        v.reserve(n);
        adviseHugePages(v.data(), n * sizeof(T));
    }
    v.resize(n);
}

}  // namespace

void CurvatureField::resize(int rowCount, int colCount) {
    reshape(rowCount, colCount);
    std::fill(valid.begin(), valid.end(), std::uint8_t(0));
    const Eigen::Vector3f zero = Eigen::Vector3f::Zero();
    for (auto* v : {&point, &normal, &dir1}) std::fill(v->begin(), v->end(), zero);
    for (auto* v : {&gaussian, &mean, &k1, &k2}) std::fill(v->begin(), v->end(), 0.0f);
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
}

float CurvatureField::shapeIndexAt(std::size_t i) const noexcept {
    return valid[i] ? float(qs::shapeIndex(double(k1[i]), double(k2[i]))) : 0.0f;
}

float CurvatureField::curvednessAt(std::size_t i) const noexcept {
    const double a = k1[i], b = k2[i];
    return valid[i] ? float(std::sqrt(0.5 * (a * a + b * b))) : 0.0f;
}

std::vector<float> CurvatureField::shapeIndexValues() const {
    std::vector<float> v(size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = shapeIndexAt(i);
    return v;
}

std::vector<float> CurvatureField::curvednessValues() const {
    std::vector<float> v(size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = curvednessAt(i);
    return v;
}

std::size_t CurvatureField::validCount() const noexcept {
    return std::size_t(std::count(valid.begin(), valid.end(), std::uint8_t(1)));
}

void CurvatureField::reshape(int rowCount, int colCount) {
    rows = rowCount;
    cols = colCount;
    const std::size_t n = size();
    // The existing storage (and values) is kept when it is large enough.
    sizeArray(valid, n);
    sizeArray(point, n);
    sizeArray(normal, n);
    sizeArray(gaussian, n);
    sizeArray(mean, n);
    sizeArray(k1, n);
    sizeArray(k2, n);
    sizeArray(dir1, n);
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
    // Cancel is polled (and progress reported) once per block of about kPollSamples samples; the
    // evaluator's per-call set-up (the v basis contractions of one span row) is small against it.
    const int block = std::max(1, int(kPollSamples / std::max<std::size_t>(1, vs.size())));
    std::atomic<bool> stop{false};
    std::atomic<int> rowsDone{0};
    auto work = [&](int begin, int end, bool reporter) {
        for (int b = begin; b < end; b += block) {
            if (reporter && b > begin)
                reportProgress(progress, double(rowsDone.load(std::memory_order_relaxed)) / double(f.rows), "curvature");
            if (stop.load(std::memory_order_relaxed)) return;
            if (isCancelled(progress)) {
                stop = true;
                return;
            }
            const int e = std::min(end, b + block);
            ev.forEach(
                [&](int iu, int iv, const SurfaceDerivatives& d) { f.set(f.index(iu, iv), curvatureFromDerivatives(d, opt)); },
                b, e);
            rowsDone.fetch_add(e - b, std::memory_order_relaxed);
        }
    };
    reportProgress(progress, 0.0, "curvature");
    if (threads == 1) {
        work(0, f.rows, true);
    } else {
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t) pool.emplace_back(work, f.rows * t / threads, f.rows * (t + 1) / threads, t == 0);
        for (auto& th : pool) th.join();
    }
    if (stop) {
        const int total = f.rows;
        f = CurvatureField();  // no partial field
        throw OperationCancelled("surface curvature: cancelled after " + std::to_string(rowsDone.load()) + " of " +
                                 std::to_string(total) + " rows");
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
