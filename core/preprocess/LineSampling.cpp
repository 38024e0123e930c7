// LineSampling: sampleRun of LineResampling.h (sampling a fitted run at regular arc-length or
// projection-angle spacing), split from LineResampling.cpp (the fit) by responsibility.
#include "core/preprocess/LineResampling.h"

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

#ifdef QS_HAVE_FMA_PATH
/// The sampling's weight walk (sampleRun) 4 samples at a time with AVX2, from sample k and input
/// index i on, for as long as a block qualifies; returns the next sample and updates i. A block
/// qualifies when i >= 1, u[i, i + 8) lies before the sentinel (i + 8 <= m), its targets do not
/// decrease and its last one is below u[i + 7]: then each sample's index, the first j >= i with
/// u[j] > uk (the scalar walk's answer, as the targets do not decrease), is i plus the count of
/// u[i + j] <= uk over j < 8 (u does not decrease), and lies in [1, m): the interpolation
/// wb[j] + (uk - u[j - 1]) ws[j] (multiply, then add: the same operations) to float. The three
/// operands of each sample are loaded by its scalar index, not gathered: on this AMD EPYC
/// (Zen 3) the three vgatherqpd were about a third of the sampling's weight walk in time
/// (session 7: chain 0.963-0.975 of the gather version in the same process, same values).
__attribute__((noinline, target("avx2"))) std::size_t weightWalkAvx2(std::size_t k, std::size_t count,
                                                                    const double* tgt, const double* u,
                                                                    std::size_t m, const double* wb,
                                                                    const double* ws, float* wo, std::size_t& io) {
    std::size_t i = io;
    for (; k + 4 <= count && i >= 1 && i + 8 <= m; k += 4) {
        const __m256d uk = _mm256_loadu_pd(tgt + k);
        // tgt[k + j] <= tgt[k + j + 1] for j < 3 in one compare (tgt is padded: k + 4 < its size)
        const int inc = _mm256_movemask_pd(_mm256_cmp_pd(uk, _mm256_loadu_pd(tgt + k + 1), _CMP_LE_OQ));
        if ((inc & 0x7) != 0x7 || !(tgt[k + 3] < u[i + 7])) break;
        __m256i cnt = _mm256_setzero_si256();
        for (int j = 0; j < 8; ++j)  // all-ones (-1) per lane where u[i + j] <= uk
            cnt = _mm256_sub_epi64(
                cnt, _mm256_castpd_si256(_mm256_cmp_pd(_mm256_broadcast_sd(u + i + j), uk, _CMP_LE_OQ)));
        const __m256i idx = _mm256_add_epi64(cnt, _mm256_set1_epi64x(std::int64_t(i)));
        const __m128i lo = _mm256_castsi256_si128(idx), hi = _mm256_extracti128_si256(idx, 1);
        const std::size_t j0 = std::size_t(_mm_cvtsi128_si64(lo)), j1 = std::size_t(_mm_extract_epi64(lo, 1));
        const std::size_t j2 = std::size_t(_mm_cvtsi128_si64(hi)), j3 = std::size_t(_mm_extract_epi64(hi, 1));
        const __m256d base = _mm256_setr_pd(wb[j0], wb[j1], wb[j2], wb[j3]);
        const __m256d slope = _mm256_setr_pd(ws[j0], ws[j1], ws[j2], ws[j3]);
        const __m256d prev = _mm256_setr_pd(u[j0 - 1], u[j1 - 1], u[j2 - 1], u[j3 - 1]);
        const __m256d w = _mm256_add_pd(base, _mm256_mul_pd(_mm256_sub_pd(uk, prev), slope));
        _mm_storeu_ps(wo + k, _mm256_cvtpd_ps(w));
        i = j3;
    }
    io = i;
    return k;
}
#endif

/// |C'(t)| of one span at the cnt parameters t (SpanPoly::deriv and norm(): b + t (2 c + (t 3) d),
/// sqrt((x^2 + y^2) + z^2), the same operations, so the same values), 4 at a time in the clones.
QS_SIMD_CLONES void derivNorms(std::size_t cnt, const SpanPoly& q, const double* __restrict t,
                               double* __restrict out) {
    const double bx = q.b.x(), by = q.b.y(), bz = q.b.z();
    const double cx = 2.0 * q.c.x(), cy = 2.0 * q.c.y(), cz = 2.0 * q.c.z();
    const double dx = q.d.x(), dy = q.d.y(), dz = q.d.z();
    for (std::size_t i = 0; i < cnt; ++i) {
        const double ti = t[i], t3 = ti * 3.0;
        const double x = bx + ti * (cx + t3 * dx), y = by + ti * (cy + t3 * dy), z = bz + ti * (cz + t3 * dz);
        out[i] = std::sqrt((x * x + y * y) + z * z);
    }
}

