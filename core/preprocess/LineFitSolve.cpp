// LineFitSolve: the least-squares cubic fit of a run for LineResampling (basis values, normal
// equations per span, banded Cholesky, span polynomials, the AVX2 + FMA kernels); see
// LineResampling.h ("fit kernels"). Split from LineResampling.cpp, which keeps fitRun's rounds.
#include "core/preprocess/LineResampling.h"

#include "core/preprocess/PreprocessSimd.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>

#ifdef QS_HAVE_FMA_PATH  // PreprocessCommon.h
#include <immintrin.h>
#endif

namespace qs::pre {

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



/// The knots and the reciprocals of the six knot differences that A2.2 divides by for degree 3,
/// of one span s: the divisor right[r+1] + left[j-r] = (U[s+r+1] - u) + (u - U[s+1-j+r]) is
/// the knot difference U[s+r+1] - U[s+1-j+r], the same for every point of the span (> 0: the
/// span holds points, so U[s] < U[s+1]). Dividing by it point by point (six divisions per point)
/// was the cost of the basis evaluation; per span it is six divisions in all. The products by
/// the reciprocals differ from the quotients in the last bit (docs/preprocess.md, round 7).
struct SpanKnots {
    double um2, um1, u0, up1, up2, up3;  // U[s + o], o = -2 .. 3
    double r11, r21, r22, r31, r32, r33;  // 1 / (U[s+r+1] - U[s+1-j+r]) for (j, r+1)
    SpanKnots(const double* U, int s) {
        um2 = U[s - 2], um1 = U[s - 1], u0 = U[s], up1 = U[s + 1], up2 = U[s + 2], up3 = U[s + 3];
        r11 = 1.0 / (up1 - u0);
        r21 = 1.0 / (up1 - um1);
        r22 = 1.0 / (up2 - u0);
        r31 = 1.0 / (up1 - um2);
        r32 = 1.0 / (up2 - um1);
        r33 = 1.0 / (up3 - u0);
    }
};

/// The four basis values N_{s-3..s,3}(x) of one point of the span (A2.2 unrolled for degree 3,
/// the divisions replaced by the span's reciprocals). T = double or a vector of doubles: the
/// same operations lane by lane.
template <typename T>
inline void basisKnots(const SpanKnots& k, const T& x, T& n0, T& n1, T& n2, T& n3) {
    const T left1 = x - k.u0, right1 = k.up1 - x;
    const T left2 = x - k.um1, right2 = k.up2 - x;
    const T left3 = x - k.um2, right3 = k.up3 - x;
    T tmp, saved;
    // j = 1 (N[0] = 1)
    tmp = T{} + k.r11;
    n0 = right1 * tmp;
    n1 = left1 * tmp;
    // j = 2
    tmp = n0 * k.r21;
    n0 = right1 * tmp;
    saved = left2 * tmp;
    tmp = n1 * k.r22;
    n1 = saved + right2 * tmp;
    n2 = left1 * tmp;
    // j = 3
    tmp = n0 * k.r31;
    n0 = right1 * tmp;
    saved = left3 * tmp;
    tmp = n1 * k.r32;
    n1 = saved + right2 * tmp;
    saved = left2 * tmp;
    tmp = n2 * k.r33;
    n2 = saved + right3 * tmp;
    n3 = left1 * tmp;
}

/// Basis values of the cnt points u[0, cnt) of span s (knots U) into N (4 per point), 4 points
/// at a time with the knots and reciprocals broadcast (no gathers), the rest one by one.
QS_SIMD_CLONES void basisSpan(std::size_t cnt, const double* __restrict u, const double* __restrict U, int s,
                              double* __restrict N) {
    const SpanKnots k(U, s);
    std::size_t i = 0;
#if defined(__GNUC__)
    typedef double V4 __attribute__((vector_size(32)));
    typedef long long I4 __attribute__((vector_size(32)));
    for (; i + 4 <= cnt; i += 4) {
        V4 x, n0, n1, n2, n3;
        std::memcpy(&x, u + i, sizeof(V4));
        basisKnots(k, x, n0, n1, n2, n3);
        // 4 x 4 transpose: lanes = points -> N[4 (i + l) + r]
#if defined(__clang__)
        const V4 t0 = __builtin_shufflevector(n0, n1, 0, 4, 2, 6), t1 = __builtin_shufflevector(n0, n1, 1, 5, 3, 7);
        const V4 t2 = __builtin_shufflevector(n2, n3, 0, 4, 2, 6), t3 = __builtin_shufflevector(n2, n3, 1, 5, 3, 7);
        const V4 p0 = __builtin_shufflevector(t0, t2, 0, 1, 4, 5), p1 = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
        const V4 p2 = __builtin_shufflevector(t0, t2, 2, 3, 6, 7), p3 = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
#else
        const V4 t0 = __builtin_shuffle(n0, n1, I4{0, 4, 2, 6}), t1 = __builtin_shuffle(n0, n1, I4{1, 5, 3, 7});
        const V4 t2 = __builtin_shuffle(n2, n3, I4{0, 4, 2, 6}), t3 = __builtin_shuffle(n2, n3, I4{1, 5, 3, 7});
        const V4 p0 = __builtin_shuffle(t0, t2, I4{0, 1, 4, 5}), p1 = __builtin_shuffle(t1, t3, I4{0, 1, 4, 5});
        const V4 p2 = __builtin_shuffle(t0, t2, I4{2, 3, 6, 7}), p3 = __builtin_shuffle(t1, t3, I4{2, 3, 6, 7});
#endif
        std::memcpy(N + 4 * i, &p0, sizeof(V4));
        std::memcpy(N + 4 * i + 4, &p1, sizeof(V4));
        std::memcpy(N + 4 * i + 8, &p2, sizeof(V4));
        std::memcpy(N + 4 * i + 12, &p3, sizeof(V4));
    }
#endif
    for (; i < cnt; ++i) basisKnots(k, u[i], N[4 * i], N[4 * i + 1], N[4 * i + 2], N[4 * i + 3]);
}

/// Spans and basis values of all points (u sorted: one forward pass over the knots, the points
/// of a span consecutive, the end of each found by binary search). span[i] per point only when
/// the plain kernels run (!fma: the basis values per point here; else spanFitFma computes them).
void evalBasis(FitBuffers& f, std::size_t m, int nPoles, bool fma) {
    f.spanRuns.clear();
    const bool perPoint = !fma;
    if (perPoint) {
        f.span.resize(m);
        f.N.resize(4 * m);
    }
    int s = kDeg;
    const double* u = f.u.data();
    std::size_t nOff = 0;
    for (std::size_t i = 0; i < m;) {
        while (s < nPoles - 1 && u[i] >= f.U[std::size_t(s + 1)]) ++s;
        // the points [i, i1) of span s: up to the first u >= U[s+1] (the last span takes the rest)
        const std::size_t i1 = s < nPoles - 1
                                   ? std::size_t(std::lower_bound(u + i + 1, u + m, f.U[std::size_t(s + 1)]) - u)
                                   : m;
        if (perPoint) {
            for (std::size_t k = i; k < i1; ++k) f.span[k] = s;
            basisSpan(i1 - i, u + i, f.U.data(), s, f.N.data() + 4 * i);
            f.spanRuns.push_back({s, i, i1, 4 * i});
        } else {  // spanFitFma computes the basis values, blocked: 16 doubles per 4 points
            f.spanRuns.push_back({s, i, i1, nOff});
            nOff += 16 * ((i1 - i + 3) / 4);
        }
        i = i1;
    }
    if (fma && f.N.size() < nOff) {  // grown only (a resize down and up again zero-fills the tail)
        f.N.resize(nOff);
        f.Wn.resize(nOff);
    }
}

/// The sums of one span's points into its 10 matrix entries a[r][k] (k <= r) and 4 right-hand
/// sides: a[r][k] += (w N_r) N_{r-k}, r* += (w N_r) p*, point by point in order, as in the
/// scalar loop, with the 4 rows r in the 4 lanes of a vector (diagonal k of the matrix in one
/// vector, lanes r < k unused), so that the 22 sums stay in 7 registers. Each lane does the same
/// operations in the same order as the scalar code: bit-identical.
QS_SIMD_CLONES void spanSums(std::size_t cnt, const double* __restrict N, const Vec3* __restrict p,
                             const float* __restrict w, double (*a)[kDeg + 1], double* rx, double* ry,
                             double* rz) {
#if defined(__GNUC__)
    typedef double V4 __attribute__((vector_size(32)));
    typedef long long I4 __attribute__((vector_size(32)));
    const V4 zero = {0, 0, 0, 0};
    V4 d0 = {a[0][0], a[1][0], a[2][0], a[3][0]};
    V4 d1 = {0, a[1][1], a[2][1], a[3][1]};
    V4 d2 = {0, 0, a[2][2], a[3][2]};
    V4 d3 = {0, 0, 0, a[3][3]};
    V4 vx = {rx[0], rx[1], rx[2], rx[3]}, vy = {ry[0], ry[1], ry[2], ry[3]}, vz = {rz[0], rz[1], rz[2], rz[3]};
    for (std::size_t i = 0; i < cnt; ++i) {
        V4 n;
        std::memcpy(&n, N + 4 * i, sizeof(V4));
#if defined(__clang__)
        const V4 n1 = __builtin_shufflevector(zero, n, 0, 4, 5, 6);
        const V4 n2 = __builtin_shufflevector(zero, n, 0, 1, 4, 5);
        const V4 n3 = __builtin_shufflevector(zero, n, 0, 1, 2, 4);
#else
        const V4 n1 = __builtin_shuffle(zero, n, I4{0, 4, 5, 6});
        const V4 n2 = __builtin_shuffle(zero, n, I4{0, 1, 4, 5});
        const V4 n3 = __builtin_shuffle(zero, n, I4{0, 1, 2, 4});
#endif
        const double wi = w ? std::max(0.05, double(w[i])) : 1.0;
        const V4 wa = wi * n;
        const double px = p[i].x(), py = p[i].y(), pz = p[i].z();
        vx += wa * px;
        vy += wa * py;
        vz += wa * pz;
        d0 += wa * n;
        d1 += wa * n1;
        d2 += wa * n2;
        d3 += wa * n3;
    }
    for (int r = 0; r <= kDeg; ++r) {
        rx[r] = vx[r];
        ry[r] = vy[r];
        rz[r] = vz[r];
        a[r][0] = d0[r];
        if (r >= 1) a[r][1] = d1[r];
        if (r >= 2) a[r][2] = d2[r];
        if (r >= 3) a[r][3] = d3[r];
    }
#else
    for (std::size_t i = 0; i < cnt; ++i) {
        const double* Ni = N + 4 * i;
        const double wi = w ? std::max(0.05, double(w[i])) : 1.0;
        const double px = p[i].x(), py = p[i].y(), pz = p[i].z();
        for (int r = 0; r <= kDeg; ++r) {
            const double wa = wi * Ni[r];
            rx[r] += wa * px;
            ry[r] += wa * py;
            rz[r] += wa * pz;
            for (int b = 0; b <= r; ++b) a[r][r - b] += wa * Ni[b];
        }
    }
#endif
}


#ifdef QS_HAVE_FMA_PATH
/// The lane sums of a, b, c, d in the lanes of one vector (two horizontal adds, two lane
/// permutes, one add).
__attribute__((always_inline, target("avx2,fma"))) inline __m256d lanes4(__m256d a, __m256d b, __m256d c, __m256d d) {
    const __m256d h0 = _mm256_hadd_pd(a, b), h1 = _mm256_hadd_pd(c, d);
    return _mm256_add_pd(_mm256_permute2f128_pd(h0, h1, 0x20), _mm256_permute2f128_pd(h0, h1, 0x31));
}

/// The chord-length parameters of the m packed points before normalisation: u[0] = 0, u[i] =
/// u[i-1] + |p[i] - p[i-1]| (AVX2): the segment lengths 4 at a time as segmentLengthsAvx2<true>
/// (the same values), their running sum by a prefix sum in the lanes plus the carry of the block
/// before (each block's sums formed as a tree, not one by one: u differs in the last bits; the
/// resampling's reference tolerance), in one pass (no lengths buffer, no scalar running sum).
__attribute__((noinline, target("avx2,fma"))) void chordParamsAvx2(std::size_t m, const double* xyz, double* u) {
    u[0] = 0.0;
    const std::size_t n = m - 1;  // segments
    std::size_t i = 0;
    if (n >= 8) {
        const __m256d zero = _mm256_setzero_pd();
        __m256d carry = zero;
        __m256d x, y, z;
        loadXyz4(xyz, x, y, z);
        for (; i + 8 <= n + 1; i += 4) {  // points i .. i + 7 exist
            __m256d nx, ny, nz;
            loadXyz4(xyz + 3 * (i + 4), nx, ny, nz);
            const __m256d dx = _mm256_sub_pd(shiftIn(x, nx), x), dy = _mm256_sub_pd(shiftIn(y, ny), y),
                          dz = _mm256_sub_pd(shiftIn(z, nz), z);
            const __m256d len = _mm256_sqrt_pd(
                _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)));
            // (l0, l0 + l1, l1 + l2, l2 + l3), then + (0, 0, l0, l0 + l1), then + the carry
            __m256d sum = _mm256_add_pd(len, _mm256_blend_pd(_mm256_permute4x64_pd(len, 0x90), zero, 0x1));
            sum = _mm256_add_pd(sum, _mm256_permute2f128_pd(sum, sum, 0x08));
            sum = _mm256_add_pd(sum, carry);
            _mm256_storeu_pd(u + i + 1, sum);
            carry = _mm256_permute4x64_pd(sum, 0xFF);
            x = nx;
            y = ny;
            z = nz;
        }
    }
    for (; i < n; ++i) {
        const double dx = xyz[3 * i + 3] - xyz[3 * i], dy = xyz[3 * i + 4] - xyz[3 * i + 1],
                     dz = xyz[3 * i + 5] - xyz[3 * i + 2];
        u[i + 1] = u[i] + std::sqrt((dx * dx + dy * dy) + dz * dz);
    }
}

