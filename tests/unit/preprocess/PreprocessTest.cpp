// Scanline pre-processing on synthetic lines with analytic references (core/sim planes and
// spheres, hand-built steps and corners).
#include "core/preprocess/ScanlinePreprocess.h"

#include "core/common/Error.h"
#include "core/preprocess/PreprocessCommon.h"
#include "core/sim/ScanSimulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace qs {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// One line of the simulated sensor (origin (0, 0, 300), fan -z in the x-z plane) over a surface.
Scanline simLine(const SyntheticSurface& s, int points, double noise = 0.0, std::uint64_t seed = 1) {
    SimSensorParams sp;
    sp.pointsPerLine = points;
    sp.noiseSigmaMm = noise;
    sp.seed = seed;
    SimScanParams sc;
    sc.lines = 1;
    return simulateScan(s, sp, sc).lines.at(0);
}

Scanline lineFrom(const std::vector<Eigen::Vector3d>& pts) {
    Scanline l;
    l.laserOrigin = {0, 0, 300};
    l.fanDirection = {0, 0, -1};
    l.planeNormal = {0, 1, 0};
    for (const auto& p : pts) l.points.push_back(p.cast<float>());
    return l;
}

/// z = 0 for x < 0, a sampled vertical face at x = 0 up to heightMm, z = heightMm for x > 0.
std::vector<Eigen::Vector3d> stepPoints(double heightMm, double h = 0.1) {
    std::vector<Eigen::Vector3d> p;
    for (int i = -100; i < 0; ++i) p.emplace_back(i * h, 0, 0);
    for (int i = 0; i * h < heightMm; ++i) p.emplace_back(0, 0, i * h);
    for (int i = 0; i <= 100; ++i) p.emplace_back(i * h, 0, heightMm);
    return p;
}

double distToPolyline(const Eigen::Vector3d& q, const std::vector<Eigen::Vector3f>& poly) {
    double best = 1e300;
    for (std::size_t i = 0; i + 1 < poly.size(); ++i) {
        const Eigen::Vector3d a = poly[i].cast<double>(), b = poly[i + 1].cast<double>();
        const Eigen::Vector3d ab = b - a;
        const double t = std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (a + t * ab - q).norm());
    }
    return best;
}

TEST(PreprocessWeights, FallsMonotonicallyWithIncidenceAsCosSquared) {
    // Plane tilted about y by t: at the fan centre the incidence is t for the laser and for the
    // camera (defaults: camera at the laser origin), so w = cos^2 t.
    PreprocessParams pp;
    pp.weights.enabled = true;
    double last = 2.0;
    for (int deg = 0; deg <= 70; deg += 10) {
        const double t = deg * kPi / 180.0;
        const Scanline l = simLine(SyntheticSurface::plane({0, 0, 0}, {std::sin(t), 0, std::cos(t)}), 1025);
        const PreprocessResult r = preprocessScanline(l, pp);
        ASSERT_EQ(r.line.quality.size(), l.points.size());
        const double wc = r.line.quality[512];
        // Analytic: n . l with the exact direction to the laser origin (= camera here).
        const Eigen::Vector3d n(std::sin(t), 0, std::cos(t));
        const double c = n.dot((l.laserOrigin - l.points[512].cast<double>()).normalized());
        EXPECT_NEAR(wc, c * c, 2e-3) << deg << " deg";
        EXPECT_NEAR(wc, std::cos(t) * std::cos(t), 0.02) << deg << " deg";
        EXPECT_LT(wc, last) << deg << " deg";
        last = wc;
        for (float w : r.line.quality) { EXPECT_GE(w, 0.0f); EXPECT_LE(w, 1.0f); }
    }
}

TEST(PreprocessWeights, NeighbourLinesSeeTiltAcrossTheLine) {
    // Tilt about x (across the line) is invisible along the line; with prev/next it gives cos^2 t.
    const double t = 40 * kPi / 180.0;
    SimSensorParams sp;
    sp.pointsPerLine = 513;
    SimScanParams sc;
    sc.lines = 3;
    const ScanPass pass = simulateScan(SyntheticSurface::plane({0, 0, 0}, {0, std::sin(t), std::cos(t)}), sp, sc);
    PreprocessParams pp;
    pp.weights.enabled = true;
    const PreprocessResult alone = preprocessScanline(pass.lines[1], pp);
    const PreprocessResult withN = preprocessScanline(pass.lines[1], pp, &pass.lines[0], &pass.lines[2]);
    EXPECT_GT(alone.line.quality[256], 0.99f);
    EXPECT_NEAR(withN.line.quality[256], std::cos(t) * std::cos(t), 5e-3);
}

