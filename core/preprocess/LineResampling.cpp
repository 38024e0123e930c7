// LineResampling: see LineResampling.h.
#include "core/preprocess/LineResampling.h"

#include "core/preprocess/PreprocessSimd.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#ifdef QS_HAVE_FMA_PATH  // PreprocessCommon.h
#include <immintrin.h>
#endif

namespace qs::pre {

/// u[i] /= len for the n values (true division, 4-wide in the avx2 clone).
QS_SIMD_CLONES void divideAll(std::size_t n, double* __restrict u, double len) {
    for (std::size_t i = 0; i < n; ++i) u[i] /= len;
}

/// Squared deviation d2[i] = |c_i - p_i|^2 of each of the m points from the curve, c_i =
/// N0 P[s-3] + N1 P[s-2] + N2 P[s-1] + N3 P[s] (s = span[i], N = the 4 basis values of point i;
/// nP poles). One point at a time with x, y, z in the lanes of a 4-double vector (AVX in the avx2
/// clone): the 4 poles are contiguous, so each is one unaligned load (the 4th lane reads the next
/// double and is ignored; the last points, whose load would pass the end, go scalar). The same
/// operations in the same order as Eigen's Vec3 expression and squaredNorm ((dx^2 + dy^2) +
/// dz^2), no contraction (the avx2 clone has no FMA): the same values.
typedef double V4d __attribute__((vector_size(32)));
QS_SIMD_CLONES void deviations(std::size_t m, const int* __restrict span, const double* __restrict N,
                               const double* __restrict P, std::size_t nP, const double* __restrict p,
                               double* __restrict d2) {
    for (std::size_t i = 0; i < m; ++i) {
        const std::size_t s = std::size_t(span[i]);
        const double* a = P + 3 * (s - 3);
        const double n0 = N[4 * i], n1 = N[4 * i + 1], n2 = N[4 * i + 2], n3 = N[4 * i + 3];
        if (s + 1 < nP && i + 1 < m) {
            V4d a0, a1, a2, a3, q;
            std::memcpy(&a0, a, sizeof(V4d));
            std::memcpy(&a1, a + 3, sizeof(V4d));
            std::memcpy(&a2, a + 6, sizeof(V4d));
            std::memcpy(&a3, a + 9, sizeof(V4d));
            std::memcpy(&q, p + 3 * i, sizeof(V4d));
            const V4d d = (((n0 * a0 + n1 * a1) + n2 * a2) + n3 * a3) - q;
            const V4d dd = d * d;
            d2[i] = (dd[0] + dd[1]) + dd[2];
        } else {
            const double cx = ((n0 * a[0] + n1 * a[3]) + n2 * a[6]) + n3 * a[9];
            const double cy = ((n0 * a[1] + n1 * a[4]) + n2 * a[7]) + n3 * a[10];
            const double cz = ((n0 * a[2] + n1 * a[5]) + n2 * a[8]) + n3 * a[11];
            const double dx = cx - p[3 * i], dy = cy - p[3 * i + 1], dz = cz - p[3 * i + 2];
            d2[i] = (dx * dx + dy * dy) + dz * dz;
        }
    }
}


/// Fits the run and refines the knots; on success f holds the curve (polys built).
RunFit fitRun(const Vec3* p, const float* w, std::size_t m, const ResampleParams& rp, FitBuffers& f) {
    RunFit res;
    f.u.resize(m);
    f.u[0] = 0.0;
    // Chord lengths: squared norms, then Eigen's packet sqrt over all of them (IEEE sqrt, the same
    // values as norm() = sqrt(squaredNorm()) one by one, which waited on a scalar sqrt per point),
    // then the running sum (u[i - 1] + |d|, the same additions). (A cloned kernel with std::sqrt
    // stays scalar: the errno call blocks vectorisation.)
#ifdef QS_HAVE_FMA_PATH
    const bool fma = haveAvx2Fma();
    if (fma) {
        chordParamsAvx2(m, p->data(), f.u.data());
    } else
#else
    const bool fma = false;
#endif
    {
        for (std::size_t i = 1; i < m; ++i) f.u[i] = (p[i] - p[i - 1]).squaredNorm();
        if (m > 1) {
            Eigen::Map<Eigen::ArrayXd> chord(f.u.data() + 1, Eigen::Index(m - 1));
            chord = chord.sqrt();
        }
        for (std::size_t i = 1; i < m; ++i) f.u[i] = f.u[i - 1] + f.u[i];
    }
    const double len = f.u[m - 1];
    if (!(len > 0)) {
        res.stop = ResampleStop::CannotRefine;
        return res;
    }
    divideAll(m, f.u.data(), len);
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
        evalBasis(f, m, n, fma);
        solveFit(f, p, w, fma);
        // Largest deviation per span, from the basis values already at hand: the points of a
        // span are consecutive (spanRuns), each span occurs once.
        f.spanErr.assign(std::size_t(n), 0.0);
        f.spanCount.assign(std::size_t(n), 0);
        double maxDev2 = 0;
#ifdef QS_HAVE_FMA_PATH
        if (fma) {
            for (const SpanRun& sr : f.spanRuns) {
                const double e = spanDeviationsBlockedFma(sr.end - sr.begin, m - sr.begin, f.N.data() + sr.nOff,
                                                          f.P[std::size_t(sr.span - kDeg)].data(),
                                                          f.u.data() + sr.begin, p + sr.begin);
                f.spanErr[std::size_t(sr.span)] = e;
                f.spanCount[std::size_t(sr.span)] = int(sr.end - sr.begin);
                maxDev2 = std::max(maxDev2, e);
            }
        } else
#endif
        {
            f.d2.resize(m);
            if (m > 0) deviations(m, f.span.data(), f.N.data(), f.P.data()->data(), f.P.size(), p->data(), f.d2.data());
            for (const SpanRun& sr : f.spanRuns) {
                double e = 0.0;
                for (std::size_t i = sr.begin; i < sr.end; ++i) e = std::max(e, f.d2[i]);
                f.spanErr[std::size_t(sr.span)] = e;
                f.spanCount[std::size_t(sr.span)] = int(sr.end - sr.begin);
                maxDev2 = std::max(maxDev2, e);
            }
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

}  // namespace qs::pre