/// Lane masks: kLaneMask[c] keeps the first c of 4 lanes.
alignas(32) constexpr long long kLaneMask[5][4] = {{0, 0, 0, 0}, {-1, 0, 0, 0}, {-1, -1, 0, 0}, {-1, -1, -1, 0}, {-1, -1, -1, -1}};

/// The inputs of one block of 4 points [i, i + 4) of a span of cnt points, avail >= cnt points
/// readable from the span's start: parameters, packed points and fit weights (max(0.05, w), 1
/// without w). The lanes past the span (a partial last block) get weight 0 (they add exact
/// zeros); they are read in place when the run has the points, else (the run's end) the block is
/// padded with its last point. The block's parameters and points are returned in pu / pp (the
/// caller's locals: as members they were stored to and reloaded from the stack on every block).
struct FitBlock {
    alignas(32) double u[4], p[12];
    __attribute__((always_inline, target("avx2,fma"))) __m256d load(std::size_t cnt, std::size_t avail, std::size_t i,
                                                                   const double* uu, const Vec3* pts,
                                                                   const float* wts, const double*& pu,
                                                                   const double*& pp) {
        if (i + 4 <= cnt) {  // a full block (all but a span's last): in place, no masks
            pu = uu + i;
            pp = pts[i].data();
            if (!wts) return _mm256_set1_pd(1.0);
            return _mm256_max_pd(_mm256_cvtps_pd(_mm_loadu_ps(wts + i)), _mm256_set1_pd(0.05));
        }
        const std::size_t c = std::min<std::size_t>(4, cnt - i);
        if (i + 4 <= avail) {
            pu = uu + i;
            pp = pts[i].data();
        } else {
            for (std::size_t l = 0; l < 4; ++l) {
                const std::size_t j = i + std::min(l, c - 1);
                u[l] = uu[j];
                for (int d = 0; d < 3; ++d) p[3 * l + std::size_t(d)] = pts[j][d];
            }
            pu = u;
            pp = p;
        }
        __m256d wv = _mm256_set1_pd(1.0);
        if (wts) {
            __m128 w4;
            if (i + 4 <= avail) {
                w4 = _mm_loadu_ps(wts + i);
            } else {
                alignas(16) float wb[4];
                for (std::size_t l = 0; l < 4; ++l) wb[l] = wts[i + std::min(l, c - 1)];
                w4 = _mm_load_ps(wb);
            }
            wv = _mm256_max_pd(_mm256_cvtps_pd(w4), _mm256_set1_pd(0.05));
        }
        if (c < 4) wv = _mm256_and_pd(wv, _mm256_load_pd(reinterpret_cast<const double*>(kLaneMask[c])));
        return wv;
    }
};

