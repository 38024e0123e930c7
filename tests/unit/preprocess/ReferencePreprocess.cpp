// Reference copy of the scanline pre-processing as of commit 6849aee (before the round-3
// optimisations), kept verbatim apart from the namespace (qs::ref), the dropped target_clones
// and the class renamed ReferencePreprocessor: the optimised core/preprocess must reproduce its output
// bit for bit (PreprocessReferenceTest). Compiled with the test's default flags.
#include "tests/unit/preprocess/ReferencePreprocess.h"

#include "core/common/Error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#define QS_SIMD_CLONES

namespace qs::ref {

// ---- PreprocessCommon.h


using Vec3 = Eigen::Vector3d;
using Run = std::pair<std::size_t, std::size_t>;  // [begin, end) in the compacted points

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

inline void require(bool ok, const std::string& what) {
    if (!ok) throw InvalidArgument("preprocess: " + what);
}

/// Runs [begin, end) split where consecutive points are farther apart than gap.
inline void splitRuns(const std::vector<Vec3>& p, double gap, std::vector<Run>& runs) {
    runs.clear();
    const double gap2 = gap * gap;
    std::size_t b = 0;
    for (std::size_t i = 1; i <= p.size(); ++i) {
        if (i == p.size() || (p[i] - p[i - 1]).squaredNorm() > gap2) {
            if (i > b) runs.emplace_back(b, i);
            b = i;
        }
    }
}


// ---- LineWeights.h


/// Float structure-of-arrays buffers of the weights: the line's points, the across-line
/// direction per point, and the finite points of a neighbouring line (non-finite cells moved far
/// away, so that the nearest-point walk passes over them without a test).
struct WeightBuffers {
    std::vector<float> x, y, z, sx, sy, sz, q, nx, ny, nz;
};

/// Quality weight per compacted point (docs/preprocess.md): viewing and projection cosines,
/// the edge term, the sensor's extraction quality; neighbouring lines refine the normal.
void computeWeights(const Scanline& line, const std::vector<Vec3>& p, const std::vector<std::size_t>& src,
                    const std::vector<Run>& runs, const WeightParams& wp, const Scanline* prev, const Scanline* next,
                    std::vector<float>& w, WeightBuffers& wb);


// ---- LineWeights.cpp


constexpr float kFarMm = 1e15f;

/// The neighbour line's points into nx/ny/nz (non-finite -> kFarMm).
void loadNeighbour(const Scanline& l, WeightBuffers& b) {
    const std::size_t m = l.points.size();
    b.nx.resize(m);
    b.ny.resize(m);
    b.nz.resize(m);
    for (std::size_t j = 0; j < m; ++j) {
        const Eigen::Vector3f& o = l.points[j];
        const bool ok = std::isfinite(o.x()) && std::isfinite(o.y()) && std::isfinite(o.z());
        b.nx[j] = ok ? o.x() : kFarMm;
        b.ny[j] = ok ? o.y() : kFarMm;
        b.nz[j] = ok ? o.z() : kFarMm;
    }
}

/// Nearest point of the loaded neighbour line for every point of the line, tracked along it: the
/// search starts at the previous answer (the lines run side by side, so it moves by about one
/// point per step) and walks downhill in distance, bounded by `window` steps, to a local minimum.
/// sign +1: s += q - p (next line), -1: s += p - q (previous line), so that with both lines
/// s = q_next - q_prev, and with one the one-sided difference.
void nearestAlong(const WeightBuffers& wb, std::size_t count, std::size_t srcCount, const std::size_t* src,
                  int window, float sign, float* sx, float* sy, float* sz) {
    const std::size_t m = wb.nx.size();
    if (m == 0 || count == 0) return;
    const float* X = wb.nx.data();
    const float* Y = wb.ny.data();
    const float* Z = wb.nz.data();
    std::size_t c = srcCount > 1 ? std::size_t(std::llround(double(src[0]) * double(m - 1) / double(srcCount - 1))) : 0;
    c = std::min(c, m - 1);
    for (std::size_t i = 0; i < count; ++i) {
        const float px = wb.x[i], py = wb.y[i], pz = wb.z[i];
        auto dist = [&](std::size_t j) {
            const float dx = X[j] - px, dy = Y[j] - py, dz = Z[j] - pz;
            return dx * dx + dy * dy + dz * dz;
        };
        float dc = dist(c);
        for (int step = 0; step < window; ++step) {
            const float dl = c > 0 ? dist(c - 1) : 3e38f;
            const float dr = c + 1 < m ? dist(c + 1) : 3e38f;
            if (dl < dc && dl <= dr) { --c; dc = dl; }
            else if (dr < dc) { ++c; dc = dr; }
            else break;
        }
        if (X[c] == kFarMm) continue;  // only empty cells within reach
        sx[i] += sign * (X[c] - px);
        sy[i] += sign * (Y[c] - py);
        sz[i] += sign * (Z[c] - pz);
    }
}

/// Loop-invariant inputs of the weight kernel. The viewing vector is v = vBase + vScale * p
/// (camera position: (cam, -1); far camera: (direction, 0); camera at the laser: (origin, -1)).
struct WeightConsts {
    float ox, oy, oz;           // laser origin
    float pnx, pny, pnz;        // unit laser-plane normal
    float vx, vy, vz, vScale;   // vBase and vScale
    float cosEdgeMin, invEdgeRamp;  // edge term = clamp((cosEdgeMin - cos phi) * invEdgeRamp)
};

/// Weights of n points, from the chord ends a = p[i-k], b = p[i+k], the point c = p[i], the
/// across-line directions s (0 where there is none) and the quality q (1 where absent). Cosines
/// only: one square root per cosine, no angle. Branch-free and element-wise so that it vectorises.
template <bool Pow>
QS_SIMD_CLONES void weightKernel(std::size_t n, const float* __restrict ax, const float* __restrict ay,
                                 const float* __restrict az, const float* __restrict cx, const float* __restrict cy,
                                 const float* __restrict cz, const float* __restrict bx, const float* __restrict by,
                                 const float* __restrict bz, const float* __restrict sx, const float* __restrict sy,
                                 const float* __restrict sz, const float* __restrict q, float* __restrict w,
                                 WeightConsts k, float ve, float le, float qe) {
    for (std::size_t i = 0; i < n; ++i) {
        const float tx = bx[i] - ax[i], ty = by[i] - ay[i], tz = bz[i] - az[i];
        const float tt = tx * tx + ty * ty + tz * tz;
        // Across the lines, t x s, where s is not parallel to t; else within the laser plane,
        // t x planeN.
        const float ux = ty * sz[i] - tz * sy[i], uy = tz * sx[i] - tx * sz[i], uz = tx * sy[i] - ty * sx[i];
        const float uu = ux * ux + uy * uy + uz * uz;
        const float ss = sx[i] * sx[i] + sy[i] * sy[i] + sz[i] * sz[i];
        const bool use = uu > 1e-12f * tt * std::max(ss, 1.0f);
        const float nx = use ? ux : ty * k.pnz - tz * k.pny;
        const float ny = use ? uy : tz * k.pnx - tx * k.pnz;
        const float nz = use ? uz : tx * k.pny - ty * k.pnx;
        const float nn = nx * nx + ny * ny + nz * nz;
        const float lx = k.ox - cx[i], ly = k.oy - cy[i], lz = k.oz - cz[i];
        const float ll = lx * lx + ly * ly + lz * lz;
        const float vx = k.vx + k.vScale * cx[i], vy = k.vy + k.vScale * cy[i], vz = k.vz + k.vScale * cz[i];
        const float vv = vx * vx + vy * vy + vz * vz;
        const float dl = nx * lx + ny * ly + nz * lz, dv = nx * vx + ny * vy + nz * vz;
        const float cl = std::min(1.0f, std::fabs(dl) / std::sqrt(std::max(nn * ll, 1e-30f)));
        const float cv = std::min(1.0f, std::fabs(dv) / std::sqrt(std::max(nn * vv, 1e-30f)));
        const float geom = Pow ? std::pow(cv, ve) * std::pow(cl, le) : cv * cl;
        // Edge term from the cosine of the turning angle between p[i] - p[i-k] and p[i+k] - p[i].
        const float ex = cx[i] - ax[i], ey = cy[i] - ay[i], ez = cz[i] - az[i];
        const float fx = bx[i] - cx[i], fy = by[i] - cy[i], fz = bz[i] - cz[i];
        const float ef = (ex * ex + ey * ey + ez * ez) * (fx * fx + fy * fy + fz * fz);
        const float cosRaw = (ex * fx + ey * fy + ez * fz) / std::sqrt(std::max(ef, 1e-30f));
        const float cosPhi = ef > 0.0f ? cosRaw : 1.0f;
        const float edgeRaw = (k.cosEdgeMin - cosPhi) * k.invEdgeRamp;
        const float edge = std::min(1.0f, std::max(0.0f, edgeRaw));
        const float qi = std::min(1.0f, std::max(0.0f, q[i]));
        const float wg = geom + (1.0f - geom) * edge;
        const float wi = std::min(1.0f, std::max(0.0f, wg)) * (Pow ? std::pow(qi, qe) : qi);
        const float nt = std::min(nn, tt);
        w[i] = nt > 0.0f ? wi : 1.0f;  // degenerate chord: keep weight 1
    }
}

void computeWeights(const Scanline& line, const std::vector<Vec3>& p, const std::vector<std::size_t>& src,
                    const std::vector<Run>& runs, const WeightParams& wp, const Scanline* prev, const Scanline* next,
                    std::vector<float>& w, WeightBuffers& wb) {
    const std::size_t n = p.size();
    wb.x.resize(n);
    wb.y.resize(n);
    wb.z.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        wb.x[i] = float(p[i].x());
        wb.y[i] = float(p[i].y());
        wb.z[i] = float(p[i].z());
    }
    WeightConsts k;
    k.ox = float(line.laserOrigin.x());
    k.oy = float(line.laserOrigin.y());
    k.oz = float(line.laserOrigin.z());
    const Vec3 planeN = line.planeNormal.normalized();
    k.pnx = float(planeN.x());
    k.pny = float(planeN.y());
    k.pnz = float(planeN.z());
    const Vec3 vBase = wp.cameraPositionMm ? *wp.cameraPositionMm
                                           : (wp.cameraDirection ? wp.cameraDirection->normalized() : line.laserOrigin);
    k.vx = float(vBase.x());
    k.vy = float(vBase.y());
    k.vz = float(vBase.z());
    k.vScale = wp.cameraDirection && !wp.cameraPositionMm ? 0.0f : -1.0f;
    const double cosMin = std::cos(wp.edgeMinDeg * kPi / 180.0), cosFull = std::cos(wp.edgeFullDeg * kPi / 180.0);
    k.cosEdgeMin = float(cosMin);
    k.invEdgeRamp = float(1.0 / std::max(1e-12, cosMin - cosFull));
    const bool quality = line.hasQuality() && wp.qualityExponent > 0;
    wb.q.resize(n);
    for (std::size_t i = 0; i < n; ++i) wb.q[i] = quality ? line.quality[src[i]] : 1.0f;
    const bool havePrev = prev && !prev->points.empty(), haveNext = next && !next->points.empty();
    wb.sx.assign(n, 0.0f);
    wb.sy.assign(n, 0.0f);
    wb.sz.assign(n, 0.0f);
    {
        const std::size_t srcCount = line.points.size();
        if (havePrev) {
            loadNeighbour(*prev, wb);
            nearestAlong(wb, n, srcCount, src.data(), wp.neighbourWindow, -1.0f, wb.sx.data(), wb.sy.data(),
                         wb.sz.data());
        }
        if (haveNext) {
            loadNeighbour(*next, wb);
            nearestAlong(wb, n, srcCount, src.data(), wp.neighbourWindow, 1.0f, wb.sx.data(), wb.sy.data(),
                         wb.sz.data());
        }
    }
    w.resize(n);
    const bool pw = wp.viewExponent != 1.0 || wp.laserExponent != 1.0 || (quality && wp.qualityExponent != 1.0);
    const float ve = float(wp.viewExponent), le = float(wp.laserExponent), qe = float(wp.qualityExponent);
    const float* X = wb.x.data();
    const float* Y = wb.y.data();
    const float* Z = wb.z.data();
    auto kernel = [&](std::size_t cnt, std::size_t ia, std::size_t i, std::size_t ib) {
        (pw ? weightKernel<true> : weightKernel<false>)(cnt, X + ia, Y + ia, Z + ia, X + i, Y + i, Z + i, X + ib,
                                                        Y + ib, Z + ib, wb.sx.data() + i, wb.sy.data() + i,
                                                        wb.sz.data() + i, wb.q.data() + i, w.data() + i, k, ve, le, qe);
    };
    const std::size_t kk = std::size_t(wp.baselinePoints);
    for (const auto& [b, e] : runs) {
        if (e - b > 2 * kk) {  // interior: the full chord, one vectorised call
            kernel(e - b - 2 * kk, b, b + kk, b + 2 * kk);
            for (std::size_t i = b; i < b + kk; ++i) kernel(1, b, i, std::min(e - 1, i + kk));
            for (std::size_t i = e - kk; i < e; ++i) kernel(1, i - kk, i, e - 1);
        } else {
            for (std::size_t i = b; i < e; ++i) kernel(1, i >= b + kk ? i - kk : b, i, std::min(e - 1, i + kk));
        }
    }
}


