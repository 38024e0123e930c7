#include "core/analysis/MeshCurvature.h"

#include "core/common/Error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

namespace qs {

namespace {

/// Knots between two polls of the cancel flag (about 25 ms of fitting on one core).
constexpr std::size_t kPollKnots = 65536;

/// Grid tangent along rows (dr = 1) or columns (dc = 1): central difference when both
/// neighbours are valid, else one-sided.
bool tangent(const QuadGrid& g, int r, int c, int dr, int dc, Eigen::Vector3d& t) {
    const bool hi = g.inside(r + dr, c + dc) && g.valid(r + dr, c + dc);
    const bool lo = g.inside(r - dr, c - dc) && g.valid(r - dr, c - dc);
    if (!hi && !lo) return false;
    const Eigen::Vector3d a = (hi ? g.position(r + dr, c + dc) : g.position(r, c)).cast<double>();
    const Eigen::Vector3d b = (lo ? g.position(r - dr, c - dc) : g.position(r, c)).cast<double>();
    t = a - b;
    return t.squaredNorm() > 0.0;
}

/// In-place LDL^T of the symmetric 6 x 6 normal matrix (lower triangle used), without pivoting:
/// the matrix is a Gram matrix of monomials of coordinates scaled to about one cell, so it is
/// positive definite unless the window is degenerate, which the relative pivot test below detects.
/// Returns false for a pivot <= 1e-10 times the largest diagonal entry (the rank test of the
/// pivoted LDLT this replaces, D.min > 1e-10 D.max, where D.max is that diagonal entry).
bool ldlt6(double a[6][6], double dMinRatio) {
    double dMax = 0.0;
    for (int k = 0; k < 6; ++k) dMax = std::max(dMax, a[k][k]);
    const double tol = dMinRatio * dMax;
    for (int j = 0; j < 6; ++j) {
        double d = a[j][j];
        for (int k = 0; k < j; ++k) d -= a[j][k] * a[j][k] * a[k][k];
        if (!(d > tol)) return false;
        a[j][j] = d;
        const double inv = 1.0 / d;
        for (int i = j + 1; i < 6; ++i) {
            double s = a[i][j];
            for (int k = 0; k < j; ++k) s -= a[i][k] * a[j][k] * a[k][k];
            a[i][j] = s * inv;
        }
    }
    return true;
}

void ldltSolve6(const double a[6][6], double x[6]) {
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < i; ++k) x[i] -= a[i][k] * x[k];
    for (int i = 0; i < 6; ++i) x[i] /= a[i][i];
    for (int i = 5; i >= 0; --i)
        for (int k = i + 1; k < 6; ++k) x[i] -= a[k][i] * x[k];
}

/// The quadric fit at knot (r, c). The window sums are the 15 distinct moments of the monomial
/// vector m = (x^2, xy, y^2, x, y, 1) (A = sum m m^T) and the 6 of b = sum z m, accumulated in one
/// pass over the valid knots of the window (20 running sums in registers; gathering the local
/// coordinates first and taking 21 separate dot products over 9 or 25 values cost more in loop
/// and reduction overhead than the arithmetic).
CurvatureSample knotCurvature(const QuadGrid& g, int r, int c, const MeshCurvatureParams& prm) {
    CurvatureSample none;
    Eigen::Vector3d tu, tv;
    const int rs = prm.rowStride, cs = prm.colStride;
    // The frame from the strided neighbours (less tilt noise), else the adjacent ones.
    if (!(tangent(g, r, c, rs, 0, tu) || tangent(g, r, c, 1, 0, tu)) || !(tangent(g, r, c, 0, cs, tv) || tangent(g, r, c, 0, 1, tv)))
        return none;
    Eigen::Vector3d nz = tu.cross(tv);
    if (!(nz.norm() > 1e-12 * tu.norm() * tv.norm())) return none;
    nz.normalize();
    const Eigen::Vector3d ex = (tu - tu.dot(nz) * nz).normalized();
    const Eigen::Vector3d ey = nz.cross(ex);
    const Eigen::Vector3d o = g.position(r, c).cast<double>();
    // Scale local coordinates by the (strided) cell size for conditioning.
    const double s = 2.0 / (tu.norm() + tv.norm()) * 2.0;
    const double sx0 = ex.x() * s, sx1 = ex.y() * s, sx2 = ex.z() * s;
    const double sy0 = ey.x() * s, sy1 = ey.y() * s, sy2 = ey.z() * s;
    const double sz0 = nz.x() * s, sz1 = nz.y() * s, sz2 = nz.z() * s;
    const double o0 = o.x(), o1 = o.y(), o2 = o.z();

    int count = 0;
    const int rad = prm.radius;
    const int cols = g.cols();
    // Window rows r + k rs and columns c + k cs, |k| <= rad, inside the grid.
    const int i0 = r - rs * std::min(rad, r / rs), i1 = r + rs * std::min(rad, (g.rows() - 1 - r) / rs);
    const int j0 = c - cs * std::min(rad, c / cs), j1 = c + cs * std::min(rad, (cols - 1 - c) / cs);
    const Eigen::Vector3f* pos = g.positions().data();
    const std::uint8_t* val = g.validity().data();
    double m40 = 0, m31 = 0, m22 = 0, m13 = 0, m04 = 0;  // sum x^i y^j, i + j = 4
    double m30 = 0, m21 = 0, m12 = 0, m03 = 0;           // degree 3
    double m20 = 0, m11 = 0, m02 = 0, m10 = 0, m01 = 0;  // degrees 2 and 1
    double z20 = 0, z11 = 0, z02 = 0, z10 = 0, z01 = 0, z00 = 0;  // sum z x^i y^j
    for (int i = i0; i <= i1; i += rs) {
        const std::size_t rowBase = std::size_t(i) * std::size_t(cols);
        for (int j = j0; j <= j1; j += cs) {
            const std::size_t k = rowBase + std::size_t(j);
            if (!val[k]) continue;
            const double q0 = double(pos[k].x()) - o0, q1 = double(pos[k].y()) - o1, q2 = double(pos[k].z()) - o2;
            const double x = q0 * sx0 + q1 * sx1 + q2 * sx2;
            const double y = q0 * sy0 + q1 * sy1 + q2 * sy2;
            const double z = q0 * sz0 + q1 * sz1 + q2 * sz2;
            const double x2 = x * x, xy = x * y, y2 = y * y;
            m40 += x2 * x2, m31 += x2 * xy, m22 += x2 * y2, m13 += xy * y2, m04 += y2 * y2;
            m30 += x2 * x, m21 += x2 * y, m12 += x * y2, m03 += y2 * y;
            m20 += x2, m11 += xy, m02 += y2, m10 += x, m01 += y;
            z20 += z * x2, z11 += z * xy, z02 += z * y2, z10 += z * x, z01 += z * y, z00 += z;
            ++count;
        }
    }
    if (count < prm.minNeighbours) return none;
    // A over m = (x^2, xy, y^2, x, y, 1), lower triangle.
    double a[6][6];
    a[0][0] = m40;
    a[1][0] = m31, a[1][1] = m22;
    a[2][0] = m22, a[2][1] = m13, a[2][2] = m04;
    a[3][0] = m30, a[3][1] = m21, a[3][2] = m12, a[3][3] = m20;
    a[4][0] = m21, a[4][1] = m12, a[4][2] = m03, a[4][3] = m11, a[4][4] = m02;
    a[5][0] = m20, a[5][1] = m11, a[5][2] = m02, a[5][3] = m10, a[5][4] = m01, a[5][5] = double(count);
    double k[6] = {z20, z11, z02, z10, z01, z00};
    if (!ldlt6(a, 1e-10)) return none;
    ldltSolve6(a, k);
    // Back to mm: h(x) = k0 s x^2 + k1 s xy + k2 s y^2 + k3 x + k4 y + k5 / s in mm coordinates.
    const double qa = k[0] * s, qb = k[1] * s, qc = k[2] * s, qd = k[3], qe = k[4], qf = k[5] / s;
    SurfaceDerivatives sd;
    sd.valid = true;
    sd.p = o + qf * nz;
    sd.su = ex + qd * nz;
    sd.sv = ey + qe * nz;
    sd.suu = 2.0 * qa * nz;
    sd.suv = qb * nz;
    sd.svv = 2.0 * qc * nz;
    return curvatureFromDerivatives(sd, prm.options);
}

void checkParams(const MeshCurvatureParams& params) {
    if (params.radius < 1) throw InvalidArgument("mesh curvature: radius must be >= 1, got " + std::to_string(params.radius));
    if (params.rowStride < 1 || params.colStride < 1)
        throw InvalidArgument("mesh curvature: rowStride and colStride must be >= 1, got " +
                              std::to_string(params.rowStride) + " and " + std::to_string(params.colStride));
    if (params.minNeighbours < 6)
        throw InvalidArgument("mesh curvature: minNeighbours must be >= 6 (the quadric has 6 unknowns), got " +
                              std::to_string(params.minNeighbours));
}

}  // namespace