TEST(PreprocessWeights, StepEdgeKeepsItsWeight) {
    const auto pts = stepPoints(5.0);
    const Scanline l = lineFrom(pts);
    PreprocessParams pp;
    pp.weights.enabled = true;
    const PreprocessResult r = preprocessScanline(l, pp);
    PreprocessParams noEdge = pp;
    noEdge.weights.edgeMinDeg = 179.0;
    noEdge.weights.edgeFullDeg = 180.0;
    const PreprocessResult r0 = preprocessScanline(l, noEdge);
    // The top corner: the first point at full height; it and the next 3 points of the top face.
    std::size_t corner = 0;
    while (pts[corner].z() < 5.0 - 1e-9) ++corner;
    double minEdge = 1.0, minNoEdge = 1.0;
    for (std::size_t i = corner; i <= corner + 3; ++i) {
        minEdge = std::min(minEdge, double(r.line.quality[i]));
        minNoEdge = std::min(minNoEdge, double(r0.line.quality[i]));
    }
    const double flat = r.line.quality[corner + 50];
    EXPECT_GT(flat, 0.99);
    EXPECT_GE(minEdge, 0.9 * flat);  // the edge keeps its weight ...
    EXPECT_LT(minNoEdge, 0.8);       // ... which the geometric term alone would lower
    // The vertical face, seen at grazing incidence, is down-weighted.
    EXPECT_LT(r.line.quality[corner - 25], 0.05f);
}

TEST(PreprocessWeights, CornerKeepsWeightAndQualityFoldsIn) {
    // 90-degree roof z = -|x|: faces at 45 deg (w = 0.5); the ridge keeps at least that.
    std::vector<Eigen::Vector3d> p;
    for (int i = -200; i <= 200; ++i) p.emplace_back(i * 0.05, 0, -std::abs(i * 0.05));
    Scanline l = lineFrom(p);
    l.quality.assign(l.points.size(), 1.0f);
    l.quality[10] = 0.5f;
    PreprocessParams pp;
    pp.weights.enabled = true;
    const PreprocessResult r = preprocessScanline(l, pp);
    for (std::size_t i = 195; i <= 205; ++i) EXPECT_GE(r.line.quality[i], 0.95f * r.line.quality[100]);
    const Eigen::Vector3d n = Eigen::Vector3d(-1, 0, 1).normalized();
    const double c = n.dot((l.laserOrigin - p[100]).normalized());
    EXPECT_NEAR(r.line.quality[100], c * c, 2e-3);
    EXPECT_NEAR(r.line.quality[10], 0.5 * r.line.quality[11], 0.01);
}

TEST(PreprocessWeights, EdgeTermIsLinearInTheCosineOfTheTurningAngle) {
    // Shallow roof z = -|x| tan(12.5 deg): the turning angle at the ridge is 25 deg, inside the
    // 10..45 deg ramp. There the chord is horizontal, so n = +z: |n.l| = 1 (laser straight
    // above) and |n.v| = cos 60 deg (far camera tilted 60 deg), wGeom = 0.5.
    const double half = 12.5 * kPi / 180.0;
    std::vector<Eigen::Vector3d> p;
    for (int i = -100; i <= 100; ++i) p.emplace_back(i * 0.05, 0, -std::abs(i * 0.05) * std::tan(half));
    const Scanline l = lineFrom(p);
    PreprocessParams pp;
    pp.weights.enabled = true;
    pp.weights.cameraDirection = Eigen::Vector3d(std::sin(kPi / 3), 0, std::cos(kPi / 3));
    const PreprocessResult r = preprocessScanline(l, pp);
    const double cosMin = std::cos(10 * kPi / 180), cosFull = std::cos(45 * kPi / 180);
    const double e = (cosMin - std::cos(2 * half)) / (cosMin - cosFull);  // 0.283 (angle-linear: 0.429)
    EXPECT_NEAR(r.line.quality[100], 0.5 + 0.5 * e, 2e-4);
    // Away from the ridge: no edge term, wGeom of the face (normal tilted by 12.5 deg).
    const Eigen::Vector3d n(-std::sin(half), 0, std::cos(half));  // face x < 0 rises with x
    const Eigen::Vector3d v = *pp.weights.cameraDirection, lp = (l.laserOrigin - p[20]).normalized();
    EXPECT_NEAR(r.line.quality[20], std::abs(n.dot(v)) * std::abs(n.dot(lp)), 2e-4);
}

