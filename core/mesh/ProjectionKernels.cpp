#include "core/mesh/ProjectionKernels.h"

#include <cmath>
#include <cstring>
#include <limits>

#if (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
#define QS_PROJECTION_AVX2 1
#include <immintrin.h>
#endif

namespace qs::projection {

bool& simdKernelsAllowed() noexcept {
    static bool allowed = true;
    return allowed;
}

bool haveAvx2() noexcept {
#ifdef QS_PROJECTION_AVX2
    static const bool ok = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") != 0;
    }();
    return ok && simdKernelsAllowed();
#else
    return false;
#endif
}

namespace {

// ---- scalar kernels (x86-64 baseline; the reference order of operations) ----

/// One point: a, b (A = -1, B = 0 when unusable); returns whether it is unusable.
inline bool planePoint(const Eigen::Vector3f& p, const PlaneFrame& f, double& A, double& B) {
    const double vx = double(p.x()) - f.ox, vy = double(p.y()) - f.oy, vz = double(p.z()) - f.oz;
    const double a = vx * f.dx + vy * f.dy + vz * f.dz;
    const double b = vx * f.ux + vy * f.uy + vz * f.uz;
    // NaN fails both tests; points behind the laser have no theta in (-90, 90) deg.
    const bool ok = (a > 0.0) & (std::abs(b) <= std::numeric_limits<double>::max());
    A = ok ? a : -1.0;
    B = ok ? b : 0.0;
    return !ok;
}

std::size_t planeCoordinatesScalar(const Eigen::Vector3f* pts, std::size_t begin, std::size_t n, const PlaneFrame& f,
                                   double* A, double* B, double* L) {
    std::size_t skipped = 0;
    if (begin == 0 && n > 0) {
        skipped += planePoint(pts[0], f, A[0], B[0]) ? 1 : 0;
        L[0] = 0.0;
        begin = 1;
    }
    for (std::size_t i = begin; i < n; ++i) {
        skipped += planePoint(pts[i], f, A[i], B[i]) ? 1 : 0;
        const float ex = pts[i].x() - pts[i - 1].x(), ey = pts[i].y() - pts[i - 1].y(), ez = pts[i].z() - pts[i - 1].z();
        L[i] = double(ex) * ex + double(ey) * ey + double(ez) * ez;
    }
    return skipped;
}

int strictMonotonicDirectionScalar(const double* A, const double* B, std::size_t n) {
    const double cross1 = A[0] * B[1] - B[0] * A[1];
    const int dir = cross1 > 0.0 ? 1 : cross1 < 0.0 ? -1 : 0;
    std::size_t i = 2;
    if (dir > 0) {
        while (i < n && A[i - 1] * B[i] - B[i - 1] * A[i] > 0.0) ++i;
    } else if (dir < 0) {
        while (i < n && A[i - 1] * B[i] - B[i - 1] * A[i] < 0.0) ++i;
    }
    return dir != 0 && i == n ? dir : 0;
}

void emitColumnKnotsScalar(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                           const double* tk, const std::int32_t* seg, int kLo, int kHi, const KnotRow& out) {
    for (int k = kLo; k <= kHi; ++k) {
        const std::int32_t i = seg[k];
        if (i <= 0) {
            out.pos[k] = Eigen::Vector3f::Zero();
            out.wgt[k] = 0.0f;
            out.val[k] = 0;
            continue;
        }
        const std::size_t i0 = std::size_t(i - 1), i1 = std::size_t(i);
        const double s = segmentParameter(A, B, i0, i1, tk[k]);
        // The position in float (s in double, rounded once): see "knot arithmetic" in
        // ProjectionKernels.h for the bound against the double lerp.
        const Eigen::Vector3f& p0 = pts[i0];
        const Eigen::Vector3f& p1 = pts[i1];
        const float sf = float(s);
        const float x = p0.x() + sf * (p1.x() - p0.x());
        const float y = p0.y() + sf * (p1.y() - p0.y());
        const float z = p0.z() + sf * (p1.z() - p0.z());
        out.pos[k] = Eigen::Vector3f(x, y, z);
        out.wgt[k] = quality ? float(double(quality[i0]) + s * (double(quality[i1]) - double(quality[i0]))) : 1.0f;
        out.val[k] = 1;
    }
}

/// The column walk of a single run over the points [i, end) (ProjectionKernels.h,
/// singleRunKnots): the columns from k on that point i passes go to its segment, bridged or not.
inline void walkUp(const double* A, const double* B, const double* L, double maxGap2, std::size_t i,
                   std::size_t end, const double* lo, int& k, std::int32_t* seg) {
    int kk = k;
    for (; i < end; ++i) {
        const std::int32_t owner = L[i] <= maxGap2 ? std::int32_t(i) : 0;
        const double a = A[i], b = B[i];
        for (; a * lo[kk] <= b; ++kk) seg[kk] = owner;
    }
    k = kk;
}

inline void walkDown(const double* A, const double* B, const double* L, double maxGap2, std::size_t i,
                     std::size_t end, const double* hi, int& k, std::int32_t* seg) {
    int kk = k;
    for (; i < end; ++i) {
        const std::int32_t owner = L[i] <= maxGap2 ? std::int32_t(i) : 0;
        const double a = A[i], b = B[i];
        for (; a * hi[kk] >= b; --kk) seg[kk] = owner;
    }
    k = kk;
}

bool singleRunKnotsScalar(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                          const double* L, double maxGap2, std::size_t n, int dir, int kStart,
                          const ColumnTables& t, std::int32_t* seg, const KnotRow& out, int& kLo, int& kHi) {
    if (strictMonotonicDirectionScalar(A, B, n) != dir) return false;
    int k = kStart;
    if (dir > 0) {
        walkUp(A, B, L, maxGap2, 1, n, t.lo, k, seg);
        kLo = kStart;
        kHi = k - 1;
    } else {
        walkDown(A, B, L, maxGap2, 1, n, t.hi, k, seg);
        kLo = k + 1;
        kHi = kStart;
    }
    emitColumnKnotsScalar(pts, quality, A, B, t.tk, seg, kLo, kHi, out);
    return true;
}

#ifdef QS_PROJECTION_AVX2
// ---- AVX2 kernels: the scalar operations above, four lanes at a time, same order ----
// Only "avx2" is enabled (not "fma"), so a * b + c is never contracted and every lane rounds
// exactly as the scalar code does.
#define QS_AVX2 __attribute__((target("avx2")))

/// x, y, z of 4 consecutive packed points (12 floats at p).
QS_AVX2 inline void loadXyz4(const float* p, __m128& x, __m128& y, __m128& z) {
    const __m128 r0 = _mm_loadu_ps(p);      // x0 y0 z0 x1
    const __m128 r1 = _mm_loadu_ps(p + 4);  // y1 z1 x2 y2
    const __m128 r2 = _mm_loadu_ps(p + 8);  // z2 x3 y3 z3
    const __m128 u = _mm_shuffle_ps(r1, r2, _MM_SHUFFLE(0, 1, 0, 2));          // x2 . x3 .
    x = _mm_shuffle_ps(r0, u, _MM_SHUFFLE(2, 0, 3, 0));                        // x0 x1 x2 x3
    const __m128 y01 = _mm_shuffle_ps(r0, r1, _MM_SHUFFLE(0, 0, 1, 1));        // y0 . y1 .
    const __m128 y23 = _mm_shuffle_ps(r1, r2, _MM_SHUFFLE(2, 2, 3, 3));        // y2 . y3 .
    y = _mm_shuffle_ps(y01, y23, _MM_SHUFFLE(2, 0, 2, 0));                     // y0 y1 y2 y3
    const __m128 z01 = _mm_shuffle_ps(r0, r1, _MM_SHUFFLE(1, 1, 2, 2));        // z0 . z1 .
    z = _mm_shuffle_ps(z01, r2, _MM_SHUFFLE(3, 0, 2, 0));                      // z0 z1 z2 z3
}

/// (prev[3], cur[0], cur[1], cur[2]): the previous point's lane for each point.
QS_AVX2 inline __m128 shiftInPrevious(__m128 cur, __m128 prev) {
    return _mm_castsi128_ps(_mm_alignr_epi8(_mm_castps_si128(cur), _mm_castps_si128(prev), 12));
}

QS_AVX2 std::size_t planeCoordinatesAvx2(const Eigen::Vector3f* pts, std::size_t n, const PlaneFrame& f, double* A,
                                         double* B, double* L) {
    const float* p = pts[0].data();
    const __m256d ox = _mm256_set1_pd(f.ox), oy = _mm256_set1_pd(f.oy), oz = _mm256_set1_pd(f.oz);
    const __m256d dx = _mm256_set1_pd(f.dx), dy = _mm256_set1_pd(f.dy), dz = _mm256_set1_pd(f.dz);
    const __m256d ux = _mm256_set1_pd(f.ux), uy = _mm256_set1_pd(f.uy), uz = _mm256_set1_pd(f.uz);
    const __m256d zero = _mm256_setzero_pd(), minusOne = _mm256_set1_pd(-1.0);
    const __m256d absMask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
    const __m256d dmax = _mm256_set1_pd(std::numeric_limits<double>::max());
    __m256i usable = _mm256_setzero_si256();  // per lane, the usable points
    std::size_t i = 0;
    __m128 px = _mm_setzero_ps(), py = _mm_setzero_ps(), pz = _mm_setzero_ps();
    for (; i + 4 <= n; i += 4) {
        __m128 x, y, z;
        loadXyz4(p + 3 * i, x, y, z);
        const __m256d vx = _mm256_sub_pd(_mm256_cvtps_pd(x), ox);
        const __m256d vy = _mm256_sub_pd(_mm256_cvtps_pd(y), oy);
        const __m256d vz = _mm256_sub_pd(_mm256_cvtps_pd(z), oz);
        const __m256d a =
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(vx, dx), _mm256_mul_pd(vy, dy)), _mm256_mul_pd(vz, dz));
        const __m256d b =
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(vx, ux), _mm256_mul_pd(vy, uy)), _mm256_mul_pd(vz, uz));
        const __m256d ok = _mm256_and_pd(_mm256_cmp_pd(a, zero, _CMP_GT_OQ),
                                         _mm256_cmp_pd(_mm256_and_pd(b, absMask), dmax, _CMP_LE_OQ));
        _mm256_storeu_pd(A + i, _mm256_blendv_pd(minusOne, a, ok));
        _mm256_storeu_pd(B + i, _mm256_and_pd(b, ok));
        usable = _mm256_sub_epi64(usable, _mm256_castpd_si256(ok));  // ok lanes are -1
        // Segment lengths: float differences to the previous point, squares summed in double.
        const __m256d ex = _mm256_cvtps_pd(_mm_sub_ps(x, shiftInPrevious(x, px)));
        const __m256d ey = _mm256_cvtps_pd(_mm_sub_ps(y, shiftInPrevious(y, py)));
        const __m256d ez = _mm256_cvtps_pd(_mm_sub_ps(z, shiftInPrevious(z, pz)));
        _mm256_storeu_pd(L + i, _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey)),
                                              _mm256_mul_pd(ez, ez)));
        px = x;
        py = y;
        pz = z;
    }
    if (n > 0) L[0] = 0.0;
    alignas(32) std::int64_t lanes[4];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), usable);
    const std::size_t skipped = i - std::size_t(lanes[0] + lanes[1] + lanes[2] + lanes[3]);
    return skipped + planeCoordinatesScalar(pts, i, n, f, A, B, L);
}