// ---- LineSmoothing.h


/// Float structure-of-arrays buffers of the smoothing, so the window loops vectorise.
struct SmoothBuffers {
    std::vector<float> ox, oy, oz, cx, cy, cz, tx, ty, tz, ax, ay, az, as, aw;
    void resize(std::size_t n) {
        for (auto* v : {&ox, &oy, &oz, &cx, &cy, &cz, &tx, &ty, &tz, &ax, &ay, &az, &as, &aw}) v->resize(n);
    }
};

/// Bounded bilateral smoothing along the runs; returns the largest displacement (mm).
double smooth(std::vector<Vec3>& p, const std::vector<Run>& runs, const LineSmoothingParams& sp, double spacing,
              SmoothBuffers& s);


// ---- LineSmoothing.cpp


/// Unit tangents c[i+1] - c[i-1] of the interior points i in [1, n-1) of a run, and the
/// accumulators reset (the point itself has weight 1).
QS_SIMD_CLONES void interiorTangents(std::size_t n, const float* __restrict cx, const float* __restrict cy,
                                     const float* __restrict cz, float* __restrict tx, float* __restrict ty,
                                     float* __restrict tz) {
    for (std::size_t i = 1; i + 1 < n; ++i) {
        const float x = cx[i + 1] - cx[i - 1], y = cy[i + 1] - cy[i - 1], z = cz[i + 1] - cz[i - 1];
        const float l2 = x * x + y * y + z * z;
        const float inv = l2 > 0 ? 1.0f / std::sqrt(l2) : 0.0f;
        tx[i] = x * inv;
        ty[i] = y * inv;
        tz[i] = z * inv;
    }
}