/// inv[i] = 1 / max(1e-300, u[i + 1] - u[i]) for the n intervals of u (4 wide in the avx2 clone).
QS_SIMD_CLONES void segmentReciprocals(std::size_t n, const double* __restrict u, double* __restrict inv) {
    for (std::size_t i = 0; i < n; ++i) {
        const double d = u[i + 1] - u[i];
        inv[i] = 1.0 / (d > 1e-300 ? d : 1e-300);
    }
}

/// The curve parameters t in [0, 1] of the samples k in [kb, ke) of table interval j (span j / kSub):
/// target tg = c0 + k step, t = ta + clamp((tg - cum[j]) inv[j], 0, 1) / kSub with ta = (j mod kSub) /
/// kSub (the expressions of the per-sample loop before, so the same values), for every interval in one
/// call; 4 samples at a time, the last block of an interval writing up to 3 slots past its end (t is
/// padded by 3; the next interval overwrites them).
constexpr int kSub = 8;  // table sub-intervals per span (a power of two: t / kSub is exact)
QS_SIMD_CLONES void intervalParams(std::size_t nInt, const std::size_t* __restrict kStart, const double* __restrict cum,
                                   const double* __restrict inv, double c0, double step,
                                   double* __restrict t) {
#if defined(__GNUC__)
    typedef double V4 __attribute__((vector_size(32)));
    const V4 lane = {0.0, 1.0, 2.0, 3.0};
    const V4 zero = {0, 0, 0, 0}, one = zero + 1.0;
#endif
    for (std::size_t j = 0; j < nInt; ++j) {
        const std::size_t kb = kStart[j], ke = kStart[j + 1];
        // (j mod kSub) / kSub and 1 / kSub: constants of the power of two, the same values
        const double ta = double(j % std::size_t(kSub)) / kSub, cj = cum[j], ij = inv[j], isub = 1.0 / kSub;
        std::size_t k = kb;
#if defined(__GNUC__)
        for (; k < ke; k += 4) {
            const V4 tg = c0 + (double(std::int64_t(k)) + lane) * step;  // signed: one conversion
            V4 a = (tg - cj) * ij;
            a = a < zero ? zero : a;  // std::clamp(a, 0, 1)
            a = one < a ? one : a;
            const V4 tv = ta + a * isub;  // a / kSub: kSub is a power of two, so the same value
            std::memcpy(t + k, &tv, sizeof(V4));
        }
#else
        for (; k < ke; ++k) {
            const double tg = c0 + double(std::int64_t(k)) * step;
            t[k] = ta + std::clamp((tg - cj) * ij, 0.0, 1.0) / kSub;
        }
#endif
    }
}

/// base[i] = w[i], slope[i] = (w[i + 1] - w[i]) inv[i] for the n input intervals (in double).
QS_SIMD_CLONES void weightSlopes(std::size_t n, const float* __restrict w, const double* __restrict inv,
                                 double* __restrict base, double* __restrict slope) {
    for (std::size_t i = 0; i < n; ++i) {
        base[i] = double(w[i]);
        slope[i] = (double(w[i + 1]) - double(w[i])) * inv[i];
    }
}