/// Basis values and normal-equation sums of the cnt points of span s, AVX2 + FMA, 4 points in the
/// lanes (chosen at run time; the plain path is basisSpan + spanSums): the basis values as
/// basisSpan (the same operations), stored blocked (Nb: per block of 4 points n0[4] n1[4] n2[4]
/// n3[4], for spanDeviationsBlockedFma), then the matrix entries L(s-3+r, s-3+r-k) += sum w N_r N_{r-k}
/// (A, diagonal k at A + k S) and the right-hand sides (R: x, y, z at R, R + S, R + 2 S) += sum w N_r p*
/// summed per lane and the lanes added at the end (lanes4) (another order than spanSums: rounds
/// differently in the last bits; PreprocessReference compares the resampling within a bound).
/// Two loops (the matrix, then the right-hand sides from the stored w N) so that the sums stay in
/// registers. Wb: scratch of the same size as the span's Nb.
__attribute__((noinline, target("avx2,fma"))) void spanFitFma(std::size_t cnt, std::size_t avail, const double* u,
                                                              const double* U, int s, const Vec3* p, const float* w,
                                                              double* Nb, double* Wb, double* A, std::size_t S,
                                                              double* R) {
    const SpanKnots kn(U, s);
    typedef double V4 __attribute__((vector_size(32)));
    __m256d a00 = _mm256_setzero_pd(), a10 = a00, a11 = a00, a20 = a00, a21 = a00, a22 = a00, a30 = a00,
            a31 = a00, a32 = a00, a33 = a00;
    FitBlock blk;
    const double* pu;  // the block's parameters and points (in place, or blk's padded copy)
    const double* pp;
    for (std::size_t i = 0; i < cnt; i += 4) {
        const __m256d wv = blk.load(cnt, avail, i, u, p, w, pu, pp);
        V4 x, v0, v1, v2, v3;
        std::memcpy(&x, pu, sizeof(V4));
        basisKnots(kn, x, v0, v1, v2, v3);
        const __m256d n0 = __m256d(v0), n1 = __m256d(v1), n2 = __m256d(v2), n3 = __m256d(v3);
        double* nb = Nb + 4 * i;
        _mm256_storeu_pd(nb, n0);
        _mm256_storeu_pd(nb + 4, n1);
        _mm256_storeu_pd(nb + 8, n2);
        _mm256_storeu_pd(nb + 12, n3);
        const __m256d w0 = _mm256_mul_pd(wv, n0), w1 = _mm256_mul_pd(wv, n1), w2 = _mm256_mul_pd(wv, n2),
                      w3 = _mm256_mul_pd(wv, n3);
        double* wb = Wb + 4 * i;
        _mm256_storeu_pd(wb, w0);
        _mm256_storeu_pd(wb + 4, w1);
        _mm256_storeu_pd(wb + 8, w2);
        _mm256_storeu_pd(wb + 12, w3);
        a00 = _mm256_fmadd_pd(w0, n0, a00);
        a10 = _mm256_fmadd_pd(w1, n1, a10);
        a11 = _mm256_fmadd_pd(w1, n0, a11);
        a20 = _mm256_fmadd_pd(w2, n2, a20);
        a21 = _mm256_fmadd_pd(w2, n1, a21);
        a22 = _mm256_fmadd_pd(w2, n0, a22);
        a30 = _mm256_fmadd_pd(w3, n3, a30);
        a31 = _mm256_fmadd_pd(w3, n2, a31);
        a32 = _mm256_fmadd_pd(w3, n1, a32);
        a33 = _mm256_fmadd_pd(w3, n0, a33);
    }
    // Rows s-3 .. s: diagonal k of the matrix at A + k S (L(i, i-k) = A[k S + i]).
    const std::size_t r0 = std::size_t(s - kDeg);
    const __m256d zero = _mm256_setzero_pd();
    double* d0 = A + r0;
    _mm256_storeu_pd(d0, _mm256_add_pd(_mm256_loadu_pd(d0), lanes4(a00, a10, a20, a30)));
    double* d1 = A + S + r0 + 1;  // rows s-2 .. s (+ 0 into the padding row s + 1)
    _mm256_storeu_pd(d1, _mm256_add_pd(_mm256_loadu_pd(d1), lanes4(a11, a21, a31, zero)));
    alignas(32) double g[4];
    _mm256_store_pd(g, lanes4(a22, a32, a33, zero));
    A[2 * S + r0 + 2] += g[0];
    A[2 * S + r0 + 3] += g[1];
    A[3 * S + r0 + 3] += g[2];
    __m256d x0 = _mm256_setzero_pd(), x1 = x0, x2 = x0, x3 = x0, y0 = x0, y1 = x0, y2 = x0, y3 = x0, z0 = x0,
            z1 = x0, z2 = x0, z3 = x0;
    for (std::size_t i = 0; i < cnt; i += 4) {
        blk.load(cnt, avail, i, u, p, nullptr, pu, pp);
        __m256d px, py, pz;
        loadXyz4(pp, px, py, pz);
        const double* wb = Wb + 4 * i;
        const __m256d w0 = _mm256_loadu_pd(wb), w1 = _mm256_loadu_pd(wb + 4), w2 = _mm256_loadu_pd(wb + 8),
                      w3 = _mm256_loadu_pd(wb + 12);
        x0 = _mm256_fmadd_pd(w0, px, x0);
        x1 = _mm256_fmadd_pd(w1, px, x1);
        x2 = _mm256_fmadd_pd(w2, px, x2);
        x3 = _mm256_fmadd_pd(w3, px, x3);
        y0 = _mm256_fmadd_pd(w0, py, y0);
        y1 = _mm256_fmadd_pd(w1, py, y1);
        y2 = _mm256_fmadd_pd(w2, py, y2);
        y3 = _mm256_fmadd_pd(w3, py, y3);
        z0 = _mm256_fmadd_pd(w0, pz, z0);
        z1 = _mm256_fmadd_pd(w1, pz, z1);
        z2 = _mm256_fmadd_pd(w2, pz, z2);
        z3 = _mm256_fmadd_pd(w3, pz, z3);
    }
    double* rx = R + r0;  // the right-hand sides of x, y, z at R, R + S, R + 2 S
    _mm256_storeu_pd(rx, _mm256_add_pd(_mm256_loadu_pd(rx), lanes4(x0, x1, x2, x3)));
    _mm256_storeu_pd(rx + S, _mm256_add_pd(_mm256_loadu_pd(rx + S), lanes4(y0, y1, y2, y3)));
    _mm256_storeu_pd(rx + 2 * S, _mm256_add_pd(_mm256_loadu_pd(rx + 2 * S), lanes4(z0, z1, z2, z3)));
}