QS_AVX2 int strictMonotonicDirectionAvx2(const double* A, const double* B, std::size_t n) {
    // Lanes of cross products i = 1 .. n-1; "not > 0" and "not < 0" are accumulated and the
    // loop stops once both have been seen (a reversal: the general walk's line).
    __m256d notPos = _mm256_setzero_pd(), notNeg = _mm256_setzero_pd();
    const __m256d zero = _mm256_setzero_pd();
    std::size_t i = 1;
    for (; i + 4 <= n; i += 4) {
        const __m256d c = _mm256_sub_pd(_mm256_mul_pd(_mm256_loadu_pd(A + i - 1), _mm256_loadu_pd(B + i)),
                                        _mm256_mul_pd(_mm256_loadu_pd(B + i - 1), _mm256_loadu_pd(A + i)));
        notPos = _mm256_or_pd(notPos, _mm256_cmp_pd(c, zero, _CMP_NGT_UQ));
        notNeg = _mm256_or_pd(notNeg, _mm256_cmp_pd(c, zero, _CMP_NLT_UQ));
        if (_mm256_movemask_pd(notPos) && _mm256_movemask_pd(notNeg)) return 0;
    }
    bool anyNotPos = _mm256_movemask_pd(notPos) != 0, anyNotNeg = _mm256_movemask_pd(notNeg) != 0;
    for (; i < n; ++i) {
        const double c = A[i - 1] * B[i] - B[i - 1] * A[i];
        anyNotPos = anyNotPos || !(c > 0.0);
        anyNotNeg = anyNotNeg || !(c < 0.0);
    }
    return !anyNotPos ? 1 : !anyNotNeg ? -1 : 0;
}