#if defined(__GNUC__) && !defined(__clang__)
typedef double D4 __attribute__((vector_size(32)));
typedef float F4 __attribute__((vector_size(16)));
typedef int J4 __attribute__((vector_size(16)));
/// 4 points given as 4 x, 4 y and 4 z doubles, each coordinate rounded to float (the cast of the
/// point, as the output line holds floats) and stored as packed xyz: x0 y0 z0 x1 | y1 z1 x2 y2 |
/// z2 x3 y3 z3 (12 floats at o).
__attribute__((always_inline)) inline void storeXyz4(float* o, D4 x, D4 y, D4 z) {
    const F4 xf = __builtin_convertvector(x, F4), yf = __builtin_convertvector(y, F4),
             zf = __builtin_convertvector(z, F4);
    // six shufps: two of the three vectors' lanes each, then the outputs from those
    const F4 xy = __builtin_shuffle(xf, yf, J4{0, 2, 4, 6});  // x0 x2 y0 y2
    const F4 yz = __builtin_shuffle(yf, zf, J4{1, 3, 5, 7});  // y1 y3 z1 z3
    const F4 zx = __builtin_shuffle(zf, xf, J4{0, 2, 5, 7});  // z0 z2 x1 x3
    const F4 s0 = __builtin_shuffle(xy, zx, J4{0, 2, 4, 6});  // x0 y0 z0 x1
    const F4 s1 = __builtin_shuffle(yz, xy, J4{0, 2, 5, 7});  // y1 z1 x2 y2
    const F4 s2 = __builtin_shuffle(zx, yz, J4{1, 3, 5, 7});  // z2 x3 y3 z3
    std::memcpy(o, &s0, sizeof(F4));
    std::memcpy(o + 4, &s1, sizeof(F4));
    std::memcpy(o + 8, &s2, sizeof(F4));
}
#endif

/// C(t) = a + t (b + t (c + t d)) of one span at the cnt parameters t into xyz (packed floats: the
/// output line's points, each coordinate the cast of the double value), and u = u0 + t (u1 - u0):
/// SpanPoly::at coordinate by coordinate, the same operations (no FMA contraction), 4 samples at a
/// time (rounded to float and transposed into 3 packed stores).
QS_SIMD_CLONES void evalSamples(std::size_t cnt, const SpanPoly& q, const double* __restrict t,
                                float* __restrict xyz, double* __restrict u) {
    const double ax = q.a.x(), ay = q.a.y(), az = q.a.z(), bx = q.b.x(), by = q.b.y(), bz = q.b.z();
    const double cx = q.c.x(), cy = q.c.y(), cz = q.c.z(), dx = q.d.x(), dy = q.d.y(), dz = q.d.z();
    const double u0 = q.u0, du = q.u1 - q.u0;
    std::size_t i = 0;
#if defined(__GNUC__) && !defined(__clang__)
    typedef double V4 __attribute__((vector_size(32)));
    for (; i + 4 <= cnt; i += 4) {
        V4 ti;
        std::memcpy(&ti, t + i, sizeof(V4));
        const V4 x = ax + ti * (bx + ti * (cx + ti * dx));
        const V4 y = ay + ti * (by + ti * (cy + ti * dy));
        const V4 z = az + ti * (bz + ti * (cz + ti * dz));
        const V4 uu = u0 + ti * du;
        storeXyz4(xyz + 3 * i, x, y, z);
        std::memcpy(u + i, &uu, sizeof(V4));
    }
#endif
    for (; i < cnt; ++i) {
        const double ti = t[i];
        xyz[3 * i] = float(ax + ti * (bx + ti * (cx + ti * dx)));
        xyz[3 * i + 1] = float(ay + ti * (by + ti * (cy + ti * dy)));
        xyz[3 * i + 2] = float(az + ti * (bz + ti * (cz + ti * dz)));
        u[i] = u0 + ti * du;
    }
}

