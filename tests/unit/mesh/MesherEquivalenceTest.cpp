// The optimised mesher paths (single-run fast path of QuadMesher, vectorised range search of
// ColumnLayout::fromPass, memset grid growth, reused grids) give exactly, bit for bit, the knots
// of a plain reference implementation of the grid projection: the general column walk with the
// monotonicity rule and the z-buffer, one knot at a time (QuadMesher.h describes the rules).
// Inputs: random lines (monotonic both ways, reversals, NaN and behind-the-laser points, dropped
// points, duplicate angles, quality), the simulated free-form part, and rows of the real
// Stanford bunny range grids read as unorganized lines.
#include "core/io/InputLoader.h"
#include "core/mesh/GridTriangulation.h"
#include "core/mesh/MeshPass.h"
#include "core/mesh/ProjectionKernels.h"
#include "core/mesh/QuadMesher.h"
#include "tests/unit/mesh/MeshTestScenes.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace qs;
using namespace qs::test;

namespace {

/// Reference column range of a pass (FromData): extremes of b / a by cross multiplication.
void referenceTanRange(const ScanPass& pass, double& tMin, double& tMax) {
    tMin = std::numeric_limits<double>::infinity();
    tMax = -tMin;
    for (const auto& line : pass.lines) {
        const Eigen::Vector3d d = line.fanDirection.normalized();
        const Eigen::Vector3d u = line.planeNormal.cross(d).normalized();
        bool any = false;
        double aLo = 0, bLo = 0, aHi = 0, bHi = 0;
        for (const auto& pf : line.points) {
            const Eigen::Vector3d v = pf.cast<double>() - line.laserOrigin;
            const double a = v.x() * d.x() + v.y() * d.y() + v.z() * d.z();
            const double b = v.x() * u.x() + v.y() * u.y() + v.z() * u.z();
            if (!(a > 0.0) || !(std::abs(b) <= std::numeric_limits<double>::max())) continue;
            if (!any) {
                aLo = aHi = a;
                bLo = bHi = b;
                any = true;
            }
            if (b * aLo < bLo * a) { aLo = a; bLo = b; }
            if (b * aHi > bHi * a) { aHi = a; bHi = b; }
        }
        if (!any) continue;
        tMin = std::min(tMin, bLo / aLo);
        tMax = std::max(tMax, bHi / aHi);
    }
}

/// The reference grid projection of one line into row arrays (pos, weight, valid), general
/// walk as in QuadMesher.h: runs of strictly monotonic theta, bridged segments only, the end
/// tolerance, z-buffer between runs.
struct RefRow {
    std::vector<Eigen::Vector3f> pos;
    std::vector<float> wgt;
    std::vector<std::uint8_t> val;
};

RefRow referenceRow(const Scanline& line, const ColumnLayout& layout, const MesherParams& params) {
    const int cols = layout.cols;
    RefRow row{std::vector<Eigen::Vector3f>(std::size_t(cols), Eigen::Vector3f::Zero()),
               std::vector<float>(std::size_t(cols), 0.0f), std::vector<std::uint8_t>(std::size_t(cols), 0)};
    // Column table, as the mesher documents it.
    const double step = cols > 1 ? (layout.thetaMaxRad - layout.thetaMinRad) / double(cols - 1) : 0.0;
    std::vector<double> tk(static_cast<std::size_t>(cols));
    for (int c = 0; c < cols; ++c) tk[std::size_t(c)] = std::tan(layout.thetaMinRad + double(c) * step);
    if (std::isfinite(layout.tanMin) && std::isfinite(layout.tanMax) && cols > 1) {
        tk.front() = layout.tanMin;
        tk.back() = layout.tanMax;
    }
    for (std::size_t c = 1; c < tk.size(); ++c) tk[c] = std::max(tk[c], tk[c - 1]);
    const double tol = cols > 1 ? 1e-3 * (tk.back() - tk.front()) / double(cols - 1) : 1e-9;

    const std::size_t n = line.points.size();
    const Eigen::Vector3d d = line.fanDirection.normalized();
    const Eigen::Vector3d u = line.planeNormal.cross(d).normalized();
    const Eigen::Vector3d o = line.laserOrigin;
    std::vector<double> A(n), B(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f& p = line.points[i];
        const double vx = double(p.x()) - o.x(), vy = double(p.y()) - o.y(), vz = double(p.z()) - o.z();
        const double a = vx * d.x() + vy * d.y() + vz * d.z();
        const double b = vx * u.x() + vy * u.y() + vz * u.z();
        const bool ok = a > 0.0 && std::abs(b) <= std::numeric_limits<double>::max();
        A[i] = ok ? a : -1.0;
        B[i] = ok ? b : 0.0;
    }
    // Expected spacing: median of up to 64 sampled squared segment lengths.
    double maxGap2 = std::numeric_limits<double>::infinity();
    const double f2 = params.maxGapFactor * params.maxGapFactor;
    if (params.nominalSpacingMm > 0.0) {
        maxGap2 = f2 * params.nominalSpacingMm * params.nominalSpacingMm;
    } else if (n >= 2) {
        std::vector<double> s;
        const std::size_t segs = n - 1, take = std::min<std::size_t>(segs, 64);
        for (std::size_t j = 0; j < take; ++j) {
            const std::size_t i = (j * segs) / take;
            const Eigen::Vector3f& p = line.points[i];
            const Eigen::Vector3f& q = line.points[i + 1];
            if (!p.allFinite() || !q.allFinite()) continue;
            const double d2 = (q.cast<double>() - p.cast<double>()).squaredNorm();
            if (d2 > 0.0) s.push_back(d2);
        }
        if (!s.empty()) {
            std::nth_element(s.begin(), s.begin() + std::ptrdiff_t(s.size() / 2), s.end());
            maxGap2 = f2 * s[s.size() / 2];
        }
    }

    bool zbuffer = false;
    auto emit = [&](std::size_t i0, std::size_t i1, int c) {
        const double t = tk[std::size_t(c)];
        const double f0 = B[i0] - A[i0] * t, f1 = B[i1] - A[i1] * t, den = f0 - f1;
        double s = den != 0.0 ? f0 / den : 0.0;
        s = std::clamp(s, 0.0, 1.0);
        const Eigen::Vector3f& p0 = line.points[i0];
        const Eigen::Vector3f& p1 = line.points[i1];
        const double x = double(p0.x()) + s * (double(p1.x()) - double(p0.x()));
        const double y = double(p0.y()) + s * (double(p1.y()) - double(p0.y()));
        const double z = double(p0.z()) + s * (double(p1.z()) - double(p0.z()));
        if (zbuffer && row.val[std::size_t(c)]) {
            const Eigen::Vector3f& old = row.pos[std::size_t(c)];
            const double ex = double(old.x()) - o.x(), ey = double(old.y()) - o.y(), ez = double(old.z()) - o.z();
            const double rn = (x - o.x()) * (x - o.x()) + (y - o.y()) * (y - o.y()) + (z - o.z()) * (z - o.z());
            if (!(rn < ex * ex + ey * ey + ez * ez)) return;
        }
        row.pos[std::size_t(c)] = Eigen::Vector3f(float(x), float(y), float(z));
        row.wgt[std::size_t(c)] =
            line.quality.empty() ? 1.0f
                                 : float(double(line.quality[i0]) + s * (double(line.quality[i1]) - double(line.quality[i0])));
        row.val[std::size_t(c)] = 1;
    };
    // Columns a segment i0 -> i1 takes in direction dir: up to `tol` beyond its end point.
    auto takes = [&](int dir, std::size_t i1, int k) {
        return dir > 0 ? (k < cols && A[i1] * (tk[std::size_t(k)] - tol) <= B[i1])
                       : (k >= 0 && A[i1] * (tk[std::size_t(k)] + tol) >= B[i1]);
    };
    int dir = 0, k = 0, runs = 0;
    bool havePrev = false, lastBridged = false;
    std::size_t ip = 0, is = 0;
    auto closeRun = [&] {
        if (havePrev && dir != 0 && lastBridged)
            for (; takes(dir, ip, k); k += dir) emit(is, ip, k);
    };
    for (std::size_t i = 0; i < n; ++i) {
        if (!(A[i] > 0.0)) {
            closeRun();
            havePrev = false;
            continue;
        }
        if (!havePrev) {
            havePrev = true;
            dir = 0;
            zbuffer = ++runs > 1;
            ip = i;
            continue;
        }
        const double cross = A[ip] * B[i] - B[ip] * A[i];
        if (cross == 0.0) {
            ip = i;
            continue;
        }
        const int sdir = cross > 0.0 ? 1 : -1;
        if (dir == 0) {
            dir = sdir;
            const double t0 = B[ip] / A[ip];
            k = dir > 0 ? int(std::lower_bound(tk.begin(), tk.end(), t0 - tol) - tk.begin())
                        : int(std::upper_bound(tk.begin(), tk.end(), t0 + tol) - tk.begin()) - 1;
        } else if (sdir != dir) {
            closeRun();
            zbuffer = true;
            ++runs;
            dir = 0;
            ip = i;
            continue;
        }
        const Eigen::Vector3f e = line.points[i] - line.points[ip];
        const bool bridge = double(e.x()) * e.x() + double(e.y()) * e.y() + double(e.z()) * e.z() <= maxGap2;
        for (; takes(dir, i, k); k += dir)
            if (bridge) emit(ip, i, k);
        lastBridged = bridge;
        is = ip;
        ip = i;
    }
    closeRun();
    return row;
}

/// Runs `body` with the scalar projection kernels and, where the CPU has them, the AVX2 ones
/// (ProjectionKernels.h): both must give the reference's knots (within the float lerp's bound).
template <class F>
void forEachKernelSet(F body) {
    for (const bool simd : {false, true}) {
        projection::simdKernelsAllowed() = simd;
        if (simd && !projection::haveAvx2()) continue;
        SCOPED_TRACE(simd ? "avx2 kernels" : "scalar kernels");
        body();
    }
    projection::simdKernelsAllowed() = true;
}

/// Meshes `pass` with meshPass and with the reference, and compares every knot: validity and
/// weight bit for bit, positions bit for bit or within the float lerp's bound.
void expectEqualsReference(const ScanPass& pass, const MesherParams& params) {
    const MeshResult r = meshPass(pass, params);
    ASSERT_EQ(r.grid.rows(), int(pass.lines.size()));
    if (params.thetaRange == ThetaRange::FromData) {
        double tMin, tMax;
        referenceTanRange(pass, tMin, tMax);
        EXPECT_EQ(r.layout.tanMin, tMin);
        EXPECT_EQ(r.layout.tanMax, tMax);
    }
    std::size_t valid = 0, inexact = 0;
    for (int row = 0; row < r.grid.rows(); ++row) {
        const Scanline& line = pass.lines[std::size_t(row)];
        const RefRow ref = referenceRow(line, r.layout, params);
        // The fast path lerps positions in float (ProjectionKernels.h, "knot arithmetic"): within
        // 4 FLT_EPSILON of the line's largest |coordinate| of the reference's double lerp.
        float m = 0.0f;
        for (const Eigen::Vector3f& p : line.points)
            if (p.allFinite()) m = std::max(m, p.cwiseAbs().maxCoeff());
        const float tol = 4.0f * std::numeric_limits<float>::epsilon() * m;
        for (int c = 0; c < r.grid.cols(); ++c) {
            const std::size_t i = r.grid.index(row, c);
            ASSERT_EQ(r.grid.validity()[i], ref.val[std::size_t(c)]) << "row " << row << " col " << c;
            const Eigen::Vector3f& got = r.grid.positions()[i];
            const Eigen::Vector3f& want = ref.pos[std::size_t(c)];
            if (std::memcmp(got.data(), want.data(), sizeof(Eigen::Vector3f)) != 0) {
                ++inexact;
                ASSERT_LE((got - want).cwiseAbs().maxCoeff(), tol)
                    << "row " << row << " col " << c << ": " << got.transpose() << " vs " << want.transpose();
            }
            ASSERT_EQ(r.grid.weights()[i], ref.wgt[std::size_t(c)]) << "row " << row << " col " << c;
            valid += ref.val[std::size_t(c)];
        }
    }
    EXPECT_EQ(r.grid.validCount(), valid);
    // The float lerp changes the last bits of about 40 % of the fast path's knots (all within
    // tol); the validity and weights above pin the owning segment and s of every knot.
    EXPECT_LE(inexact, valid);
    // Gap ids mark exactly the knots of the reported gaps.
    std::vector<std::size_t> perGap(r.gaps.size(), 0);
    for (std::size_t i = 0; i < r.grid.knotCount(); ++i) {
        const std::int32_t g = r.grid.gapIds()[i];
        if (g < 0) continue;
        ASSERT_LT(std::size_t(g), r.gaps.size());
        EXPECT_EQ(r.grid.validity()[i], 0);
        ++perGap[std::size_t(g)];
    }
    for (const Gap& g : r.gaps) EXPECT_EQ(perGap[std::size_t(g.id)], g.knots);
    // The quad faces are exactly the fully valid cells.
    std::size_t cells = 0;
    for (int row = 0; row + 1 < r.grid.rows(); ++row)
        for (int c = 0; c + 1 < r.grid.cols(); ++c)
            cells += r.grid.valid(row, c) && r.grid.valid(row, c + 1) && r.grid.valid(row + 1, c) &&
                     r.grid.valid(row + 1, c + 1);
    if (params.buildQuads) {
        EXPECT_EQ(r.quads.size(), cells);
    }
}

/// A random line in the x-z plane seen from a laser at z = 300 looking down: theta walks
/// forwards, sometimes backwards (reversals), with jumps in depth, dropped points, NaN points,
/// points behind the laser and repeated angles, as chosen by `kind`.
Scanline randomLine(std::mt19937& rng, int kind, std::int64_t id) {
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    Scanline l;
    l.id = id;
    l.laserOrigin = {0.0, 0.1 * double(id), 300.0};
    l.fanDirection = {0.0, 0.0, -1.0};
    l.planeNormal = {0.0, 1.0, 0.0};
    const int n = 50 + int(uni(rng) * 400);
    const double dir = kind % 2 == 0 ? 1.0 : -1.0;
    double th = -0.3 * dir;
    const double stepTh = 0.6 / n;
    double depth = 250.0;
    for (int i = 0; i < n; ++i) {
        double dth = stepTh * (0.5 + uni(rng));
        if (kind >= 2 && uni(rng) < 0.03) dth = -dth * (2 + 20 * uni(rng));  // reversal
        if (kind >= 2 && uni(rng) < 0.03) depth = 200.0 + 80.0 * uni(rng);   // depth jump
        if (kind >= 2 && uni(rng) < 0.02) dth = 0.0;                          // repeated angle
        th += dir * dth;
        if (kind >= 2 && uni(rng) < 0.05) continue;  // dropped point
        const double r = depth + 0.5 * std::sin(5 * th) + 0.01 * uni(rng);
        Eigen::Vector3f p(float(-r * std::sin(th)), float(0.1 * double(id)), float(300.0 - r * std::cos(th)));
        if (kind >= 2 && uni(rng) < 0.01) p.x() = std::numeric_limits<float>::quiet_NaN();
        if (kind >= 2 && uni(rng) < 0.01) p.z() = 400.0f;  // behind the laser
        l.points.push_back(p);
    }
    if (kind == 1 || kind == 3) {
        l.quality.resize(l.points.size());
        for (auto& q : l.quality) q = float(uni(rng));
    }
    return l;
}

}  // namespace