/// (lo, hi) as one 256-bit vector.
QS_AVX2 inline __m256d pair2(__m128d lo, __m128d hi) {
    return _mm256_insertf128_pd(_mm256_castpd128_pd256(lo), hi, 1);
}

QS_AVX2 void emitColumnKnotsAvx2(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                                 const double* tk, const std::int32_t* seg, int kLo, int kHi, const KnotRow& out) {
    // Four columns at a time. No gathers (slow on the CPUs measured here): the end points of a
    // segment are neighbours in memory, so each column loads (A[i0], A[i1]) and (B[i0], B[i1])
    // as pairs and its two points as two 4-float loads; s is computed four wide in double, the
    // position of each column in one 4-float lerp (x, y, z and a junk lane), as the scalar code.
    const float* P = pts[0].data();
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    const __m128i oneI = _mm_set1_epi32(1), zeroI = _mm_setzero_si128();
    int k = kLo;
    for (; k + 3 <= kHi; k += 4) {
        const __m128i si = _mm_loadu_si128(reinterpret_cast<const __m128i*>(seg + k));
        const __m128i valid = _mm_cmpgt_epi32(si, zeroI);
        // Unbridged columns use segment 0 -> 1 (in range: n >= 2) and are masked below.
        const __m128i i0v = _mm_sub_epi32(_mm_max_epi32(si, oneI), oneI);
        const int j0 = _mm_cvtsi128_si32(i0v), j1 = _mm_extract_epi32(i0v, 1), j2 = _mm_extract_epi32(i0v, 2),
                  j3 = _mm_extract_epi32(i0v, 3);
        // (X[i0], X[i1]) of columns 0, 2 and 1, 3; unpack gives X[i0] and X[i1] of the 4 columns.
        const __m256d pa02 = pair2(_mm_loadu_pd(A + j0), _mm_loadu_pd(A + j2));
        const __m256d pa13 = pair2(_mm_loadu_pd(A + j1), _mm_loadu_pd(A + j3));
        const __m256d pb02 = pair2(_mm_loadu_pd(B + j0), _mm_loadu_pd(B + j2));
        const __m256d pb13 = pair2(_mm_loadu_pd(B + j1), _mm_loadu_pd(B + j3));
        const __m256d a0 = _mm256_unpacklo_pd(pa02, pa13), a1 = _mm256_unpackhi_pd(pa02, pa13);
        const __m256d b0 = _mm256_unpacklo_pd(pb02, pb13), b1 = _mm256_unpackhi_pd(pb02, pb13);
        const __m256d t = _mm256_loadu_pd(tk + k);
        const __m256d f0 = _mm256_sub_pd(b0, _mm256_mul_pd(a0, t));
        const __m256d f1 = _mm256_sub_pd(b1, _mm256_mul_pd(a1, t));
        const __m256d den = _mm256_sub_pd(f0, f1);
        __m256d s = _mm256_div_pd(f0, den);
        s = _mm256_blendv_pd(s, zero, _mm256_cmp_pd(den, zero, _CMP_EQ_OQ));
        s = _mm256_blendv_pd(s, zero, _mm256_cmp_pd(s, zero, _CMP_LT_OQ));
        s = _mm256_blendv_pd(s, one, _mm256_cmp_pd(s, one, _CMP_GT_OQ));
        const int j[4] = {j0, j1, j2, j3};
        const __m128 sf = _mm256_cvtpd_ps(s);
        const __m128 sl[4] = {_mm_shuffle_ps(sf, sf, 0x00), _mm_shuffle_ps(sf, sf, 0x55), _mm_shuffle_ps(sf, sf, 0xAA),
                              _mm_shuffle_ps(sf, sf, 0xFF)};
        const __m128i lane[4] = {_mm_shuffle_epi32(valid, 0x00), _mm_shuffle_epi32(valid, 0x55),
                                 _mm_shuffle_epi32(valid, 0xAA), _mm_shuffle_epi32(valid, 0xFF)};
        __m128 r[4];
        for (int c = 0; c < 4; ++c) {
            const float* q = P + 3 * std::size_t(j[c]);
            const __m128 p0 = _mm_loadu_ps(q);  // x0 y0 z0 (x1)
            // z0 x1 y1 z1 -> x1 y1 z1 (z1): never reads past the last point.
            const __m128 q1 = _mm_loadu_ps(q + 2);
            const __m128 p1 = _mm_shuffle_ps(q1, q1, _MM_SHUFFLE(3, 3, 2, 1));
            r[c] = _mm_and_ps(_mm_add_ps(p0, _mm_mul_ps(sl[c], _mm_sub_ps(p1, p0))), _mm_castsi128_ps(lane[c]));
        }
        // 16-byte stores: the junk lane lands on the next knot's x, which is written afterwards
        // (by this block, the next one or the scalar tail, all up to kHi) ...
        float* dst = out.pos[k].data();
        _mm_storeu_ps(dst, r[0]);
        _mm_storeu_ps(dst + 3, r[1]);
        _mm_storeu_ps(dst + 6, r[2]);
        if (k + 4 <= kHi) {
            _mm_storeu_ps(dst + 9, r[3]);
        } else {
            // ... except for the row's last knot (x, y, z: the next one may be outside the row).
            _mm_storel_pi(reinterpret_cast<__m64*>(dst + 9), r[3]);
            _mm_store_ss(dst + 11, _mm_movehl_ps(r[3], r[3]));
        }
        __m128 w;
        if (quality) {
            const __m256d q0 = _mm256_set_pd(double(quality[j3]), double(quality[j2]), double(quality[j1]),
                                             double(quality[j0]));
            const __m256d q1 = _mm256_set_pd(double(quality[j3 + 1]), double(quality[j2 + 1]), double(quality[j1 + 1]),
                                             double(quality[j0 + 1]));
            w = _mm256_cvtpd_ps(_mm256_add_pd(q0, _mm256_mul_pd(s, _mm256_sub_pd(q1, q0))));
        } else {
            w = _mm_set1_ps(1.0f);
        }
        _mm_storeu_ps(out.wgt + k, _mm_and_ps(w, _mm_castsi128_ps(valid)));
        const __m128i v8 = _mm_packus_epi16(_mm_packs_epi32(_mm_and_si128(valid, oneI), zeroI), zeroI);
        const std::int32_t v4 = _mm_cvtsi128_si32(v8);
        std::memcpy(out.val + k, &v4, 4);
    }
    emitColumnKnotsScalar(pts, quality, A, B, tk, seg, k, kHi, out);
}