/// The largest squared deviation |c_i - p_i|^2 of the cnt points of one span from the curve (AVX2
/// + FMA): the basis values blocked as spanFitFma stores them, the span's 4 poles P (12 doubles)
/// broadcast, 4 points at a time; c = n0 P0, then + n1 P1, + n2 P2, + n3 P3 fused, d2 = (dx^2 +
/// dy^2) + dz^2 (the order of the Eigen expression of the plain kernel, products fused); the padded lanes of a partial block count 0.
/// A NaN d2 is passed over, as by std::max(m, d2).
__attribute__((noinline, target("avx2,fma"))) double spanDeviationsBlockedFma(std::size_t cnt, std::size_t avail,
                                                                             const double* Nb,
                                                                             const double* P, const double* u,
                                                                             const Vec3* p) {
    __m256d mx = _mm256_setzero_pd();
    FitBlock blk;
    const double* pu;
    const double* pp;
    for (std::size_t i = 0; i < cnt; i += 4) {
        blk.load(cnt, avail, i, u, p, nullptr, pu, pp);
        const double* nb = Nb + 4 * i;
        const __m256d n0 = _mm256_loadu_pd(nb), n1 = _mm256_loadu_pd(nb + 4), n2 = _mm256_loadu_pd(nb + 8),
                      n3 = _mm256_loadu_pd(nb + 12);
        __m256d q[3];
        loadXyz4(pp, q[0], q[1], q[2]);
        __m256d dc[3];
        for (int c = 0; c < 3; ++c) {
            __m256d v = _mm256_mul_pd(n0, _mm256_broadcast_sd(P + c));
            v = _mm256_fmadd_pd(n1, _mm256_broadcast_sd(P + 3 + c), v);
            v = _mm256_fmadd_pd(n2, _mm256_broadcast_sd(P + 6 + c), v);
            v = _mm256_fmadd_pd(n3, _mm256_broadcast_sd(P + 9 + c), v);
            dc[c] = _mm256_sub_pd(v, q[c]);
        }
        __m256d dd = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dc[0], dc[0]), _mm256_mul_pd(dc[1], dc[1])),
                                   _mm256_mul_pd(dc[2], dc[2]));
        if (cnt - i < 4)  // the lanes past the span: 0
            dd = _mm256_and_pd(dd, _mm256_load_pd(reinterpret_cast<const double*>(kLaneMask[cnt - i])));
        mx = _mm256_max_pd(dd, mx);  // mx where dd is NaN
    }
    alignas(32) double m4[4];
    _mm256_store_pd(m4, mx);
    return std::max(std::max(m4[0], m4[1]), std::max(m4[2], m4[3]));
}
#endif