#ifdef QS_HAVE_FMA_PATH
/// evalSamples with AVX2 + FMA (chosen at run time): Horner's steps fused, the three coordinates
/// rounded to float and transposed to packed xyz (storeXyz4). Rounds fewer times than
/// SpanPoly::at (PreprocessReference compares the resampling within a bound).
__attribute__((noinline, target("avx2,fma"))) void evalSamplesFma(std::size_t cnt, const SpanPoly& q,
                                                                  const double* t, float* xyz, double* u) {
    const __m256d ax = _mm256_set1_pd(q.a.x()), ay = _mm256_set1_pd(q.a.y()), az = _mm256_set1_pd(q.a.z());
    const __m256d bx = _mm256_set1_pd(q.b.x()), by = _mm256_set1_pd(q.b.y()), bz = _mm256_set1_pd(q.b.z());
    const __m256d cx = _mm256_set1_pd(q.c.x()), cy = _mm256_set1_pd(q.c.y()), cz = _mm256_set1_pd(q.c.z());
    const __m256d dx = _mm256_set1_pd(q.d.x()), dy = _mm256_set1_pd(q.d.y()), dz = _mm256_set1_pd(q.d.z());
    const __m256d u0 = _mm256_set1_pd(q.u0), du = _mm256_set1_pd(q.u1 - q.u0);
    std::size_t i = 0;
    for (; i + 4 <= cnt; i += 4) {
        const __m256d ti = _mm256_loadu_pd(t + i);
        const __m256d x = _mm256_fmadd_pd(ti, _mm256_fmadd_pd(ti, _mm256_fmadd_pd(ti, dx, cx), bx), ax);
        const __m256d y = _mm256_fmadd_pd(ti, _mm256_fmadd_pd(ti, _mm256_fmadd_pd(ti, dy, cy), by), ay);
        const __m256d z = _mm256_fmadd_pd(ti, _mm256_fmadd_pd(ti, _mm256_fmadd_pd(ti, dz, cz), bz), az);
        storeXyz4(xyz + 3 * i, x, y, z);
        _mm256_storeu_pd(u + i, _mm256_fmadd_pd(ti, du, u0));
    }
    for (; i < cnt; ++i) {
        const double ti = t[i];
        for (int d = 0; d < 3; ++d)
            xyz[3 * i + std::size_t(d)] =
                float(__builtin_fma(ti, __builtin_fma(ti, __builtin_fma(ti, q.d[d], q.c[d]), q.b[d]), q.a[d]));
        u[i] = __builtin_fma(ti, q.u1 - q.u0, q.u0);
    }
}
#endif

