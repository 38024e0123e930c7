// LineSmoothing: see LineSmoothing.h.
#include "core/preprocess/LineSmoothing.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#ifdef QS_HAVE_FMA_PATH  // PreprocessCommon.h
#include <immintrin.h>
#endif

namespace qs::pre {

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

/// c += normal part of the weighted mean offset, clipped to tol from the input o. FromInput (the
/// first iteration): the current positions are o itself, so c is written without being read (no
/// copy of o into c needed); else c is updated in place. (One restrict pointer per array: an
/// in-place call with separate in and out pointers would be versioned to a scalar loop.)
template <bool FromInput>
QS_SIMD_CLONES void moveClipped(std::size_t n, float* __restrict cx, float* __restrict cy, float* __restrict cz,
                                const float* __restrict ox, const float* __restrict oy, const float* __restrict oz,
                                const float* __restrict tx, const float* __restrict ty, const float* __restrict tz,
                                const float* __restrict ax, const float* __restrict ay, const float* __restrict az,
                                const float* __restrict as, const float* __restrict aw, float tol) {
    const float tol2 = tol * tol;
    for (std::size_t i = 0; i < n; ++i) {
        const float inv = 1.0f / aw[i];
        const float dx = (FromInput ? ox[i] : cx[i]) + (ax[i] - as[i] * tx[i]) * inv - ox[i];
        const float dy = (FromInput ? oy[i] : cy[i]) + (ay[i] - as[i] * ty[i]) * inv - oy[i];
        const float dz = (FromInput ? oz[i] : cz[i]) + (az[i] - as[i] * tz[i]) * inv - oz[i];
        const float d2 = dx * dx + dy * dy + dz * dz;
        const float f = d2 > tol2 ? tol / std::sqrt(d2) : 1.0f;
        cx[i] = ox[i] + dx * f;
        cy[i] = oy[i] + dy * f;
        cz[i] = oz[i] + dz * f;
    }
}

/// One pair term of the bilateral filter: point c with unit tangent t, partner j at d = j - c,
/// sd = d . t (tangential), d2 = |d|^2, h2 = d2 - sd^2 (normal distance squared), x = sd^2 iS +
/// h2 iR. The weight g(x) = 1 / (1 + x + x^2/2) = 2 / ((1 + x)^2 + 1) is summed as half of it,
/// wj = 1 / (y^2 + 1) with y = 1 + x = sd^2 (iS - iR) + (d2 iR + 1) (the point itself then
/// weighs 1/2: the ratios the move uses are the same). No clamp of h2 at 0 is needed: y >= 1 up
/// to rounding, so wj <= 1/2 always. The same expression as the vector kernels (the FMA one
/// rounds fewer times; docs/preprocess.md, round 7).
struct PairSums {
    float x = 0.0f, y = 0.0f, z = 0.0f, s = 0.0f, w = 0.5f;  // wj d, wj sd and wj; the point itself weighs 1/2
};
inline void addPair(PairSums& a, float cx, float cy, float cz, float jx, float jy, float jz, float tx, float ty,
                    float tz, float iSR, float iR) {
    const float dx = jx - cx, dy = jy - cy, dz = jz - cz;
    const float sd = dx * tx + dy * ty + dz * tz;
    const float d2 = dx * dx + dy * dy + dz * dz;
    const float y = sd * sd * iSR + (d2 * iR + 1.0f);
    const float wj = 1.0f / (y * y + 1.0f);  // g(x) / 2, no libm call
    a.x += wj * dx;
    a.y += wj * dy;
    a.z += wj * dz;
    a.s += wj * sd;
    a.w += wj;
}

/// Window sums of point i of the run [b, e) over the offsets +1, -1, +2, -2, ... +-r that stay
/// inside the run (the run ends; the order is that of the vector kernel).
inline void windowPoint(SmoothBuffers& s, const float* X, const float* Y, const float* Z, std::size_t b,
                        std::size_t e, std::size_t i, std::size_t r, float iSR, float iR) {
    PairSums a;
    const float cx = X[i], cy = Y[i], cz = Z[i], tx = s.tx[i], ty = s.ty[i], tz = s.tz[i];
    for (std::size_t k = 1; k <= r; ++k) {
        if (i + k < e) addPair(a, cx, cy, cz, X[i + k], Y[i + k], Z[i + k], tx, ty, tz, iSR, iR);
        if (i >= b + k) addPair(a, cx, cy, cz, X[i - k], Y[i - k], Z[i - k], tx, ty, tz, iSR, iR);
    }
    s.ax[i] = a.x;
    s.ay[i] = a.y;
    s.az[i] = a.z;
    s.as[i] = a.s;
    s.aw[i] = a.w;
}

#if defined(__GNUC__)
#define QS_SMOOTH_VECTOR 1
/// 8 floats (GCC/Clang vector extension: AVX in the avx2 clone, two SSE halves otherwise).
typedef float V8 __attribute__((vector_size(32)));
// Unaligned loads and stores by memcpy (no V8 in a function signature: that would warn about the
// ABI of the non-AVX clone).
#define QS_LOAD8(v, ptr) std::memcpy(&(v), (ptr), sizeof(V8))
#define QS_STORE8(ptr, v) std::memcpy((ptr), &(v), sizeof(V8))

/// Window sums of the n points c[0, n) whose whole window c[-r, n + r) lies in the run, 8 at a
/// time with the sums in registers (one pass over the window instead of one pass over the line
/// per offset with the sums in memory). Returns how many points were done (a multiple of 8).
QS_SIMD_CLONES std::size_t windowInterior(std::size_t n, std::size_t r, const float* cxp, const float* cyp,
                                          const float* czp, const float* txp, const float* typ, const float* tzp,
                                          float* axp, float* ayp, float* azp, float* asp, float* awp, float iSR,
                                          float iR) {
    const V8 zero = {0, 0, 0, 0, 0, 0, 0, 0};
    const V8 one = zero + 1.0f, half = zero + 0.5f;
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        V8 cx, cy, cz, tx, ty, tz;
        QS_LOAD8(cx, cxp + i);
        QS_LOAD8(cy, cyp + i);
        QS_LOAD8(cz, czp + i);
        QS_LOAD8(tx, txp + i);
        QS_LOAD8(ty, typ + i);
        QS_LOAD8(tz, tzp + i);
        V8 ax = zero, ay = zero, az = zero, as = zero, aw = half;
        auto pair = [&](std::ptrdiff_t off) {  // addPair, 8 points at a time
            V8 jx, jy, jz;
            QS_LOAD8(jx, cxp + std::ptrdiff_t(i) + off);
            QS_LOAD8(jy, cyp + std::ptrdiff_t(i) + off);
            QS_LOAD8(jz, czp + std::ptrdiff_t(i) + off);
            const V8 dx = jx - cx, dy = jy - cy, dz = jz - cz;
            const V8 sd = dx * tx + dy * ty + dz * tz;
            const V8 d2 = dx * dx + dy * dy + dz * dz;
            const V8 y = sd * sd * iSR + (d2 * iR + one);
            const V8 wj = one / (y * y + one);
            ax += wj * dx;
            ay += wj * dy;
            az += wj * dz;
            as += wj * sd;
            aw += wj;
        };
        for (std::size_t k = 1; k <= r; ++k) {
            pair(std::ptrdiff_t(k));
            pair(-std::ptrdiff_t(k));
        }
        QS_STORE8(axp + i, ax);
        QS_STORE8(ayp + i, ay);
        QS_STORE8(azp + i, az);
        QS_STORE8(asp + i, as);
        QS_STORE8(awp + i, aw);
    }
    return i;
}
#undef QS_LOAD8
#undef QS_STORE8
#endif