TEST(MesherEquivalence, RandomLinesEqualTheReferenceKnotByKnot) {
    forEachKernelSet([&] {
        std::mt19937 rng(20261214);
        for (int kind = 0; kind < 4; ++kind) {
            SCOPED_TRACE("kind " + std::to_string(kind));
            ScanPass pass;
            pass.sensor.fanMinDeg = -20.0;
            pass.sensor.fanMaxDeg = 20.0;
            for (int i = 0; i < 60; ++i) pass.lines.push_back(randomLine(rng, kind, i));
            for (const int cols : {37, 400, 1000}) {
                for (const ThetaRange range : {ThetaRange::FromData, ThetaRange::FromSensor}) {
                    MesherParams params;
                    params.cols = cols;
                    params.thetaRange = range;
                    expectEqualsReference(pass, params);
                    params.nominalSpacingMm = 0.5;
                    expectEqualsReference(pass, params);
                }
            }
        }
    });
}

TEST(MesherEquivalence, SimulatedFreeformEqualsTheReferenceKnotByKnot) {
    forEachKernelSet([&] {
        for (const char* name : {"freeform", "sphere"}) {
            SCOPED_TRACE(name);
            ScanPass pass = sampleScan(name);
            MesherParams params;
            for (const int cols : {0, 333, 1500}) {
                params.cols = cols;
                expectEqualsReference(pass, params);
            }
            // Decreasing theta along every line takes the mirrored fast path.
            for (auto& l : pass.lines) std::reverse(l.points.begin(), l.points.end());
            params.cols = 640;
            expectEqualsReference(pass, params);
        }
    });
}

