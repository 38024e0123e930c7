#include "core/nurbs/NurbsSurface.h"

#include "core/common/Format.h"

#include "core/common/Error.h"
#include "core/common/MemoryAdvice.h"

#include "core/nurbs/NurbsMath.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace qs {

namespace {

std::string num(double v) { return formatNumber(v, 17); }

bool inKnotDomain(const KnotVector& kv, double u) {
    const double slack = 1e-12 * std::max(1.0, std::abs(kv.last() - kv.first()));
    return std::isfinite(u) && u >= kv.first() - slack && u <= kv.last() + slack;
}

/// A5.1 on one row of homogeneous poles; returns the new knots (the caller builds the KnotVector).
std::vector<Eigen::Vector4d> insertIntoRow(const std::vector<double>& U, int p, int k, int s, double u, int times,
                                           const std::vector<Eigen::Vector4d>& pw) {
    const int np = int(pw.size()) - 1;
    std::vector<Eigen::Vector4d> qw(std::size_t(np + 1 + times));
    for (int i = 0; i <= k - p; ++i) qw[std::size_t(i)] = pw[std::size_t(i)];
    for (int i = k - s; i <= np; ++i) qw[std::size_t(i + times)] = pw[std::size_t(i)];
    std::vector<Eigen::Vector4d> rw(std::size_t(p + 1));
    for (int i = 0; i <= p - s; ++i) rw[std::size_t(i)] = pw[std::size_t(k - p + i)];
    int l = 0;
    for (int j = 1; j <= times; ++j) {
        l = k - p + j;
        for (int i = 0; i <= p - j - s; ++i) {
            const double alpha = (u - U[std::size_t(l + i)]) / (U[std::size_t(i + k + 1)] - U[std::size_t(l + i)]);
            rw[std::size_t(i)] = alpha * rw[std::size_t(i + 1)] + (1.0 - alpha) * rw[std::size_t(i)];
        }
        qw[std::size_t(l)] = rw[0];
        qw[std::size_t(k + times - j - s)] = rw[std::size_t(p - j - s)];
    }
    for (int i = l + 1; i < k - s; ++i) qw[std::size_t(i)] = rw[std::size_t(i - l)];
    return qw;
}

}  // namespace

NurbsSurface::NurbsSurface(KnotVector knotsU, KnotVector knotsV, std::vector<Eigen::Vector3d> poles,
                           std::vector<double> weights)
    : m_knotsU(std::move(knotsU)), m_knotsV(std::move(knotsV)), m_poles(std::move(poles)) {
    if (m_knotsU.empty() || m_knotsV.empty()) throw InvalidArgument("NURBS surface: empty knot vector");
    const std::size_t n = std::size_t(poleCountU()) * std::size_t(poleCountV());
    if (m_poles.size() != n)
        throw InvalidArgument("NURBS surface: " + std::to_string(m_poles.size()) + " poles, but the knot vectors need " +
                              std::to_string(poleCountU()) + " x " + std::to_string(poleCountV()) + " = " +
                              std::to_string(n));
    if (weights.empty()) weights.assign(n, 1.0);
    if (weights.size() != n)
        throw InvalidArgument("NURBS surface: " + std::to_string(weights.size()) + " weights for " + std::to_string(n) +
                              " poles");
    rebuild(std::move(weights));
}