#ifdef QS_HAVE_FMA_PATH
/// One pair term of windowInteriorFma for 8 points (partners at c_j = c[j .. j + 8)): n = c - c_j
/// (= -d, so that the partner is a memory operand of the subtraction), q = d2 + rho sd^2 with
/// rho = iSR / iR and the tangent pre-scaled by sqrt|rho| (sd' = n . t', q = d2 +- sd'^2), y =
/// q iR + 1 (= sd^2 iSR + d2 iR + 1, the y of addPair), wj = 1 / (y^2 + 1); the sums of wj n
/// (= -sum wj d) and of wj. 17 vector operations per pair (29 in the plain kernel); the tangential
/// sum, sum wj sd = t . sum wj d, is formed once per point afterwards.
/// Masked: only the lanes of mask have this partner (a run end): the partner is loaded only there
/// (no read outside the run) and the pair weight is 0 elsewhere, so those lanes add exact zeros.
template <bool NegRho, bool Masked = false>
__attribute__((always_inline, target("avx2,fma"))) inline void fmaPair(
    const float* cxj, const float* cyj, const float* czj, const __m256& cx, const __m256& cy, const __m256& cz,
    const __m256& tx, const __m256& ty, const __m256& tz, const __m256& vR, const __m256& one, __m256& ax,
    __m256& ay, __m256& az, __m256& aw, __m256i mask = __m256i{}) {
    const __m256 nx = _mm256_sub_ps(cx, Masked ? _mm256_maskload_ps(cxj, mask) : _mm256_loadu_ps(cxj));
    const __m256 ny = _mm256_sub_ps(cy, Masked ? _mm256_maskload_ps(cyj, mask) : _mm256_loadu_ps(cyj));
    const __m256 nz = _mm256_sub_ps(cz, Masked ? _mm256_maskload_ps(czj, mask) : _mm256_loadu_ps(czj));
    const __m256 sd = _mm256_fmadd_ps(nz, tz, _mm256_fmadd_ps(ny, ty, _mm256_mul_ps(nx, tx)));
    const __m256 d2 = _mm256_fmadd_ps(nz, nz, _mm256_fmadd_ps(ny, ny, _mm256_mul_ps(nx, nx)));
    const __m256 q = NegRho ? _mm256_fnmadd_ps(sd, sd, d2) : _mm256_fmadd_ps(sd, sd, d2);
    const __m256 y = _mm256_fmadd_ps(q, vR, one);
    __m256 wj = _mm256_div_ps(one, _mm256_fmadd_ps(y, y, one));
    if (Masked) wj = _mm256_and_ps(wj, _mm256_castsi256_ps(mask));
    ax = _mm256_fmadd_ps(wj, nx, ax);
    ay = _mm256_fmadd_ps(wj, ny, ay);
    az = _mm256_fmadd_ps(wj, nz, az);
    aw = _mm256_add_ps(aw, wj);
    // Keeps the weight sum in a register pair by pair: otherwise GCC sinks these additions to
    // the end of the window and parks every wj on the stack meanwhile (a store per pair).
    asm("" : "+x"(aw));
}

