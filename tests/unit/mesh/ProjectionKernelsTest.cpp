// The projection kernels (core/mesh/ProjectionKernels.h): the AVX2 versions give the scalar
// versions' bits on every length (block tails), with unusable points, quality and unbridged
// columns, and write nothing outside their columns; the scalar ones give analytic values.
#include "core/mesh/ProjectionKernels.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace qs;
using namespace qs::projection;

namespace {

/// A tilted laser frame (no zero components, so that every product and sum rounds): the line
/// tests' x-z plane turned by R and moved by t.
const Eigen::Matrix3d kR = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()) *
                            Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                               .toRotationMatrix();
const Eigen::Vector3d kT(12.25, -7.5, 3.125);
const Eigen::Vector3d kO = kR * Eigen::Vector3d(0.0, 0.0, 300.0) + kT;
const Eigen::Vector3d kD = kR * Eigen::Vector3d(0.0, 0.0, -1.0);
const Eigen::Vector3d kU = kR * Eigen::Vector3d(1.0, 0.0, 0.0);
const PlaneFrame kFrame{kO.x(), kO.y(), kO.z(), kD.x(), kD.y(), kD.z(), kU.x(), kU.y(), kU.z()};
const PlaneFrame kAxisFrame{0.0, 0.0, 300.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0};

/// A line of n points in the laser plane of kFrame (below a laser at z = 300 looking down -z,
/// u = +x, then turned by kR), theta increasing, with optional NaN and behind-the-laser points.
std::vector<Eigen::Vector3f> lineOf(std::size_t n, std::mt19937& rng, bool bad) {
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<Eigen::Vector3f> pts;
    for (std::size_t i = 0; i < n; ++i) {
        const double th = -0.3 + 0.6 * (double(i) + 0.3 * uni(rng)) / double(n);
        const double r = 250.0 + 0.5 * std::sin(7.0 * th);
        Eigen::Vector3d q(r * std::sin(th), 0.01 * uni(rng), 300.0 - r * std::cos(th));
        if (bad && uni(rng) < 0.1) q.z() = 420.0;  // behind the laser
        Eigen::Vector3f p = (kR * q + kT).cast<float>();
        if (bad && uni(rng) < 0.1) p.y() = std::numeric_limits<float>::quiet_NaN();
        pts.push_back(p);
    }
    return pts;
}

/// tan theta of a point in kFrame: b / a.
double tanTheta(const Eigen::Vector3d& p) { return (p - kO).dot(kU) / (p - kO).dot(kD); }

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(ProjectionKernels, ScalarPlaneCoordinatesAreAnalytic) {
    const std::vector<Eigen::Vector3f> pts = {{10.0f, 0.0f, 200.0f}, {-5.0f, 1.0f, 250.0f}, {0.0f, 0.0f, 301.0f},
                                              {1.0f, std::nanf(""), 100.0f}};
    std::vector<double> A(4), B(4), L(4);
    EXPECT_EQ(planeCoordinates(pts.data(), 4, kAxisFrame, A.data(), B.data(), L.data(), false), 2u);
    EXPECT_EQ(A[0], 100.0);  // (p - o) . d with d = -z
    EXPECT_EQ(B[0], 10.0);   // (p - o) . u with u = +x
    EXPECT_EQ(A[1], 50.0);
    EXPECT_EQ(B[1], -5.0);
    EXPECT_EQ(A[2], -1.0);  // behind the laser
    EXPECT_EQ(B[2], 0.0);
    EXPECT_EQ(A[3], -1.0);  // NaN
    EXPECT_EQ(L[0], 0.0);
    EXPECT_EQ(L[1], 15.0 * 15.0 + 1.0 + 50.0 * 50.0);
    EXPECT_EQ(strictMonotonicDirection(A.data(), B.data(), 2, false), -1);  // theta decreases
}