/// Samples the fitted run at `count` equally spaced coordinates (arc length, or fan angle when
/// `angle`), appending points and their interpolated weights. Coordinates are tabulated at
/// kSub sub-intervals per span (Gauss-Legendre lengths / exact angles); the samples of each table
/// interval are found by one forward pass over the targets, their parameters by linear
/// interpolation in the interval (fan angle: then one Newton step).
__attribute__((always_inline)) inline void sampleRunBody(const Scanline& line, const float* w, std::size_t m,
                                                        double spacing, bool angle, FitBuffers& f,
                                                        std::vector<Eigen::Vector3f>& outP, std::vector<float>& outW, bool haveW,
                                                        std::size_t* cells) {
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
        // The arc length of every sub-interval [t0, t1] by 3-point Gauss-Legendre on |C'(t)| (exact
        // for polynomials of degree 5): the 3 kSub parameters are the same in every span, so they
        // are evaluated in one vectorised call per span, then summed point by point in order.
        static constexpr double gx[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
        static constexpr double gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
        double tq[3 * kSub], hk[kSub], nq[3 * kSub];
        for (int k = 0; k < kSub; ++k) {
            const double t0 = double(k) / kSub, t1 = double(k + 1) / kSub;
            const double h = 0.5 * (t1 - t0), c = 0.5 * (t1 + t0);
            hk[k] = h;
            for (int g = 0; g < 3; ++g) tq[3 * k + g] = c + h * gx[g];
        }
        f.cum[0] = 0;
        for (std::size_t s = 0; s < S; ++s) {
            derivNorms(3 * kSub, f.polys[s], tq, nq);
            for (int k = 0; k < kSub; ++k) {
                const std::size_t j = s * kSub + std::size_t(k);
                double len = 0;
                for (int g = 0; g < 3; ++g) len += gw[g] * nq[3 * k + g];
                f.cum[j + 1] = f.cum[j] + len * hk[k];
            }
        }
    }
    const double c0 = f.cum[0], total = f.cum[T - 1] - c0;
    // spacing: mm (arc length) or degrees (fan angle, tabulated in radians); 0 = keep the count.
    std::size_t count = m;
    if (spacing > 0) {
        const double unit = angle ? spacing * kPi / 180.0 : spacing;
        count = std::max<std::size_t>(2, std::size_t(std::llround(total / unit)) + 1);
    }
    // Output slots written in place (no push_back per sample).
    const std::size_t outBase = outP.size();
    if (!cells) {
        outP.resize(outBase + count);
        // outW grows by resize (zero-filled, then overwritten by the weight walk), not by insert
        // from a scratch buffer: that memmove (8 KB of stale values) was 3-4 % of the chain's
        // time in perf (session 7), far more than its size; glibc's memmove also takes a slow
        // path when the destination lies a few bytes past the source modulo 4 KB (0.66 us
        // instead of 0.19 us for 8 KB, measured here). The memset is cheap.
        if (haveW) outW.resize(outBase + count);
    }
    // Reciprocals of the table intervals (one division per interval, not per sample; 0 for an
    // empty one).
    const std::size_t nInt = T - 1;
    f.inv.resize(nInt);
    for (std::size_t j = 0; j < nInt; ++j) {
        const double den = f.cum[j + 1] - f.cum[j];
        f.inv[j] = den > 0 ? 1.0 / den : 0.0;
    }
    // The samples k < count - 1 (the last one is the curve's end) of each table interval j:
    // [kStart[j], kStart[j + 1]), those whose target c0 + k (total / (count - 1)) is above the end
    // of the interval before and not above the end of this one (the last interval takes the rest).
    // The same assignment as walking the table sample by sample from the previous answer, with
    // one comparison per sample.
    const std::size_t nS = count - 1;
    const double step = total / double(count - 1);
    f.kStart.resize(nInt + 1);
    {
        // The first sample past the end e of interval j from an estimate (e - c0) / step, moved
        // to the exact boundary by the comparison itself (the targets grow with k, so the test
        // is true up to the boundary and false after it): a few comparisons per interval.
        const double invStep = step > 0 ? 1.0 / step : 0.0;
        const std::int64_t n = std::int64_t(nS);
        auto target = [&](std::int64_t k) { return c0 + double(k) * step; };
        std::int64_t k = 0;
        for (std::size_t j = 0; j + 1 < nInt; ++j) {
            f.kStart[j] = std::size_t(k);
            const double e = f.cum[j + 1];
            const double est = (e - c0) * invStep;  // NaN-free: cum and step are finite
            std::int64_t k1 = est > double(n) ? n : (est > double(k) ? std::int64_t(est) : k);
            while (k1 > k && !(target(k1 - 1) <= e)) --k1;
            while (k1 < n && target(k1) <= e) ++k1;
            k = k1;
        }
        f.kStart[nInt - 1] = std::size_t(k);
        f.kStart[nInt] = nS;
    }
    // tgt: the targets (fan-angle Newton step), then the u of the samples; tk: their t within the
    // span. Both padded by 3 for the 4-wide kernels.
    f.tk.resize(count + 3);
    f.tgt.resize(count + 3);
    intervalParams(nInt, f.kStart.data(), f.cum.data(), f.inv.data(), c0, step, f.tk.data());
    if (angle)
        for (std::size_t j = 0; j < nInt; ++j) {  // one Newton step on the angle
            if (!(f.cum[j + 1] - f.cum[j] > 0)) continue;
            const SpanPoly& q = f.polys[j / kSub];
            const double ta = double(j % kSub) / kSub;
            for (std::size_t k = std::max<std::size_t>(f.kStart[j], 1); k < f.kStart[j + 1]; ++k) {
                double t = f.tk[k];
                const Vec3 r = q.at(t) - line.laserOrigin, dr = q.deriv(t);
                const double x = r.dot(dir), y = r.dot(side), dx = dr.dot(dir), dy = dr.dot(side);
                const double sg = neg ? -1.0 : 1.0;
                const double th = sg * std::atan2(y, x);
                const double dth = sg * (x * dy - y * dx) / (x * x + y * y);
                if (dth != 0) t -= (th - (c0 + double(k) * step)) / dth;
                f.tk[k] = std::clamp(t, ta, ta + 1.0 / kSub);
            }
        }
#ifdef QS_HAVE_FMA_PATH
    const bool fma = haveAvx2Fma();
#endif
    // The points, and (for the weights) the u of the samples into tgt: span by span (the samples
    // of one span are consecutive), 4 at a time; one by one into organized cells.
    for (std::size_t s = 0; s < S; ++s) {
        const std::size_t k0 = f.kStart[s * kSub], k1 = f.kStart[(s + 1) * kSub];
        if (k1 == k0) continue;
        const SpanPoly& q = f.polys[s];
        if (!cells) {
            static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed xyz points");
#ifdef QS_HAVE_FMA_PATH
            if (fma)
                evalSamplesFma(k1 - k0, q, f.tk.data() + k0, outP[outBase + k0].data(), f.tgt.data() + k0);
            else
#endif
                evalSamples(k1 - k0, q, f.tk.data() + k0, outP[outBase + k0].data(), f.tgt.data() + k0);
        } else {
            for (std::size_t k = k0; k < k1; ++k) {
                const double t = f.tk[k];
                outP[cells[k]] = q.at(t).cast<float>();
                f.tgt[k] = q.u0 + t * (q.u1 - q.u0);
            }
        }
    }
    outP[cells ? cells[count - 1] : outBase + count - 1] = f.polys[S - 1].at(1.0).cast<float>();
    f.tgt[count - 1] = 1.0;
    if (!haveW) return;
    // Weights: linear in u between the input points. u gets a +inf sentinel at u[m], so that
    // the walk needs no bound test.
    f.u.resize(m + 1);
    f.u[m] = kInf;
    // The reciprocals of the input intervals, 4 wide (as many divisions as samples when the count
    // is kept, but not one by one on the scalar divider).
    f.invSeg.resize(m);
    if (m > 1) segmentReciprocals(m - 1, f.u.data(), f.invSeg.data() + 1);
    float* wo = outW.data() + outBase;  // organized: into a buffer, then into the cells
    if (cells) {
        f.wOut.resize(count);
        wo = f.wOut.data();
    }
    // Per input interval i (between u[i-1] and u[i]) the weight's start and slope in u, in one
    // element-wise pass, so that a sample costs its walk step, one multiply-add and the store:
    // w(uk) = w[i-1] + (uk - u[i-1]) (w[i] - w[i-1]) / (u[i] - u[i-1]) (the value of
    // (1 - b) w[i-1] + b w[i] up to the last bits of a double; the result is a float).
    f.wBase.resize(m);
    f.wSlope.resize(m);
    if (m > 1) weightSlopes(m - 1, w, f.invSeg.data() + 1, f.wBase.data() + 1, f.wSlope.data() + 1);
    const double* u = f.u.data();
    const double* wb = f.wBase.data();
    const double* ws = f.wSlope.data();
    std::size_t i = 0;
    std::size_t k = 0;
#ifdef QS_HAVE_FMA_PATH
    // The first sample by the scalar walk (i = 0 before it), then blocks of 4 (weightWalkAvx2)
    // until one does not qualify, one sample by the walk, and the blocks again.
    const bool vectorWalk = fma && m >= 9 && count >= 5;
#endif
    for (; k < count; ++k) {
#ifdef QS_HAVE_FMA_PATH
        if (vectorWalk && i >= 1) {
            k = weightWalkAvx2(k, count, f.tgt.data(), u, m, wb, ws, wo, i);
            if (k >= count) break;
        }
#endif
        const double uk = f.tgt[k];
        // A branch per step, not a branch-free step: that would chain each sample's start to
        // the previous sample's loads and compares (measured slower, as in the neighbour walk).
        while (u[i] <= uk) ++i;
        if (i - 1 >= m - 1)  // i == 0 (before the first point) or i >= m (past the last): one test
            wo[k] = i == 0 ? w[0] : w[m - 1];
        else
            wo[k] = float(wb[i] + (uk - u[i - 1]) * ws[i]);
    }
    if (cells)
        for (std::size_t c = 0; c < count; ++c) outW[cells[c]] = wo[c];
}

#ifdef QS_HAVE_FMA_PATH
/// sampleRunBody compiled for AVX2 (the FMA path; no contraction: the same values), so that its
/// own loops (the arc-length table, the reciprocals, the interval search) use it too.
__attribute__((noinline, target("avx2,fma"))) void sampleRunAvx2(const Scanline& line, const float* w, std::size_t m,
                                                                 double spacing, bool angle, FitBuffers& f,
                                                                 std::vector<Eigen::Vector3f>& outP, std::vector<float>& outW,
                                                                 bool haveW, std::size_t* cells) {
    sampleRunBody(line, w, m, spacing, angle, f, outP, outW, haveW, cells);
}
#endif

void sampleRun(const Scanline& line, const float* w, std::size_t m, double spacing, bool angle,
               FitBuffers& f, std::vector<Eigen::Vector3f>& outP, std::vector<float>& outW, bool haveW, std::size_t* cells) {
#ifdef QS_HAVE_FMA_PATH
    if (haveAvx2Fma()) {
        sampleRunAvx2(line, w, m, spacing, angle, f, outP, outW, haveW, cells);
        return;
    }
#endif
    sampleRunBody(line, w, m, spacing, angle, f, outP, outW, haveW, cells);
}

}  // namespace qs::pre