/// windowInterior with AVX2 + FMA (x86-64-v3; chosen at run time when the CPU has both, as
/// target_clones dispatches on one feature only), fused with the move (moveClipped): the window
/// sums stay in registers and each point's new position, the normal part of its weighted mean
/// offset clipped to tol from the input o, goes to out (not to c: the later blocks still read the
/// old positions, Jacobi). R = the window radius as a constant (0: the runtime r), so that the
/// partner offsets are immediate displacements of the loads and the loop over them is unrolled.
/// The same sums and move in another form (fmaPair, fused products): rounds differently from the
/// plain kernels in the last bits (PreprocessReference compares within a tolerance).
/// Edge 1 / 2: one block of 8 points at the start / end of a run, R <= 8 (the block holds the r
/// points with a truncated window): the partners -k of lanes l < k (start) or +k of lanes l > 7 - k
/// (end) lie outside the run and are masked out (fmaPair<., true>); the other lanes get the
/// interior kernel's values (the same operations; the mask only clears absent pairs).
template <int R, bool NegRho, int Edge = 0>
__attribute__((noinline, target("avx2,fma"))) std::size_t windowInteriorFma(
    std::size_t n, std::size_t r, const float* cxp, const float* cyp, const float* czp, const float* txp,
    const float* typ, const float* tzp, const float* oxp, const float* oyp, const float* ozp, float* outx,
    float* outy, float* outz, float tScale, float iR, float tol) {
    const __m256 vR = _mm256_set1_ps(iR), one = _mm256_set1_ps(1.0f), vS = _mm256_set1_ps(tScale);
    const __m256 vTol = _mm256_set1_ps(tol), vTol2 = _mm256_set1_ps(tol * tol);
    const std::ptrdiff_t rr = R > 0 ? R : std::ptrdiff_t(r);
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256 cx = _mm256_loadu_ps(cxp + i), cy = _mm256_loadu_ps(cyp + i), cz = _mm256_loadu_ps(czp + i);
        const __m256 sx = _mm256_mul_ps(_mm256_loadu_ps(txp + i), vS);
        const __m256 sy = _mm256_mul_ps(_mm256_loadu_ps(typ + i), vS);
        const __m256 sz = _mm256_mul_ps(_mm256_loadu_ps(tzp + i), vS);
        __m256 ax = _mm256_setzero_ps(), ay = ax, az = ax, aw = _mm256_set1_ps(0.5f);
        const float* jx = cxp + i;
        const float* jy = cyp + i;
        const float* jz = czp + i;
        const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        for (std::ptrdiff_t k = 1; k <= rr; ++k) {  // the order of windowInterior: +1, -1, +2, -2, ...
            if constexpr (Edge == 2)  // +k exists for lanes l <= 7 - k
                fmaPair<NegRho, true>(jx + k, jy + k, jz + k, cx, cy, cz, sx, sy, sz, vR, one, ax, ay, az, aw,
                                      _mm256_cmpgt_epi32(_mm256_set1_epi32(int(8 - k)), lane));
            else
                fmaPair<NegRho>(jx + k, jy + k, jz + k, cx, cy, cz, sx, sy, sz, vR, one, ax, ay, az, aw);
            if constexpr (Edge == 1)  // -k exists for lanes l >= k
                fmaPair<NegRho, true>(jx - k, jy - k, jz - k, cx, cy, cz, sx, sy, sz, vR, one, ax, ay, az, aw,
                                      _mm256_cmpgt_epi32(lane, _mm256_set1_epi32(int(k - 1))));
            else
                fmaPair<NegRho>(jx - k, jy - k, jz - k, cx, cy, cz, sx, sy, sz, vR, one, ax, ay, az, aw);
        }
        // The sums A = sum wj n = -(sum wj d) = -a. The move m = (a - (t . a) t) / aw (the normal
        // part) = -(A - sA t) / aw with sA = t . A: the signs folded into the fused operations
        // (exact: the same values as negating A first).
        // The tangents loaded again, not kept in registers through the pair loop (which needs
        // them all; the empty asm hides that these are the loads above, or GCC keeps the values
        // and spills the positions instead).
        const float* tqx = txp + i;
        const float* tqy = typ + i;
        const float* tqz = tzp + i;
        asm("" : "+r"(tqx), "+r"(tqy), "+r"(tqz));
        const __m256 tx = _mm256_loadu_ps(tqx), ty = _mm256_loadu_ps(tqy), tz = _mm256_loadu_ps(tqz);
        const __m256 sa = _mm256_fmadd_ps(az, tz, _mm256_fmadd_ps(ay, ty, _mm256_mul_ps(ax, tx)));
        const __m256 inv = _mm256_div_ps(one, aw);
        // d = c + m - o, clipped to tol: out = o + d f, f = tol / |d| where |d| > tol, else 1
        const __m256 ox = _mm256_loadu_ps(oxp + i), oy = _mm256_loadu_ps(oyp + i), oz = _mm256_loadu_ps(ozp + i);
        const __m256 dx = _mm256_sub_ps(_mm256_fnmadd_ps(_mm256_fnmadd_ps(sa, tx, ax), inv, cx), ox);
        const __m256 dy = _mm256_sub_ps(_mm256_fnmadd_ps(_mm256_fnmadd_ps(sa, ty, ay), inv, cy), oy);
        const __m256 dz = _mm256_sub_ps(_mm256_fnmadd_ps(_mm256_fnmadd_ps(sa, tz, az), inv, cz), oz);
        const __m256 d2 = _mm256_fmadd_ps(dz, dz, _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx)));
        const __m256 clip = _mm256_cmp_ps(d2, vTol2, _CMP_GT_OQ);
        // The square root and division only for a block with a clipped point (most blocks have
        // none): they held the divider (vsqrtps ymm ~5 cycles, vdivps ~3.5 here) and the block's
        // tail; f = 1 gives the values of the blend's 1 lanes.
        __m256 f = one;
        if (_mm256_movemask_ps(clip) != 0) f = _mm256_blendv_ps(one, _mm256_div_ps(vTol, _mm256_sqrt_ps(d2)), clip);
        _mm256_storeu_ps(outx + i, _mm256_fmadd_ps(dx, f, ox));
        _mm256_storeu_ps(outy + i, _mm256_fmadd_ps(dy, f, oy));
        _mm256_storeu_ps(outz + i, _mm256_fmadd_ps(dz, f, oz));
    }
    return i;
}

