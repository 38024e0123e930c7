// The faster curvature paths against verbatim copies of the implementations they replaced
// (commit 455c82b): the mesh quadric fit (moment sums + unpivoted LDL^T instead of a generic
// normal-equation build + pivoted LDLT) and the principal directions (closed-form eigenvector
// instead of atan2/cos/sin). Results must agree to 1e-9 relative in double precision.
#include "core/analysis/CurvatureField.h"
#include "core/analysis/MeshCurvature.h"
#include "core/common/Error.h"
#include "core/nurbs/LeastSquaresFit.h"
#include "core/nurbs/NurbsConics.h"
#include "tests/unit/analysis/AnalysisTestGrids.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace qs {
namespace {

namespace reference {

// --- copy of the previous curvatureFromDerivatives (core/analysis/Curvature.cpp) ---
CurvatureSample curvatureFromDerivatives(const SurfaceDerivatives& d, const CurvatureOptions& options) {
    CurvatureSample c;
    if (!d.valid) return c;
    const double E = d.su.dot(d.su), F = d.su.dot(d.sv), G = d.sv.dot(d.sv);
    const Eigen::Vector3d cr = d.su.cross(d.sv);
    const double det = E * G - F * F;
    if (!(det > 1e-20 * (E + G) * (E + G))) return c;
    Eigen::Vector3d n = cr / std::sqrt(det);
    if (options.flipNormal) n = -n;
    const double L = d.suu.dot(n), M = d.suv.dot(n), N = d.svv.dot(n);
    c.valid = true;
    c.point = d.p;
    c.normal = n;
    c.E = E, c.F = F, c.G = G, c.L = L, c.M = M, c.N = N;
    const double inv = 1.0 / det;
    c.gaussian = (L * N - M * M) * inv;
    c.mean = (L * G - 2.0 * F * M + E * N) * 0.5 * inv;
    const Eigen::Vector3d e1 = d.su.normalized(), e2 = n.cross(e1);
    const double c11 = d.su.norm(), c12 = e1.dot(d.sv), c22 = e2.dot(d.sv);
    const double i11 = 1.0 / c11, i12 = -c12 / (c11 * c22), i22 = 1.0 / c22;
    const double wa = i11 * i11 * L;
    const double wb = i11 * (i12 * L + i22 * M);
    const double wc = i12 * i12 * L + 2.0 * i12 * i22 * M + i22 * i22 * N;
    const double half = 0.5 * (wa - wc);
    const double disc = std::hypot(half, wb);
    c.k1 = 0.5 * (wa + wc) + disc;
    c.k2 = 0.5 * (wa + wc) - disc;
    const double theta = (disc > 1e-12 * (std::abs(c.k1) + std::abs(c.k2))) ? 0.5 * std::atan2(wb, half) : 0.0;
    c.dir1 = std::cos(theta) * e1 + std::sin(theta) * e2;
    c.dir2 = n.cross(c.dir1);
    c.shapeIndex = shapeIndex(c.k1, c.k2);
    c.curvedness = std::sqrt(0.5 * (c.k1 * c.k1 + c.k2 * c.k2));
    return c;
}

// --- copy of the previous mesh quadric kernel (core/analysis/MeshCurvature.cpp) ---
bool tangent(const QuadGrid& g, int r, int c, int dr, int dc, Eigen::Vector3d& t) {
    const bool hi = g.inside(r + dr, c + dc) && g.valid(r + dr, c + dc);
    const bool lo = g.inside(r - dr, c - dc) && g.valid(r - dr, c - dc);
    if (!hi && !lo) return false;
    const Eigen::Vector3d a = (hi ? g.position(r + dr, c + dc) : g.position(r, c)).cast<double>();
    const Eigen::Vector3d b = (lo ? g.position(r - dr, c - dc) : g.position(r, c)).cast<double>();
    t = a - b;
    return t.squaredNorm() > 0.0;
}

/// `cond`: condition number of the window's normal matrix (test addition).
CurvatureSample knotCurvature(const QuadGrid& g, int r, int c, const MeshCurvatureParams& prm, double* cond) {
    CurvatureSample none;
    *cond = 1.0;
    if (!g.valid(r, c)) return none;
    Eigen::Vector3d tu, tv;
    if (!tangent(g, r, c, 1, 0, tu) || !tangent(g, r, c, 0, 1, tv)) return none;
    Eigen::Vector3d nz = tu.cross(tv);
    if (!(nz.norm() > 1e-12 * tu.norm() * tv.norm())) return none;
    nz.normalize();
    const Eigen::Vector3d ex = (tu - tu.dot(nz) * nz).normalized();
    const Eigen::Vector3d ey = nz.cross(ex);
    const Eigen::Vector3d o = g.position(r, c).cast<double>();
    const double s = 2.0 / (tu.norm() + tv.norm()) * 2.0;
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    int count = 0;
    const int rad = prm.radius;
    for (int i = std::max(0, r - rad); i <= std::min(g.rows() - 1, r + rad); ++i)
        for (int j = std::max(0, c - rad); j <= std::min(g.cols() - 1, c + rad); ++j) {
            if (!g.valid(i, j)) continue;
            const Eigen::Vector3d q = g.position(i, j).cast<double>() - o;
            const double x = q.dot(ex) * s, y = q.dot(ey) * s, z = q.dot(nz) * s;
            const double row[6] = {x * x, x * y, y * y, x, y, 1.0};
            for (int a = 0; a < 6; ++a) {
                for (int b = 0; b <= a; ++b) ata(a, b) += row[a] * row[b];
                atb[a] += z * row[a];
            }
            ++count;
        }
    if (count < prm.minNeighbours) return none;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(ata.selfadjointView<Eigen::Lower>());
    *cond = es.eigenvalues()(5) / std::max(es.eigenvalues()(0), 1e-300);
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(ata.selfadjointView<Eigen::Lower>());
    const auto D = ldlt.vectorD();
    if (ldlt.info() != Eigen::Success || !(D.minCoeff() > 1e-10 * D.maxCoeff())) return none;
    const Eigen::Matrix<double, 6, 1> k = ldlt.solve(atb);
    const double a = k[0] * s, b = k[1] * s, cc = k[2] * s, d = k[3], e = k[4], f = k[5] / s;
    SurfaceDerivatives sd;
    sd.valid = true;
    sd.p = o + f * nz;
    sd.su = ex + d * nz;
    sd.sv = ey + e * nz;
    sd.suu = 2.0 * a * nz;
    sd.suv = b * nz;
    sd.svv = 2.0 * cc * nz;
    return reference::curvatureFromDerivatives(sd, prm.options);
}

}  // namespace reference

/// |a - b| relative to the curvature scale of the sample (H or K may pass through 0).
void expectSame(const CurvatureSample& got, const CurvatureSample& ref, double tol, bool directions) {
    ASSERT_EQ(got.valid, ref.valid);
    if (!ref.valid) return;
    const double kScale = std::max({std::abs(ref.k1), std::abs(ref.k2), 1e-300});
    EXPECT_LE(std::abs(got.k1 - ref.k1), tol * kScale);
    EXPECT_LE(std::abs(got.k2 - ref.k2), tol * kScale);
    EXPECT_LE(std::abs(got.mean - ref.mean), tol * kScale);
    EXPECT_LE(std::abs(got.gaussian - ref.gaussian), tol * kScale * kScale);
    EXPECT_LE(std::abs(got.shapeIndex - ref.shapeIndex), tol);
    EXPECT_LE(std::abs(got.curvedness - ref.curvedness), tol * kScale);
    EXPECT_LE((got.normal - ref.normal).norm(), tol);
    EXPECT_LE((got.point - ref.point).norm(), tol * std::max(1.0, ref.point.norm()));
    // Principal directions are defined where k1 != k2; the eigenvector's conditioning is
    // 1 / (k1 - k2), so compare them where the gap is at least 1e-3 of the curvature. Both
    // orient dir1 with dir1.e1 >= 0 (e1 = Su/|Su|); where dir1 is within rounding of
    // perpendicular to e1 the two may pick opposite signs, so lines are compared.
    if (directions && ref.k1 - ref.k2 > 1e-3 * kScale) {
        const double gap = (ref.k1 - ref.k2) / kScale;
        auto lineDiff = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::min((a - b).norm(), (a + b).norm()); };
        EXPECT_LE(lineDiff(got.dir1, ref.dir1), tol / gap);
        EXPECT_LE(lineDiff(got.dir2, ref.dir2), tol / gap);
        EXPECT_NEAR(got.dir2.dot(got.normal.cross(got.dir1)), 1.0, tol);
    }
}