/// The bridged mask (L <= maxGap2) of 4 points as 4 x 32-bit lanes.
QS_AVX2 inline __m128i bridged4(const double* L, __m256d maxGap2) {
    const __m256d m = _mm256_cmp_pd(_mm256_loadu_pd(L), maxGap2, _CMP_LE_OQ);
    return _mm_castps_si128(_mm_shuffle_ps(_mm_castpd_ps(_mm256_castpd256_pd128(m)),
                                           _mm_castpd_ps(_mm256_extractf128_pd(m, 1)), _MM_SHUFFLE(2, 0, 2, 0)));
}

/// The 4 knots of the segments i-1 -> i .. i+2 -> i+3 in the points' order (one column per point),
/// for the columns' tan theta t (lane j: point i + j's column): emitColumnKnots' operations on
/// contiguous loads (a0, b0 = A, B of points i-1 .. i+2; a1, b1 of points i .. i+3). The 12 floats
/// are the lerps of the 12 floats of points i-1 .. i+2 towards those of i .. i+3, each lane with
/// the s of its knot, masked by valid: o01 = k0x k0y k0z k1x k1y k1z k2x k2y, o2 = k2z k3x k3y k3z;
/// w the masked weights. alignedKnotsUp / alignedKnotsDown store them in column order.
struct AlignedKnots {
    __m256 o01;
    __m128 o2, w;
};
template <bool Q>
QS_AVX2 __attribute__((always_inline)) inline AlignedKnots alignedKnots(const float* P, const float* quality,
                                                                        __m256d a0, __m256d a1, __m256d b0,
                                                                        __m256d b1, __m256d t, std::size_t i,
                                                                        __m128i valid) {
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    const __m256d f0 = _mm256_sub_pd(b0, _mm256_mul_pd(a0, t));
    const __m256d f1 = _mm256_sub_pd(b1, _mm256_mul_pd(a1, t));
    const __m256d den = _mm256_sub_pd(f0, f1);
    // s = den != 0 ? f0 / den : +0, then s < 0 ? 0 : s and s > 1 ? 1 : s: maxpd / minpd return
    // their second operand unless the first is greater / smaller, i.e. these selects exactly.
    __m256d s = _mm256_andnot_pd(_mm256_cmp_pd(den, zero, _CMP_EQ_OQ), _mm256_div_pd(f0, den));
    s = _mm256_min_pd(one, _mm256_max_pd(zero, s));
    const __m128 sf = _mm256_cvtpd_ps(s);
    const __m128 vm = _mm_castsi128_ps(valid);
    // Lanes of the 12 floats: knots 0 0 0 1 1 1 2 2 | 2 3 3 3.
    const __m256i idx01 = _mm256_setr_epi32(0, 0, 0, 1, 1, 1, 2, 2);
    const __m256 s01 = _mm256_permutevar8x32_ps(_mm256_castps128_ps256(sf), idx01);
    const __m128 s2 = _mm_shuffle_ps(sf, sf, _MM_SHUFFLE(3, 3, 3, 2));
    const __m256 m01 = _mm256_permutevar8x32_ps(_mm256_castps128_ps256(vm), idx01);
    const __m128 m2 = _mm_shuffle_ps(vm, vm, _MM_SHUFFLE(3, 3, 3, 2));
    const float* p = P + 3 * (i - 1);
    const __m256 r01 = _mm256_loadu_ps(p), q01 = _mm256_loadu_ps(p + 3);
    const __m128 r2 = _mm_loadu_ps(p + 8), q2 = _mm_loadu_ps(p + 11);
    AlignedKnots out;
    out.o01 = _mm256_and_ps(_mm256_add_ps(r01, _mm256_mul_ps(s01, _mm256_sub_ps(q01, r01))), m01);
    out.o2 = _mm_and_ps(_mm_add_ps(r2, _mm_mul_ps(s2, _mm_sub_ps(q2, r2))), m2);
    __m128 w;
    if (Q) {
        const __m256d w0 = _mm256_cvtps_pd(_mm_loadu_ps(quality + i - 1));
        const __m256d w1 = _mm256_cvtps_pd(_mm_loadu_ps(quality + i));
        w = _mm256_cvtpd_ps(_mm256_add_pd(w0, _mm256_mul_pd(s, _mm256_sub_pd(w1, w0))));
    } else {
        w = _mm_set1_ps(1.0f);
    }
    out.w = _mm_and_ps(w, vm);
    return out;
}

