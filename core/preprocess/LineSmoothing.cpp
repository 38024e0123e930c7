// LineSmoothing: see LineSmoothing.h.
#include "core/preprocess/LineSmoothing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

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

}  // namespace qs::pre