QuadGrid noisyWithHoles(QuadGrid g, double sigma, double holeFraction, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, float(sigma));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
            if (u(rng) < holeFraction) {
                g.invalidate(r, c);
                continue;
            }
            g.setKnot(r, c, g.position(r, c) + Eigen::Vector3f(noise(rng), noise(rng), noise(rng)));
        }
    return g;
}

TEST(CurvatureEquivalence, MeshQuadricMatchesThePreviousImplementation) {
    const double rs = 50.0;
    const std::vector<QuadGrid> grids = {
        test::heightField(61, 61, 0.5, [rs](double x, double y) { return std::sqrt(rs * rs - x * x - y * y); }),
        noisyWithHoles(test::heightField(61, 61, 0.5, [rs](double x, double y) { return std::sqrt(rs * rs - x * x - y * y); }),
                       0.01, 0.1, 1),
        test::heightField(41, 41, 0.05, [](double x, double y) { return x * x - y * y; }),
        noisyWithHoles(test::heightField(50, 70, 0.3, [](double x, double y) { return 3.0 * std::sin(x / 4.0) * std::cos(y / 3.0); }),
                       0.005, 0.3, 2),
    };
    std::size_t compared = 0, valid = 0, wellConditioned = 0;
    for (const QuadGrid& g : grids)
        for (const MeshCurvatureParams prm : {MeshCurvatureParams{1, 6, {}, 1}, MeshCurvatureParams{2, 8, {}, 1},
                                              MeshCurvatureParams{3, 8, {true}, 1}, MeshCurvatureParams{2, 20, {}, 1}}) {
            const CurvatureField f = meshCurvature(g, prm);
            for (int r = 0; r < g.rows(); ++r)
                for (int c = 0; c < g.cols(); ++c) {
                    double cond = 1.0;
                    const CurvatureSample ref = reference::knotCurvature(g, r, c, prm, &cond);
                    const CurvatureSample got = meshCurvatureAt(g, r, c, prm);
                    SCOPED_TRACE(testing::Message() << "knot " << r << ", " << c << " radius " << prm.radius
                                                    << " cond " << cond);
                    // 1e-9 relative; windows with an ill-conditioned fit (6 to 8 knots at a border
                    // or around holes) agree to their condition number times the rounding error.
                    expectSame(got, ref, std::max(1e-9, 1e-15 * cond), true);
                    if (cond < 1e6) ++wellConditioned;
                    ASSERT_EQ(f.valid[f.index(r, c)] != 0, ref.valid);
                    if (ref.valid) {
                        // The field stores floats: equal to the double result rounded.
                        const double kScale = std::max(std::abs(ref.k1), std::abs(ref.k2));
                        EXPECT_LE(std::abs(f.mean[f.index(r, c)] - ref.mean), 1e-6 * kScale);
                        EXPECT_LE(std::abs(f.k2[f.index(r, c)] - ref.k2), 1e-6 * kScale);
                        ++valid;
                    }
                    ++compared;
                }
        }
    EXPECT_GT(valid, compared / 2);  // the comparison covered mostly valid windows
    EXPECT_LT(valid, compared);      // and invalid ones (holes, sparse windows, minNeighbours 20)
    EXPECT_GT(wellConditioned, valid * 9 / 10);  // the 1e-9 bound held for the bulk
}