TEST(PreprocessOutliers, SpikesAndIsolatedPointsRemovedWithReason) {
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < 300; ++i) p.emplace_back(-15 + i * 0.1, 0, 0);
    p[50].z() += 4.0;   // reflection spike
    p[200].z() -= 3.0;  // another
    p.emplace_back(30, 0, 0);  // two isolated points far off the line end
    p.emplace_back(30.1, 0, 0);
    const Scanline l = lineFrom(p);
    PreprocessParams pp;
    pp.outliers.enabled = true;
    const PreprocessResult r = preprocessScanline(l, pp);
    ASSERT_EQ(r.removed.size(), 4u);
    EXPECT_EQ(r.removed[0].index, 50u);
    EXPECT_EQ(r.removed[0].reason, RemovalReason::Spike);
    EXPECT_EQ(r.removed[1].index, 200u);
    EXPECT_EQ(r.removed[1].reason, RemovalReason::Spike);
    EXPECT_EQ(r.removed[2].index, 300u);
    EXPECT_EQ(r.removed[2].reason, RemovalReason::Isolated);
    EXPECT_EQ(r.removed[3].reason, RemovalReason::Isolated);
    EXPECT_EQ(r.line.points.size(), 298u);
}

TEST(PreprocessOutliers, NoFalsePositivesOnEdgesSpheresAndNoise) {
    PreprocessParams pp;
    pp.outliers.enabled = true;
    EXPECT_TRUE(preprocessScanline(lineFrom(stepPoints(5.0)), pp).removed.empty());
    EXPECT_TRUE(preprocessScanline(simLine(SyntheticSurface::sphere({0, 0, -150}, 200), 1024, 0.02), pp).removed.empty());
    // NaN cells are dropped with their own reason.
    Scanline l = lineFrom(stepPoints(1.0));
    l.points[7] = Eigen::Vector3f::Constant(std::nanf(""));
    const PreprocessResult r = preprocessScanline(l, pp);
    ASSERT_EQ(r.removed.size(), 1u);
    EXPECT_EQ(r.removed[0].reason, RemovalReason::NotFinite);
}

// The spacing median's radix select (pre::kthBits) against std::nth_element on the doubles, bit
// for bit: spread and clustered values (the bench line's squared spacings: one exponent, the
// mantissa's top bits equal), many ties and zeros, subnormals next to huge values, +inf, every
// size 1..600 and rank at random. A wrong digit, rank or candidate compaction gives another value.
TEST(PreprocessOutliers, SpacingMedianSelectMatchesNthElement) {
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int it = 0; it < 6000; ++it) {
        const std::size_t n = 1 + std::size_t(g() % 600);
        const int mode = it % 6;
        std::vector<double> v(n);
        for (double& x : v) {
            const double r = uni(g);
            switch (mode) {
                case 0: x = r; break;
                case 1: x = 0.036 * (1.0 + 0.1 * (r - 0.5)); break;
                case 2: x = double(g() % 4) * 0.25; break;
                case 3: x = g() % 50 == 0 ? 1e300 * r : std::ldexp(r, -1070 + int(g() % 10)); break;
                case 4: x = g() % 20 == 0 ? HUGE_VAL : 0.036 + 1e-17 * double(g() % 3); break;
                default: x = std::ldexp(r, int(g() % 2000) - 1000); break;
            }
        }
        std::vector<std::uint64_t> u(n);
        for (std::size_t i = 0; i < n; ++i) std::memcpy(&u[i], &v[i], sizeof(double));
        const std::size_t k = it % 2 ? n / 2 : std::size_t(g() % n);
        const std::uint64_t got = pre::kthBits(u.data(), n, k);
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
        std::uint64_t want;
        std::memcpy(&want, &v[k], sizeof want);
        ASSERT_EQ(got, want) << "mode " << mode << ", n " << n << ", k " << k;
    }
}

