// The optimised pre-processing chain against the reference copy of the code before the round-3
// optimisations (ReferencePreprocess.cpp), for every step alone and the whole chain, on simulated
// lines with neighbours, organized lines with NaN cells, edges, spikes, both resampling modes,
// the power-law exponents and a reused ScanlinePreprocessor over lines of different lengths.
// The outlier removal must be bit-identical (points, removed points, the reported figures), the
// weights too with the plain kernel, within kFmaWeight (1e-5) with the FMA one (session 5, see
// tolFor). Since round 7 the smoothing sums its pair weights in another (fused, FMA)
// order and the resampling multiplies by reciprocals of knot and table intervals instead of
// dividing point by point; both change the float results in the last bit or two. So:
// - smoothing alone and resampling alone agree within kStep (1e-4 mm: three float ulps at 256 mm,
//   1/800 of the bench's smoothing tolerance; observed <= 7.6e-6 mm, one ulp at 64-128 mm; a wrong
//   window, partner, weight or basis value moves points by 1e-3 mm or more);
// - the chain with both agrees within kChain (1e-2 mm, weights 0.05), with the same counts,
//   removed points, pole counts and stop reasons. Looser because the resampling amplifies its
//   input's last-bit differences where it is ill-conditioned: in spans without data (gaps, NaN
//   cells: only the tiny smoothness penalty holds those poles, and the arc length through them
//   shifts every later sample along the curve; observed up to 6e-4 mm) and where a knot decision
//   flips on a noise-free corner (the roof line: 4.4e-3 mm, weight 0.04 at the corner). Every
//   chain scenario is also run with each of the two steps alone against kStep.
#include "core/preprocess/PreprocessCommon.h"
#include "core/preprocess/ScanlinePreprocess.h"
#include "tests/unit/preprocess/ReferencePreprocess.h"

