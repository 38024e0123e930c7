// LineSampling: sampleRun of LineResampling.h (sampling a fitted run at regular arc-length or
// projection-angle spacing), split from LineResampling.cpp (the fit) by responsibility.
#include "core/preprocess/LineResampling.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace qs::pre {

/// 3-point Gauss-Legendre on [t0, t1] of |C'(t)| of one span (exact for polynomials of degree 5).
inline double spanLength(const SpanPoly& q, double t0, double t1) {
    static constexpr double x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
    static constexpr double wt[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    const double h = 0.5 * (t1 - t0), c = 0.5 * (t1 + t0);
    double s = 0;
    for (int k = 0; k < 3; ++k) s += wt[k] * q.deriv(c + h * x[k]).norm();
    return s * h;
}

/// inv[i] = 1 / max(1e-300, u[i + 1] - u[i]) for the n intervals of u (4 wide in the avx2 clone).
QS_SIMD_CLONES void segmentReciprocals(std::size_t n, const double* __restrict u, double* __restrict inv) {
    for (std::size_t i = 0; i < n; ++i) {
        const double d = u[i + 1] - u[i];
        inv[i] = 1.0 / (d > 1e-300 ? d : 1e-300);
    }
}

/// C(t) = a + t (b + t (c + t d)) of one span at the cnt parameters t into xyz (packed), and
/// u = u0 + t (u1 - u0): SpanPoly::at coordinate by coordinate, the same operations (no FMA
/// contraction), 4 samples at a time in the clones.
QS_SIMD_CLONES void evalSamples(std::size_t cnt, const SpanPoly& q, const double* __restrict t,
                                double* __restrict xyz, double* __restrict u) {
    const double ax = q.a.x(), ay = q.a.y(), az = q.a.z(), bx = q.b.x(), by = q.b.y(), bz = q.b.z();
    const double cx = q.c.x(), cy = q.c.y(), cz = q.c.z(), dx = q.d.x(), dy = q.d.y(), dz = q.d.z();
    const double u0 = q.u0, du = q.u1 - q.u0;
    for (std::size_t i = 0; i < cnt; ++i) {
        const double ti = t[i];
        xyz[3 * i] = ax + ti * (bx + ti * (cx + ti * dx));
        xyz[3 * i + 1] = ay + ti * (by + ti * (cy + ti * dy));
        xyz[3 * i + 2] = az + ti * (bz + ti * (cz + ti * dz));
        u[i] = u0 + ti * du;
    }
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
    // Output slots written in place (no push_back per sample).
    const std::size_t outBase = outP.size();
    if (!cells) {
        outP.resize(outBase + count);
        // outW grows by insert from a buffer of the run's size (a resize would zero-fill the
        // new tail on every line, as outW is cleared per line).
        if (haveW) {
            f.wOut.resize(count);
            outW.insert(outW.end(), f.wOut.begin(), f.wOut.end());
        }
    }
    // In passes over the samples, so that the three divisions per sample are independent of
    // one another and of the table walk (the same expressions as one loop per sample, so the
    // values are the same). Targets:
    f.tgt.resize(count);
    f.tk.resize(count);
    f.jk.resize(count);
    // Reciprocals of the table intervals (one division per interval, not per sample; 0 for an
    // empty one).
    f.inv.resize(T - 1);
    for (std::size_t j = 0; j + 1 < T; ++j) {
        const double den = f.cum[j + 1] - f.cum[j];
        f.inv[j] = den > 0 ? 1.0 / den : 0.0;
    }
    // Per sample k: the target c0 + k (total / (count - 1)) (one division in all), its table
    // interval (the first one from that of sample k - 1 on whose end is not below the target, or
    // the last one) and the curve parameter within the span, t in [0, 1], linear in the interval.
    {
        const double step = total / double(count - 1);
        double kd = 0.0;
        std::size_t j = 0;
        for (std::size_t k = 0; k < count; ++k, kd += 1.0) {
            const double tg = c0 + kd * step;
            while (j + 2 < T && f.cum[j + 1] < tg) ++j;
            f.tgt[k] = tg;
            f.jk[k] = j;
            const double ta = double(j % kSub) / kSub;
            const double a = std::clamp((tg - f.cum[j]) * f.inv[j], 0.0, 1.0);
            f.tk[k] = ta + a / kSub;
        }
    }
    if (angle)
        for (std::size_t k = 1; k + 1 < count; ++k) {  // one Newton step on the angle
            const std::size_t j = f.jk[k];
            if (!(f.cum[j + 1] - f.cum[j] > 0)) continue;
            const SpanPoly& q = f.polys[j / kSub];
            const double ta = double(j % kSub) / kSub;
            double t = f.tk[k];
            {
                const Vec3 r = q.at(t) - line.laserOrigin, dr = q.deriv(t);
                const double x = r.dot(dir), y = r.dot(side), dx = dr.dot(dir), dy = dr.dot(side);
                const double sg = neg ? -1.0 : 1.0;
                const double th = sg * std::atan2(y, x);
                const double dth = sg * (x * dy - y * dx) / (x * x + y * y);
                if (dth != 0) t -= (th - f.tgt[k]) / dth;
            }
            f.tk[k] = std::clamp(t, ta, ta + 1.0 / kSub);
        }
    // The points, and (for the weights) the u of the samples into tgt: span by span (the samples
    // of one span are consecutive), 4 at a time; one by one into organized cells.
    if (!cells) {
        static_assert(sizeof(Vec3) == 3 * sizeof(double), "packed xyz points");
        for (std::size_t k0 = 0; k0 + 1 < count;) {
            const std::size_t sp = f.jk[k0] / kSub;
            std::size_t k1 = k0 + 1;
            while (k1 + 1 < count && f.jk[k1] / kSub == sp) ++k1;
            evalSamples(k1 - k0, f.polys[sp], f.tk.data() + k0, outP[outBase + k0].data(), f.tgt.data() + k0);
            k0 = k1;
        }
    } else {
        for (std::size_t k = 0; k + 1 < count; ++k) {
            const SpanPoly& q = f.polys[f.jk[k] / kSub];
            const double t = f.tk[k];
            outP[cells[k]] = q.at(t);
            f.tgt[k] = q.u0 + t * (q.u1 - q.u0);
        }
    }
    outP[cells ? cells[count - 1] : outBase + count - 1] = f.polys[S - 1].at(1.0);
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
    std::size_t i = 0;
    for (std::size_t k = 0; k < count; ++k) {
        const double uk = f.tgt[k];
        // A branch per step, not a branch-free step: that would chain each sample's start to
        // the previous sample's loads and compares (measured slower, as in the neighbour walk).
        while (f.u[i] <= uk) ++i;
        float wk;
        if (i == 0) wk = w[0];
        else if (i >= m) wk = w[m - 1];
        else {
            const double b = (uk - f.u[i - 1]) * f.invSeg[i];
            wk = float((1 - b) * w[i - 1] + b * w[i]);
        }
        outW[cells ? cells[k] : outBase + k] = wk;
    }
}

}  // namespace qs::pre