TEST(CurvatureEquivalence, PrincipalDirectionsMatchTheTrigonometricForm) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int compared = 0;
    for (int i = 0; i < 20000; ++i) {
        SurfaceDerivatives d;
        d.valid = true;
        d.p = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 10.0;
        d.su = Eigen::Vector3d(u(rng), u(rng), u(rng));
        d.sv = Eigen::Vector3d(u(rng), u(rng), u(rng));
        d.suu = Eigen::Vector3d(u(rng), u(rng), u(rng));
        d.suv = Eigen::Vector3d(u(rng), u(rng), u(rng));
        d.svv = Eigen::Vector3d(u(rng), u(rng), u(rng));
        if (i % 4 == 1) d.suv.setZero();  // W diagonal in some frames: wb = 0 branches
        for (const bool flip : {false, true}) {
            const CurvatureOptions opt{flip};
            const CurvatureSample ref = reference::curvatureFromDerivatives(d, opt);
            const CurvatureSample got = curvatureFromDerivatives(d, opt);
            SCOPED_TRACE(testing::Message() << "sample " << i << " flip " << flip);
            // Random tangents can be nearly parallel: compare at a tolerance scaled by the
            // conditioning of the first fundamental form.
            const double cond = (ref.E + ref.G) * (ref.E + ref.G) / std::max(ref.E * ref.G - ref.F * ref.F, 1e-300);
            expectSame(got, ref, 1e-13 * cond, true);
            compared += ref.valid ? 1 : 0;
        }
    }
    EXPECT_GT(compared, 39000);
}