/// Weighted least squares with a tiny second-difference penalty (keeps empty spans well posed);
/// the normal matrix is banded (half-bandwidth = degree): banded Cholesky, O(poles). Storage by
/// diagonals: entry (i, i-k) at A[k S + i], S = n + 4 (padded, so that a span's rows are one
/// vector); the right-hand sides (then the solution) of x, y, z at R, R + S, R + 2 S.
void solveFit(FitBuffers& f, const Vec3* p, const float* w, bool fma) {
    (void)fma;  // without QS_HAVE_FMA_PATH only the plain kernels exist
    const int n = int(f.U.size()) - kDeg - 1;
    const std::size_t S = std::size_t(n) + 4;
    f.A.assign(4 * S, 0.0);
    f.R.assign(3 * S, 0.0);
    double* A = f.A.data();
    double* R = f.R.data();
    auto L = [&](int i, int k) -> double& { return A[std::size_t(k) * S + std::size_t(i)]; };
    // The points of one span add to the same 10 matrix and 4 right-hand-side entries: they are
    // summed in registers over the span (spanSums: 4 rows per vector, loaded at its first point and
    // stored after its last; spanFitFma: per lane, the lanes added at the end).
    for (const SpanRun& sr : f.spanRuns) {  // the points [i0, i1) of span s (evalBasis)
        const int s = sr.span;
        const std::size_t i0 = sr.begin, i1 = sr.end;
#ifdef QS_HAVE_FMA_PATH
        if (fma) {  // the basis values too (blocked at nOff; evalBasis only found the spans)
            spanFitFma(i1 - i0, f.spanRuns.back().end - i0, f.u.data() + i0, f.U.data(), s, p + i0,
                       w ? w + i0 : nullptr, f.N.data() + sr.nOff, f.Wn.data() + sr.nOff, A, S, R);
            continue;
        }
#endif
        double a[kDeg + 1][kDeg + 1];  // a[r][k] = L(s - 3 + r, s - 3 + r - k), k <= r
        double rx[kDeg + 1], ry[kDeg + 1], rz[kDeg + 1];
        for (int r = 0; r <= kDeg; ++r) {
            const int row = s - kDeg + r;
            for (int k = 0; k <= r; ++k) a[r][k] = L(row, k);
            rx[r] = R[std::size_t(row)];
            ry[r] = R[S + std::size_t(row)];
            rz[r] = R[2 * S + std::size_t(row)];
        }
        spanSums(i1 - i0, f.N.data() + 4 * i0, p + i0, w ? w + i0 : nullptr, a, rx, ry, rz);
        for (int r = 0; r <= kDeg; ++r) {
            const int row = s - kDeg + r;
            for (int k = 0; k <= r; ++k) L(row, k) = a[r][k];
            R[std::size_t(row)] = rx[r];
            R[S + std::size_t(row)] = ry[r];
            R[2 * S + std::size_t(row)] = rz[r];
        }
    }
    double* D0 = A;
    double* D1 = A + S;
    double* D2 = A + 2 * S;
    double* D3 = A + 3 * S;
    double tr = 0;
    for (int i = 0; i < n; ++i) tr += D0[i];
    const double lam = 1e-7 * tr / n;
    // lam (P_i - 2 P_i+1 + P_i+2)^2 for every i, entry by entry in the order of the loop over i
    // (lam c_a c_b with c = 1, -2, 1: exact multiples of lam).
    const double l1 = lam * 1 * 1, l2 = lam * -2 * 1, l4 = lam * -2 * -2;
    for (int i = 0; i + 2 < n; ++i) {
        D0[i] += l1;
        D1[i + 1] += l2;
        D0[i + 1] += l4;
        D2[i + 2] += l1;
        D1[i + 2] += l2;
        D0[i + 2] += l1;
    }
    const double eps = 1e-12 * tr / n;
    for (int i = 0; i < n; ++i) D0[i] += eps;
    // Cholesky L L^T in place (L(i, i-k) at D_k[i]); rows from 3 on unrolled (the first three
    // have fewer entries), the same operations in the same order.
    for (int i = 0; i < std::min(n, kDeg); ++i) {
        for (int j = 0; j <= i; ++j) {
            double sum = L(i, i - j);
            for (int k = 0; k < j; ++k) sum -= L(i, i - k) * L(j, j - k);
            if (i == j) L(i, 0) = std::sqrt(std::max(sum, 1e-300));
            else L(i, i - j) = sum / L(j, 0);
        }
    }
    for (int i = kDeg; i < n; ++i) {
        const double l3 = D3[i] / D0[i - 3];
        const double l2i = (D2[i] - l3 * D1[i - 2]) / D0[i - 2];
        const double l1i = ((D1[i] - l3 * D2[i - 1]) - l2i * D1[i - 1]) / D0[i - 1];
        D3[i] = l3;
        D2[i] = l2i;
        D1[i] = l1i;
        D0[i] = std::sqrt(std::max(((D0[i] - l3 * l3) - l2i * l2i) - l1i * l1i, 1e-300));
    }
    // L y = r, then L^T x = y, per coordinate.
    // The rows with all three neighbours unrolled (k ascending, as in the loops for the others).
    // The three coordinates row by row in one loop (each its own operations in its own order, so
    // the same values as one coordinate after the other): their dependency chains (a division per
    // row waiting on the row before) then overlap instead of running one after the other.
    double* const X = R;
    double* const Y = R + S;
    double* const Z = R + 2 * S;
    for (int i = 0; i < std::min(n, kDeg); ++i)
        for (double* x : {X, Y, Z}) {
            double sum = x[i];
            for (int k = 0; k < i; ++k) sum -= L(i, i - k) * x[k];
            x[i] = sum / D0[i];
        }
    for (int i = kDeg; i < n; ++i) {
        const double d3 = D3[i], d2 = D2[i], d1 = D1[i], d0 = D0[i];
        X[i] = (((X[i] - d3 * X[i - 3]) - d2 * X[i - 2]) - d1 * X[i - 1]) / d0;
        Y[i] = (((Y[i] - d3 * Y[i - 3]) - d2 * Y[i - 2]) - d1 * Y[i - 1]) / d0;
        Z[i] = (((Z[i] - d3 * Z[i - 3]) - d2 * Z[i - 2]) - d1 * Z[i - 1]) / d0;
    }
    for (int i = n - 1; i >= std::max(0, n - kDeg); --i)
        for (double* x : {X, Y, Z}) {
            double sum = x[i];
            for (int k = i + 1; k < n; ++k) sum -= L(k, k - i) * x[k];
            x[i] = sum / D0[i];
        }
    for (int i = n - kDeg - 1; i >= 0; --i) {
        const double d1 = D1[i + 1], d2 = D2[i + 2], d3 = D3[i + 3], d0 = D0[i];
        X[i] = (((X[i] - d1 * X[i + 1]) - d2 * X[i + 2]) - d3 * X[i + 3]) / d0;
        Y[i] = (((Y[i] - d1 * Y[i + 1]) - d2 * Y[i + 2]) - d3 * Y[i + 3]) / d0;
        Z[i] = (((Z[i] - d1 * Z[i + 1]) - d2 * Z[i + 2]) - d3 * Z[i + 3]) / d0;
    }
    f.P.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) f.P[std::size_t(i)] = Vec3(R[std::size_t(i)], R[S + std::size_t(i)], R[2 * S + std::size_t(i)]);
}

