#include "core/analysis/Curvature.h"

#include <Eigen/Geometry>

#include <cmath>

namespace qs {

double shapeIndex(double k1, double k2) noexcept {
    const double diff = k1 - k2, sum = k1 + k2;
    if (diff == 0.0 && sum == 0.0) return 0.0;
    return (2.0 / M_PI) * std::atan2(sum, diff);
}

CurvatureValues curvatureValues(const SurfaceDerivatives& d, const CurvatureOptions& options) {
    CurvatureValues c;
    if (!d.valid) return c;
    const double E = d.su.dot(d.su), F = d.su.dot(d.sv), G = d.sv.dot(d.sv);
    const double det = E * G - F * F;
    if (!(det > 1e-20 * (E + G) * (E + G))) return c;
    const double invLen = 1.0 / std::sqrt(det);
    Eigen::Vector3d n = d.su.cross(d.sv) * invLen;
    if (options.flipNormal) n = -n;
    const double L = d.suu.dot(n), M = d.suv.dot(n), N = d.svv.dot(n);
    const double inv = 1.0 / det;
    c.valid = true;
    c.normal = n;
    c.gaussian = (L * N - M * M) * inv;
    c.mean = (L * G - 2.0 * F * M + E * N) * 0.5 * inv;
    // ((k1 - k2) / 2)^2 = H^2 - K = ((L G - N E)^2 / 4 + (M E - L F)^2 ... written without the
    // cancellation of H^2 - K: with a = L G - N E, b = 2 (M E - L F) / ... see curvatureFromDerivatives.
    const double c11 = std::sqrt(E), c12 = F / c11, c22 = det / (c11 * std::sqrt(det));
    const double i11 = 1.0 / c11, i12 = -c12 / (c11 * c22), i22 = 1.0 / c22;
    const double wa = i11 * i11 * L, wb = i11 * (i12 * L + i22 * M), wc = i12 * i12 * L + 2.0 * i12 * i22 * M + i22 * i22 * N;
    const double half = 0.5 * (wa - wc);
    const double disc = std::sqrt(half * half + wb * wb);
    c.k1 = 0.5 * (wa + wc) + disc;
    c.k2 = 0.5 * (wa + wc) - disc;
    return c;
}

CurvatureSample curvatureFromDerivatives(const SurfaceDerivatives& d, const CurvatureOptions& options) {
    CurvatureSample c;
    if (!d.valid) return c;
    const double E = d.su.dot(d.su), F = d.su.dot(d.sv), G = d.sv.dot(d.sv);
    const Eigen::Vector3d cr = d.su.cross(d.sv);
    const double det = E * G - F * F;
    if (!(det > 1e-20 * (E + G) * (E + G))) return c;
    const double invArea = 1.0 / std::sqrt(det);  // |Su x Sv|^2 = EG - F^2
    Eigen::Vector3d n = cr * invArea;
    if (options.flipNormal) n = -n;
    const double L = d.suu.dot(n), M = d.suv.dot(n), N = d.svv.dot(n);
    c.valid = true;
    c.point = d.p;
    c.normal = n;
    c.E = E, c.F = F, c.G = G, c.L = L, c.M = M, c.N = N;
    const double inv = 1.0 / det;
    c.gaussian = (L * N - M * M) * inv;
    c.mean = (L * G - 2.0 * F * M + E * N) * 0.5 * inv;
    // Principal curvatures and directions from the shape operator in the orthonormal tangent
    // basis (e1 = Su/|Su|, e2 = n x e1), where it is the symmetric W = C^-T II C^-1 with
    // [Su Sv] = [e1 e2] C. The closed form H +- sqrt(H^2 - K) loses half the digits near umbilics.
    // c11 = |Su|, c12 = F / c11, c22 = e2.Sv = |Su x Sv| / c11 (orientation of n kept by the flip).
    const double c11 = std::sqrt(E), i11 = 1.0 / c11;
    const Eigen::Vector3d e1 = d.su * i11, e2 = n.cross(e1);
    // C^-1 = [[1/c11, -c12/(c11 c22)], [0, 1/c22]]
    const double flip = options.flipNormal ? -1.0 : 1.0;
    const double i12 = -flip * F * i11 * invArea, i22 = flip * c11 * invArea;
    // W = Ci^T II Ci with II = [[L, M], [M, N]], Ci = [[i11, i12], [0, i22]]
    const double wa = i11 * i11 * L;
    const double wb = i11 * (i12 * L + i22 * M);
    const double wc = i12 * i12 * L + 2.0 * i12 * i22 * M + i22 * i22 * N;
    const double half = 0.5 * (wa - wc);
    const double disc = std::sqrt(half * half + wb * wb);
    c.k1 = 0.5 * (wa + wc) + disc;
    c.k2 = 0.5 * (wa + wc) - disc;
    // Eigenvector of W for k1 without trigonometry: with half = disc cos 2t, wb = disc sin 2t,
    // (half + disc, wb) = 2 disc cos t (cos t, sin t) and (wb, disc - half) = 2 disc sin t (cos t, sin t);
    // take the better conditioned one, oriented so that cos t >= 0 (t = atan2(wb, half) / 2).
    double a1 = 1.0, a2 = 0.0;  // umbilic: any direction, e1 by convention
    if (disc > 1e-12 * (std::abs(c.k1) + std::abs(c.k2))) {
        if (half >= 0.0) {
            a1 = half + disc;
            a2 = wb;
        } else {
            const double s = wb < 0.0 ? -1.0 : 1.0;
            a1 = s * wb;
            a2 = s * (disc - half);
        }
        const double invLen = 1.0 / std::sqrt(a1 * a1 + a2 * a2);
        a1 *= invLen;
        a2 *= invLen;
    }
    c.dir1 = a1 * e1 + a2 * e2;
    c.dir2 = n.cross(c.dir1);
    c.shapeIndex = shapeIndex(c.k1, c.k2);
    c.curvedness = std::sqrt(0.5 * (c.k1 * c.k1 + c.k2 * c.k2));
    return c;
}

CurvatureSample curvatureAt(const NurbsSurface& surface, double u, double v, const CurvatureOptions& options) {
    SurfaceDerivatives d;
    surface.evaluate(u, v, d, 2);
    return curvatureFromDerivatives(d, options);
}

}  // namespace qs