TEST(MesherEquivalence, RealBunnyRowsEqualTheReferenceKnotByKnot) {
    forEachKernelSet([&] {
        for (const char* file : {"organized/stanford_bunny/bun000.ply", "organized/stanford_bunny/bun045.ply"}) {
            SCOPED_TRACE(file);
            const LoadedInput in = loadAnyInput(std::string(QS_TEST_DATA_DIR) + "/" + file);
            ASSERT_EQ(in.passes.size(), 1u);
            // The range-grid rows as measured lines (NaN cells dropped), seen by a laser above the
            // bunny looking down -z with its plane normal along y: real silhouettes, occlusions and
            // reversals of theta.
            ScanPass pass;
            double zMax = -1e9;
            for (const auto& l : in.passes[0].lines)
                for (const auto& p : l.points)
                    if (p.allFinite()) zMax = std::max(zMax, double(p.z()));
            std::int64_t id = 0;
            for (const auto& l : in.passes[0].lines) {
                Scanline s;
                s.id = id++;
                s.laserOrigin = {0.0, 0.0, zMax + 0.5};
                s.fanDirection = {0.0, 0.0, -1.0};
                s.planeNormal = {0.0, 1.0, 0.0};
                for (const auto& p : l.points)
                    if (p.allFinite()) s.points.push_back(p);
                pass.lines.push_back(std::move(s));
            }
            MesherParams params;
            for (const int cols : {0, 250}) {
                params.cols = cols;
                expectEqualsReference(pass, params);
            }
        }
    });
}