using WindowKernel = std::size_t (*)(std::size_t, std::size_t, const float*, const float*, const float*,
                                     const float*, const float*, const float*, const float*, const float*,
                                     const float*, float*, float*, float*, float, float, float);

/// The FMA kernel for radius r (unrolled up to 10) and the sign of rho.
template <bool NegRho>
WindowKernel fmaKernelFor(std::size_t r) {
    switch (r) {
        case 1: return &windowInteriorFma<1, NegRho>;
        case 2: return &windowInteriorFma<2, NegRho>;
        case 3: return &windowInteriorFma<3, NegRho>;
        case 4: return &windowInteriorFma<4, NegRho>;
        case 5: return &windowInteriorFma<5, NegRho>;
        case 6: return &windowInteriorFma<6, NegRho>;
        case 7: return &windowInteriorFma<7, NegRho>;
        case 8: return &windowInteriorFma<8, NegRho>;
        case 9: return &windowInteriorFma<9, NegRho>;
        case 10: return &windowInteriorFma<10, NegRho>;
        default: return &windowInteriorFma<0, NegRho>;
    }
}

/// The run-end kernels (Edge 1: start, 2: end) for radius r <= 8, else null (point by point).
template <bool NegRho, int Edge>
WindowKernel fmaEdgeKernelFor(std::size_t r) {
    switch (r) {
        case 1: return &windowInteriorFma<1, NegRho, Edge>;
        case 2: return &windowInteriorFma<2, NegRho, Edge>;
        case 3: return &windowInteriorFma<3, NegRho, Edge>;
        case 4: return &windowInteriorFma<4, NegRho, Edge>;
        case 5: return &windowInteriorFma<5, NegRho, Edge>;
        case 6: return &windowInteriorFma<6, NegRho, Edge>;
        case 7: return &windowInteriorFma<7, NegRho, Edge>;
        case 8: return &windowInteriorFma<8, NegRho, Edge>;
        default: return nullptr;
    }
}
#endif