/// c += normal part of the weighted mean offset, clipped to tol from the input o.
QS_SIMD_CLONES void moveClipped(std::size_t n, float* __restrict cx, float* __restrict cy, float* __restrict cz,
                                const float* __restrict ox, const float* __restrict oy, const float* __restrict oz,
                                const float* __restrict tx, const float* __restrict ty, const float* __restrict tz,
                                const float* __restrict ax, const float* __restrict ay, const float* __restrict az,
                                const float* __restrict as, const float* __restrict aw, float tol) {
    const float tol2 = tol * tol;
    for (std::size_t i = 0; i < n; ++i) {
        const float inv = 1.0f / aw[i];
        const float dx = cx[i] + (ax[i] - as[i] * tx[i]) * inv - ox[i];
        const float dy = cy[i] + (ay[i] - as[i] * ty[i]) * inv - oy[i];
        const float dz = cz[i] + (az[i] - as[i] * tz[i]) * inv - oz[i];
        const float d2 = dx * dx + dy * dy + dz * dz;
        const float f = d2 > tol2 ? tol / std::sqrt(d2) : 1.0f;
        cx[i] = ox[i] + dx * f;
        cy[i] = oy[i] + dy * f;
        cz[i] = oz[i] + dz * f;
    }
}

/// Window term of the bilateral filter for the pairs (i, i + off), i in [b, e - off) (forward,
/// off > 0) or (i, i - off), i in [b + off, e) (backward): accumulates w, w d and w s for point i.
/// Written as element-wise loops over i so that the compiler vectorises them.
/// One window offset for n consecutive points: c = the points, j = their partners (c + offset),
/// t = unit tangents; a* accumulate w d, w s and w for each point. Raw pointers (no aliasing)
/// so that the loop vectorises.
QS_SIMD_CLONES void accumulatePairs(std::size_t n, const float* __restrict cx, const float* __restrict cy,
                                               const float* __restrict cz, const float* __restrict jx,
                                               const float* __restrict jy, const float* __restrict jz,
                                               const float* __restrict tx, const float* __restrict ty,
                                               const float* __restrict tz, float* __restrict ax, float* __restrict ay,
                                               float* __restrict az, float* __restrict as, float* __restrict aw, float iS,
                                               float iR) {
    for (std::size_t i = 0; i < n; ++i) {
        const float dx = jx[i] - cx[i], dy = jy[i] - cy[i], dz = jz[i] - cz[i];
        const float sd = dx * tx[i] + dy * ty[i] + dz * tz[i];
        const float d2 = dx * dx + dy * dy + dz * dz;
        const float h2r = d2 - sd * sd;
        const float h2 = h2r > 0.0f ? h2r : 0.0f;
        const float x = sd * sd * iS + h2 * iR;
        const float wj = 1.0f / (1.0f + x + 0.5f * x * x);  // ~exp(-x), no libm call
        ax[i] += wj * dx;
        ay[i] += wj * dy;
        az[i] += wj * dz;
        as[i] += wj * sd;
        aw[i] += wj;
    }
}