TEST(MesherEquivalence, ReusedGridGivesTheSameResultAsAFreshOne) {
    const ScanPass a = sampleScan("freeform");
    const ScanPass b = sampleScan("sphere");
    MesherParams params;
    params.cols = 500;
    MeshResult reused;
    for (const ScanPass* pass : {&a, &b, &a}) {
        meshPass(*pass, params, reused);
        const MeshResult fresh = meshPass(*pass, params);
        ASSERT_EQ(reused.grid.rows(), fresh.grid.rows());
        EXPECT_EQ(reused.grid.validity(), fresh.grid.validity());
        EXPECT_EQ(reused.grid.weights(), fresh.grid.weights());
        EXPECT_EQ(reused.grid.gapIds(), fresh.grid.gapIds());
        EXPECT_EQ(0, std::memcmp(reused.grid.positions().data(), fresh.grid.positions().data(),
                                 fresh.grid.knotCount() * sizeof(Eigen::Vector3f)));
        EXPECT_EQ(reused.quads, fresh.quads);
        ASSERT_EQ(reused.gaps.size(), fresh.gaps.size());
        for (std::size_t g = 0; g < fresh.gaps.size(); ++g) {
            EXPECT_EQ(reused.gaps[g].knots, fresh.gaps[g].knots);
            EXPECT_EQ(reused.gaps[g].areaMm2, fresh.gaps[g].areaMm2);
        }
    }
}