TEST(CurvatureEquivalence, ReusedFieldEqualsAFreshOne) {
    QuadGrid g = test::heightField(60, 50, 0.4, [](double x, double y) { return 0.02 * x * x - 0.03 * x * y; });
    g.invalidate(10, 10);
    const QuadGrid other = test::heightField(60, 50, 0.4, [](double x, double y) { return std::sin(x) + y; });
    CurvatureField reused = meshCurvature(other);
    meshCurvature(g, MeshCurvatureParams{}, reused);
    const CurvatureField fresh = meshCurvature(g);
    EXPECT_EQ(reused.valid, fresh.valid);
    EXPECT_EQ(reused.mean, fresh.mean);
    EXPECT_EQ(reused.gaussian, fresh.gaussian);
    EXPECT_FALSE(reused.valid[reused.index(10, 10)]);
    EXPECT_EQ(reused.mean[reused.index(10, 10)], 0.0f);  // invalid samples are cleared, not stale

    LsqFitParams p;
    p.ctrlU = p.ctrlV = 12;
    const SurfaceFit fit = fitLeastSquares(g, p);
    CurvatureField s = surfaceCurvatureAtKnots(fitLeastSquares(other, p));
    surfaceCurvatureAtKnots(fit, SurfaceCurvatureParams{}, false, s);
    const CurvatureField sFresh = surfaceCurvatureAtKnots(fit);
    EXPECT_EQ(s.valid, sFresh.valid);
    EXPECT_EQ(s.mean, sFresh.mean);
    EXPECT_EQ(s.k1, sFresh.k1);
    EXPECT_EQ(s.dir1, sFresh.dir1);
    EXPECT_FALSE(s.valid[s.index(10, 10)]);
}

// Arrays of 2 MB and more take the huge-page path of CurvatureField::reshape (reserve, advise,
// then resize): a 600 x 600 field (1.4 MB validity, 4.3 MB Vector3f arrays) computed fresh, into a
// smaller field that must grow, and into a larger one that must shrink, gives the same values;
// resize() clears every array of a field that held values.
TEST(CurvatureEquivalence, LargeFieldsAreTheSameFreshGrownAndShrunk) {
    QuadGrid g = test::heightField(600, 600, 0.1, [](double x, double y) { return 2.0 * std::sin(x / 5.0) * std::cos(y / 7.0); });
    g.invalidate(300, 300);
    const MeshCurvatureParams prm{1, 6, {}, 2};
    const CurvatureField fresh = meshCurvature(g, prm);
    ASSERT_EQ(fresh.size(), std::size_t(360000));
    EXPECT_GT(fresh.validCount(), std::size_t(359000));  // all but the hole, corners and some border windows
    CurvatureField grown = meshCurvature(test::heightField(20, 30, 0.1, [](double x, double) { return x; }), prm);
    meshCurvature(g, prm, grown);
    CurvatureField shrunk = meshCurvature(test::heightField(700, 650, 0.1, [](double x, double y) { return x * y; }), prm);
    meshCurvature(g, prm, shrunk);
    for (const CurvatureField* f : {&grown, &shrunk}) {
        EXPECT_EQ(f->rows, 600);
        EXPECT_EQ(f->cols, 600);
        EXPECT_EQ(f->valid, fresh.valid);
        EXPECT_EQ(f->point, fresh.point);
        EXPECT_EQ(f->normal, fresh.normal);
        EXPECT_EQ(f->gaussian, fresh.gaussian);
        EXPECT_EQ(f->mean, fresh.mean);
        EXPECT_EQ(f->k1, fresh.k1);
        EXPECT_EQ(f->k2, fresh.k2);
        EXPECT_EQ(f->dir1, fresh.dir1);
        EXPECT_EQ(f->shapeIndexValues(), fresh.shapeIndexValues());
        EXPECT_EQ(f->curvednessValues(), fresh.curvednessValues());
    }
    // The values themselves: the quadric's H at an interior knot against the analytic mean curvature.
    const std::size_t i = fresh.index(200, 400);
    const double x = (200 - 299.5) * 0.1, y = (400 - 299.5) * 0.1;
    const double zx = 0.4 * std::cos(x / 5.0) * std::cos(y / 7.0), zy = -2.0 / 7.0 * std::sin(x / 5.0) * std::sin(y / 7.0);
    const double zxx = -0.08 * std::sin(x / 5.0) * std::cos(y / 7.0), zyy = -2.0 / 49.0 * std::sin(x / 5.0) * std::cos(y / 7.0);
    const double zxy = -0.4 / 7.0 * std::cos(x / 5.0) * std::sin(y / 7.0);
    const double w = 1.0 + zx * zx + zy * zy;
    const double H = ((1.0 + zy * zy) * zxx - 2.0 * zx * zy * zxy + (1.0 + zx * zx) * zyy) / (2.0 * std::pow(w, 1.5));
    EXPECT_NEAR(fresh.mean[i], H, 2e-3 * std::abs(H) + 1e-5);

    CurvatureField cleared = fresh;
    cleared.resize(600, 600);
    EXPECT_EQ(cleared.validCount(), 0u);
    EXPECT_TRUE(std::all_of(cleared.mean.begin(), cleared.mean.end(), [](float v) { return v == 0.0f; }));
    EXPECT_TRUE(std::all_of(cleared.dir1.begin(), cleared.dir1.end(), [](const Eigen::Vector3f& v) { return v.isZero(0.0f); }));
    const std::vector<float> cv = cleared.curvednessValues();
    EXPECT_TRUE(std::all_of(cv.begin(), cv.end(), [](float v) { return v == 0.0f; }));
    EXPECT_TRUE(cleared.dir2At(7).isZero(0.0f));
}