/// Validity bytes of the 4 lanes of valid (0xff or 0 each, masked to 1) in the byte order given
/// by the shuffle control (lane j's low byte is byte 4 j).
QS_AVX2 __attribute__((always_inline)) inline void storeValidity(__m128i valid, __m128i order, std::uint8_t* val) {
    const __m128i v8 = _mm_and_si128(_mm_shuffle_epi8(valid, order), _mm_set1_epi8(1));
    const std::int32_t v4 = _mm_cvtsi128_si32(v8);
    std::memcpy(val, &v4, 4);
}

/// The knots of columns k .. k+3 owned by the segments i-1 -> i .. i+2 -> i+3 (one column per
/// point, theta increasing: point i + j owns column k + j).
template <bool Q>
QS_AVX2 inline void alignedKnotsUp(const float* P, const float* quality, __m256d a0, __m256d a1, __m256d b0,
                                   __m256d b1, const double* tk, std::size_t i, std::ptrdiff_t k, __m128i valid,
                                   float* pos, float* wgt, std::uint8_t* val) {
    const AlignedKnots kn = alignedKnots<Q>(P, quality, a0, a1, b0, b1, _mm256_loadu_pd(tk + k), i, valid);
    float* dst = pos + 3 * k;
    _mm256_storeu_ps(dst, kn.o01);
    _mm_storeu_ps(dst + 8, kn.o2);
    _mm_storeu_ps(wgt + k, kn.w);
    storeValidity(valid, _mm_setr_epi8(0, 4, 8, 12, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1), val + k);
}

