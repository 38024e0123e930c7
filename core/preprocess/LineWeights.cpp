// LineWeights: see LineWeights.h.
#include "core/preprocess/LineWeights.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#ifdef QS_HAVE_FMA_PATH  // PreprocessCommon.h
#include <immintrin.h>
#endif

namespace qs::pre {

constexpr float kFarMm = 1e15f;

#if defined(__GNUC__)
#define QS_WALK_VECTOR 1
/// 8 floats / 8 lane masks (GCC/Clang vector extension: AVX in the avx2 clone, two SSE halves otherwise).
typedef float V8 __attribute__((vector_size(32)));
typedef int I8 __attribute__((vector_size(32)));
// Unaligned loads and stores by memcpy (as in LineSmoothing.cpp).
#define QS_LOAD8(v, ptr) std::memcpy(&(v), (ptr), sizeof(V8))
#define QS_STORE8(ptr, v) std::memcpy((ptr), &(v), sizeof(V8))
#endif

/// m packed xyz points into x/y/z, a point with a non-finite coordinate -> kFarMm, and their raw
/// copy into raw (in the same pass: a memcpy of its own would be a rep movsb). Finite as
/// |v| <= FLT_MAX (false for NaN and inf, like std::isfinite) with & instead of &&, so that the
/// loop vectorises (the same values: selects only).
QS_SIMD_CLONES void loadFinite(std::size_t m, const float* __restrict xyz, float* __restrict x,
                               float* __restrict y, float* __restrict z, float* __restrict raw) {
    const float big = std::numeric_limits<float>::max();
    for (std::size_t j = 0; j < m; ++j) {
        const float px = xyz[3 * j], py = xyz[3 * j + 1], pz = xyz[3 * j + 2];
        raw[3 * j] = px;
        raw[3 * j + 1] = py;
        raw[3 * j + 2] = pz;
        const bool ok = (std::fabs(px) <= big) & (std::fabs(py) <= big) & (std::fabs(pz) <= big);
        x[j] = ok ? px : kFarMm;
        y[j] = ok ? py : kFarMm;
        z[j] = ok ? pz : kFarMm;
    }
}

#ifdef QS_HAVE_FMA_PATH
/// The whole 1 KB blocks of sameBits: the number of floats compared equal (a multiple of 256), or
/// size_t(-1) at the first block that differs.
static __attribute__((noinline, target("avx2"))) std::size_t sameBitsPrefixAvx2(std::size_t n, const float* a,
                                                                               const float* b) {
    std::size_t i = 0;
    for (; i + 256 <= n; i += 256) {
        __m256i acc = _mm256_setzero_si256();
        for (std::size_t k = i; k < i + 256; k += 16) {
            const __m256i a0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + k));
            const __m256i a1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + k + 8));
            const __m256i b0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + k));
            const __m256i b1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + k + 8));
            acc = _mm256_or_si256(acc, _mm256_or_si256(_mm256_xor_si256(a0, b0), _mm256_xor_si256(a1, b1)));
        }
        if (!_mm256_testz_si256(acc, acc)) return std::size_t(-1);
    }
    return i;
}
#endif

/// Whether the n floats at a and b are the same bits (memcmp(a, b, 4 n) == 0): with AVX2 the XOR
/// of 64 bytes at a time ORed into an accumulator that is tested once per 1 KB (glibc's memcmp
/// tests every 32 bytes); the cache check of lineCopy, which compares a whole line per hit.
static bool sameBits(std::size_t n, const float* a, const float* b) {
    std::size_t i = 0;
#ifdef QS_HAVE_FMA_PATH
    if (haveAvx2Fma()) i = sameBitsPrefixAvx2(n, a, b);
    if (i == std::size_t(-1)) return false;
#endif
    return i == n || std::memcmp(a + i, b + i, (n - i) * sizeof(float)) == 0;
}