TEST(ProjectionKernels, Avx2PlaneCoordinatesAndMonotonicityEqualScalarBits) {
    if (!haveAvx2()) GTEST_SKIP() << "CPU without AVX2: only the scalar kernels run";
    std::mt19937 rng(7);
    for (std::size_t n = 1; n <= 67; ++n) {
        for (const bool bad : {false, true}) {
            SCOPED_TRACE("n " + std::to_string(n) + (bad ? " with unusable points" : ""));
            const std::vector<Eigen::Vector3f> pts = lineOf(n, rng, bad);
            std::vector<double> A0(n), B0(n), L0(n), A1(n, 7.0), B1(n, 7.0), L1(n, 7.0);
            const std::size_t s0 = planeCoordinates(pts.data(), n, kFrame, A0.data(), B0.data(), L0.data(), false);
            const std::size_t s1 = planeCoordinates(pts.data(), n, kFrame, A1.data(), B1.data(), L1.data(), true);
            EXPECT_EQ(s0, s1);
            if (!bad) {
                EXPECT_EQ(s0, 0u);
            }
            for (std::size_t i = 0; i < n; ++i) {
                ASSERT_TRUE(sameBits(A0[i], A1[i])) << i;
                ASSERT_TRUE(sameBits(B0[i], B1[i])) << i;
                ASSERT_TRUE(sameBits(L0[i], L1[i])) << i;
            }
            if (n < 2) continue;
            const int d0 = strictMonotonicDirection(A0.data(), B0.data(), n, false);
            EXPECT_EQ(d0, strictMonotonicDirection(A0.data(), B0.data(), n, true));
            if (!bad) {
                EXPECT_EQ(d0, 1);
            }
            // Reversed: decreasing; one swapped pair anywhere: not monotonic.
            std::vector<double> Ar(A0.rbegin(), A0.rend()), Br(B0.rbegin(), B0.rend());
            EXPECT_EQ(strictMonotonicDirection(Ar.data(), Br.data(), n, false),
                      strictMonotonicDirection(Ar.data(), Br.data(), n, true));
            if (!bad) {
                EXPECT_EQ(strictMonotonicDirection(Ar.data(), Br.data(), n, true), -1);
            }
            if (!bad && n >= 3) {
                const std::size_t j = n / 2;
                std::swap(A0[j], A0[j - 1]);
                std::swap(B0[j], B0[j - 1]);
                EXPECT_EQ(strictMonotonicDirection(A0.data(), B0.data(), n, false), 0);
                EXPECT_EQ(strictMonotonicDirection(A0.data(), B0.data(), n, true), 0);
            }
        }
    }
}