/// Window sums of every point of the run [b, e) (the plain path; the FMA path is windowMovesFma):
/// the interior by the vector kernel, the rest (run ends, remainder) point by point in the same
/// order.
void windowSums(SmoothBuffers& s, const float* X, const float* Y, const float* Z, std::size_t b, std::size_t e,
                std::size_t r, float iSR, float iR) {
    std::size_t lo = b, hi = b;  // [lo, hi): done by the vector kernel
#ifdef QS_SMOOTH_VECTOR
    if (e - b > 2 * r) {
        lo = b + r;
        const std::size_t cnt = e - b - 2 * r;
        {
            auto call = [&](std::size_t at, std::size_t c) {
                return windowInterior(c, r, X + at, Y + at, Z + at, s.tx.data() + at, s.ty.data() + at,
                                      s.tz.data() + at, s.ax.data() + at, s.ay.data() + at, s.az.data() + at,
                                      s.as.data() + at, s.aw.data() + at, iSR, iR);
            };
            hi = lo + call(lo, cnt);
            if (hi < lo + cnt && cnt >= 8) hi = lo + cnt - 8 + call(lo + cnt - 8, 8);  // as above
        }
    }
#endif
    for (std::size_t i = b; i < lo; ++i) windowPoint(s, X, Y, Z, b, e, i, r, iSR, iR);
    for (std::size_t i = hi; i < e; ++i) windowPoint(s, X, Y, Z, b, e, i, r, iSR, iR);
}

#ifdef QS_HAVE_FMA_PATH
/// The move of point i (moveClipped's expression) from the current positions X/Y/Z and its window
/// sums in s, into out (the run ends of windowMovesFma).
inline void movePoint(const SmoothBuffers& s, std::size_t i, const float* X, const float* Y, const float* Z,
                      const float* ox, const float* oy, const float* oz, float* outx, float* outy, float* outz,
                      float tol) {
    const float inv = 1.0f / s.aw[i];
    const float dx = X[i] + (s.ax[i] - s.as[i] * s.tx[i]) * inv - ox[i];
    const float dy = Y[i] + (s.ay[i] - s.as[i] * s.ty[i]) * inv - oy[i];
    const float dz = Z[i] + (s.az[i] - s.as[i] * s.tz[i]) * inv - oz[i];
    const float d2 = dx * dx + dy * dy + dz * dz;
    const float f = d2 > tol * tol ? tol / std::sqrt(d2) : 1.0f;
    outx[i] = ox[i] + dx * f;
    outy[i] = oy[i] + dy * f;
    outz[i] = oz[i] + dz * f;
}