GridSpacing gridSpacing(const QuadGrid& grid) {
    GridSpacing out;
    const int rows = grid.rows(), cols = grid.cols();
    if (rows <= 0 || cols <= 0) return out;
    // About 140 x 140 sample knots spread over the grid, each with its right and lower neighbour.
    const int rStep = std::max(1, rows / 140), cStep = std::max(1, cols / 140);
    std::vector<double> along, across;
    for (int r = 0; r < rows; r += rStep)
        for (int c = 0; c < cols; c += cStep) {
            if (!grid.valid(r, c)) continue;
            const Eigen::Vector3f p = grid.position(r, c);
            if (c + 1 < cols && grid.valid(r, c + 1)) along.push_back(double((grid.position(r, c + 1) - p).norm()));
            if (r + 1 < rows && grid.valid(r + 1, c)) across.push_back(double((grid.position(r + 1, c) - p).norm()));
        }
    auto median = [](std::vector<double>& v) {
        if (v.empty()) return 0.0;
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
        return v[v.size() / 2];
    };
    out.alongRowMm = median(along);
    out.acrossRowsMm = median(across);
    return out;
}

MeshCurvatureParams meshCurvatureWindow(const QuadGrid& grid, double halfWidthMm, MeshCurvatureParams base) {
    if (!(halfWidthMm > 0.0) || !std::isfinite(halfWidthMm))
        throw InvalidArgument("mesh curvature: the window's half-width must be > 0 mm, got " + std::to_string(halfWidthMm));
    if (base.radius < 1) throw InvalidArgument("mesh curvature: radius must be >= 1, got " + std::to_string(base.radius));
    const GridSpacing sp = gridSpacing(grid);
    auto stride = [&](double spacing) {
        if (!(spacing > 0.0)) return 1;
        const double s = std::ceil(halfWidthMm / (double(base.radius) * spacing) - 1e-6);  // spans >= w
        return int(std::clamp(s, 1.0, 100000.0));
    };
    base.colStride = stride(sp.alongRowMm);
    base.rowStride = stride(sp.acrossRowsMm);
    return base;
}