/// The float copy of line l's points (LineCopy): a cached one when its raw copy equals them, else
/// the least recently used slot refilled (the up to three lines of one call never evict each other).
const LineCopy& lineCopy(const Scanline& l, WeightBuffers& b) {
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed xyz points");
    const std::size_t m = l.points.size();
    const float* xyz = m > 0 ? l.points.data()->data() : nullptr;
    LineCopy* slot = &b.copies[0];
    for (LineCopy& c : b.copies) {
        if (c.data == l.points.data() && c.raw.size() == 3 * m &&
            (m == 0 || sameBits(3 * m, c.raw.data(), xyz))) {
            c.used = ++b.clock;
            return c;
        }
        if (c.used < slot->used) slot = &c;
    }
    slot->data = l.points.data();
    slot->raw.resize(3 * m);
    slot->x.resize(m);
    slot->y.resize(m);
    slot->z.resize(m);
    if (m > 0) loadFinite(m, xyz, slot->x.data(), slot->y.data(), slot->z.data(), slot->raw.data());
    slot->used = ++b.clock;
    return *slot;
}

/// Nearest point of the loaded neighbour line for every point of the line, tracked along it: the
/// search starts at the previous answer (the lines run side by side, so it moves by about one
/// point per step) and walks downhill in distance, bounded by `window` steps, to a local minimum.
/// sign +1: s += q - p (next line), -1: s += p - q (previous line), so that with both lines
/// s = q_next - q_prev, and with one the one-sided difference. Assign (the first neighbour line):
/// s = sign (q - p), 0 where only empty cells are within reach, so that s needs no zero fill
/// (the same values as 0 + sign (q - p) but for the sign of a zero, which the weights only square
/// or take the absolute value of).
///
/// Fast path, 8 points at a time: the lines run side by side at the same density, so the walk
/// almost always moves by exactly one point (99.7 % on the bench line). For a block of 8 points
/// starting at c, the distances to the neighbour points c+k-1, c+k, c+k+1, c+k+2 of point i+k are
/// contiguous loads; where every lane passes the walk's own tests for "one step right, then stop"
/// (the same comparisons on the same floats: (dx^2 + dy^2) + dz^2 per lane, no contraction) the
/// block is taken at once, otherwise one point goes through the walk below and the block is
/// retried. One predictable branch per 8 points instead of several per point.
template <bool Assign>
QS_SIMD_CLONES void nearestAlong(const WeightBuffers& wb, const LineCopy& nb, std::size_t count, std::size_t srcCount,
                                 const std::size_t* src, int window, float sign, float* sx, float* sy, float* sz) {
    const std::size_t m = nb.x.size();
    if (m == 0 || count == 0) {
        if constexpr (Assign)
            for (std::size_t i = 0; i < count; ++i) sx[i] = sy[i] = sz[i] = 0.0f;
        return;
    }
    const float* X = nb.x.data();
    const float* Y = nb.y.data();
    const float* Z = nb.z.data();
    std::size_t c = srcCount > 1 ? std::size_t(std::llround(double(src[0]) * double(m - 1) / double(srcCount - 1))) : 0;
    c = std::min(c, m - 1);
#ifdef QS_WALK_VECTOR
    const float* PX = wb.ownX;
    const float* PY = wb.ownY;
    const float* PZ = wb.ownZ;
    const V8 far = V8{} + kFarMm, sgn = V8{} + sign;
#endif
    for (std::size_t i = 0; i < count; ++i) {
#ifdef QS_WALK_VECTOR
        // window >= 2: the walk takes its step and then tests the next one (window 1 would stop
        // after the step without that test).
        while (window >= 2 && c >= 1 && c + 10 <= m && i + 8 <= count) {
            V8 px8, py8, pz8;
            QS_LOAD8(px8, PX + i);
            QS_LOAD8(py8, PY + i);
            QS_LOAD8(pz8, PZ + i);
            // p - q, not q - p: the partner is then a memory operand of the subtraction, and
            // (p - q)^2 = (q - p)^2 exactly (IEEE negation is exact), so the same distances.
            auto diff8 = [&](std::size_t j, V8& dx, V8& dy, V8& dz) {  // out parameters: no V8 return (ABI warning)
                QS_LOAD8(dx, X + j);
                QS_LOAD8(dy, Y + j);
                QS_LOAD8(dz, Z + j);
                dx = px8 - dx;
                dy = py8 - dy;
                dz = pz8 - dz;
            };
            auto dist8 = [&](std::size_t j, V8& d) {
                V8 dx, dy, dz;
                diff8(j, dx, dy, dz);
                d = dx * dx + dy * dy + dz * dz;
            };
            V8 dL, dC, dR, dRR, rx, ry, rz;
            dist8(c - 1, dL);
            dist8(c, dC);
            diff8(c + 1, rx, ry, rz);
            dR = rx * rx + ry * ry + rz * rz;
            dist8(c + 2, dRR);
            V8 qx;
            QS_LOAD8(qx, X + c + 1);
            // not left (dl < dc && dl <= dr), right (dr < dc), then stop (!(d[c+2] < d[c+1])),
            // and the answer is not an empty cell.
            const I8 ok = ~((dL < dC) & (dL <= dR)) & (dR < dC) & ~(dRR < dR) & (qx != far);
            // Every lane true (all bits set): the two 128-bit halves ANDed in a vector, then two
            // 64-bit words (7 instructions in the avx2 clone; four scalar words were 10).
            typedef long long L4 __attribute__((vector_size(32)));
            static_assert(sizeof(L4) == sizeof ok, "8 lanes of 32 bits");
            L4 w;
            std::memcpy(&w, &ok, sizeof w);
            const auto h = __builtin_shufflevector(w, w, 0, 1) & __builtin_shufflevector(w, w, 2, 3);
            if ((h[0] & h[1]) != -1) break;
            // sign (q - p) = (-sign) (p - q), exactly (the differences of c + 1 at hand), but for
            // the sign of a zero difference, which the weights only square or take the absolute
            // value of (as with Assign; the driver dump of every step set is bit-identical)
            const V8 nsgn = -sgn;
            V8 ax = nsgn * rx, ay = nsgn * ry, az = nsgn * rz;
            if constexpr (!Assign) {
                V8 bx, by, bz;
                QS_LOAD8(bx, sx + i);
                QS_LOAD8(by, sy + i);
                QS_LOAD8(bz, sz + i);
                ax = bx + ax;
                ay = by + ay;
                az = bz + az;
            }
            QS_STORE8(sx + i, ax);
            QS_STORE8(sy + i, ay);
            QS_STORE8(sz + i, az);
            c += 8;
            i += 8;
        }
        if (i >= count) break;
#endif
        const float px = wb.ownX[i], py = wb.ownY[i], pz = wb.ownZ[i];
        auto dist = [&](std::size_t j) {
            const float dx = X[j] - px, dy = Y[j] - py, dz = Z[j] - pz;
            return dx * dx + dy * dy + dz * dz;
        };
        float dc = dist(c);
        // Branches, not selects: the walk usually moves by one point, which the predictor
        // follows; a branch-free step puts the distance computations on the critical path from
        // one point's answer to the next point's start (tried: 3x slower).
        // After a step the point just left is the new neighbour on that side: its distance is
        // the old dc (the same float), so only the other side is computed again.
        float dl = 0.0f, dr = 0.0f;
        bool haveL = false, haveR = false;
        for (int step = 0; step < window; ++step) {
            if (!haveL) dl = c > 0 ? dist(c - 1) : 3e38f;
            if (!haveR) dr = c + 1 < m ? dist(c + 1) : 3e38f;
            if (dl < dc && dl <= dr) {
                --c;
                dr = dc;
                dc = dl;
                haveR = true;
                haveL = false;
            } else if (dr < dc) {
                ++c;
                dl = dc;
                dc = dr;
                haveL = true;
                haveR = false;
            } else {
                break;
            }
        }
        if (X[c] == kFarMm) {  // only empty cells within reach
            if constexpr (Assign) sx[i] = sy[i] = sz[i] = 0.0f;
            continue;
        }
        if constexpr (Assign) {
            sx[i] = sign * (X[c] - px);
            sy[i] = sign * (Y[c] - py);
            sz[i] = sign * (Z[c] - pz);
        } else {
            sx[i] += sign * (X[c] - px);
            sy[i] += sign * (Y[c] - py);
            sz[i] += sign * (Z[c] - pz);
        }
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

/// a * b + c: fused (one rounding) in the FMA kernel, else as written (two roundings).
template <bool Fma>
__attribute__((always_inline)) inline float madd(float a, float b, float c) {
    if constexpr (Fma)
        return std::fma(a, b, c);
    else
        return a * b + c;
}

/// The weight of point i (weightKernel): from the chord ends a = p[i-k], b = p[i+k], the point
/// c = p[i], the across-line direction s (0 where there is none) and the quality q (1 where
/// absent). Cosines only: one square root per cosine, no angle. Branch-free and element-wise so
/// that the loops around it vectorise. Fma: the sums of products fused (madd), which rounds
/// differently in the last bits (the reference test's weight tolerance); the plain form is the
/// round-2 code's operation order (bit-identical).
/// SameView: the camera is taken at the laser origin (v = l): the viewing cosine is the laser
/// cosine, computed once (the same operations give the same values: vScale c + vBase = o - c).
template <bool Pow, bool Fma, bool SameView = false>
__attribute__((always_inline)) inline float weightAt(
    std::size_t i, const float* __restrict ax, const float* __restrict ay, const float* __restrict az,
    const float* __restrict cx, const float* __restrict cy, const float* __restrict cz, const float* __restrict bx,
    const float* __restrict by, const float* __restrict bz, const float* __restrict sx, const float* __restrict sy,
    const float* __restrict sz, const float* __restrict q, const WeightConsts& k, float ve, float le, float qe) {
    auto dot = [](float x0, float y0, float z0, float x1, float y1, float z1) {
        return Fma ? madd<Fma>(z0, z1, madd<Fma>(y0, y1, x0 * x1)) : x0 * x1 + y0 * y1 + z0 * z1;
    };
    // a * b - c * d (the cross products): one fused multiply-add on the rounded c * d.
    auto cross = [](float a, float b, float c, float d) { return Fma ? madd<Fma>(a, b, -(c * d)) : a * b - c * d; };
    const float tx = bx[i] - ax[i], ty = by[i] - ay[i], tz = bz[i] - az[i];
    const float tt = dot(tx, ty, tz, tx, ty, tz);
    // Across the lines, t x s, where s is not parallel to t; else within the laser plane,
    // t x planeN.
    const float ux = cross(ty, sz[i], tz, sy[i]), uy = cross(tz, sx[i], tx, sz[i]), uz = cross(tx, sy[i], ty, sx[i]);
    const float uu = dot(ux, uy, uz, ux, uy, uz);
    const float ss = dot(sx[i], sy[i], sz[i], sx[i], sy[i], sz[i]);
    const bool use = uu > 1e-12f * tt * std::max(ss, 1.0f);
    const float nx = use ? ux : cross(ty, k.pnz, tz, k.pny);
    const float ny = use ? uy : cross(tz, k.pnx, tx, k.pnz);
    const float nz = use ? uz : cross(tx, k.pny, ty, k.pnx);
    const float nn = dot(nx, ny, nz, nx, ny, nz);
    const float lx = k.ox - cx[i], ly = k.oy - cy[i], lz = k.oz - cz[i];
    const float ll = dot(lx, ly, lz, lx, ly, lz);
    const float dl = dot(nx, ny, nz, lx, ly, lz);
    const float cl = std::min(1.0f, std::fabs(dl) / std::sqrt(std::max(nn * ll, 1e-30f)));
    float cv = cl;
    if constexpr (!SameView) {
        const float vx = madd<Fma>(k.vScale, cx[i], k.vx), vy = madd<Fma>(k.vScale, cy[i], k.vy),
                    vz = madd<Fma>(k.vScale, cz[i], k.vz);
        const float vv = dot(vx, vy, vz, vx, vy, vz);
        const float dv = dot(nx, ny, nz, vx, vy, vz);
        cv = std::min(1.0f, std::fabs(dv) / std::sqrt(std::max(nn * vv, 1e-30f)));
    }
    const float geom = Pow ? std::pow(cv, ve) * std::pow(cl, le) : cv * cl;
    // Edge term from the cosine of the turning angle between p[i] - p[i-k] and p[i+k] - p[i].
    const float ex = cx[i] - ax[i], ey = cy[i] - ay[i], ez = cz[i] - az[i];
    const float fx = bx[i] - cx[i], fy = by[i] - cy[i], fz = bz[i] - cz[i];
    const float ef = dot(ex, ey, ez, ex, ey, ez) * dot(fx, fy, fz, fx, fy, fz);
    const float cosRaw = dot(ex, ey, ez, fx, fy, fz) / std::sqrt(std::max(ef, 1e-30f));
    const float cosPhi = ef > 0.0f ? cosRaw : 1.0f;
    const float edgeRaw = (k.cosEdgeMin - cosPhi) * k.invEdgeRamp;
    const float edge = std::min(1.0f, std::max(0.0f, edgeRaw));
    const float qi = std::min(1.0f, std::max(0.0f, q[i]));
    const float wg = madd<Fma>(1.0f - geom, edge, geom);
    const float wi = std::min(1.0f, std::max(0.0f, wg)) * (Pow ? std::pow(qi, qe) : qi);
    const float nt = std::min(nn, tt);
    return nt > 0.0f ? wi : 1.0f;  // degenerate chord: keep weight 1
}

/// Weights of n points (weightAt), the plain form: vectorised in the AVX2 clone.
template <bool Pow>
QS_SIMD_CLONES void weightKernel(std::size_t n, const float* __restrict ax, const float* __restrict ay,
                                 const float* __restrict az, const float* __restrict cx, const float* __restrict cy,
                                 const float* __restrict cz, const float* __restrict bx, const float* __restrict by,
                                 const float* __restrict bz, const float* __restrict sx, const float* __restrict sy,
                                 const float* __restrict sz, const float* __restrict q, float* __restrict w,
                                 WeightConsts k, float ve, float le, float qe) {
    for (std::size_t i = 0; i < n; ++i)
        w[i] = weightAt<Pow, false>(i, ax, ay, az, cx, cy, cz, bx, by, bz, sx, sy, sz, q, k, ve, le, qe);
}

#ifdef QS_HAVE_FMA_PATH
/// weightKernel with AVX2 + FMA (chosen at run time, haveAvx2Fma): the sums of products fused.
template <bool Pow, bool SameView>
__attribute__((noinline, target("avx2,fma"))) void weightKernelFma(
    std::size_t n, const float* __restrict ax, const float* __restrict ay, const float* __restrict az,
    const float* __restrict cx, const float* __restrict cy, const float* __restrict cz, const float* __restrict bx,
    const float* __restrict by, const float* __restrict bz, const float* __restrict sx, const float* __restrict sy,
    const float* __restrict sz, const float* __restrict q, float* __restrict w, WeightConsts k, float ve, float le,
    float qe) {
    for (std::size_t i = 0; i < n; ++i)
        w[i] = weightAt<Pow, true, SameView>(i, ax, ay, az, cx, cy, cz, bx, by, bz, sx, sy, sz, q, k, ve, le, qe);
}
#else
template <bool Pow, bool SameView>
constexpr auto weightKernelFma = weightKernel<Pow>;  // not called: no FMA path in this build
#endif

/// The n packed double xyz points into float x, y, z (element-wise: vectorised in the clones).
QS_SIMD_CLONES void narrowXyz(std::size_t n, const double* __restrict xyz, float* __restrict x, float* __restrict y,
                              float* __restrict z) {
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = float(xyz[3 * i]);
        y[i] = float(xyz[3 * i + 1]);
        z[i] = float(xyz[3 * i + 2]);
    }
}

void computeWeights(const Scanline& line, const std::vector<Vec3>& p, const std::vector<std::size_t>& src,
                    const std::vector<Run>& runs, const WeightParams& wp, const Scanline* prev, const Scanline* next,
                    std::vector<float>& w, WeightBuffers& wb) {
    const std::size_t n = p.size();
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "packed xyz points");
    if (n == line.points.size()) {  // no point dropped: p = the line's points, all finite
        const LineCopy& own = lineCopy(line, wb);
        wb.ownX = own.x.data();
        wb.ownY = own.y.data();
        wb.ownZ = own.z.data();
    } else {
        wb.x.resize(n);
        wb.y.resize(n);
        wb.z.resize(n);
        if (n > 0) narrowXyz(n, p.data()->data(), wb.x.data(), wb.y.data(), wb.z.data());
        wb.ownX = wb.x.data();
        wb.ownY = wb.y.data();
        wb.ownZ = wb.z.data();
    }
    wb.ownCount = n;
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
    if (!quality) std::fill(wb.q.begin(), wb.q.end(), 1.0f);
    else if (n == line.points.size()) std::copy(line.quality.begin(), line.quality.end(), wb.q.begin());  // src[i] = i
    else for (std::size_t i = 0; i < n; ++i) wb.q[i] = line.quality[src[i]];
    const bool havePrev = prev && !prev->points.empty(), haveNext = next && !next->points.empty();
    if (havePrev || haveNext) {  // the first neighbour line assigns s, the second adds to it
        wb.sx.resize(n);
        wb.sy.resize(n);
        wb.sz.resize(n);
        const std::size_t srcCount = line.points.size();
        if (havePrev)
            nearestAlong<true>(wb, lineCopy(*prev, wb), n, srcCount, src.data(), wp.neighbourWindow, -1.0f,
                               wb.sx.data(), wb.sy.data(), wb.sz.data());
        if (haveNext)
            (havePrev ? nearestAlong<false> : nearestAlong<true>)(wb, lineCopy(*next, wb), n, srcCount, src.data(),
                                                                 wp.neighbourWindow, 1.0f, wb.sx.data(),
                                                                 wb.sy.data(), wb.sz.data());
    } else {
        wb.sx.assign(n, 0.0f);
        wb.sy.assign(n, 0.0f);
        wb.sz.assign(n, 0.0f);
    }
    w.resize(n);
    const bool pw = wp.viewExponent != 1.0 || wp.laserExponent != 1.0 || (quality && wp.qualityExponent != 1.0);
    const float ve = float(wp.viewExponent), le = float(wp.laserExponent), qe = float(wp.qualityExponent);
    const float* X = wb.ownX;
    const float* Y = wb.ownY;
    const float* Z = wb.ownZ;
#ifdef QS_HAVE_FMA_PATH
    const bool fma = haveAvx2Fma();
#else
    constexpr bool fma = false;
#endif
    // The camera at the laser origin (neither position nor direction given): v = l.
    const bool same = !wp.cameraPositionMm && !wp.cameraDirection;
    auto kernel = [&](std::size_t cnt, std::size_t ia, std::size_t i, std::size_t ib) {
        const auto fmaKernel = same ? (pw ? weightKernelFma<true, true> : weightKernelFma<false, true>)
                                    : (pw ? weightKernelFma<true, false> : weightKernelFma<false, false>);
        (fma ? fmaKernel : (pw ? weightKernel<true> : weightKernel<false>))(cnt, X + ia, Y + ia, Z + ia, X + i, Y + i, Z + i, X + ib,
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

}  // namespace qs::pre