// dir2, shape index and curvedness are no longer stored but derived from normal, dir1, k1 and k2:
// equal to the double-precision sample's values within float rounding.
TEST(CurvatureEquivalence, DerivedFieldValuesMatchTheSamples) {
    const QuadGrid g = noisyWithHoles(
        test::heightField(50, 70, 0.3, [](double x, double y) { return 3.0 * std::sin(x / 4.0) * std::cos(y / 3.0); }), 0.002,
        0.1, 5);
    const MeshCurvatureParams prm{2, 8, {}, 1};
    const CurvatureField f = meshCurvature(g, prm);
    const std::vector<float> si = f.shapeIndexValues(), cu = f.curvednessValues();
    std::size_t valid = 0;
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
            const std::size_t i = f.index(r, c);
            const CurvatureSample s = meshCurvatureAt(g, r, c, prm);
            SCOPED_TRACE(testing::Message() << "knot " << r << ", " << c);
            ASSERT_EQ(f.valid[i] != 0, s.valid);
            if (!s.valid) {
                EXPECT_EQ(si[i], 0.0f);
                EXPECT_EQ(cu[i], 0.0f);
                continue;
            }
            const double kScale = std::max(std::abs(s.k1), std::abs(s.k2));
            EXPECT_NEAR(si[i], s.shapeIndex, 1e-5);
            EXPECT_EQ(si[i], f.shapeIndexAt(i));
            EXPECT_NEAR(cu[i], s.curvedness, 1e-6 * kScale);
            EXPECT_EQ(cu[i], f.curvednessAt(i));
            EXPECT_LE((f.dir2At(i).cast<double>() - s.dir2).norm(), 1e-5);
            ++valid;
        }
    EXPECT_GT(valid, std::size_t(50 * 70 * 3 / 4));
}

TEST(CurvatureEquivalence, MeshCurvatureAtRejectsKnotsOutsideTheGrid) {
    const QuadGrid g = test::heightField(10, 10, 1.0, [](double, double) { return 0.0; });
    EXPECT_THROW(meshCurvatureAt(g, 10, 0), InvalidArgument);
    EXPECT_THROW(meshCurvatureAt(g, 0, -1), InvalidArgument);
    EXPECT_FALSE(meshCurvatureAt(g, 0, 0, MeshCurvatureParams{1, 9, {}, 1}).valid);  // corner: 4 neighbours
    EXPECT_TRUE(meshCurvatureAt(g, 5, 5).valid);
}

}  // namespace
}  // namespace qs