#include "core/io/InputLoader.h"
#include "core/sim/ScanSimulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace qs {
namespace {

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Agreement bounds (see the file comment): positions and the reported distances in mm, weights
/// in [0, 1]. {0, 0} = bit-identical.
struct Tol {
    double point = 0.0, weight = 0.0;
};
constexpr Tol kExact{0.0, 0.0};
constexpr Tol kStep{1e-4, 1e-5};
constexpr Tol kChain{1e-2, 5e-2};
constexpr double kFmaWeight = 1e-5;  // the FMA weight kernel (tolFor)

/// tol = 0: bit-identical; else |a - b| <= tol or both NaN (empty organized cells).
bool agree(double a, double b, double tol) {
    if (tol == 0) return sameBits(a, b);
    return std::isnan(a) ? std::isnan(b) : std::fabs(a - b) <= tol;
}
bool agree(float a, float b, double tol) { return tol == 0 ? sameBits(a, b) : agree(double(a), double(b), tol); }

/// Bit-identical results (kExact) or within the bounds; the first difference is reported with its
/// index. Counts, removed points, poles and the stop reason always equal.
::testing::AssertionResult sameResult(const PreprocessResult& a, const PreprocessResult& b, Tol tol = kExact) {
    const double pt = tol.point, wt = tol.weight;
    if (a.fitPoles != b.fitPoles || a.fitStop != b.fitStop)
        return ::testing::AssertionFailure() << "poles " << a.fitPoles << " vs " << b.fitPoles << ", stop "
                                             << int(a.fitStop) << " vs " << int(b.fitStop);
    if (a.line.points.size() != b.line.points.size())
        return ::testing::AssertionFailure() << "points " << a.line.points.size() << " vs " << b.line.points.size();
    for (std::size_t i = 0; i < a.line.points.size(); ++i)
        for (int c = 0; c < 3; ++c)
            if (!agree(a.line.points[i][c], b.line.points[i][c], pt))
                return ::testing::AssertionFailure() << "point " << i << "[" << c << "] " << a.line.points[i][c]
                                                     << " vs " << b.line.points[i][c];
    if (a.line.quality.size() != b.line.quality.size())
        return ::testing::AssertionFailure() << "quality " << a.line.quality.size() << " vs " << b.line.quality.size();
    for (std::size_t i = 0; i < a.line.quality.size(); ++i)
        if (!agree(a.line.quality[i], b.line.quality[i], wt))
            return ::testing::AssertionFailure() << "quality " << i << " " << a.line.quality[i] << " vs "
                                                 << b.line.quality[i];
    if (a.removed.size() != b.removed.size())
        return ::testing::AssertionFailure() << "removed " << a.removed.size() << " vs " << b.removed.size();
    for (std::size_t i = 0; i < a.removed.size(); ++i)
        if (a.removed[i].index != b.removed[i].index || a.removed[i].reason != b.removed[i].reason)
            return ::testing::AssertionFailure() << "removed " << i;
    if (!agree(a.maxDisplacementMm, b.maxDisplacementMm, pt))
        return ::testing::AssertionFailure() << "maxDisplacementMm " << a.maxDisplacementMm << " vs " << b.maxDisplacementMm;
    if (!agree(a.maxFitDeviationMm, b.maxFitDeviationMm, pt))
        return ::testing::AssertionFailure() << "maxFitDeviationMm " << a.maxFitDeviationMm << " vs " << b.maxFitDeviationMm;
    return ::testing::AssertionSuccess();
}

ScanPass spherePass(int lines, int points, double noise, std::uint64_t seed) {
    SimSensorParams sp;
    sp.pointsPerLine = points;
    sp.noiseSigmaMm = noise;
    sp.seed = seed;
    SimScanParams sc;
    sc.lines = lines;
    sc.stepMm = {0.0, 0.1, 0.0};
    return simulateScan(SyntheticSurface::sphere({0, 0, -150}, 200), sp, sc);
}

/// The bench's parameters (bench/preprocess), steps as in BM_Chain2048: 0 weights, 1 outliers,
/// 2 smoothing, 3 resampling, 4 all.
PreprocessParams benchParams(int steps) {
    PreprocessParams p;
    p.weights.enabled = steps == 0 || steps == 4;
    p.outliers.enabled = steps == 1 || steps == 4;
    p.smoothing.enabled = steps == 2 || steps == 4;
    p.resample.enabled = steps == 3 || steps == 4;
    p.smoothing.toleranceMm = 0.08;
    p.resample.maxDeviationMm = 0.1;
    return p;
}

/// The bound for these parameters: exact for the weights and outliers, kStep with smoothing or
/// resampling alone, kChain with both.
Tol tolFor(const PreprocessParams& pp) {
    Tol t = pp.smoothing.enabled && pp.resample.enabled ? kChain
                                                        : (pp.smoothing.enabled || pp.resample.enabled ? kStep : kExact);
#ifdef QS_HAVE_FMA_PATH
    // Since session 5 round 2 the weight kernel fuses its sums of products where the CPU has FMA
    // (the plain kernel stays bit-identical: PlainKernelsMatchReference): the weights then
    // differ in their last bits. kFmaWeight = 1e-5 (kStep's weight bound, 170 float ulps at 1;
    // the weights are in [0, 1]): each cosine takes ~10 roundings of products and sums, now fused,
    // the cross product t x s cancels where t and s are nearly parallel, and the edge
    // ramp multiplies the turning cosine's error by 1 / (cos 10 deg - cos 45 deg) = 3.6. Observed,
    // FMA against the plain kernel: <= 3.6e-7 on the bench sphere, 5.4e-7 with the power-law
    // exponents, 6.0e-7 on the casting part's edges, 2.1e-6 on the jagged lines of
    // CachedLineCopiesFollowInPlaceEdits (every 7th point raised by 0.2 mm). A wrong chord end,
    // neighbour point or normal changes a weight by 1e-3 or more; the plain kernel stays
    // bit-identical (PlainKernelsMatchReference), the points and removed sets too.
    if (pp.weights.enabled && pre::haveAvx2Fma()) t.weight = std::max(t.weight, kFmaWeight);
#endif
    return t;
}

/// Every line of the pass through one reused preprocessor and through the reference.
void comparePass(const ScanPass& pass, const PreprocessParams& pp, bool organized, const std::string& what) {
    const Tol tol = tolFor(pp);
    ScanlinePreprocessor pre(pp);
    ref::ReferencePreprocessor refPre(pp);
    const std::size_t n = pass.lines.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Scanline* prev = i > 0 ? &pass.lines[i - 1] : nullptr;
        const Scanline* next = i + 1 < n ? &pass.lines[i + 1] : nullptr;
        const PreprocessResult& got = organized ? pre.processOrganized(pass.lines[i], prev, next)
                                                : pre.process(pass.lines[i], prev, next);
        const PreprocessResult& want = refPre.process(pass.lines[i], prev, next, organized);
        ASSERT_TRUE(sameResult(got, want, tol)) << what << ", line " << i;
    }
    // The allocating free functions agree too.
    const std::size_t mid = n / 2;
    const Scanline* prev = mid > 0 ? &pass.lines[mid - 1] : nullptr;
    const Scanline* next = mid + 1 < n ? &pass.lines[mid + 1] : nullptr;
    if (n > 0 && !organized) {
        ASSERT_TRUE(sameResult(preprocessScanline(pass.lines[mid], pp, prev, next),
                               ref::referencePreprocess(pass.lines[mid], pp, prev, next, false), tol))
            << what << ", free function";
    }
}