TEST(ProjectionKernels, EmitColumnKnotsHitsTheSegmentAndMatchesAcrossKernels) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (const std::size_t n : {2u, 3u, 5u, 40u, 257u, 4001u}) {
        const std::vector<Eigen::Vector3f> pts = lineOf(n, rng, false);
        std::vector<double> A(n), B(n), L(n);
        planeCoordinates(pts.data(), n, kFrame, A.data(), B.data(), L.data(), false);
        std::vector<float> quality(n);
        for (auto& q : quality) q = float(uni(rng));
        const int cols = 2 * int(n) + 3;
        // Column k: a ray inside segment seg[k] - 1 -> seg[k] (or seg 0 = not bridged).
        const std::size_t ncols = static_cast<std::size_t>(cols);
        std::vector<std::int32_t> seg(ncols);
        std::vector<double> tk(ncols);
        for (int k = 0; k < cols; ++k) {
            const std::int32_t i = 1 + std::int32_t(std::size_t(k) * (n - 1) / std::size_t(cols));
            const double w = uni(rng);
            tk[std::size_t(k)] = (1.0 - w) * B[std::size_t(i - 1)] / A[std::size_t(i - 1)] + w * B[std::size_t(i)] / A[std::size_t(i)];
            seg[std::size_t(k)] = uni(rng) < 0.2 ? 0 : i;
        }
        for (const bool withQuality : {false, true}) {
            for (const int kLo : {0, 1, 3}) {
                const int kHi = cols - 1 - kLo % 2;
                SCOPED_TRACE("n " + std::to_string(n) + " cols [" + std::to_string(kLo) + ", " + std::to_string(kHi) +
                             "]" + (withQuality ? " quality" : ""));
                const float* q = withQuality ? quality.data() : nullptr;
                const Eigen::Vector3f guard(-7.0f, -7.0f, -7.0f);
                std::vector<Eigen::Vector3f> pos0(ncols, guard), pos1(ncols, guard);
                std::vector<float> w0(ncols, -7.0f), w1(ncols, -7.0f);
                std::vector<std::uint8_t> v0(ncols, 7), v1(ncols, 7);
                emitColumnKnots(pts.data(), q, A.data(), B.data(), tk.data(), seg.data(), kLo, kHi,
                                KnotRow{pos0.data(), w0.data(), v0.data()}, false);
                for (int k = 0; k < cols; ++k) {
                    const std::size_t kk = std::size_t(k);
                    if (k < kLo || k > kHi) {
                        EXPECT_EQ(pos0[kk], guard);
                        EXPECT_EQ(v0[kk], 7);
                        continue;
                    }
                    const std::int32_t i = seg[kk];
                    if (i == 0) {
                        EXPECT_EQ(pos0[kk], Eigen::Vector3f::Zero());
                        EXPECT_EQ(w0[kk], 0.0f);
                        EXPECT_EQ(v0[kk], 0);
                        continue;
                    }
                    // On the segment, and on the column ray: b / a of the knot = tan theta_k.
                    const Eigen::Vector3d p0 = pts[std::size_t(i - 1)].cast<double>(), p1 = pts[std::size_t(i)].cast<double>();
                    const Eigen::Vector3d e = p1 - p0, x = pos0[kk].cast<double>();
                    const double s = (x - p0).dot(e) / e.squaredNorm();
                    EXPECT_GE(s, -1e-4);
                    EXPECT_LE(s, 1.0 + 1e-4);
                    EXPECT_LT((p0 + s * e - x).norm(), 1e-4);
                    EXPECT_NEAR(tanTheta(x), tk[kk], 1e-6);
                    EXPECT_EQ(v0[kk], 1);
                    if (withQuality) {
                        EXPECT_NEAR(w0[kk], (1.0 - s) * quality[std::size_t(i - 1)] + s * quality[std::size_t(i)], 1e-4);
                    } else {
                        EXPECT_EQ(w0[kk], 1.0f);
                    }
                }
                if (!haveAvx2()) continue;
                emitColumnKnots(pts.data(), q, A.data(), B.data(), tk.data(), seg.data(), kLo, kHi,
                                KnotRow{pos1.data(), w1.data(), v1.data()}, true);
                EXPECT_EQ(0, std::memcmp(pos0.data(), pos1.data(), pos0.size() * sizeof(Eigen::Vector3f)));
                EXPECT_EQ(w0, w1);
                EXPECT_EQ(v0, v1);
            }
        }
    }
}

namespace {

/// The column tables of QuadMesher for `cols` columns over [th0, th1] (tan, tan -/+ tol with
/// their infinite sentinels), and the run's first column as QuadMesher::projectSingleRun finds it.
struct Tables {
    std::vector<double> tk, lo, hiStore;
    double tol = 0.0;
    Tables(int cols, double th0, double th1) {
        const std::size_t nc = std::size_t(cols);
        tk.resize(nc);
        for (std::size_t c = 0; c < nc; ++c) tk[c] = std::tan(th0 + (th1 - th0) * double(c) / double(cols - 1));
        tol = 1e-3 * (tk.back() - tk.front()) / double(cols - 1);
        lo.resize(nc + 1);
        hiStore.resize(nc + 1);
        for (std::size_t c = 0; c < nc; ++c) {
            lo[c] = tk[c] - tol;
            hiStore[c + 1] = tk[c] + tol;
        }
        lo[nc] = std::numeric_limits<double>::infinity();
        hiStore[0] = -std::numeric_limits<double>::infinity();
    }
    ColumnTables tables() const { return ColumnTables{tk.data(), lo.data(), hiStore.data() + 1, int(tk.size())}; }
    int start(double t0, int dir) const {
        const double* b = tk.data();
        const double* e = b + tk.size();
        return dir > 0 ? int(std::lower_bound(b, e, t0 - tol) - b) : int(std::upper_bound(b, e, t0 + tol) - b) - 1;
    }
};

/// Points on the column rays of `t` (radius about 250 mm in kFrame), one per column from column
/// c0 to c1, with the columns in `drop` left out and the points of the columns in `raised` 20 mm
/// nearer the laser (depth jumps: unbridged segments between points that own one column each).
std::vector<Eigen::Vector3f> alignedLine(const Tables& t, int c0, int c1, std::mt19937& rng,
                                         const std::vector<int>& drop, const std::vector<int>& raised = {}) {
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<Eigen::Vector3f> pts;
    for (int c = c0; c <= c1; ++c) {
        if (std::find(drop.begin(), drop.end(), c) != drop.end()) continue;
        const double th = std::atan(t.tk[std::size_t(c)]);
        const bool up = std::find(raised.begin(), raised.end(), c) != raised.end();
        const double r = 250.0 + 0.5 * std::sin(7.0 * th) + 0.01 * uni(rng) - (up ? 20.0 : 0.0);
        const Eigen::Vector3d q(r * std::sin(th), 0.0, 300.0 - r * std::cos(th));
        pts.push_back((kR * q + kT).cast<float>());
    }
    return pts;
}

}  // namespace