/// The knots of columns k-3 .. k owned by the segments i+2 -> i+3 .. i-1 -> i (one column per
/// point, theta decreasing: point i + j owns column k - j). The same knots as alignedKnotsUp in
/// the points' order (lane j: column k - j), then their triples, weights and validity bytes are
/// reversed into column order.
template <bool Q>
QS_AVX2 inline void alignedKnotsDown(const float* P, const float* quality, __m256d a0, __m256d a1, __m256d b0,
                                     __m256d b1, const double* tk, std::size_t i, int k, __m128i valid, float* pos,
                                     float* wgt, std::uint8_t* val) {
    const __m256d t = _mm256_permute4x64_pd(_mm256_loadu_pd(tk + k - 3), _MM_SHUFFLE(0, 1, 2, 3));
    const AlignedKnots kn = alignedKnots<Q>(P, quality, a0, a1, b0, b1, t, i, valid);
    const __m256 o01 = kn.o01;
    const __m128 o2 = kn.o2;
    const __m128 lo4 = _mm256_castps256_ps128(o01);   // k0x k0y k0z k1x
    const __m128 hi4 = _mm256_extractf128_ps(o01, 1);  // k1y k1z k2x k2y
    // Column order k3 k2 k1 k0: (k3x k3y k3z k2x) (k2y k2z k1x k1y) (k1z k0x k0y k0z).
    const __m128 u = _mm_shuffle_ps(o2, hi4, _MM_SHUFFLE(3, 2, 0, 3));     // k3z . k2x .
    const __m128 c0 = _mm_shuffle_ps(o2, u, _MM_SHUFFLE(2, 0, 2, 1));      // k3x k3y k3z k2x
    const __m128 v = _mm_shuffle_ps(hi4, o2, _MM_SHUFFLE(0, 0, 0, 3));     // k2y . k2z .
    const __m128 w = _mm_shuffle_ps(lo4, hi4, _MM_SHUFFLE(0, 0, 0, 3));    // k1x . k1y .
    const __m128 c1 = _mm_shuffle_ps(v, w, _MM_SHUFFLE(2, 0, 2, 0));       // k2y k2z k1x k1y
    const __m128 c2 = _mm256_castps256_ps128(
        _mm256_permutevar8x32_ps(o01, _mm256_setr_epi32(5, 0, 1, 2, 0, 0, 0, 0)));  // k1z k0x k0y k0z
    float* dst = pos + 3 * std::size_t(k - 3);
    _mm_storeu_ps(dst, c0);
    _mm_storeu_ps(dst + 4, c1);
    _mm_storeu_ps(dst + 8, c2);
    _mm_storeu_ps(wgt + k - 3, _mm_shuffle_ps(kn.w, kn.w, _MM_SHUFFLE(0, 1, 2, 3)));
    storeValidity(valid, _mm_setr_epi8(12, 8, 4, 0, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1), val + k - 3);
}

/// Cross products A[i-1] B[i] - B[i-1] A[i] of points i .. i+3 (a0, b0 of points i-1 .. i+2).
QS_AVX2 inline __m256d cross4(__m256d a0, __m256d a1, __m256d b0, __m256d b1) {
    return _mm256_sub_pd(_mm256_mul_pd(a0, b1), _mm256_mul_pd(b0, a1));
}