/// Window term of the bilateral filter for the pairs (i, i + off), i in [b, e - off) (forward,
/// off > 0) or (i, i - off), i in [b + off, e) (backward).
void accumulateOffset(SmoothBuffers& s, std::size_t b, std::size_t e, std::ptrdiff_t off, float iS, float iR) {
    const std::size_t lo = off > 0 ? b : b + std::size_t(-off);
    const std::size_t hi = off > 0 ? e - std::size_t(off) : e;
    const std::ptrdiff_t jo = std::ptrdiff_t(lo) + off;
    accumulatePairs(hi - lo, s.cx.data() + lo, s.cy.data() + lo, s.cz.data() + lo, s.cx.data() + jo, s.cy.data() + jo,
                    s.cz.data() + jo, s.tx.data() + lo, s.ty.data() + lo, s.tz.data() + lo, s.ax.data() + lo,
                    s.ay.data() + lo, s.az.data() + lo, s.as.data() + lo, s.aw.data() + lo, iS, iR);
}

double smooth(std::vector<Vec3>& p, const std::vector<Run>& runs, const LineSmoothingParams& sp, double spacing,
              SmoothBuffers& s) {
    const std::size_t n = p.size();
    s.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        s.ox[i] = s.cx[i] = float(p[i].x());
        s.oy[i] = s.cy[i] = float(p[i].y());
        s.oz[i] = s.cz[i] = float(p[i].z());
    }
    const double sigS = std::max(1e-12, sp.radiusPoints * spacing);
    const double sigR = sp.rangeSigmaMm > 0 ? sp.rangeSigmaMm : 2.0 * sp.toleranceMm;
    const float iS = float(1.0 / (2 * sigS * sigS)), iR = float(1.0 / (2 * sigR * sigR));
    const std::ptrdiff_t r = sp.radiusPoints;
    const float tol = float(sp.toleranceMm);
    bool moved = false;
    for (int it = 0; it < sp.iterations; ++it) {
        for (const auto& [b, e] : runs) {
            if (e - b < 3) continue;
            // Unit tangents from the neighbours (one-sided at the run ends).
            const std::size_t m = e - b;
            interiorTangents(m, s.cx.data() + b, s.cy.data() + b, s.cz.data() + b, s.tx.data() + b, s.ty.data() + b,
                             s.tz.data() + b);
            for (std::size_t i : {b, e - 1}) {
                const std::size_t ip = std::min(e - 1, i + 1), im = i > b ? i - 1 : b;
                const float x = s.cx[ip] - s.cx[im], y = s.cy[ip] - s.cy[im], z = s.cz[ip] - s.cz[im];
                const float len = std::sqrt(x * x + y * y + z * z);
                const float inv = len > 0 ? 1.0f / len : 0.0f;
                s.tx[i] = x * inv;
                s.ty[i] = y * inv;
                s.tz[i] = z * inv;
            }
            std::fill(s.ax.begin() + std::ptrdiff_t(b), s.ax.begin() + std::ptrdiff_t(e), 0.0f);
            std::fill(s.ay.begin() + std::ptrdiff_t(b), s.ay.begin() + std::ptrdiff_t(e), 0.0f);
            std::fill(s.az.begin() + std::ptrdiff_t(b), s.az.begin() + std::ptrdiff_t(e), 0.0f);
            std::fill(s.as.begin() + std::ptrdiff_t(b), s.as.begin() + std::ptrdiff_t(e), 0.0f);
            std::fill(s.aw.begin() + std::ptrdiff_t(b), s.aw.begin() + std::ptrdiff_t(e), 1.0f);  // the point itself
            for (std::ptrdiff_t k = 1; k <= r && std::size_t(k) < e - b; ++k) {
                accumulateOffset(s, b, e, k, iS, iR);
                accumulateOffset(s, b, e, -k, iS, iR);
            }
        }
        // Move along the normal component of the weighted mean offset, clipped to the
        // tolerance from the input position. Jacobi update: the window loops above used the old
        // positions of every point.
        for (const auto& [b, e] : runs) {
            if (e - b < 3) continue;
            moveClipped(e - b, s.cx.data() + b, s.cy.data() + b, s.cz.data() + b, s.ox.data() + b, s.oy.data() + b,
                        s.oz.data() + b, s.tx.data() + b, s.ty.data() + b, s.tz.data() + b, s.ax.data() + b,
                        s.ay.data() + b, s.az.data() + b, s.as.data() + b, s.aw.data() + b, tol);
            moved = true;
        }
    }
    if (!moved) return 0.0;
    double maxD = 0;
    for (std::size_t i = 0; i < n; ++i) {
        // The bound holds against the float input; report it in double.
        const Vec3 q(s.cx[i], s.cy[i], s.cz[i]);
        const Vec3 o0(s.ox[i], s.oy[i], s.oz[i]);
        Vec3 d = q - o0;
        const double dn = d.norm();
        if (dn > sp.toleranceMm) d *= sp.toleranceMm / dn;  // float rounding at the clip
        p[i] += d;
        maxD = std::max(maxD, std::min(dn, sp.toleranceMm));
    }
    return maxD;
}


// ---- LineResampling.h


/// One span of the curve in power form, C(t) = a + t (b + t (c + t d)), t in [0, 1] over
/// [U_s, U_s+1]: evaluation and derivatives without basis functions.
struct SpanPoly {
    Vec3 a, b, c, d;
    double u0 = 0, u1 = 0;
    Vec3 at(double t) const { return a + t * (b + t * (c + t * d)); }
    Vec3 deriv(double t) const { return b + t * (2.0 * c + t * 3.0 * d); }  // dC/dt
};

/// Buffers of the resampling, reused between runs and lines.
struct FitBuffers {
    std::vector<double> u, N, U, A, interior, add, spanErr, cum;
    std::vector<int> span, spanCount;
    std::vector<Vec3> rhs, P;
    std::vector<SpanPoly> polys;
};