/// comparePass, and for a chain with smoothing and resampling also each of the two alone (kStep).
void expectPassIdentical(const ScanPass& pass, const PreprocessParams& pp, bool organized, const std::string& what) {
    comparePass(pass, pp, organized, what);
    if (pp.smoothing.enabled && pp.resample.enabled) {
        PreprocessParams alone = pp;
        alone.resample.enabled = false;
        comparePass(pass, alone, organized, what + " (smoothing alone)");
        alone = pp;
        alone.smoothing.enabled = false;
        comparePass(pass, alone, organized, what + " (resampling alone)");
    }
}

TEST(PreprocessReference, BenchLineEveryStepAndChainMatchReference) {
    const ScanPass pass = spherePass(5, 2048, 0.02, 1);
    for (int steps = 0; steps <= 4; ++steps) expectPassIdentical(pass, benchParams(steps), false, "steps " + std::to_string(steps));
}

/// The plain (non-FMA) weight, smoothing and resampling kernels, which a CPU without AVX2 + FMA runs,
/// against the reference too (on an FMA machine the other tests run the FMA kernels).
TEST(PreprocessReference, PlainKernelsMatchReference) {
#ifdef QS_HAVE_FMA_PATH
    struct Restore {
        ~Restore() { pre::fmaKernelsAllowed() = true; }
    } restore;
    pre::fmaKernelsAllowed() = false;
#endif
    const ScanPass pass = spherePass(3, 2048, 0.02, 4);
    for (int steps = 0; steps <= 4; ++steps) expectPassIdentical(pass, benchParams(steps), false, "steps " + std::to_string(steps));
    PreprocessParams p = benchParams(4);
    p.smoothing.radiusPoints = 9;
    p.resample.mode = ResampleSpacing::ProjectionAngle;
    p.resample.spacing = 0.05;
    expectPassIdentical(pass, p, true, "radius 9, projection angle, organized");
}

/// The neighbour walk's 8-point fast path (one step per point) and its fallback: neighbour lines
/// of the same, twice and half the density, shifted, with empty cells, and walk windows 1..3.
TEST(PreprocessReference, NeighbourWalkDensitiesMatchReference) {
    const ScanPass same = spherePass(3, 2048, 0.02, 21);
    const ScanPass dense = spherePass(3, 4096, 0.02, 22);
    const ScanPass sparse = spherePass(3, 1024, 0.02, 23);
    Scanline holes = same.lines[2];
    for (std::size_t i = 300; i < 340; ++i) holes.points[i] = Eigen::Vector3f::Constant(std::nanf(""));
    for (std::size_t i = 1000; i < 2048; i += 61) holes.points[i] = Eigen::Vector3f::Constant(std::nanf(""));
    Scanline shifted = same.lines[0];
    shifted.points.erase(shifted.points.begin(), shifted.points.begin() + 37);
    const std::vector<std::pair<const Scanline*, const Scanline*>> neighbours = {
        {&same.lines[0], &same.lines[2]}, {&dense.lines[0], &sparse.lines[2]}, {&sparse.lines[0], &dense.lines[2]},
        {&shifted, &holes},               {nullptr, &holes},                   {&dense.lines[0], nullptr}};
    for (int steps : {0, 4}) {
        for (int window : {1, 2, 3, 16}) {
            PreprocessParams pp = benchParams(steps);
            pp.weights.neighbourWindow = window;
            ScanlinePreprocessor pre(pp);
            ref::ReferencePreprocessor refPre(pp);
            for (std::size_t k = 0; k < neighbours.size(); ++k) {
                const auto [prev, next] = neighbours[k];
                ASSERT_TRUE(sameResult(pre.process(same.lines[1], prev, next),
                                       refPre.process(same.lines[1], prev, next, false), tolFor(pp)))
                    << "steps " << steps << ", window " << window << ", neighbours " << k;
                ASSERT_TRUE(sameResult(pre.processOrganized(holes, prev, next),
                                       refPre.process(holes, prev, next, true), tolFor(pp)))
                    << "organized, steps " << steps << ", window " << window << ", neighbours " << k;
            }
        }
    }
}