/// Power form of every non-empty span, from 4 points of the span (exact for a cubic): the basis
/// values at t = 0, 1/3, 2/3, 1 in the 4 lanes of one basisKnots call (the span's six knot
/// reciprocals instead of 24 divisions), the points as their combinations of the 4 poles.
__attribute__((always_inline)) inline void buildPolysBody(FitBuffers& f) {
    const int n = int(f.P.size());
    f.polys.clear();
#if defined(__GNUC__)
    typedef double V4 __attribute__((vector_size(32)));
#endif
    for (int s = kDeg; s < n; ++s) {
        const double u0 = f.U[std::size_t(s)], u1 = f.U[std::size_t(s + 1)];
        if (!(u1 > u0)) continue;
        const SpanKnots kn(f.U.data(), s);
        const Vec3* P = f.P.data() + (s - kDeg);
        Vec3 c[4];
#if defined(__GNUC__)
        const V4 x = {u0, u0 + (u1 - u0) * 1 / 3.0, u0 + (u1 - u0) * 2 / 3.0, u1};
        V4 n0, n1, n2, n3;
        basisKnots(kn, x, n0, n1, n2, n3);
        V4 cc[3];
        for (int d = 0; d < 3; ++d) cc[d] = ((n0 * P[0][d] + n1 * P[1][d]) + n2 * P[2][d]) + n3 * P[3][d];
        for (int k = 0; k < 4; ++k) c[k] = Vec3(cc[0][k], cc[1][k], cc[2][k]);
#else
        for (int k = 0; k < 4; ++k) {
            double N[4];
            basis(f.U.data(), s, k == 3 ? u1 : u0 + (u1 - u0) * k / 3.0, N);
            c[k] = N[0] * P[0] + N[1] * P[1] + N[2] * P[2] + N[3] * P[3];
        }
#endif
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

#ifdef QS_HAVE_FMA_PATH
/// buildPolysBody compiled for AVX2 (the FMA path; no contraction: the same values), where its
/// 4-lane vectors are one register instead of two SSE halves.
__attribute__((noinline, target("avx2,fma"))) void buildPolysAvx2(FitBuffers& f) { buildPolysBody(f); }
#endif

void buildPolys(FitBuffers& f) {
#ifdef QS_HAVE_FMA_PATH
    if (haveAvx2Fma()) {
        buildPolysAvx2(f);
        return;
    }
#endif
    buildPolysBody(f);
}

}  // namespace qs::pre