/// What fitRun reached: the largest deviation (mm), the pole count and why it stopped.
struct RunFit {
    double maxDev = 0;
    int poles = 0;
    ResampleStop stop = ResampleStop::Converged;
};

constexpr int kDeg = 3;

/// Fits the run and refines the knots; on success f holds the curve (polys built).
RunFit fitRun(const Vec3* p, const float* w, std::size_t m, const ResampleParams& rp, FitBuffers& f);

/// Samples the fitted curve of a run at regular arc-length or projection-angle spacing into
/// outP/outW (appended, or into the given organized cells).
void sampleRun(const Scanline& line, const float* w, std::size_t m, double spacing, bool angle,
               FitBuffers& f, std::vector<Vec3>& outP, std::vector<float>& outW, bool haveW, std::size_t* cells);


// ---- LineResampling.cpp


/// Basis functions N_{s-3..s,3}(u) of span s (The NURBS Book, A2.2).
inline void basis(const double* U, int span, double u, double* N) {
    double left[kDeg + 1], right[kDeg + 1];
    N[0] = 1.0;
    for (int j = 1; j <= kDeg; ++j) {
        left[j] = u - U[span + 1 - j];
        right[j] = U[span + j] - u;
        double saved = 0.0;
        for (int r = 0; r < j; ++r) {
            const double tmp = N[r] / (right[r + 1] + left[j - r]);
            N[r] = saved + right[r + 1] * tmp;
            saved = left[j - r] * tmp;
        }
        N[j] = saved;
    }
}



/// Spans and basis values of all points (u sorted: one forward pass over the knots).
void evalBasis(FitBuffers& f, std::size_t m, int nPoles) {
    f.span.resize(m);
    f.N.resize(4 * m);
    int s = kDeg;
    for (std::size_t i = 0; i < m; ++i) {
        const double ui = f.u[i];
        while (s < nPoles - 1 && ui >= f.U[std::size_t(s + 1)]) ++s;
        f.span[i] = s;
        basis(f.U.data(), s, ui, &f.N[4 * i]);
    }
}

/// Weighted least squares with a tiny second-difference penalty (keeps empty spans well posed);
/// the normal matrix is banded (half-bandwidth = degree): banded Cholesky, O(poles).
void solveFit(FitBuffers& f, const Vec3* p, const float* w, std::size_t m) {
    const int n = int(f.U.size()) - kDeg - 1;
    const int bw = kDeg + 1;
    f.A.assign(std::size_t(n * bw), 0.0);  // A[i*bw + k] = N(i, i-k)
    f.rhs.assign(std::size_t(n), Vec3::Zero());
    double* A = f.A.data();
    for (std::size_t i = 0; i < m; ++i) {
        const int s = f.span[i];
        const double* N = &f.N[4 * i];
        const double wi = w ? std::max(0.05, double(w[i])) : 1.0;
        for (int a = 0; a <= kDeg; ++a) {
            const int r = s - kDeg + a;
            const double wa = wi * N[a];
            f.rhs[std::size_t(r)] += wa * p[i];
            for (int b = 0; b <= a; ++b) A[r * bw + (a - b)] += wa * N[b];
        }
    }
    double tr = 0;
    for (int i = 0; i < n; ++i) tr += A[i * bw];
    const double lam = 1e-7 * tr / n;
    for (int i = 0; i + 2 < n; ++i) {  // lam * (P_i - 2 P_i+1 + P_i+2)^2
        const int id[3] = {i, i + 1, i + 2};
        const double c[3] = {1, -2, 1};
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b <= a; ++b) A[id[a] * bw + (a - b)] += lam * c[a] * c[b];
    }
    for (int i = 0; i < n; ++i) A[i * bw] += 1e-12 * tr / n;
    // Cholesky L L^T in place (L(i, i-k) at A[i*bw + k]).
    for (int i = 0; i < n; ++i) {
        for (int j = std::max(0, i - kDeg); j <= i; ++j) {
            double s = A[i * bw + (i - j)];
            for (int k = std::max(0, i - kDeg); k < j; ++k) s -= A[i * bw + (i - k)] * A[j * bw + (j - k)];
            if (i == j) A[i * bw] = std::sqrt(std::max(s, 1e-300));
            else A[i * bw + (i - j)] = s / A[j * bw];
        }
    }
    f.P.assign(std::size_t(n), Vec3::Zero());
    for (int i = 0; i < n; ++i) {
        Vec3 s = f.rhs[std::size_t(i)];
        for (int k = std::max(0, i - kDeg); k < i; ++k) s -= A[i * bw + (i - k)] * f.P[std::size_t(k)];
        f.P[std::size_t(i)] = s / A[i * bw];
    }
    for (int i = n - 1; i >= 0; --i) {
        Vec3 s = f.P[std::size_t(i)];
        for (int k = i + 1; k <= std::min(n - 1, i + kDeg); ++k) s -= A[k * bw + (k - i)] * f.P[std::size_t(k)];
        f.P[std::size_t(i)] = s / A[i * bw];
    }
}

/// Power form of every non-empty span, from 4 points of the span (exact for a cubic).
void buildPolys(FitBuffers& f) {
    const int n = int(f.P.size());
    f.polys.clear();
    for (int s = kDeg; s < n; ++s) {
        const double u0 = f.U[std::size_t(s)], u1 = f.U[std::size_t(s + 1)];
        if (!(u1 > u0)) continue;
        Vec3 c[4];
        for (int k = 0; k < 4; ++k) {
            double N[4];
            const double uk = k == 3 ? u1 : u0 + (u1 - u0) * k / 3.0;
            basis(f.U.data(), s, uk, N);
            c[k] = N[0] * f.P[std::size_t(s - 3)] + N[1] * f.P[std::size_t(s - 2)] + N[2] * f.P[std::size_t(s - 1)] +
                   N[3] * f.P[std::size_t(s)];
        }
        // Interpolating cubic through t = 0, 1/3, 2/3, 1 (inverse Vandermonde).
        SpanPoly q;
        q.u0 = u0;
        q.u1 = u1;
        q.a = c[0];
        q.b = -5.5 * c[0] + 9.0 * c[1] - 4.5 * c[2] + c[3];
        q.c = 9.0 * c[0] - 22.5 * c[1] + 18.0 * c[2] - 4.5 * c[3];
        q.d = -4.5 * c[0] + 13.5 * c[1] - 13.5 * c[2] + 4.5 * c[3];
        f.polys.push_back(q);
    }
}