void NurbsSurface::rebuild(std::vector<double> weights) {
    bool any = false;
    if (m_pw.capacity() < m_poles.size()) {
        // A 2000 x 1000 net is 64 MB of homogeneous poles: back it with huge pages before the
        // loop below touches it (its 4 KB first-touch faults were most of the page-fault time of
        // the control-net approximation; docs/benchmarks.md).
        std::vector<Eigen::Vector4d>().swap(m_pw);
        m_pw.reserve(m_poles.size());
        adviseHugePages(m_pw.data(), m_poles.size() * sizeof(Eigen::Vector4d));
    }
    m_pw.resize(m_poles.size());
    for (std::size_t k = 0; k < m_poles.size(); ++k) {
        const Eigen::Vector3d& p = m_poles[k];
        const double w = weights[k];
        if (!p.allFinite() || !std::isfinite(w) || w < 0.0) {
            const std::string at = "(" + std::to_string(k / std::size_t(poleCountV())) + ", " +
                                   std::to_string(k % std::size_t(poleCountV())) + ")";
            if (!p.allFinite()) throw InvalidArgument("NURBS surface: pole " + at + " is not finite (NaN or inf)");
            throw InvalidArgument("NURBS surface: weight of pole " + at + " = " + num(w) + " must be finite and >= 0");
        }
        any = any || w > 0.0;
        m_pw[k] = Eigen::Vector4d(w * p.x(), w * p.y(), w * p.z(), w);
    }
    if (!any) throw InvalidArgument("NURBS surface: all weights are zero; the surface is undefined everywhere");
}

std::vector<double> NurbsSurface::weights() const {
    std::vector<double> w(m_pw.size());
    for (std::size_t k = 0; k < w.size(); ++k) w[k] = m_pw[k][3];
    return w;
}

bool NurbsSurface::inDomain(double u, double v) const noexcept {
    return inKnotDomain(m_knotsU, u) && inKnotDomain(m_knotsV, v);
}

bool NurbsSurface::evaluate(double u, double v, SurfaceDerivatives& out, int order) const {
    if (!inDomain(u, v))
        throw InvalidArgument("NURBS surface: (u, v) = (" + num(u) + ", " + num(v) + ") outside the domain [" +
                              num(m_knotsU.first()) + ", " + num(m_knotsU.last()) + "] x [" + num(m_knotsV.first()) +
                              ", " + num(m_knotsV.last()) + "]");
    if (order < 0 || order > 2)
        throw InvalidArgument("NURBS surface evaluate: order must be 0, 1 or 2, got " + std::to_string(order));
    u = std::clamp(u, m_knotsU.first(), m_knotsU.last());
    v = std::clamp(v, m_knotsV.first(), m_knotsV.last());
    const int p = degreeU(), q = degreeV();
    const int su = m_knotsU.findSpan(u), sv = m_knotsV.findSpan(v);
    double nu[3 * (KnotVector::kMaxDegree + 1)];
    double nv[3 * (KnotVector::kMaxDegree + 1)];
    m_knotsU.dersBasisFuns(su, u, order, nu);
    m_knotsV.dersBasisFuns(sv, v, order, nv);
    const int nvCount = poleCountV();
    Eigen::Vector4d h[6];
    for (auto& x : h) x.setZero();
    for (int a = 0; a <= p; ++a) {
        const Eigen::Vector4d* row = &m_pw[std::size_t(su - p + a) * std::size_t(nvCount) + std::size_t(sv - q)];
        // Contract along v first: t_l = sum_b N_b^(l)(v) Pw_ab.
        Eigen::Vector4d t0 = Eigen::Vector4d::Zero(), t1 = Eigen::Vector4d::Zero(), t2 = Eigen::Vector4d::Zero();
        for (int b = 0; b <= q; ++b) {
            t0 += nv[b] * row[b];
            if (order >= 1) t1 += nv[(q + 1) + b] * row[b];
            if (order >= 2) t2 += nv[2 * (q + 1) + b] * row[b];
        }
        h[0] += nu[a] * t0;
        if (order >= 1) {
            h[1] += nu[(p + 1) + a] * t0;
            h[2] += nu[a] * t1;
        }
        if (order >= 2) {
            h[3] += nu[2 * (p + 1) + a] * t0;
            h[4] += nu[(p + 1) + a] * t1;
            h[5] += nu[a] * t2;
        }
    }
    rationalDerivatives(h, order, out);
    return out.valid;
}