double gridNoiseMm(const QuadGrid& grid) {
    const int rows = grid.rows(), cols = grid.cols();
    if (rows <= 0 || cols < 3) return 0.0;
    const int rStep = std::max(1, rows / 140), cStep = std::max(1, cols / 140);
    std::vector<double> dev;
    for (int r = 0; r < rows; r += rStep)
        for (int c = 1; c + 1 < cols; c += cStep) {
            if (!grid.valid(r, c - 1) || !grid.valid(r, c) || !grid.valid(r, c + 1)) continue;
            const Eigen::Vector3d a = grid.position(r, c - 1).cast<double>(), p = grid.position(r, c).cast<double>(),
                                  b = grid.position(r, c + 1).cast<double>();
            // The normal from the row tangent and the tangent across rows (either neighbour row).
            Eigen::Vector3d across;
            if (!tangent(grid, r, c, 1, 0, across)) continue;
            Eigen::Vector3d n = (b - a).cross(across);
            if (!(n.squaredNorm() > 0.0)) continue;
            n.normalize();
            dev.push_back(std::fabs((a - 2.0 * p + b).dot(n)));
        }
    if (dev.empty()) return 0.0;
    std::nth_element(dev.begin(), dev.begin() + std::ptrdiff_t(dev.size() / 2), dev.end());
    return dev[dev.size() / 2] / (0.6745 * std::sqrt(6.0));
}