/// Fits the run and refines the knots; on success f holds the curve (polys built).
RunFit fitRun(const Vec3* p, const float* w, std::size_t m, const ResampleParams& rp, FitBuffers& f) {
    RunFit res;
    f.u.resize(m);
    f.u[0] = 0.0;
    for (std::size_t i = 1; i < m; ++i) f.u[i] = f.u[i - 1] + (p[i] - p[i - 1]).norm();
    const double len = f.u[m - 1];
    if (!(len > 0)) {
        res.stop = ResampleStop::CannotRefine;
        return res;
    }
    for (auto& x : f.u) x /= len;
    f.u[m - 1] = 1.0;
    const int spans0 = std::max(1, std::min(std::max(rp.initialSpans, int(m / 48)), int(m) - kDeg));
    f.interior.clear();
    for (int s = 1; s < spans0; ++s) f.interior.push_back(double(s) / spans0);
    const double dev2 = rp.maxDeviationMm * rp.maxDeviationMm;
    for (int round = 0;; ++round) {
        f.U.assign(kDeg + 1, 0.0);
        f.U.insert(f.U.end(), f.interior.begin(), f.interior.end());
        f.U.insert(f.U.end(), kDeg + 1, 1.0);
        const int n = int(f.U.size()) - kDeg - 1;
        evalBasis(f, m, n);
        solveFit(f, p, w, m);
        // Largest deviation per span, from the basis values already at hand.
        f.spanErr.assign(std::size_t(n), 0.0);
        f.spanCount.assign(std::size_t(n), 0);
        double maxDev2 = 0;
        for (std::size_t i = 0; i < m; ++i) {
            const int s = f.span[i];
            const double* N = &f.N[4 * i];
            const Vec3 c = N[0] * f.P[std::size_t(s - 3)] + N[1] * f.P[std::size_t(s - 2)] +
                           N[2] * f.P[std::size_t(s - 1)] + N[3] * f.P[std::size_t(s)];
            const double d2 = (c - p[i]).squaredNorm();
            f.spanErr[std::size_t(s)] = std::max(f.spanErr[std::size_t(s)], d2);
            ++f.spanCount[std::size_t(s)];
            maxDev2 = std::max(maxDev2, d2);
        }
        res.maxDev = std::sqrt(maxDev2);
        res.poles = n;
        if (maxDev2 <= dev2) { res.stop = ResampleStop::Converged; break; }
        if (round + 1 >= rp.maxRounds) { res.stop = ResampleStop::MaxRounds; break; }
        // Knot insertion only where the deviation is too large: split each failing span at the
        // median parameter of its points (so both halves keep data), while poles < points.
        f.add.clear();
        std::size_t i0 = 0;
        for (int s = kDeg; s < n && int(f.add.size()) + n < int(m); ++s) {
            const int c = f.spanCount[std::size_t(s)];
            if (f.spanErr[std::size_t(s)] > dev2 && c >= 1) {
                while (i0 < m && f.u[i0] < f.U[std::size_t(s)]) ++i0;
                const double um = c >= 2 ? 0.5 * (f.u[i0 + std::size_t(c / 2) - 1] + f.u[i0 + std::size_t(c / 2)])
                                         : 0.5 * (f.U[std::size_t(s)] + f.U[std::size_t(s + 1)]);
                if (um > f.U[std::size_t(s)] + 1e-12 && um < f.U[std::size_t(s + 1)] - 1e-12) f.add.push_back(um);
            }
        }
        if (f.add.empty()) { res.stop = ResampleStop::CannotRefine; break; }
        const std::size_t mid = f.interior.size();
        f.interior.insert(f.interior.end(), f.add.begin(), f.add.end());
        std::inplace_merge(f.interior.begin(), f.interior.begin() + std::ptrdiff_t(mid), f.interior.end());
    }
    if (res.stop == ResampleStop::Converged) buildPolys(f);
    return res;
}