bool NurbsSurface::derivatives(double u, double v, int order, std::vector<Eigen::Vector3d>& skl) const {
    if (!inDomain(u, v))
        throw InvalidArgument("NURBS surface: (u, v) = (" + num(u) + ", " + num(v) + ") outside the domain");
    if (order < 0) throw InvalidArgument("NURBS surface: derivative order must be >= 0, got " + std::to_string(order));
    u = std::clamp(u, m_knotsU.first(), m_knotsU.last());
    v = std::clamp(v, m_knotsV.first(), m_knotsV.last());
    const int p = degreeU(), q = degreeV(), d1 = order + 1;
    const int su = m_knotsU.findSpan(u), sv = m_knotsV.findSpan(v);
    std::vector<double> nu(std::size_t(d1 * (p + 1))), nv(std::size_t(d1 * (q + 1)));
    m_knotsU.dersBasisFuns(su, u, order, nu.data());
    m_knotsV.dersBasisFuns(sv, v, order, nv.data());
    // A3.6 SurfaceDerivsAlg1 on homogeneous poles.
    std::vector<Eigen::Vector4d> h(std::size_t(d1 * d1), Eigen::Vector4d::Zero());
    for (int k = 0; k <= order; ++k)
        for (int l = 0; l <= order - k; ++l) {
            Eigen::Vector4d acc = Eigen::Vector4d::Zero();
            for (int a = 0; a <= p; ++a) {
                Eigen::Vector4d t = Eigen::Vector4d::Zero();
                for (int b = 0; b <= q; ++b)
                    t += nv[std::size_t(l * (q + 1) + b)] * m_pw[poleIndex(su - p + a, sv - q + b)];
                acc += nu[std::size_t(k * (p + 1) + a)] * t;
            }
            h[std::size_t(k * d1 + l)] = acc;
        }
    const double w = h[0][3];
    if (!(w > 0.0)) return false;
    // A4.4 RatSurfaceDerivs.
    skl.assign(std::size_t(d1 * d1), Eigen::Vector3d::Zero());
    auto A = [&](int k, int l) { return Eigen::Vector3d(h[std::size_t(k * d1 + l)].head<3>()); };
    auto W = [&](int k, int l) { return h[std::size_t(k * d1 + l)][3]; };
    for (int k = 0; k <= order; ++k)
        for (int l = 0; l <= order - k; ++l) {
            Eigen::Vector3d v2 = A(k, l);
            for (int j = 1; j <= l; ++j) v2 -= binomial(l, j) * W(0, j) * skl[std::size_t(k * d1 + l - j)];
            for (int i = 1; i <= k; ++i) {
                v2 -= binomial(k, i) * W(i, 0) * skl[std::size_t((k - i) * d1 + l)];
                Eigen::Vector3d v3 = Eigen::Vector3d::Zero();
                for (int j = 1; j <= l; ++j) v3 += binomial(l, j) * W(i, j) * skl[std::size_t((k - i) * d1 + l - j)];
                v2 -= binomial(k, i) * v3;
            }
            skl[std::size_t(k * d1 + l)] = v2 / w;
        }
    return true;
}

Eigen::Vector3d NurbsSurface::point(double u, double v) const {
    SurfaceDerivatives d;
    if (!evaluate(u, v, d, 0))
        throw InvalidArgument("NURBS surface: undefined at (u, v) = (" + num(u) + ", " + num(v) +
                              "): all poles with influence have weight 0");
    return d.p;
}

bool NurbsSurface::normal(double u, double v, Eigen::Vector3d& n) const {
    SurfaceDerivatives d;
    if (!evaluate(u, v, d, 1)) return false;
    const Eigen::Vector3d c = d.su.cross(d.sv);
    const double len = c.norm();
    if (!(len > 1e-300) || !(len > 1e-14 * d.su.norm() * d.sv.norm())) return false;
    n = c / len;
    return true;
}