/// Increasing theta (ProjectionKernels.h, singleRunKnots). Returns false when a cross product
/// is not > 0 (then the row holds partial knots).
template <bool Q>
QS_AVX2 bool singleRunUpAvx2(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                             const double* L, double maxGap2, std::size_t n, int kStart, const ColumnTables& t,
                             std::int32_t* seg, const KnotRow& out, int& kHi) {
    const __m256d g = _mm256_set1_pd(maxGap2), zero = _mm256_setzero_pd();
    const float* P = pts[0].data();
    // Locals, so that the stores into the row are not taken to alias the tables or `out`.
    float* const pos = out.pos[0].data();
    float* const wgt = out.wgt;
    std::uint8_t* const val = out.val;
    const double* const lo = t.lo;
    const double* const tk = t.tk;
    const int cols = t.cols;
    __m256d notPos = zero;  // lanes of cross products that were not > 0
    bool mono = true;       // the same for the points of the tail
    int k = kStart;
    int pend = k;  // columns [pend, k) were walked, not yet emitted
    std::size_t i = 1;
    while (i + 4 <= n && k + 4 <= cols) {
        // A stretch of one-column blocks from point i at column k = i + d: the column tables and
        // the row are indexed by j + d, the point index plus a constant (fewer live registers
        // in the loop).
        const std::ptrdiff_t d = std::ptrdiff_t(k) - std::ptrdiff_t(i);
        const std::size_t lim = std::min(n, std::size_t(std::ptrdiff_t(cols) - d));  // i + 4 <= n, k + 4 <= cols
        bool flush = pend < k;
        std::size_t j = i;
        bool direct = true;
        for (; j + 4 <= lim; j += 4) {
            const __m256d a0 = _mm256_loadu_pd(A + j - 1), b0 = _mm256_loadu_pd(B + j - 1);
            const __m256d a1 = _mm256_loadu_pd(A + j), b1 = _mm256_loadu_pd(B + j);
            notPos = _mm256_or_pd(notPos, _mm256_cmp_pd(cross4(a0, a1, b0, b1), zero, _CMP_NGT_UQ));
            const std::ptrdiff_t c = std::ptrdiff_t(j) + d;  // the block's first column
            const __m256d take = _mm256_cmp_pd(_mm256_mul_pd(a1, _mm256_loadu_pd(lo + c)), b1, _CMP_LE_OQ);
            const __m256d stop = _mm256_cmp_pd(_mm256_mul_pd(a1, _mm256_loadu_pd(lo + c + 1)), b1, _CMP_NLE_UQ);
            if (_mm256_movemask_pd(_mm256_and_pd(take, stop)) != 0xF) {
                direct = false;
                break;
            }
            if (flush) {
                emitColumnKnotsAvx2(pts, quality, A, B, tk, seg, pend, k - 1, out);
                flush = false;
            }
            alignedKnotsUp<Q>(P, quality, a0, a1, b0, b1, tk, j, c, bridged4(L + j, g), pos, wgt, val);
        }
        if (j > i) {
            k = int(std::ptrdiff_t(j) + d);
            pend = k;
        }
        i = j;
        if (direct) break;  // the end of the stretch: the tail below
        // Block j is not one column per point (its crosses are in notPos): the scalar walk.
        walkUp(A, B, L, maxGap2, j, j + 4, lo, k, seg);
        i = j + 4;
    }
    for (std::size_t j = i; j < n; ++j) mono = mono && A[j - 1] * B[j] - B[j - 1] * A[j] > 0.0;
    if (!mono || _mm256_movemask_pd(notPos) != 0) return false;
    walkUp(A, B, L, maxGap2, i, n, lo, k, seg);
    if (pend < k) emitColumnKnotsAvx2(pts, quality, A, B, tk, seg, pend, k - 1, out);
    kHi = k - 1;
    return true;
}