TEST(PreprocessSmoothing, NoisyPlaneRmsHalvedWithinTolerance) {
    const double sigma = 0.05;
    const Scanline l = simLine(SyntheticSurface::plane({0, 0, 0}, {0, 0, 1}), 2048, sigma, 7);
    PreprocessParams pp;
    pp.smoothing.enabled = true;
    pp.smoothing.toleranceMm = 4 * sigma;
    const PreprocessResult r = preprocessScanline(l, pp);
    ASSERT_EQ(r.line.points.size(), l.points.size());
    double in = 0, out = 0;
    for (std::size_t i = 0; i < l.points.size(); ++i) {
        in += double(l.points[i].z()) * l.points[i].z();
        out += double(r.line.points[i].z()) * r.line.points[i].z();
        EXPECT_LE((r.line.points[i] - l.points[i]).norm(), pp.smoothing.toleranceMm + 1e-5);
    }
    in = std::sqrt(in / double(l.points.size()));
    out = std::sqrt(out / double(l.points.size()));
    std::printf("[ info ] noisy plane rms %.4f -> %.4f mm\n", in, out);
    EXPECT_LE(out, 0.5 * in);
    EXPECT_LE(r.maxDisplacementMm, pp.smoothing.toleranceMm + 1e-12);
}

TEST(PreprocessSmoothing, StepEdgeNoPointMovesMoreThanTolerance) {
    auto p = stepPoints(2.0);
    std::mt19937 rng(3);
    std::normal_distribution<double> g(0.0, 0.02);
    for (auto& q : p) q.z() += g(rng);
    const Scanline l = lineFrom(p);
    PreprocessParams pp;
    pp.smoothing.enabled = true;
    pp.smoothing.toleranceMm = 0.05;
    const PreprocessResult r = preprocessScanline(l, pp);
    ASSERT_EQ(r.line.points.size(), l.points.size());
    double worst = 0;
    for (std::size_t i = 0; i < l.points.size(); ++i) worst = std::max(worst, double((r.line.points[i] - l.points[i]).norm()));
    EXPECT_LE(worst, 0.05 + 1e-5);
    // The step is kept: the top corner stays at full height within the tolerance.
    std::size_t corner = 0;
    while (std::abs(p[corner].x()) < 1e-9 || p[corner].x() < 0) ++corner;  // first top point after x = 0
    EXPECT_NEAR(r.line.points[corner].z(), 2.0, 0.05 + 0.08);
    EXPECT_NEAR(r.line.points[corner - 5].x(), 0.0, 0.05 + 1e-5);  // vertical face stays vertical
}

TEST(PreprocessResample, SphereWithinDeviationAndRegularSpacing) {
    // A sphere cap that fills the fan (no grazing limb, one run).
    const Scanline l = simLine(SyntheticSurface::sphere({0, 0, -150}, 200), 700);
    for (double dev : {0.05, 0.005}) {
        PreprocessParams pp;
        pp.resample.enabled = true;
        pp.resample.maxDeviationMm = dev;
        pp.resample.spacing = 0.25;
        const PreprocessResult r = preprocessScanline(l, pp);
        EXPECT_EQ(r.fitStop, ResampleStop::Converged);
        EXPECT_LE(r.maxFitDeviationMm, dev);
        // Every input point within the deviation of the resampled line (plus its chord sag).
        for (const auto& q : l.points) EXPECT_LE(distToPolyline(q.cast<double>(), r.line.points), dev + 1e-3);
        double mean = 0;
        const std::size_t n = r.line.points.size();
        ASSERT_GT(n, 10u);
        for (std::size_t i = 0; i + 1 < n; ++i) mean += (r.line.points[i + 1] - r.line.points[i]).norm();
        mean /= double(n - 1);
        EXPECT_NEAR(mean, 0.25, 0.25 * 0.01);
        for (std::size_t i = 0; i + 1 < n; ++i)
            EXPECT_NEAR((r.line.points[i + 1] - r.line.points[i]).norm(), mean, 0.01 * mean) << i;
        std::printf("[ info ] sphere line dev %.3f: %d poles, max dev %.4f mm, %zu -> %zu points\n", dev, r.fitPoles,
                    r.maxFitDeviationMm, l.points.size(), n);
    }
}