/// The weights step keeps float copies of the lines between calls (a stream converts each line
/// once). A line rewritten in place (same point array, same count, new contents) must be read
/// again: every call agrees with a fresh preprocessor and the reference, also when the line itself
/// or a neighbour changed since the last call.
TEST(PreprocessReference, CachedLineCopiesFollowInPlaceEdits) {
    ScanPass pass = spherePass(3, 2048, 0.02, 31);
    for (int steps : {0, 4}) {
        const PreprocessParams pp = benchParams(steps);
        ScanlinePreprocessor pre(pp);
        ref::ReferencePreprocessor refPre(pp);
        for (int round = 0; round < 4; ++round) {
            Scanline& edited = pass.lines[std::size_t(round % 3)];
            const Eigen::Vector3f* before = edited.points.data();
            for (std::size_t i = 0; i < edited.points.size(); i += 7) edited.points[i].z() += 0.05f * float(round + 1);
            if (round == 3) edited.points[100] = Eigen::Vector3f::Constant(std::nanf(""));  // an empty cell appears
            ASSERT_EQ(edited.points.data(), before) << "edited in place";
            const PreprocessResult& got = pre.process(pass.lines[1], &pass.lines[0], &pass.lines[2]);
            ASSERT_TRUE(sameResult(got, refPre.process(pass.lines[1], &pass.lines[0], &pass.lines[2], false), tolFor(pp)))
                << "steps " << steps << ", round " << round;
            ScanlinePreprocessor fresh(pp);
            ASSERT_TRUE(sameResult(got, fresh.process(pass.lines[1], &pass.lines[0], &pass.lines[2]), kExact))
                << "steps " << steps << ", round " << round << ": cached copies differ from fresh ones";
        }
    }
}

TEST(PreprocessReference, OptionsMatchReference) {
    ScanPass pass = spherePass(4, 1500, 0.03, 5);
    // Extraction quality, spikes, a gap (two runs) and NaN cells.
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> uq(0.2f, 1.0f);
    for (auto& l : pass.lines) {
        l.quality.resize(l.points.size());
        for (auto& q : l.quality) q = uq(rng);
        for (std::size_t i = 100; i < l.points.size(); i += 97) l.points[i].z() += 3.0f;
        for (std::size_t i = 700; i < 705; ++i) l.points[i] = Eigen::Vector3f::Constant(std::nanf(""));
        for (std::size_t i = 705; i < 800; ++i) l.points[i].x() += 5.0f;
    }
    PreprocessParams all = benchParams(4);
    expectPassIdentical(pass, all, false, "all");
    expectPassIdentical(pass, all, true, "all organized");
    PreprocessParams p = all;
    p.weights.viewExponent = 2.0;
    p.weights.laserExponent = 0.5;
    p.weights.qualityExponent = 1.5;
    p.weights.cameraPositionMm = Eigen::Vector3d(80, 10, 250);
    expectPassIdentical(pass, p, false, "exponents, camera position");
    p = all;
    p.weights.cameraDirection = Eigen::Vector3d(0.5, 0, 1);
    p.weights.baselinePoints = 1;
    p.weights.neighbourWindow = 2;
    p.smoothing.radiusPoints = 3;
    p.smoothing.iterations = 3;
    p.smoothing.rangeSigmaMm = 0.05;
    p.resample.spacing = 0.2;
    expectPassIdentical(pass, p, false, "camera direction, small windows, arc-length spacing");
    p = all;
    p.resample.mode = ResampleSpacing::ProjectionAngle;
    p.resample.spacing = 0.05;
    p.resample.maxDeviationMm = 0.01;
    p.smoothing.radiusPoints = 9;
    expectPassIdentical(pass, p, false, "projection angle");
    expectPassIdentical(pass, p, true, "projection angle organized");
    p.outliers.gapMm = 0.5;
    p.outliers.spikeMm = 1.0;
    p.outliers.minRunPoints = 20;
    expectPassIdentical(pass, p, false, "explicit gap and spike");
}