/// 3-point Gauss-Legendre on [t0, t1] of |C'(t)| of one span (exact for polynomials of degree 5).
inline double spanLength(const SpanPoly& q, double t0, double t1) {
    static constexpr double x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
    static constexpr double wt[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    const double h = 0.5 * (t1 - t0), c = 0.5 * (t1 + t0);
    double s = 0;
    for (int k = 0; k < 3; ++k) s += wt[k] * q.deriv(c + h * x[k]).norm();
    return s * h;
}

/// Samples the fitted run at `count` equally spaced coordinates (arc length, or fan angle when
/// `angle`), appending points and their interpolated weights. Coordinates are tabulated at
/// kSub sub-intervals per span (Gauss-Legendre lengths / exact angles); each target is found by
/// one forward pass over the table, linear interpolation, then one Newton step.
void sampleRun(const Scanline& line, const float* w, std::size_t m, double spacing, bool angle,
               FitBuffers& f, std::vector<Vec3>& outP, std::vector<float>& outW, bool haveW, std::size_t* cells) {
    constexpr int kSub = 8;
    const std::size_t S = f.polys.size();
    const std::size_t T = S * kSub + 1;
    f.cum.resize(T);
    const Vec3 dir = line.fanDirection.normalized(), side = line.planeNormal.normalized().cross(dir);
    auto angleAt = [&](const SpanPoly& q, double t) {
        const Vec3 r = q.at(t) - line.laserOrigin;
        return std::atan2(r.dot(side), r.dot(dir));
    };
    bool neg = false;  // angle decreasing along the curve: tabulate -angle
    if (angle) {
        for (std::size_t s = 0; s < S; ++s)
            for (int k = 0; k < kSub; ++k) f.cum[s * kSub + std::size_t(k)] = angleAt(f.polys[s], double(k) / kSub);
        f.cum[T - 1] = angleAt(f.polys[S - 1], 1.0);
        bool inc = true, dec = true;
        for (std::size_t j = 1; j < T; ++j) {
            inc = inc && f.cum[j] > f.cum[j - 1];
            dec = dec && f.cum[j] < f.cum[j - 1];
        }
        if (!inc && !dec) angle = false;  // not monotonic: arc length instead
        else if (dec) {
            neg = true;
            for (auto& x : f.cum) x = -x;
        }
    }
    if (!angle) {
        f.cum[0] = 0;
        for (std::size_t s = 0; s < S; ++s)
            for (int k = 0; k < kSub; ++k) {
                const std::size_t j = s * kSub + std::size_t(k);
                f.cum[j + 1] = f.cum[j] + spanLength(f.polys[s], double(k) / kSub, double(k + 1) / kSub);
            }
    }
    const double c0 = f.cum[0], total = f.cum[T - 1] - c0;
    // spacing: mm (arc length) or degrees (fan angle, tabulated in radians); 0 = keep the count.
    std::size_t count = m;
    if (spacing > 0) {
        const double unit = angle ? spacing * kPi / 180.0 : spacing;
        count = std::max<std::size_t>(2, std::size_t(std::llround(total / unit)) + 1);
    }
    std::size_t j = 0, wi = 0;
    for (std::size_t k = 0; k < count; ++k) {
        const double target = c0 + total * double(k) / double(count - 1);
        while (j + 2 < T && f.cum[j + 1] < target) ++j;
        const std::size_t s = j / kSub;
        const SpanPoly& q = f.polys[s];
        const double ta = double(j % kSub) / kSub;
        const double den = f.cum[j + 1] - f.cum[j];
        const double a = den > 0 ? std::clamp((target - f.cum[j]) / den, 0.0, 1.0) : 0.0;
        double t = ta + a / kSub;
        if (angle && k > 0 && k + 1 < count && den > 0) {  // one Newton step on the angle
            {
                const Vec3 r = q.at(t) - line.laserOrigin, dr = q.deriv(t);
                const double x = r.dot(dir), y = r.dot(side), dx = dr.dot(dir), dy = dr.dot(side);
                const double sg = neg ? -1.0 : 1.0;
                const double th = sg * std::atan2(y, x);
                const double dth = sg * (x * dy - y * dx) / (x * x + y * y);
                if (dth != 0) t -= (th - target) / dth;
            }
            t = std::clamp(t, ta, ta + 1.0 / kSub);
        }
        const Vec3 c = k + 1 == count ? f.polys[S - 1].at(1.0) : q.at(t);
        if (cells) {
            outP[cells[k]] = c;
        } else {
            outP.push_back(c);
        }
        if (haveW) {  // weight: linear in u between the input points
            const double uk = k + 1 == count ? 1.0 : q.u0 + t * (q.u1 - q.u0);
            while (wi < m && f.u[wi] <= uk) ++wi;
            float wk;
            if (wi == 0) wk = w[0];
            else if (wi >= m) wk = w[m - 1];
            else {
                const double b = (uk - f.u[wi - 1]) / std::max(1e-300, f.u[wi] - f.u[wi - 1]);
                wk = float((1 - b) * w[wi - 1] + b * w[wi]);
            }
            if (cells) outW[cells[k]] = wk;
            else outW.push_back(wk);
        }
    }
}


// ---- ScanlinePreprocess.cpp (ScanlinePreprocessor::run with local buffers)
struct ReferencePreprocessor::Workspace {
    std::vector<Vec3> p, outP;
    std::vector<std::size_t> src, cells;
    std::vector<float> w, outW;
    std::vector<double> spacing;
    std::vector<char> drop;
    std::vector<Run> runs;
    SmoothBuffers smooth;
    WeightBuffers weights;
    FitBuffers fit;
};

ReferencePreprocessor::ReferencePreprocessor(const PreprocessParams& params)
    : m_params(params), m_ws(std::make_unique<Workspace>()) {}
ReferencePreprocessor::~ReferencePreprocessor() = default;

PreprocessResult referencePreprocess(const Scanline& line, const PreprocessParams& params, const Scanline* prev,
                                     const Scanline* next, bool organized) {
    ReferencePreprocessor pre(params);
    return pre.process(line, prev, next, organized);
}

const PreprocessResult& ReferencePreprocessor::process(const Scanline& line, const Scanline* prev, const Scanline* next,
                                                       bool organized) {
    if (line.hasQuality() && line.quality.size() != line.points.size())
        throw InvalidArgument("preprocess: line " + std::to_string(line.id) + " has " +
                              std::to_string(line.quality.size()) + " quality values for " +
                              std::to_string(line.points.size()) + " points");
    const PreprocessParams& params = m_params;
    Workspace& ws = *m_ws;
    PreprocessResult& res = m_result;
    // Geometry fields of the line; the point buffers keep their capacity.
    res.line.id = line.id;
    res.line.timestampS = line.timestampS;
    res.line.sensorId = line.sensorId;
    res.line.stagePose = line.stagePose;
    res.line.laserOrigin = line.laserOrigin;
    res.line.fanDirection = line.fanDirection;
    res.line.planeNormal = line.planeNormal;
    res.removed.clear();
    res.maxDisplacementMm = 0.0;
    res.maxFitDeviationMm = 0.0;
    res.fitPoles = 0;
    res.fitStop = ResampleStop::NotRun;

    // Finite points with their input indices.
    std::vector<Vec3>& p = ws.p;
    std::vector<std::size_t>& src = ws.src;
    std::vector<float>& w = ws.w;
    p.clear();
    src.clear();
    w.clear();
    for (std::size_t i = 0; i < line.points.size(); ++i) {
        const Eigen::Vector3f& q = line.points[i];
        if (std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z())) {
            p.push_back(q.cast<double>());
            src.push_back(i);
        } else {
            res.removed.push_back({i, RemovalReason::NotFinite});
        }
    }
    if (line.hasQuality())
        for (std::size_t i : src) w.push_back(line.quality[i]);

    double spacing = 0.0;
    if (p.size() >= 2) {
        // Median of at most kMedianSamples evenly spread segments (the exact median of all of
        // them costs more than the rest of the outlier step).
        constexpr std::size_t kMedianSamples = 512;
        const std::size_t segs = p.size() - 1, stride = (segs + kMedianSamples - 1) / kMedianSamples;
        ws.spacing.clear();
        for (std::size_t i = 0; i < segs; i += stride) ws.spacing.push_back((p[i + 1] - p[i]).squaredNorm());
        auto mid = ws.spacing.begin() + std::ptrdiff_t(ws.spacing.size() / 2);
        std::nth_element(ws.spacing.begin(), mid, ws.spacing.end());
        spacing = std::sqrt(*mid);
    }
    const double gap = params.outliers.gapMm > 0 ? params.outliers.gapMm
                                                 : (spacing > 0 ? params.outliers.gapFactor * spacing : 1e300);

    auto keepOnly = [&](const std::vector<char>& drop, RemovalReason why) {
        std::size_t o = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (drop[i]) { res.removed.push_back({src[i], why}); continue; }
            p[o] = p[i]; src[o] = src[i]; if (!w.empty()) w[o] = w[i];
            ++o;
        }
        p.resize(o); src.resize(o); if (!w.empty()) w.resize(o);
    };
    if (params.outliers.enabled && p.size() >= 3) {
        const double spike = params.outliers.spikeMm > 0 ? params.outliers.spikeMm : params.outliers.spikeFactor * spacing;
        const double spike2 = spike * spike;
        ws.drop.assign(p.size(), 0);
        bool any = false;
        for (std::size_t i = 1; i + 1 < p.size(); ++i) {
            const double dp = (p[i] - p[i - 1]).squaredNorm(), dn = (p[i] - p[i + 1]).squaredNorm();
            if (dp > spike2 && dn > spike2 && (p[i + 1] - p[i - 1]).squaredNorm() < 0.25 * std::min(dp, dn)) {
                ws.drop[i] = 1;
                any = true;
            }
        }
        if (any) keepOnly(ws.drop, RemovalReason::Spike);
        splitRuns(p, gap, ws.runs);
        ws.drop.assign(p.size(), 0);
        any = false;
        for (const auto& [b, e] : ws.runs)
            if (e - b < std::size_t(params.outliers.minRunPoints)) {
                for (std::size_t i = b; i < e; ++i) ws.drop[i] = 1;
                any = true;
            }
        if (any) keepOnly(ws.drop, RemovalReason::Isolated);
        std::sort(res.removed.begin(), res.removed.end(),
                  [](const RemovedPoint& a, const RemovedPoint& b) { return a.index < b.index; });
    }
    splitRuns(p, gap, ws.runs);
    const std::vector<Run>& runs = ws.runs;

    if (params.weights.enabled) computeWeights(line, p, src, runs, params.weights, prev, next, w, ws.weights);
    if (params.smoothing.enabled) res.maxDisplacementMm = smooth(p, runs, params.smoothing, spacing, ws.smooth);

    const bool haveW = !w.empty();
    std::vector<Eigen::Vector3f>& outPts = res.line.points;
    std::vector<float>& outQ = res.line.quality;
    if (params.resample.enabled) {
        std::vector<Vec3>& outP = ws.outP;
        std::vector<float>& outW = ws.outW;
        outP.clear();
        outW.clear();
        if (organized) {  // every cell keeps its place; runs are re-distributed over their cells
            outP.assign(line.points.size(), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
            if (haveW) outW.assign(line.points.size(), 0.0f);
            for (std::size_t i = 0; i < p.size(); ++i) {
                outP[src[i]] = p[i];
                if (haveW) outW[src[i]] = w[i];
            }
        }
        res.fitStop = ResampleStop::Converged;
        for (const auto& [b, e] : runs) {
            const std::size_t m = e - b;
            RunFit rf;
            if (m < std::size_t(kDeg + 1)) {
                rf.stop = ResampleStop::CannotRefine;
            } else {
                rf = fitRun(p.data() + b, haveW ? w.data() + b : nullptr, m, params.resample, ws.fit);
                res.fitStop = std::max(res.fitStop, rf.stop);
            }
            if (rf.stop != ResampleStop::Converged) {  // keep the deviation promise: pass the run through
                rf.maxDev = 0.0;
                if (!organized)
                    for (std::size_t i = b; i < e; ++i) {
                        outP.push_back(p[i]);
                        if (haveW) outW.push_back(w[i]);
                    }
            } else {
                const bool angle = params.resample.mode == ResampleSpacing::ProjectionAngle;
                const double runSpacing = organized ? 0.0 : params.resample.spacing;
                sampleRun(line, haveW ? w.data() + b : nullptr, m, runSpacing, angle, ws.fit, outP, outW, haveW,
                          organized ? src.data() + b : nullptr);
            }
            res.maxFitDeviationMm = std::max(res.maxFitDeviationMm, rf.maxDev);
            res.fitPoles += rf.poles;
        }
        outPts.resize(outP.size());
        for (std::size_t i = 0; i < outP.size(); ++i) outPts[i] = outP[i].cast<float>();
        outQ.assign(outW.begin(), outW.end());
    } else if (organized) {
        outPts.assign(line.points.size(), Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
        if (haveW) outQ.assign(line.points.size(), 0.0f);
        else outQ.clear();
        for (std::size_t i = 0; i < p.size(); ++i) {
            outPts[src[i]] = p[i].cast<float>();
            if (haveW) outQ[src[i]] = w[i];
        }
    } else {
        outPts.resize(p.size());
        for (std::size_t i = 0; i < p.size(); ++i) outPts[i] = p[i].cast<float>();
        outQ.assign(w.begin(), w.end());
    }
    // An organized line with no finite point still carries a (zero) weight per cell.
    if (organized && outQ.size() != outPts.size() && (params.weights.enabled || line.hasQuality()))
        outQ.assign(outPts.size(), 0.0f);
    return res;
}

}  // namespace qs::ref