void NurbsSurface::insertKnotU(double u, int times) {
    if (!inKnotDomain(m_knotsU, u)) throw InvalidArgument("NURBS surface insertKnotU: u = " + num(u) + " outside the domain");
    const int p = degreeU(), s = m_knotsU.multiplicity(u);
    if (times < 1 || s + times > p)
        throw InvalidArgument("NURBS surface insertKnotU: " + std::to_string(times) + " insertion(s) of " + num(u) +
                              " onto multiplicity " + std::to_string(s) + " exceeds degree " + std::to_string(p));
    const int k = m_knotsU.findSpan(u), nu = poleCountU(), nv = poleCountV();
    std::vector<Eigen::Vector4d> npw(std::size_t(nu + times) * std::size_t(nv));
    std::vector<Eigen::Vector4d> col(static_cast<std::size_t>(nu));
    for (int j = 0; j < nv; ++j) {
        for (int i = 0; i < nu; ++i) col[std::size_t(i)] = m_pw[poleIndex(i, j)];
        const auto q = insertIntoRow(m_knotsU.knots(), p, k, s, u, times, col);
        for (int i = 0; i < nu + times; ++i) npw[std::size_t(i) * std::size_t(nv) + std::size_t(j)] = q[std::size_t(i)];
    }
    std::vector<double> U = m_knotsU.knots();
    U.insert(U.begin() + k + 1, std::size_t(times), u);
    m_knotsU = KnotVector(p, std::move(U), "surface u knots");
    m_pw = std::move(npw);
    m_poles.resize(m_pw.size());
    for (std::size_t i = 0; i < m_pw.size(); ++i)
        m_poles[i] = m_pw[i][3] > 0.0 ? Eigen::Vector3d(m_pw[i].head<3>() / m_pw[i][3]) : Eigen::Vector3d(m_pw[i].head<3>());
}

void NurbsSurface::insertKnotV(double v, int times) {
    if (!inKnotDomain(m_knotsV, v)) throw InvalidArgument("NURBS surface insertKnotV: v = " + num(v) + " outside the domain");
    const int q = degreeV(), s = m_knotsV.multiplicity(v);
    if (times < 1 || s + times > q)
        throw InvalidArgument("NURBS surface insertKnotV: " + std::to_string(times) + " insertion(s) of " + num(v) +
                              " onto multiplicity " + std::to_string(s) + " exceeds degree " + std::to_string(q));
    const int k = m_knotsV.findSpan(v), nu = poleCountU(), nv = poleCountV();
    std::vector<Eigen::Vector4d> npw(std::size_t(nu) * std::size_t(nv + times));
    std::vector<Eigen::Vector4d> row(static_cast<std::size_t>(nv));
    for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) row[std::size_t(j)] = m_pw[poleIndex(i, j)];
        const auto r = insertIntoRow(m_knotsV.knots(), q, k, s, v, times, row);
        for (int j = 0; j < nv + times; ++j) npw[std::size_t(i) * std::size_t(nv + times) + std::size_t(j)] = r[std::size_t(j)];
    }
    std::vector<double> V = m_knotsV.knots();
    V.insert(V.begin() + k + 1, std::size_t(times), v);
    m_knotsV = KnotVector(q, std::move(V), "surface v knots");
    m_pw = std::move(npw);
    m_poles.resize(m_pw.size());
    for (std::size_t i = 0; i < m_pw.size(); ++i)
        m_poles[i] = m_pw[i][3] > 0.0 ? Eigen::Vector3d(m_pw[i].head<3>() / m_pw[i][3]) : Eigen::Vector3d(m_pw[i].head<3>());
}

std::vector<std::uint8_t> NurbsSurface::spanSupport() const {
    const auto spansU = m_knotsU.nonEmptySpans(), spansV = m_knotsV.nonEmptySpans();
    const int p = degreeU(), q = degreeV();
    std::vector<std::uint8_t> mask(spansU.size() * spansV.size(), 0);
    for (std::size_t a = 0; a < spansU.size(); ++a)
        for (std::size_t b = 0; b < spansV.size(); ++b) {
            int nonZero = 0;
            for (int i = spansU[a] - p; i <= spansU[a]; ++i)
                for (int j = spansV[b] - q; j <= spansV[b]; ++j) nonZero += weight(i, j) > 0.0 ? 1 : 0;
            mask[a * spansV.size() + b] = nonZero == 0 ? 0 : (nonZero == (p + 1) * (q + 1) ? 2 : 1);
        }
    return mask;
}

}  // namespace qs