TEST(PreprocessResample, CornerNeedsKnotInsertion) {
    std::vector<Eigen::Vector3d> p;
    for (int i = -200; i <= 200; ++i) p.emplace_back(i * 0.05, 0, -std::abs(i * 0.05));
    const Scanline l = lineFrom(p);
    PreprocessParams pp;
    pp.resample.enabled = true;
    pp.resample.maxDeviationMm = 0.01;
    pp.resample.initialSpans = 2;
    const PreprocessResult r = preprocessScanline(l, pp);
    EXPECT_EQ(r.fitStop, ResampleStop::Converged);
    EXPECT_LE(r.maxFitDeviationMm, 0.01);
    EXPECT_GT(r.fitPoles, 5);
    EXPECT_EQ(r.line.points.size(), l.points.size());  // spacing 0 keeps the count
    for (const auto& q : l.points) EXPECT_LE(distToPolyline(q.cast<double>(), r.line.points), 0.01 + 1e-4);
}

TEST(PreprocessResample, ProjectionAngleSpacingIsRegular) {
    const Scanline l = simLine(SyntheticSurface::plane({0, 0, 0}, {0.2, 0, 1}), 900, 0.01);
    PreprocessParams pp;
    pp.resample.enabled = true;
    pp.resample.maxDeviationMm = 0.05;
    pp.resample.spacing = 0.1;  // degrees
    pp.resample.mode = ResampleSpacing::ProjectionAngle;
    const PreprocessResult r = preprocessScanline(l, pp);
    std::vector<double> a;
    for (const auto& q : r.line.points) {
        const Eigen::Vector3d d = q.cast<double>() - l.laserOrigin;
        a.push_back(std::atan2(-d.x(), -d.z()) * 180.0 / kPi);
    }
    ASSERT_GT(a.size(), 100u);
    const double mean = (a.back() - a.front()) / double(a.size() - 1);
    EXPECT_NEAR(std::abs(mean), 0.1, 0.001);
    for (std::size_t i = 0; i + 1 < a.size(); ++i) EXPECT_NEAR(a[i + 1] - a[i], mean, 0.01 * std::abs(mean)) << i;
}

TEST(PreprocessChain, PassWithAllStepsAndBadParams) {
    const ScanPass src = sampleScan("sphere");
    ScanPass pass = src;
    PreprocessParams pp;
    pp.weights.enabled = pp.outliers.enabled = pp.smoothing.enabled = pp.resample.enabled = true;
    pp.resample.spacing = 0.3;
    const PassPreprocessResult r = preprocessPass(pass, pp);
    EXPECT_EQ(pass.lines.size(), src.lines.size());
    EXPECT_EQ(r.inputPoints, src.pointCount());
    EXPECT_EQ(r.outputPoints, pass.pointCount());
    EXPECT_LE(r.maxDisplacementMm, pp.smoothing.toleranceMm + 1e-12);
    EXPECT_EQ(r.linesNotConverged, 0u);
    EXPECT_LE(r.maxFitDeviationMm, pp.resample.maxDeviationMm);
    for (const auto& l : pass.lines) {
        ASSERT_EQ(l.quality.size(), l.points.size());
        for (float w : l.quality) { ASSERT_GE(w, 0.0f); ASSERT_LE(w, 1.0f); }
    }
    PreprocessParams bad;
    bad.smoothing.toleranceMm = -1;
    EXPECT_THROW(preprocessScanline(src.lines[0], bad), InvalidArgument);
    Scanline q = src.lines[0];
    q.quality.assign(3, 1.0f);
    EXPECT_THROW(preprocessScanline(q, PreprocessParams{}), InvalidArgument);
}

}  // namespace
}  // namespace qs