MeshCurvatureParams meshCurvatureAuto(const QuadGrid& grid, MeshCurvatureParams base) {
    if (base.radius < 1) throw InvalidArgument("mesh curvature: radius must be >= 1, got " + std::to_string(base.radius));
    const double sigma = gridNoiseMm(grid);
    const GridSpacing sp = gridSpacing(grid);
    const double knotWindow = double(base.radius) * std::max(sp.alongRowMm, sp.acrossRowsMm);
    // sd(h_xx) = 2 sigma / sqrt(sum (x^2 - mean x^2)^2) over the window's samples, for radius 2 on
    // a square window of spacing w / 2: 0.956 sigma / w^2 (about the same for other radii).
    double w = std::sqrt(0.956 * sigma / kAutoWindowCurvatureNoise);
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    bool any = false;
    for (int r = 0; r < grid.rows(); ++r)
        for (int c = 0; c < grid.cols(); ++c) {
            if (!grid.valid(r, c)) continue;
            const Eigen::Vector3f p = grid.position(r, c);
            for (int a = 0; a < 3; ++a) {
                lo[a] = any ? std::min(lo[a], double(p[a])) : double(p[a]);
                hi[a] = any ? std::max(hi[a], double(p[a])) : double(p[a]);
            }
            any = true;
        }
    const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                  (hi[2] - lo[2]) * (hi[2] - lo[2]));
    w = std::min(w, 0.05 * diag);
    if (!(w > knotWindow) || !std::isfinite(w)) {
        base.rowStride = base.colStride = 1;
        return base;
    }
    return meshCurvatureWindow(grid, w, base);
}

CurvatureSample meshCurvatureAt(const QuadGrid& grid, int row, int col, const MeshCurvatureParams& params) {
    checkParams(params);
    if (!grid.inside(row, col))
        throw InvalidArgument("mesh curvature: knot (" + std::to_string(row) + ", " + std::to_string(col) +
                              ") outside the " + std::to_string(grid.rows()) + " x " + std::to_string(grid.cols()) +
                              " grid");
    if (!grid.valid(row, col)) return CurvatureSample{};
    return knotCurvature(grid, row, col, params);
}

void meshCurvature(const QuadGrid& grid, const MeshCurvatureParams& params, CurvatureField& out,
                   ProgressSink* progress) {
    checkParams(params);
    CurvatureField& f = out;
    f.reshape(grid.rows(), grid.cols());
    int threads = params.threads > 0 ? params.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::max(1, std::min(threads, std::max(1, grid.rows())));
    // Every sample is written (invalid ones as zeros), so reshape() needs not clear the arrays.
    // Cancel is polled (and progress reported) once per block of about kPollKnots knots.
    const int block = std::max(1, int(kPollKnots / std::size_t(std::max(1, grid.cols()))));
    std::atomic<bool> stop{false};
    std::atomic<int> rowsDone{0};
    auto work = [&](int begin, int end, bool reporter) {
        const CurvatureSample none;
        for (int b = begin; b < end; b += block) {
            if (reporter && b > begin)
                reportProgress(progress, double(rowsDone.load(std::memory_order_relaxed)) / double(grid.rows()), "mesh curvature");
            if (stop.load(std::memory_order_relaxed)) return;
            if (isCancelled(progress)) {
                stop = true;
                return;
            }
            const int e = std::min(end, b + block);
            for (int r = b; r < e; ++r)
                for (int c = 0; c < grid.cols(); ++c)
                    f.set(f.index(r, c), grid.valid(r, c) ? knotCurvature(grid, r, c, params) : none);
            rowsDone.fetch_add(e - b, std::memory_order_relaxed);
        }
    };
    reportProgress(progress, 0.0, "mesh curvature");
    if (threads == 1) {
        work(0, grid.rows(), true);
    } else {
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t)
            pool.emplace_back(work, grid.rows() * t / threads, grid.rows() * (t + 1) / threads, t == 0);
        for (auto& th : pool) th.join();
    }
    if (stop) {
        f = CurvatureField();  // no partial field
        throw OperationCancelled("mesh curvature: cancelled after " + std::to_string(rowsDone.load()) + " of " +
                                 std::to_string(grid.rows()) + " rows");
    }
    reportProgress(progress, 1.0, "mesh curvature");
}

CurvatureField meshCurvature(const QuadGrid& grid, const MeshCurvatureParams& params, ProgressSink* progress) {
    CurvatureField f;
    meshCurvature(grid, params, f, progress);
    return f;
}

}  // namespace qs