/// One iteration of the run [b, e) with the FMA kernels: the new positions of its points from the
/// current ones X/Y/Z (tangents in s) into out (Jacobi: out is not X). The interior by
/// windowInteriorFma (sums and move in registers), the rest (run ends, remainder) by windowPoint
/// and movePoint.
void windowMovesFma(SmoothBuffers& s, const float* X, const float* Y, const float* Z, const float* ox,
                    const float* oy, const float* oz, float* outx, float* outy, float* outz, std::size_t b,
                    std::size_t e, std::size_t r, float iSR, float iR, float tol) {
    std::size_t lo = b, hi = b;  // [lo, hi): done by the vector kernel
    if (e - b > 2 * r) {
        lo = b + r;
        const std::size_t cnt = e - b - 2 * r;
        // y = sd^2 iSR + d2 iR + 1 = (d2 + rho sd^2) iR + 1, rho = iSR / iR: the tangent scaled
        // by sqrt|rho| (iR > 0 always: rangeSigma is finite).
        const double rho = double(iSR) / double(iR);
        const float tScale = float(std::sqrt(std::fabs(rho)));
        const WindowKernel kernel = rho < 0 ? fmaKernelFor<true>(r) : fmaKernelFor<false>(r);
        auto call = [&](std::size_t at, std::size_t c) {
            return kernel(c, r, X + at, Y + at, Z + at, s.tx.data() + at, s.ty.data() + at, s.tz.data() + at,
                          ox + at, oy + at, oz + at, outx + at, outy + at, outz + at, tScale, iR, tol);
        };
        hi = lo + call(lo, cnt);
        // The remainder (< 8 interior points) as one more block of the last 8 interior points:
        // the kernel writes each point's new position from the old positions alone, so the
        // points done twice get the same values again.
        if (hi < lo + cnt && cnt >= 8) hi = lo + cnt - 8 + call(lo + cnt - 8, 8);
        // The run ends as one masked block each, when the block's other partners lie in the run
        // (e - b > 8 + r) and it holds all r truncated points (r <= 8); the points it shares with
        // the interior get the same values again.
        const WindowKernel first = rho < 0 ? fmaEdgeKernelFor<true, 1>(r) : fmaEdgeKernelFor<false, 1>(r);
        const WindowKernel last = rho < 0 ? fmaEdgeKernelFor<true, 2>(r) : fmaEdgeKernelFor<false, 2>(r);
        if (first && last && e - b > 8 + r && hi == e - r) {
            auto edge = [&](WindowKernel k, std::size_t at) {
                k(8, r, X + at, Y + at, Z + at, s.tx.data() + at, s.ty.data() + at, s.tz.data() + at, ox + at, oy + at,
                  oz + at, outx + at, outy + at, outz + at, tScale, iR, tol);
            };
            edge(first, b);
            edge(last, e - 8);
            return;
        }
    }
    for (std::size_t i = b; i < lo; ++i) {
        windowPoint(s, X, Y, Z, b, e, i, r, iSR, iR);
        movePoint(s, i, X, Y, Z, ox, oy, oz, outx, outy, outz, tol);
    }
    for (std::size_t i = hi; i < e; ++i) {
        windowPoint(s, X, Y, Z, b, e, i, r, iSR, iR);
        movePoint(s, i, X, Y, Z, ox, oy, oz, outx, outy, outz, tol);
    }
}
#endif

/// The n packed double xyz points into the float input o and the current positions c.
QS_SIMD_CLONES void narrowPoints(std::size_t n, const double* __restrict xyz, float* __restrict ox,
                                 float* __restrict oy, float* __restrict oz, float* __restrict cx,
                                 float* __restrict cy, float* __restrict cz) {
    for (std::size_t i = 0; i < n; ++i) {
        ox[i] = cx[i] = float(xyz[3 * i]);
        oy[i] = cy[i] = float(xyz[3 * i + 1]);
        oz[i] = cz[i] = float(xyz[3 * i + 2]);
    }
}

/// p += c - o for the n points (packed double xyz), in double: the bound holds against the float
/// input o, and d is clipped to tol again for the float rounding at the clip; disp[i] = min(|d|, tol).
/// The operations of the Eigen expression it replaces (|d| = sqrt((dx^2 + dy^2) + dz^2)), element-wise
/// without Vec3 temporaries.
QS_SIMD_CLONES void applyMoves(std::size_t n, const float* __restrict cx, const float* __restrict cy,
                               const float* __restrict cz, const float* __restrict ox, const float* __restrict oy,
                               const float* __restrict oz, double tol, double* __restrict xyz,
                               double* __restrict disp) {
    for (std::size_t i = 0; i < n; ++i) {
        const double dx = double(cx[i]) - double(ox[i]), dy = double(cy[i]) - double(oy[i]),
                     dz = double(cz[i]) - double(oz[i]);
        const double dn = std::sqrt((dx * dx + dy * dy) + dz * dz);
        const double f = dn > tol ? tol / dn : 1.0;
        xyz[3 * i] += dx * f;
        xyz[3 * i + 1] += dy * f;
        xyz[3 * i + 2] += dz * f;
        disp[i] = tol < dn ? tol : dn;
    }
}

