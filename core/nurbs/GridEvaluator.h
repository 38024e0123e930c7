#pragma once
/// \file GridEvaluator.h
/// Batch evaluation of a NurbsSurface over a tensor grid of parameters (us x vs). The basis
/// functions and their derivatives (A2.3) are computed once per u and once per v value; the
/// v-contraction sum_b N_b^(l)(v) Pw_ab is computed once per (pole row a, v value) and kept in a
/// ring of p + 1 rows while the u span advances, shared by all u values whose span uses row a. Per
/// sample only the u-contraction and the rational quotient rule
/// (A4.4) remain, which makes 1 M samples of a bicubic surface a few tens of milliseconds.

#include "core/nurbs/NurbsSurface.h"

#include <algorithm>
#include <vector>

namespace qs {

class GridEvaluator {
public:
    /// `us`, `vs`: parameters (any order; each value must lie in the domain, else
    /// qs::InvalidArgument naming the index). `order` 0, 1 or 2. The surface must outlive this.
    GridEvaluator(const NurbsSurface& surface, std::vector<double> us, std::vector<double> vs, int order = 2);

    int sizeU() const noexcept { return int(m_us.size()); }
    int sizeV() const noexcept { return int(m_vs.size()); }
    const std::vector<double>& us() const noexcept { return m_us; }
    const std::vector<double>& vs() const noexcept { return m_vs; }

    /// Calls f(iu, iv, const SurfaceDerivatives&) for every sample; iu outer, grouped by u span.
    /// Invalid (undefined) samples are reported with d.valid == false. `rowBegin`/`rowEnd`
    /// restrict the u indices in the span-sorted order (for splitting work across threads; use
    /// 0 and sizeU() for all).
    template <class F>
    void forEach(F&& f, int rowBegin = 0, int rowEnd = -1) const;

private:
    const NurbsSurface* m_surface;
    std::vector<double> m_us, m_vs;
    int m_order;
    int m_p1, m_q1;
    std::vector<int> m_spanU, m_spanV;
    std::vector<double> m_nu, m_nv;  ///< per sample: 3 x (p+1) (resp. (q+1)) derivative rows
    std::vector<int> m_orderU;       ///< u indices sorted by span
};

template <class F>
void GridEvaluator::forEach(F&& f, int rowBegin, int rowEnd) const {
    const int nU = sizeU(), nV = sizeV();
    if (rowEnd < 0 || rowEnd > nU) rowEnd = nU;
    if (rowBegin >= rowEnd || nV == 0) return;
    const int p1 = m_p1, q1 = m_q1, order = m_order;
    const int nvPoles = m_surface->poleCountV();
    const auto& pw = m_surface->homogeneousPoles();
    // t[(iv * p1 + slot) * 3 + l] = sum_b Nv_b^(l)(v_iv) Pw(k, spanv - q + b) for pole row k in ring
    // slot k % p1. The contraction of a pole row does not depend on the u span, so when the span
    // advances by one only the one new pole row is contracted (a control net, with one grid row per
    // span, contracted every pole row p + 1 times before).
    std::vector<Eigen::Vector4d> t(std::size_t(nV) * std::size_t(p1) * 3);
    int slotRow[KnotVector::kMaxDegree + 1];
    int slotOf[KnotVector::kMaxDegree + 1];
    for (int a = 0; a < p1; ++a) slotRow[a] = -1;
    int cachedSpan = -1;
    SurfaceDerivatives d;
    Eigen::Vector4d h[6];
    for (int r = rowBegin; r < rowEnd; ++r) {
        const int iu = m_orderU[std::size_t(r)];
        const int su = m_spanU[std::size_t(iu)];
        if (su != cachedSpan) {
            cachedSpan = su;
            for (int a = 0; a < p1; ++a) {
                const int k = su - p1 + 1 + a;
                const int slot = k % p1;
                slotOf[a] = slot;
                if (slotRow[slot] == k) continue;
                slotRow[slot] = k;
                const Eigen::Vector4d* poleRow = &pw[std::size_t(k) * std::size_t(nvPoles)];
                for (int iv = 0; iv < nV; ++iv) {
                    const int sv = m_spanV[std::size_t(iv)];
                    const double* nv = &m_nv[std::size_t(iv) * std::size_t(3 * q1)];
                    const Eigen::Vector4d* row = poleRow + std::size_t(sv - q1 + 1);
                    Eigen::Vector4d t0 = Eigen::Vector4d::Zero(), t1 = Eigen::Vector4d::Zero(),
                                    t2 = Eigen::Vector4d::Zero();
                    if (order == 0) {
                        for (int b = 0; b < q1; ++b) t0 += nv[b] * row[b];
                    } else if (order == 1) {
                        for (int b = 0; b < q1; ++b) {
                            t0 += nv[b] * row[b];
                            t1 += nv[q1 + b] * row[b];
                        }
                    } else {
                        for (int b = 0; b < q1; ++b) {
                            t0 += nv[b] * row[b];
                            t1 += nv[q1 + b] * row[b];
                            t2 += nv[2 * q1 + b] * row[b];
                        }
                    }
                    Eigen::Vector4d* dst = &t[(std::size_t(iv) * std::size_t(p1) + std::size_t(slot)) * 3];
                    dst[0] = t0;
                    dst[1] = t1;
                    dst[2] = t2;
                }
            }
        }
        const double* nu = &m_nu[std::size_t(iu) * std::size_t(3 * p1)];
        for (int iv = 0; iv < nV; ++iv) {
            const Eigen::Vector4d* src = &t[std::size_t(iv) * std::size_t(p1) * 3];
            for (auto& x : h) x.setZero();
            for (int a = 0; a < p1; ++a) {
                const Eigen::Vector4d* ta = src + 3 * slotOf[a];
                const Eigen::Vector4d& t0 = ta[0];
                h[0] += nu[a] * t0;
                if (order >= 1) {
                    h[1] += nu[p1 + a] * t0;
                    h[2] += nu[a] * ta[1];
                }
                if (order >= 2) {
                    h[3] += nu[2 * p1 + a] * t0;
                    h[4] += nu[p1 + a] * ta[1];
                    h[5] += nu[a] * ta[2];
                }
            }
            rationalDerivatives(h, order, d);
            f(iu, iv, d);
        }
    }
}

}  // namespace qs
