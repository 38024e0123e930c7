#include "core/analysis/MeshCurvature.h"

#include "core/common/Error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

namespace qs {

namespace {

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

/// Per-worker buffers of one window's local coordinates (valid knots only).
struct Scratch {
    std::vector<double> x, y, z, x2, xy, y2;
    explicit Scratch(int radius) {
        const std::size_t n = std::size_t(2 * radius + 1) * std::size_t(2 * radius + 1);
        for (auto* v : {&x, &y, &z, &x2, &xy, &y2}) v->resize(n);
    }
};

/// The quadric fit at knot (r, c). The window sums are the 15 distinct moments of the monomial
/// vector m = (x^2, xy, y^2, x, y, 1) (A = sum m m^T) and the 6 of b = sum z m: the local
/// coordinates of the valid knots are gathered first, then each moment is one vectorised dot
/// product, instead of the 21 + 6 products per point of a generic normal-equation build.
CurvatureSample knotCurvature(const QuadGrid& g, int r, int c, const MeshCurvatureParams& prm, Scratch& buf) {
    CurvatureSample none;
    Eigen::Vector3d tu, tv;
    if (!tangent(g, r, c, 1, 0, tu) || !tangent(g, r, c, 0, 1, tv)) return none;
    Eigen::Vector3d nz = tu.cross(tv);
    if (!(nz.norm() > 1e-12 * tu.norm() * tv.norm())) return none;
    nz.normalize();
    const Eigen::Vector3d ex = (tu - tu.dot(nz) * nz).normalized();
    const Eigen::Vector3d ey = nz.cross(ex);
    const Eigen::Vector3d o = g.position(r, c).cast<double>();
    // Scale local coordinates by the cell size for conditioning.
    const double s = 2.0 / (tu.norm() + tv.norm()) * 2.0;
    const Eigen::Vector3d sx = ex * s, sy = ey * s, sz = nz * s;

    int count = 0;
    const int rad = prm.radius;
    const int cols = g.cols();
    const int i0 = std::max(0, r - rad), i1 = std::min(g.rows() - 1, r + rad);
    const int j0 = std::max(0, c - rad), j1 = std::min(cols - 1, c + rad);
    const Eigen::Vector3f* pos = g.positions().data();
    const std::uint8_t* val = g.validity().data();
    double* bx = buf.x.data();
    double* by = buf.y.data();
    double* bz = buf.z.data();
    for (int i = i0; i <= i1; ++i) {
        const std::size_t rowBase = std::size_t(i) * std::size_t(cols);
        for (int j = j0; j <= j1; ++j) {
            const std::size_t k = rowBase + std::size_t(j);
            if (!val[k]) continue;
            const Eigen::Vector3d q = pos[k].cast<double>() - o;
            bx[count] = q.dot(sx);
            by[count] = q.dot(sy);
            bz[count] = q.dot(sz);
            ++count;
        }
    }
    if (count < prm.minNeighbours) return none;
    using Map = Eigen::Map<Eigen::ArrayXd>;
    const Map X(bx, count), Y(by, count), Z(bz, count);
    Map X2(buf.x2.data(), count), XY(buf.xy.data(), count), Y2(buf.y2.data(), count);
    X2 = X * X;
    XY = X * Y;
    Y2 = Y * Y;
    auto dot = [](const Map& u, const Map& v) { return (u * v).sum(); };
    // A over m = (x^2, xy, y^2, x, y, 1), lower triangle.
    double a[6][6];
    a[0][0] = dot(X2, X2);
    a[1][0] = dot(XY, X2), a[1][1] = dot(XY, XY);
    a[2][0] = dot(Y2, X2), a[2][1] = dot(Y2, XY), a[2][2] = dot(Y2, Y2);
    a[3][0] = (X * X2).sum(), a[3][1] = (X * XY).sum(), a[3][2] = (X * Y2).sum();
    a[3][3] = X2.sum();
    a[4][0] = a[3][1], a[4][1] = a[3][2], a[4][2] = (Y * Y2).sum();
    a[4][3] = XY.sum(), a[4][4] = Y2.sum();
    a[5][0] = a[3][3], a[5][1] = a[4][3], a[5][2] = a[4][4];
    a[5][3] = X.sum(), a[5][4] = Y.sum(), a[5][5] = double(count);
    double k[6] = {(Z * X2).sum(), (Z * XY).sum(), (Z * Y2).sum(), (Z * X).sum(), (Z * Y).sum(), Z.sum()};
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
    if (params.minNeighbours < 6)
        throw InvalidArgument("mesh curvature: minNeighbours must be >= 6 (the quadric has 6 unknowns), got " +
                              std::to_string(params.minNeighbours));
}

}  // namespace

CurvatureSample meshCurvatureAt(const QuadGrid& grid, int row, int col, const MeshCurvatureParams& params) {
    checkParams(params);
    if (!grid.inside(row, col))
        throw InvalidArgument("mesh curvature: knot (" + std::to_string(row) + ", " + std::to_string(col) +
                              ") outside the " + std::to_string(grid.rows()) + " x " + std::to_string(grid.cols()) +
                              " grid");
    if (!grid.valid(row, col)) return CurvatureSample{};
    Scratch buf(params.radius);
    return knotCurvature(grid, row, col, params, buf);
}

void meshCurvature(const QuadGrid& grid, const MeshCurvatureParams& params, CurvatureField& out,
                   ProgressSink* progress) {
    checkParams(params);
    CurvatureField& f = out;
    f.reshape(grid.rows(), grid.cols());
    int threads = params.threads > 0 ? params.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::max(1, std::min(threads, std::max(1, grid.rows())));
    // Every sample is written (invalid ones as zeros), so reshape() needs not clear the arrays.
    auto work = [&](int begin, int end) {
        const CurvatureSample none;
        Scratch buf(params.radius);
        for (int r = begin; r < end; ++r)
            for (int c = 0; c < grid.cols(); ++c)
                f.set(f.index(r, c), grid.valid(r, c) ? knotCurvature(grid, r, c, params, buf) : none);
    };
    reportProgress(progress, 0.0, "mesh curvature");
    if (threads == 1) {
        work(0, grid.rows());
    } else {
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t)
            pool.emplace_back(work, grid.rows() * t / threads, grid.rows() * (t + 1) / threads);
        for (auto& th : pool) th.join();
    }
    reportProgress(progress, 1.0, "mesh curvature");
}

CurvatureField meshCurvature(const QuadGrid& grid, const MeshCurvatureParams& params, ProgressSink* progress) {
    CurvatureField f;
    meshCurvature(grid, params, f, progress);
    return f;
}

}  // namespace qs