#ifdef QS_HAVE_FMA_PATH
/// applyMoves with AVX2 (chosen with the FMA kernels; no FMA used: the same operations, the same
/// values), 4 points at a time with the moves transposed to packed xyz (the clone's stores of
/// packed xyz were its cost), returning the largest displacement min(|d|, tol) directly.
__attribute__((noinline, target("avx2,fma"))) double applyMovesAvx2(std::size_t n, const float* cx, const float* cy,
                                                                    const float* cz, const float* ox, const float* oy,
                                                                    const float* oz, double tol, double* xyz) {
    const __m256d vt = _mm256_set1_pd(tol), one = _mm256_set1_pd(1.0);
    __m256d best = _mm256_setzero_pd(), best2 = _mm256_setzero_pd();
    // A block whose every |d|^2 lies below tol^2 (with a margin far above the rounding of tol^2
    // and of the square root) has |d| < tol in every lane: f = 1, no square root or division
    // (vsqrtpd ymm ~8.5 cycles, vdivpd ~4.5 here); its largest |d|^2 is kept instead, and
    // max min(|d|, tol) = min(sqrt(max |d|^2), tol) (sqrt is monotonic): the same values.
    const __m256d below = _mm256_set1_pd(tol * tol * (1 - 1e-9));
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        const __m256d dx = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(cx + i)), _mm256_cvtps_pd(_mm_loadu_ps(ox + i)));
        const __m256d dy = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(cy + i)), _mm256_cvtps_pd(_mm_loadu_ps(oy + i)));
        const __m256d dz = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(cz + i)), _mm256_cvtps_pd(_mm_loadu_ps(oz + i)));
        const __m256d d2 =
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
        __m256d mx = dx, my = dy, mz = dz;  // f = 1: d * 1 = d
        if (_mm256_movemask_pd(_mm256_cmp_pd(d2, below, _CMP_LT_OQ)) != 0xF) {
            const __m256d dn = _mm256_sqrt_pd(d2);
            const __m256d f = _mm256_blendv_pd(one, _mm256_div_pd(vt, dn), _mm256_cmp_pd(dn, vt, _CMP_GT_OQ));
            best = _mm256_max_pd(_mm256_min_pd(vt, dn), best);  // disp = tol < dn ? tol : dn; NaN passed over
            mx = _mm256_mul_pd(dx, f), my = _mm256_mul_pd(dy, f), mz = _mm256_mul_pd(dz, f);
        } else {
            best2 = _mm256_max_pd(d2, best2);  // |d| < tol in every lane: disp = |d|
        }
        // (x0..x3) (y..) (z..) -> x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3
        const __m256d a = _mm256_unpacklo_pd(mx, my);      // x0 y0 | x2 y2
        const __m256d b = _mm256_unpackhi_pd(my, mz);      // y1 z1 | y3 z3
        const __m256d c = _mm256_shuffle_pd(mz, mx, 0xA);  // z0 x1 | z2 x3
        double* q = xyz + 3 * i;
        _mm256_storeu_pd(q, _mm256_add_pd(_mm256_loadu_pd(q), _mm256_permute2f128_pd(a, c, 0x20)));
        _mm256_storeu_pd(q + 4, _mm256_add_pd(_mm256_loadu_pd(q + 4), _mm256_permute2f128_pd(b, a, 0x30)));
        _mm256_storeu_pd(q + 8, _mm256_add_pd(_mm256_loadu_pd(q + 8), _mm256_permute2f128_pd(c, b, 0x31)));
    }
    alignas(32) double b4[4];
    _mm256_store_pd(b4, best);
    double maxD = std::max(std::max(b4[0], b4[1]), std::max(b4[2], b4[3]));
    _mm256_store_pd(b4, best2);
    maxD = std::max(maxD, std::min(tol, std::sqrt(std::max(std::max(b4[0], b4[1]), std::max(b4[2], b4[3])))));
    for (; i < n; ++i) {
        const double dx = double(cx[i]) - double(ox[i]), dy = double(cy[i]) - double(oy[i]),
                     dz = double(cz[i]) - double(oz[i]);
        const double dn = std::sqrt((dx * dx + dy * dy) + dz * dz);
        const double f = dn > tol ? tol / dn : 1.0;
        xyz[3 * i] += dx * f;
        xyz[3 * i + 1] += dy * f;
        xyz[3 * i + 2] += dz * f;
        maxD = std::max(maxD, tol < dn ? tol : dn);
    }
    return maxD;
}
#endif