/// Decreasing theta: the same blocks on the reversed tables (point i + j owns column k - j).
template <bool Q>
QS_AVX2 bool singleRunDownAvx2(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                               const double* L, double maxGap2, std::size_t n, int kStart, const ColumnTables& t,
                               std::int32_t* seg, const KnotRow& out, int& kLo) {
    const __m256d g = _mm256_set1_pd(maxGap2), zero = _mm256_setzero_pd();
    const float* P = pts[0].data();
    float* const pos = out.pos[0].data();
    float* const wgt = out.wgt;
    std::uint8_t* const val = out.val;
    const double* const hi = t.hi;
    const double* const tk = t.tk;
    __m256d notNeg = zero;  // lanes of cross products that were not < 0
    bool mono = true;
    int k = kStart;
    int pend = k;  // columns (k, pend] were walked, not yet emitted
    std::size_t i = 1;
    for (; i + 4 <= n && k >= 3; i += 4) {
        const __m256d a0 = _mm256_loadu_pd(A + i - 1), b0 = _mm256_loadu_pd(B + i - 1);
        const __m256d a1 = _mm256_loadu_pd(A + i), b1 = _mm256_loadu_pd(B + i);
        notNeg = _mm256_or_pd(notNeg, _mm256_cmp_pd(cross4(a0, a1, b0, b1), zero, _CMP_NLT_UQ));
        const __m256d h0 = _mm256_permute4x64_pd(_mm256_loadu_pd(hi + k - 3), _MM_SHUFFLE(0, 1, 2, 3));
        const __m256d h1 = _mm256_permute4x64_pd(_mm256_loadu_pd(hi + k - 4), _MM_SHUFFLE(0, 1, 2, 3));
        const __m256d take = _mm256_cmp_pd(_mm256_mul_pd(a1, h0), b1, _CMP_GE_OQ);
        const __m256d stop = _mm256_cmp_pd(_mm256_mul_pd(a1, h1), b1, _CMP_NGE_UQ);
        if (_mm256_movemask_pd(_mm256_and_pd(take, stop)) == 0xF) {
            if (k < pend) emitColumnKnotsAvx2(pts, quality, A, B, tk, seg, k + 1, pend, out);
            alignedKnotsDown<Q>(P, quality, a0, a1, b0, b1, tk, i, k, bridged4(L + i, g), pos, wgt, val);
            k -= 4;
            pend = k;
        } else {
            walkDown(A, B, L, maxGap2, i, i + 4, hi, k, seg);
        }
    }
    for (std::size_t j = i; j < n; ++j) mono = mono && A[j - 1] * B[j] - B[j - 1] * A[j] < 0.0;
    if (!mono || _mm256_movemask_pd(notNeg) != 0) return false;
    walkDown(A, B, L, maxGap2, i, n, hi, k, seg);
    if (k < pend) emitColumnKnotsAvx2(pts, quality, A, B, tk, seg, k + 1, pend, out);
    kLo = k + 1;
    return true;
}

QS_AVX2 bool singleRunKnotsAvx2(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                                const double* L, double maxGap2, std::size_t n, int dir, int kStart,
                                const ColumnTables& t, std::int32_t* seg, const KnotRow& out, int& kLo, int& kHi) {
    // Blocks of 4 points i .. i+3 starting at column k. The walk would give point i + j exactly
    // the one column k + j (increasing; k - j decreasing) when that column passes its test and
    // the next one fails it (the tests are monotonic in the column: a > 0, sorted tables), as
    // the walk reaches point i + j at column k + j then. Such a block is written directly;
    // any other block takes the scalar walk (several or no columns for a point: holes,
    // dropped points, columns not on the points' rays). The strict monotonicity of the line is
    // tested on the way (every cross product once), on the blocks' loads.
    if (dir > 0) {
        kLo = kStart;
        return quality ? singleRunUpAvx2<true>(pts, quality, A, B, L, maxGap2, n, kStart, t, seg, out, kHi)
                       : singleRunUpAvx2<false>(pts, quality, A, B, L, maxGap2, n, kStart, t, seg, out, kHi);
    }
    kHi = kStart;
    return quality ? singleRunDownAvx2<true>(pts, quality, A, B, L, maxGap2, n, kStart, t, seg, out, kLo)
                   : singleRunDownAvx2<false>(pts, quality, A, B, L, maxGap2, n, kStart, t, seg, out, kLo);
}
#endif

}  // namespace

std::size_t planeCoordinates(const Eigen::Vector3f* pts, std::size_t n, const PlaneFrame& f, double* A, double* B,
                             double* L, bool avx2) {
#ifdef QS_PROJECTION_AVX2
    if (avx2) return planeCoordinatesAvx2(pts, n, f, A, B, L);
#endif
    (void)avx2;
    return planeCoordinatesScalar(pts, 0, n, f, A, B, L);
}

int strictMonotonicDirection(const double* A, const double* B, std::size_t n, bool avx2) {
    if (n < 2) return 0;
#ifdef QS_PROJECTION_AVX2
    if (avx2) return strictMonotonicDirectionAvx2(A, B, n);
#endif
    (void)avx2;
    return strictMonotonicDirectionScalar(A, B, n);
}

void emitColumnKnots(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                     const double* tk, const std::int32_t* seg, int kLo, int kHi, const KnotRow& out, bool avx2) {
#ifdef QS_PROJECTION_AVX2
    if (avx2) {
        emitColumnKnotsAvx2(pts, quality, A, B, tk, seg, kLo, kHi, out);
        return;
    }
#endif
    (void)avx2;
    emitColumnKnotsScalar(pts, quality, A, B, tk, seg, kLo, kHi, out);
}

bool singleRunKnots(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                    const double* L, double maxGap2, std::size_t n, int dir, int kStart, const ColumnTables& tables,
                    std::int32_t* seg, const KnotRow& out, int& kLo, int& kHi, bool avx2) {
    if (n < 2) return false;
#ifdef QS_PROJECTION_AVX2
    if (avx2) return singleRunKnotsAvx2(pts, quality, A, B, L, maxGap2, n, dir, kStart, tables, seg, out, kLo, kHi);
#endif
    (void)avx2;
    return singleRunKnotsScalar(pts, quality, A, B, L, maxGap2, n, dir, kStart, tables, seg, out, kLo, kHi);
}

}  // namespace qs::projection