TEST(PreprocessReference, EdgesShortLinesAndReuseMatchReference) {
    // A step, a roof corner, short lines (fewer points than the windows) and lines of varying
    // length through one preprocessor (buffers grown and reused).
    std::vector<Scanline> lines;
    auto lineFrom = [](const std::vector<Eigen::Vector3d>& pts) {
        Scanline l;
        l.laserOrigin = {0, 0, 300};
        l.fanDirection = {0, 0, -1};
        l.planeNormal = {0, 1, 0};
        for (const auto& q : pts) l.points.push_back(q.cast<float>());
        return l;
    };
    std::mt19937 rng(3);
    std::normal_distribution<double> g(0.0, 0.02);
    std::vector<Eigen::Vector3d> step;
    for (int i = -100; i < 0; ++i) step.emplace_back(i * 0.1, 0, g(rng));
    for (int i = 0; i < 20; ++i) step.emplace_back(g(rng), 0, i * 0.1);
    for (int i = 0; i <= 100; ++i) step.emplace_back(i * 0.1, 0, 2.0 + g(rng));
    lines.push_back(lineFrom(step));
    std::vector<Eigen::Vector3d> roof;
    for (int i = -200; i <= 200; ++i) roof.emplace_back(i * 0.05, 0, -std::abs(i * 0.05));
    lines.push_back(lineFrom(roof));
    for (int m : {1, 2, 3, 4, 5, 7, 13, 40}) {
        std::vector<Eigen::Vector3d> s;
        for (int i = 0; i < m; ++i) s.emplace_back(i * 0.1, 0, 0.01 * i * i + g(rng));
        lines.push_back(lineFrom(s));
    }
    const ScanPass big = spherePass(1, 3000, 0.02, 9);
    lines.push_back(big.lines[0]);
    lines.push_back(lines[0]);
    ScanPass pass;
    pass.lines = lines;
    for (int steps = 0; steps <= 4; ++steps) expectPassIdentical(pass, benchParams(steps), false, "steps " + std::to_string(steps));
    PreprocessParams p = benchParams(4);
    p.resample.maxDeviationMm = 0.005;
    p.resample.initialSpans = 1;
    p.resample.maxRounds = 3;  // some runs stop at MaxRounds and are passed through
    expectPassIdentical(pass, p, false, "max rounds");
}

/// The smoothing's run ends (session 6: one masked block of 8 points per end in the FMA path, for
/// radius <= 8 and runs longer than 8 + r; else point by point): every radius 1..10 on runs of 3..40
/// points around those bounds, on a curved noisy line whose ends move visibly (a masked-out partner
/// read as a real one, or a missing one, moves an end point by far more than kStep), and on two
/// runs of one line split by a gap; FMA and plain kernels, against the reference.
TEST(PreprocessReference, SmoothingRunEndsEveryRadiusMatchReference) {
    std::mt19937 rng(11);
    std::normal_distribution<double> g(0.0, 0.03);
    auto lineOf = [&](int m, double x0) {
        Scanline l;
        l.laserOrigin = {0, 0, 300};
        l.fanDirection = {0, 0, -1};
        l.planeNormal = {0, 1, 0};
        for (int i = 0; i < m; ++i) {
            const double x = x0 + i * 0.1;
            l.points.emplace_back(float(x), 0.0f, float(0.02 * x * x + g(rng)));
        }
        return l;
    };
    ScanPass pass;
    for (int m = 3; m <= 40; ++m) pass.lines.push_back(lineOf(m, -2.0));
    Scanline two = lineOf(30, -5.0);  // runs of 30 and 23 points: a 3 mm gap between them
    const Scanline second = lineOf(23, 1.0);
    two.points.insert(two.points.end(), second.points.begin(), second.points.end());
    pass.lines.push_back(two);
#ifdef QS_HAVE_FMA_PATH
    struct Restore {
        ~Restore() { pre::fmaKernelsAllowed() = true; }
    } restore;
#endif
    for (bool fma : {true, false}) {
#ifdef QS_HAVE_FMA_PATH
        pre::fmaKernelsAllowed() = fma;
#endif
        for (int r = 1; r <= 10; ++r) {
            PreprocessParams p = benchParams(2);
            p.smoothing.radiusPoints = r;
            p.smoothing.toleranceMm = 0.2;
            comparePass(pass, p, false, "radius " + std::to_string(r) + (fma ? " (fma)" : " (plain)"));
            ScanlinePreprocessor pre(p);  // the ends really move (the bound is not trivially met)
            EXPECT_GT(pre.process(pass.lines.back()).maxDisplacementMm, 0.005) << "radius " << r;
        }
    }
}

TEST(PreprocessReference, BunnyOrganizedRowsMatchReference) {
    LoadedInput in = loadAnyInput(std::string(QS_TEST_DATA_DIR) + "/organized/stanford_bunny/bun045.ply");
    ASSERT_EQ(in.passes.size(), 1u);
    const ScanPass& pass = in.passes[0];
    PreprocessParams pp;
    pp.weights.enabled = pp.outliers.enabled = pp.smoothing.enabled = pp.resample.enabled = true;
    pp.smoothing.toleranceMm = 0.2;
    pp.resample.maxDeviationMm = 0.1;
    expectPassIdentical(pass, pp, true, "bun045 organized");
}

}  // namespace
}  // namespace qs