double smooth(std::vector<Vec3>& p, const std::vector<Run>& runs, const LineSmoothingParams& sp, double spacing,
              SmoothBuffers& s, const float* const* pf) {
    const std::size_t n = p.size();
    s.resize(n);
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "packed xyz points");
    // o: the input positions (read only); the weights step's float copy of the same points when
    // there is one (not copied), else narrowed here. c: the current positions.
    const float* ox = s.ox.data();
    const float* oy = s.oy.data();
    const float* oz = s.oz.data();
    if (n > 0 && pf) {
        ox = pf[0];
        oy = pf[1];
        oz = pf[2];
    } else if (n > 0) {
        narrowPoints(n, p.data()->data(), s.ox.data(), s.oy.data(), s.oz.data(), s.cx.data(), s.cy.data(),
                     s.cz.data());
    }
    const double sigS = std::max(1e-12, sp.radiusPoints * spacing);
    const double sigR = sp.rangeSigmaMm > 0 ? sp.rangeSigmaMm : 2.0 * sp.toleranceMm;
    const double iS = 1.0 / (2 * sigS * sigS), iR = 1.0 / (2 * sigR * sigR);
    const float iSR = float(iS - iR), iRf = float(iR);  // y = 1 + x = sd^2 (iS - iR) + (d2 iR + 1)
    const std::ptrdiff_t r = sp.radiusPoints;
    const float tol = float(sp.toleranceMm);
    bool moved = false;
    auto tangents = [&](const float* X, const float* Y, const float* Z, std::size_t b, std::size_t e) {
        // Unit tangents from the neighbours (one-sided at the run ends).
        interiorTangents(e - b, X + b, Y + b, Z + b, s.tx.data() + b, s.ty.data() + b, s.tz.data() + b);
        for (std::size_t i : {b, e - 1}) {
            const std::size_t ip = std::min(e - 1, i + 1), im = i > b ? i - 1 : b;
            const float x = X[ip] - X[im], y = Y[ip] - Y[im], z = Z[ip] - Z[im];
            const float len = std::sqrt(x * x + y * y + z * z);
            const float inv = len > 0 ? 1.0f / len : 0.0f;
            s.tx[i] = x * inv;
            s.ty[i] = y * inv;
            s.tz[i] = z * inv;
        }
    };
#ifdef QS_HAVE_FMA_PATH
    if (haveAvx2Fma()) {
        // Each iteration reads the current positions (o, then the last iteration's output) and
        // writes the new ones to the other of two buffers (c, c2): the kernel moves the points as
        // it goes, so it must not overwrite positions that later blocks still read.
        const float* X = ox;
        const float* Y = oy;
        const float* Z = oz;
        for (int it = 0; it < sp.iterations; ++it) {
            float* outx = it % 2 == 0 ? s.cx.data() : s.c2x.data();
            float* outy = it % 2 == 0 ? s.cy.data() : s.c2y.data();
            float* outz = it % 2 == 0 ? s.cz.data() : s.c2z.data();
            for (const auto& [b, e] : runs) {
                if (e - b < 3) {  // not moved: the input position
                    for (std::size_t i = b; i < e; ++i) outx[i] = ox[i], outy[i] = oy[i], outz[i] = oz[i];
                    continue;
                }
                tangents(X, Y, Z, b, e);
                windowMovesFma(s, X, Y, Z, ox, oy, oz, outx, outy, outz, b, e, std::size_t(r), iSR, iRf, tol);
                moved = true;
            }
            X = outx;
            Y = outy;
            Z = outz;
        }
        if (!moved) return 0.0;
        return applyMovesAvx2(n, X, Y, Z, ox, oy, oz, sp.toleranceMm, p.data()->data());
    }
#endif
    for (int it = 0; it < sp.iterations; ++it) {
        // The current positions: o in the first iteration (c is written by its moves), then c.
        const float* X = it == 0 ? ox : s.cx.data();
        const float* Y = it == 0 ? oy : s.cy.data();
        const float* Z = it == 0 ? oz : s.cz.data();
        for (const auto& [b, e] : runs) {
            if (e - b < 3) {  // not moved: c = o
                if (it == 0)
                    for (std::size_t i = b; i < e; ++i) s.cx[i] = ox[i], s.cy[i] = oy[i], s.cz[i] = oz[i];
                continue;
            }
            tangents(X, Y, Z, b, e);
            windowSums(s, X, Y, Z, b, e, std::size_t(r), iSR, iRf);
        }
        // Move along the normal component of the weighted mean offset, clipped to the
        // tolerance from the input position. Jacobi update: the window loops above used the old
        // positions of every point.
        for (const auto& [b, e] : runs) {
            if (e - b < 3) continue;
            (it == 0 ? moveClipped<true> : moveClipped<false>)(
                e - b, s.cx.data() + b, s.cy.data() + b, s.cz.data() + b, ox + b, oy + b, oz + b, s.tx.data() + b,
                s.ty.data() + b, s.tz.data() + b, s.ax.data() + b, s.ay.data() + b, s.az.data() + b, s.as.data() + b,
                s.aw.data() + b, tol);
            moved = true;
        }
    }
    if (!moved) return 0.0;
    s.disp.resize(n);
    applyMoves(n, s.cx.data(), s.cy.data(), s.cz.data(), ox, oy, oz, sp.toleranceMm, p.data()->data(), s.disp.data());
    double maxD = 0;
    for (std::size_t i = 0; i < n; ++i) maxD = std::max(maxD, s.disp[i]);
    return maxD;
}

}  // namespace qs::pre