TEST(ProjectionKernels, SingleRunKnotsEqualAcrossKernelsOnAlignedAndUnalignedLines) {
    // The AVX2 single-run kernel takes blocks of one column per point directly and the rest by
    // the scalar walk: lines on the column rays (every block direct), with dropped points and
    // holes (walked blocks between direct ones, unbridged segments), starting and ending inside
    // the column range, in both directions, of every tail length, and lines not on the rays.
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int lines = 0;
    for (const int cols : {5, 8, 9, 10, 11, 67, 300, 2048}) {
        const Tables tab(cols, -0.3, 0.3);
        std::vector<std::vector<Eigen::Vector3f>> cases;
        cases.push_back(alignedLine(tab, 0, cols - 1, rng, {}));
        if (cols > 20) {
            cases.push_back(alignedLine(tab, 3, cols - 5, rng, {}));
            cases.push_back(alignedLine(tab, 0, cols - 1, rng, {7, 12, 13, 14, 15, 16, 17, 18, cols - 9}));
            cases.push_back(alignedLine(tab, 1, cols - 2, rng, {5, 9, 10}));
            cases.push_back(alignedLine(tab, 0, cols - 1, rng, {}, {4, 9, 10, 11, 17, 19, cols - 6}));
            cases.push_back(lineOf(std::size_t(cols), rng, false));
            cases.push_back(lineOf(std::size_t(cols / 2), rng, false));
            cases.push_back(lineOf(std::size_t(cols) * 2, rng, false));
        }
        for (std::size_t n = 2; n <= 14 && int(n) <= cols; ++n)
            cases.push_back(alignedLine(tab, 0, int(n) - 1, rng, {}));
        // Not one strictly monotonic run: two points swapped (in a one-column block, in a walked
        // block, in the tail, at the start) or repeated (a zero cross product).
        const std::size_t mono = cases.size();
        if (cols > 20) {
            for (const int at : {1, 2, 9, 10, cols / 2, cols - 5, cols - 4}) {  // < size - 1 of both lines
                std::vector<Eigen::Vector3f> swapped = alignedLine(tab, 0, cols - 1, rng, {5, 6});
                std::swap(swapped.at(std::size_t(at)), swapped.at(std::size_t(at) + 1));
                cases.push_back(swapped);
                std::vector<Eigen::Vector3f> repeated = alignedLine(tab, 0, cols - 1, rng, {});
                repeated.at(std::size_t(at)) = repeated.at(std::size_t(at) - 1);
                cases.push_back(repeated);
            }
        }
        for (std::size_t c = 0; c < cases.size(); ++c) {
            const std::vector<Eigen::Vector3f>& fwd = cases[c];
            for (const bool reversed : {false, true}) {
                std::vector<Eigen::Vector3f> pts = fwd;
                if (reversed) std::reverse(pts.begin(), pts.end());
                const std::size_t n = pts.size();
                std::vector<double> A(n), B(n), L(n);
                ASSERT_EQ(planeCoordinates(pts.data(), n, kFrame, A.data(), B.data(), L.data(), false), 0u);
                // The caller's direction: the sign of the first cross product.
                const double cross1 = A[0] * B[1] - B[0] * A[1];
                const int dir = cross1 > 0.0 ? 1 : cross1 < 0.0 ? -1 : 0;
                if (dir == 0) continue;
                const bool oneRun = strictMonotonicDirection(A.data(), B.data(), n, false) == dir;
                EXPECT_EQ(oneRun, c < mono) << "case " << c << " of " << cases.size() << " (first not monotonic "
                                            << mono << ")";
                std::vector<double> sorted(L.begin() + 1, L.end());
                std::sort(sorted.begin(), sorted.end());
                const double maxGap2 = 3.0 * 3.0 * sorted[sorted.size() / 2];  // the mesher's rule
                std::vector<float> quality(n);
                for (auto& q : quality) q = float(uni(rng));
                const int kStart = tab.start(B[0] / A[0], dir);
                for (const bool withQuality : {false, true}) {
                    SCOPED_TRACE("cols " + std::to_string(cols) + " n " + std::to_string(n) +
                                 (reversed ? " reversed" : "") + (withQuality ? " quality" : ""));
                    const float* q = withQuality ? quality.data() : nullptr;
                    const std::size_t nc = std::size_t(cols);
                    const Eigen::Vector3f guard(-7.0f, -7.0f, -7.0f);
                    std::vector<Eigen::Vector3f> pos0(nc, guard), pos1(nc, guard);
                    std::vector<float> w0(nc, -7.0f), w1(nc, -7.0f);
                    std::vector<std::uint8_t> v0(nc, 7), v1(nc, 7);
                    std::vector<std::int32_t> seg0(nc, -5), seg1(nc, -5);
                    int lo0 = -9, hi0 = -9, lo1 = -9, hi1 = -9;
                    const bool run0 =
                        singleRunKnots(pts.data(), q, A.data(), B.data(), L.data(), maxGap2, n, dir, kStart,
                                       tab.tables(), seg0.data(), KnotRow{pos0.data(), w0.data(), v0.data()}, lo0, hi0,
                                       false);
                    EXPECT_EQ(run0, oneRun);
                    if (haveAvx2()) {
                        // The AVX2 kernel gives up on the same lines (its row is then partial).
                        int l = 0, h = 0;
                        EXPECT_EQ(singleRunKnots(pts.data(), q, A.data(), B.data(), L.data(), maxGap2, n, dir, kStart,
                                                 tab.tables(), seg1.data(), KnotRow{pos1.data(), w1.data(), v1.data()},
                                                 l, h, true),
                                  oneRun);
                        std::fill(pos1.begin(), pos1.end(), guard);
                        std::fill(w1.begin(), w1.end(), -7.0f);
                        std::fill(v1.begin(), v1.end(), std::uint8_t(7));
                    }
                    if (!oneRun) continue;
                    ++lines;
                    // The scalar kernel against the plain walk's invariants: every visited column
                    // is valid or unbridged, each knot lies on its column ray.
                    ASSERT_GE(lo0, 0);
                    ASSERT_LT(hi0, cols);
                    for (int k = 0; k < cols; ++k) {
                        const std::size_t kk = std::size_t(k);
                        if (k < lo0 || k > hi0) {
                            EXPECT_EQ(pos0[kk], guard) << "column " << k;
                            EXPECT_EQ(v0[kk], 7) << "column " << k;
                            continue;
                        }
                        ASSERT_LE(v0[kk], 1);
                        if (v0[kk]) {
                            EXPECT_NEAR(tanTheta(pos0[kk].cast<double>()), tab.tk[kk], 1e-5) << "column " << k;
                        }
                    }
                    if (!haveAvx2()) continue;
                    singleRunKnots(pts.data(), q, A.data(), B.data(), L.data(), maxGap2, n, dir, kStart, tab.tables(),
                                   seg1.data(), KnotRow{pos1.data(), w1.data(), v1.data()}, lo1, hi1, true);
                    EXPECT_EQ(lo0, lo1);
                    EXPECT_EQ(hi0, hi1);
                    EXPECT_EQ(0, std::memcmp(pos0.data(), pos1.data(), nc * sizeof(Eigen::Vector3f)));
                    EXPECT_EQ(0, std::memcmp(w0.data(), w1.data(), nc * sizeof(float)));
                    EXPECT_EQ(v0, v1);
                }
            }
        }
    }
    EXPECT_GT(lines, 100);
}
