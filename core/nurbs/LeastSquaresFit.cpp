#include "core/nurbs/LeastSquaresFit.h"

#include "core/common/Error.h"
#include "core/nurbs/GridParameterisation.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

namespace qs {

namespace {

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the Legendre recurrence).
void gaussLegendre(int n, std::vector<double>& x, std::vector<double>& w) {
    x.resize(std::size_t(n));
    w.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) {
        double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0, p1 = 0.0;
            for (int k = 1; k <= n; ++k) {
                const double p2 = p1;
                p1 = p0;
                p0 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p2) / k;
            }
            dp = n * (z * p0 - p1) / (z * z - 1.0);
            const double dz = p0 / dp;
            z -= dz;
            if (std::abs(dz) < 1e-16) break;
        }
        x[std::size_t(i)] = z;
        w[std::size_t(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

/// Banded 1D Gram matrices G_d[i][j] = integral N_i^(d) N_j^(d) du, d = 0, 1, 2; layout
/// g[d][i * (2p + 1) + (j - i + p)].
std::vector<std::vector<double>> gramMatrices(const KnotVector& kv) {
    const int p = kv.degree(), n = kv.poleCount(), bw = 2 * p + 1;
    std::vector<std::vector<double>> g(3, std::vector<double>(std::size_t(n * bw), 0.0));
    std::vector<double> gx, gw, ders(std::size_t(3 * (p + 1)));
    gaussLegendre(p + 1, gx, gw);
    for (int s : kv.nonEmptySpans()) {
        const double a = kv[s], b = kv[s + 1], half = 0.5 * (b - a), mid = 0.5 * (a + b);
        for (std::size_t k = 0; k < gx.size(); ++k) {
            const double u = mid + half * gx[k], wt = half * gw[k];
            kv.dersBasisFuns(s, u, 2, ders.data());
            for (int d = 0; d < 3; ++d)
                for (int a1 = 0; a1 <= p; ++a1)
                    for (int a2 = 0; a2 <= p; ++a2)
                        g[std::size_t(d)][std::size_t((s - p + a1) * bw + (a2 - a1 + p))] +=
                            wt * ders[std::size_t(d * (p + 1) + a1)] * ders[std::size_t(d * (p + 1) + a2)];
        }
    }
    return g;
}

struct Basis1D {
    std::vector<int> span;
    std::vector<double> n;  // (p + 1) per parameter
};

Basis1D basisAt(const KnotVector& kv, const std::vector<double>& params) {
    Basis1D b;
    const int p1 = kv.degree() + 1;
    b.span.resize(params.size());
    b.n.resize(params.size() * std::size_t(p1));
    for (std::size_t i = 0; i < params.size(); ++i) {
        b.span[i] = kv.findSpan(params[i]);
        kv.basisFuns(b.span[i], params[i], &b.n[i * std::size_t(p1)]);
    }
    return b;
}

/// The normal equations in the stencil layout of the control net: entry (k, dI, dJ) couples
/// pole k = I * nv + J with pole (I + dI, J + dJ), |dI| <= p, |dJ| <= q.
struct StencilSystem {
    int nu = 0, nv = 0, p = 0, q = 0;
    std::vector<double> band;
    double at(int I, int J, int dI, int dJ) const {
        return band[(std::size_t(I) * std::size_t(nv) + std::size_t(J)) * std::size_t((2 * p + 1) * (2 * q + 1)) +
                    std::size_t((dI + p) * (2 * q + 1) + dJ + q)];
    }
};

/// Dense banded Cholesky factor of the block of poles [i0, i1) x [j0, j1) (natural ordering,
/// the shorter side inner, so the bandwidth is p * inner + q). Row l stores columns l - b .. l.
class TileFactor {
public:
    /// Polls `cancel` every kPollRows factor rows; a raised flag stops the factorisation
    /// (cancelled() true, ok() false).
    TileFactor(const StencilSystem& s, int i0, int i1, int j0, int j1, const ProgressSink* cancel)
        : m_i0(i0), m_i1(i1), m_j0(j0), m_j1(j1) {
        m_innerJ = (j1 - j0) <= (i1 - i0);
        const int ti = i1 - i0, tj = j1 - j0;
        m_inner = m_innerJ ? tj : ti;
        m_n = ti * tj;
        m_b = m_innerJ ? s.p * tj + s.q : s.q * ti + s.p;
        m_l.assign(std::size_t(m_n) * std::size_t(m_b + 1), 0.0);
        for (int I = i0; I < i1; ++I)
            for (int J = j0; J < j1; ++J) {
                const int l = local(I, J);
                for (int dI = -s.p; dI <= s.p; ++dI)
                    for (int dJ = -s.q; dJ <= s.q; ++dJ) {
                        const int I2 = I + dI, J2 = J + dJ;
                        if (I2 < i0 || I2 >= i1 || J2 < j0 || J2 >= j1) continue;
                        const int l2 = local(I2, J2);
                        if (l2 > l) continue;
                        m_l[std::size_t(l) * std::size_t(m_b + 1) + std::size_t(l2 - l + m_b)] = s.at(I, J, dI, dJ);
                    }
            }
        // Left-looking band Cholesky: L(i,j) = (A(i,j) - sum_k L(i,k) L(j,k)) / L(j,j).
        const int b = m_b, w = b + 1;
        // Rows between two cancel polls: about 64 M multiply-adds at the widest band.
        const int pollRows = std::max(16, int(64000000 / (std::int64_t(w) * std::int64_t(w))));
        for (int i = 0; i < m_n; ++i) {
            if (i % pollRows == 0 && isCancelled(cancel)) {
                m_cancelled = true;
                m_ok = false;
                return;
            }
            double* li = &m_l[std::size_t(i) * std::size_t(w)];
            const int jStart = std::max(0, i - b);
            for (int j = jStart; j <= i; ++j) {
                const double* lj = &m_l[std::size_t(j) * std::size_t(w)];
                // Overlap k in [max(i - b, j - b, 0), j - 1]: li[k - i + b], lj[k - j + b].
                const int k0 = std::max(jStart, j - b);
                const int len = j - k0;
                double sum = li[j - i + b];
                if (len > 0)
                    sum -= Eigen::Map<const Eigen::VectorXd>(li + (k0 - i + b), len)
                               .dot(Eigen::Map<const Eigen::VectorXd>(lj + (k0 - j + b), len));
                if (j < i) {
                    li[j - i + b] = sum / lj[b];
                } else {
                    if (!(sum > 1e-14 * std::abs(li[b]) + 1e-300)) {
                        m_ok = false;
                        return;
                    }
                    li[b] = std::sqrt(sum);
                }
            }
        }
    }
    bool ok() const noexcept { return m_ok; }
    bool cancelled() const noexcept { return m_cancelled; }
    int local(int I, int J) const noexcept {
        return m_innerJ ? (I - m_i0) * (m_j1 - m_j0) + (J - m_j0) : (J - m_j0) * (m_i1 - m_i0) + (I - m_i0);
    }
    /// Solves L L^T x = y in place for the three coordinate columns of y (each indexed by local()).
    void solve(Eigen::MatrixX3d& y) const {
        const int b = m_b, w = b + 1;
        for (int i = 0; i < m_n; ++i) {
            const double* li = &m_l[std::size_t(i) * std::size_t(w)];
            const int k0 = std::max(0, i - b), len = i - k0;
            const Eigen::Map<const Eigen::VectorXd> row(li + (k0 - i + b), len);
            for (int d = 0; d < 3; ++d) y(i, d) = (y(i, d) - row.dot(y.col(d).segment(k0, len))) / li[b];
        }
        for (int i = m_n - 1; i >= 0; --i) {
            const double* li = &m_l[std::size_t(i) * std::size_t(w)];
            const int k0 = std::max(0, i - b), len = i - k0;
            const Eigen::Map<const Eigen::VectorXd> row(li + (k0 - i + b), len);
            for (int d = 0; d < 3; ++d) {
                y(i, d) /= li[b];
                y.col(d).segment(k0, len) -= y(i, d) * row;
            }
        }
    }
    int i0() const noexcept { return m_i0; }
    int i1() const noexcept { return m_i1; }
    int j0() const noexcept { return m_j0; }
    int j1() const noexcept { return m_j1; }
    int size() const noexcept { return m_n; }

private:
    int m_i0, m_i1, m_j0, m_j1;
    bool m_innerJ = true;
    int m_inner = 0, m_n = 0, m_b = 0;
    bool m_ok = true;
    bool m_cancelled = false;
    std::vector<double> m_l;
};

/// Block Gauss-Seidel over tiles of the control net, each tile solved exactly by its band
/// Cholesky factor: the surface stays ONE B-spline (C^(p-1) across tile borders); the tiles only
/// split the linear algebra. Returns the number of sweeps; throws on a singular tile, and
/// OperationCancelled when `cancel` asks to stop (polled during each factorisation and per tile
/// of every sweep).
int solveTiled(const StencilSystem& s, const std::vector<Eigen::Vector3d>& rhs, std::vector<Eigen::Vector3d>& x,
               int tileSize, double tolMm, int maxSweeps, const std::string& singular, const ProgressSink* cancel) {
    std::vector<TileFactor> tiles;
    const int ntI = std::max(1, (s.nu + tileSize - 1) / tileSize), ntJ = std::max(1, (s.nv + tileSize - 1) / tileSize);
    tiles.reserve(std::size_t(ntI * ntJ));
    for (int a = 0; a < ntI; ++a)
        for (int b = 0; b < ntJ; ++b) {
            tiles.emplace_back(s, s.nu * a / ntI, s.nu * (a + 1) / ntI, s.nv * b / ntJ, s.nv * (b + 1) / ntJ, cancel);
            if (tiles.back().cancelled()) throw OperationCancelled("least-squares fit: cancelled while factoring");
            if (!tiles.back().ok()) throw InvalidArgument(singular);
        }
    Eigen::MatrixX3d y;
    const int sweepsCap = tiles.size() == 1 ? 1 : maxSweeps;
    int sweep = 0;
    for (; sweep < sweepsCap; ++sweep) {
        double maxChange = 0.0;
        for (const TileFactor& t : tiles) {
            throwIfCancelled(cancel, "least-squares fit");
            y.resize(t.size(), 3);
            for (int I = t.i0(); I < t.i1(); ++I)
                for (int J = t.j0(); J < t.j1(); ++J) {
                    Eigen::Vector3d r = rhs[std::size_t(I) * std::size_t(s.nv) + std::size_t(J)];
                    const bool border = I - t.i0() < s.p || t.i1() - 1 - I < s.p || J - t.j0() < s.q || t.j1() - 1 - J < s.q;
                    if (border)
                        for (int dI = -s.p; dI <= s.p; ++dI)
                            for (int dJ = -s.q; dJ <= s.q; ++dJ) {
                                const int I2 = I + dI, J2 = J + dJ;
                                if (I2 < 0 || I2 >= s.nu || J2 < 0 || J2 >= s.nv) continue;
                                if (I2 >= t.i0() && I2 < t.i1() && J2 >= t.j0() && J2 < t.j1()) continue;
                                r -= s.at(I, J, dI, dJ) * x[std::size_t(I2) * std::size_t(s.nv) + std::size_t(J2)];
                            }
                    y.row(t.local(I, J)) = r.transpose();
                }
            t.solve(y);
            for (int I = t.i0(); I < t.i1(); ++I)
                for (int J = t.j0(); J < t.j1(); ++J) {
                    Eigen::Vector3d& xi = x[std::size_t(I) * std::size_t(s.nv) + std::size_t(J)];
                    const Eigen::Vector3d ni = y.row(t.local(I, J)).transpose();
                    maxChange = std::max(maxChange, (ni - xi).cwiseAbs().maxCoeff());
                    xi = ni;
                }
        }
        if (maxChange <= tolMm) {
            ++sweep;
            break;
        }
    }
    return sweep;
}

struct SingleFit {
    NurbsSurface surface;
    std::string solver;
    int iterations = 0;
};

/// One fit with a ctrlU x ctrlV net. Throws OperationCancelled when `cancel` asks to stop (polled
/// per block of about 64 k knots of the assembly and inside the tiled solver).
SingleFit solveOnce(const QuadGrid& grid, const GridParameters& gp, const std::vector<float>& w, int ctrlU, int ctrlV,
                    const LsqFitParams& prm, const ProgressSink* cancel) {
    const int rows = grid.rows(), cols = grid.cols();
    const int p = prm.degreeU, q = prm.degreeV, p1 = p + 1, q1 = q + 1;
    const KnotVector ku = KnotVector::approximation(p, ctrlU, gp.rowParams);
    const KnotVector kv = KnotVector::approximation(q, ctrlV, gp.colParams);
    const Basis1D bu = basisAt(ku, gp.rowParams), bv = basisAt(kv, gp.colParams);
    const int nu = ctrlU, nv = ctrlV, bwU = 2 * p + 1, bwV = 2 * q + 1, stencil = bwU * bwV;
    const std::size_t unknowns = std::size_t(nu) * std::size_t(nv);
    std::vector<double> band(unknowns * std::size_t(stencil), 0.0);
    std::vector<Eigen::Vector3d> rhs(unknowns, Eigen::Vector3d::Zero());
    std::vector<double> rowSum(unknowns, 0.0);  // sum_rc w N_k: for the CG start

    // Data term, per grid row r: B_r[J][J'] = sum_c w_rc Nv_J Nv_J', b_r[J] = sum_c w_rc Nv_J P_rc,
    // then A += (Nu Nu^T) (x) B_r and rhs += Nu (x) b_r.
    std::vector<double> B(static_cast<std::size_t>(nv * bwV));
    std::vector<Eigen::Vector3d> b(static_cast<std::size_t>(nv));
    std::vector<double> bs(static_cast<std::size_t>(nv));
    const auto& pos = grid.positions();
    double wSum = 0.0;
    const int pollRows = std::max(1, 65536 / std::max(1, cols));
    for (int r = 0; r < rows; ++r) {
        if (r % pollRows == 0) throwIfCancelled(cancel, "least-squares fit");
        std::fill(B.begin(), B.end(), 0.0);
        std::fill(b.begin(), b.end(), Eigen::Vector3d::Zero());
        std::fill(bs.begin(), bs.end(), 0.0);
        int jLo = nv, jHi = -1;
        for (int c = 0; c < cols; ++c) {
            const std::size_t i = grid.index(r, c);
            const double wi = w[i];
            if (wi <= 0.0) continue;
            wSum += wi;
            const Eigen::Vector3d x = pos[i].cast<double>();
            const int sv = bv.span[std::size_t(c)];
            const double* nvv = &bv.n[std::size_t(c) * std::size_t(q1)];
            jLo = std::min(jLo, sv - q);
            jHi = std::max(jHi, sv);
            for (int b1 = 0; b1 < q1; ++b1) {
                const int J = sv - q + b1;
                const double wn = wi * nvv[b1];
                b[std::size_t(J)] += wn * x;
                bs[std::size_t(J)] += wn;
                double* row = &B[std::size_t(J * bwV + q - b1)];
                for (int b2 = 0; b2 < q1; ++b2) row[b2] += wn * nvv[b2];
            }
        }
        if (jHi < 0) continue;
        const int su = bu.span[std::size_t(r)];
        const double* nuu = &bu.n[std::size_t(r) * std::size_t(p1)];
        for (int a1 = 0; a1 < p1; ++a1) {
            const int I = su - p + a1;
            for (int J = jLo; J <= jHi; ++J) {
                const std::size_t k = std::size_t(I) * std::size_t(nv) + std::size_t(J);
                rhs[k] += nuu[a1] * b[std::size_t(J)];
                rowSum[k] += nuu[a1] * bs[std::size_t(J)];
            }
            for (int a2 = 0; a2 < p1; ++a2) {
                const double f = nuu[a1] * nuu[a2];
                const int offU = (a2 - a1 + p) * bwV;
                for (int J = jLo; J <= jHi; ++J) {
                    double* dst = &band[(std::size_t(I) * std::size_t(nv) + std::size_t(J)) * std::size_t(stencil) +
                                        std::size_t(offU)];
                    const double* src = &B[std::size_t(J * bwV)];
                    for (int o = 0; o < bwV; ++o) dst[o] += f * src[o];
                }
            }
        }
    }
    // Smoothness term in arc-length units (see header).
    const double Lu = gp.rowLengthMm, Lv = gp.colLengthMm;
    const double area = Lu * Lv, h2 = area / (double(rows) * double(cols));
    const double lambda = prm.smoothing * (wSum / area) * h2 * h2;
    if (lambda > 0.0) {
        const auto gu = gramMatrices(ku), gv = gramMatrices(kv);
        const double cuu = area / (Lu * Lu * Lu * Lu), cuv = 2.0 * area / (Lu * Lu * Lv * Lv),
                     cvv = area / (Lv * Lv * Lv * Lv);
        for (int I = 0; I < nu; ++I)
            for (int dI = -p; dI <= p; ++dI) {
                const int I2 = I + dI;
                if (I2 < 0 || I2 >= nu) continue;
                const std::size_t iu = std::size_t(I * bwU + dI + p);
                const double u0 = gu[0][iu], u1 = gu[1][iu], u2 = gu[2][iu];
                for (int J = 0; J < nv; ++J)
                    for (int dJ = -q; dJ <= q; ++dJ) {
                        const int J2 = J + dJ;
                        if (J2 < 0 || J2 >= nv) continue;
                        const std::size_t iv = std::size_t(J * bwV + dJ + q);
                        band[(std::size_t(I) * std::size_t(nv) + std::size_t(J)) * std::size_t(stencil) +
                             std::size_t((dI + p) * bwV + dJ + q)] +=
                            lambda * (cuu * u2 * gv[0][iv] + cuv * u1 * gv[1][iv] + cvv * u0 * gv[2][iv]);
                    }
            }
    }
    SingleFit out;
    const std::string noData =
        "least-squares fit: the normal equations are singular: control points without data and smoothing = " +
        std::to_string(prm.smoothing) + "; use smoothing > 0 or a smaller control net";
    // Start values: the local weighted average of the data each pole sees (Shepard), the mean
    // position where a pole sees none.
    std::vector<Eigen::Vector3d> x0(unknowns);
    {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        double ms = 0.0;
        for (std::size_t k = 0; k < unknowns; ++k)
            if (rowSum[k] > 0.0) mean += rhs[k], ms += rowSum[k];
        if (ms > 0.0) mean /= ms;
        for (std::size_t k = 0; k < unknowns; ++k) x0[k] = rowSum[k] > 1e-12 ? Eigen::Vector3d(rhs[k] / rowSum[k]) : mean;
    }
    Eigen::MatrixX3d X(static_cast<long>(unknowns), 3);
    if (prm.solver == LsqSolver::TiledCholesky) {
        StencilSystem sys;
        sys.nu = nu, sys.nv = nv, sys.p = p, sys.q = q;
        sys.band = std::move(band);
        const double tol = prm.solverToleranceMm > 0 ? prm.solverToleranceMm : 1e-8 * std::max(Lu, Lv);
        out.iterations = solveTiled(sys, rhs, x0, std::max(prm.tileSize, 2 * std::max(p, q) + 2), tol, prm.maxSweeps, noData, cancel);
        const int ti = (nu + prm.tileSize - 1) / prm.tileSize, tj = (nv + prm.tileSize - 1) / prm.tileSize;
        out.solver = "tiled band Cholesky (" + std::to_string(std::max(1, ti) * std::max(1, tj)) + " tile(s), " +
                     std::to_string(out.iterations) + " sweep(s)" +
                     (ti * tj > 1 && out.iterations >= prm.maxSweeps ? ", NOT converged: raise maxSweeps or tileSize" : "") +
                     ")";
        for (std::size_t k = 0; k < unknowns; ++k) X.row(long(k)) = x0[k].transpose();
    } else {
        // Eigen sparse matrix from the band (both triangles).
        std::vector<Eigen::Triplet<double>> trip;
        trip.reserve(unknowns * std::size_t(stencil));
        for (int I = 0; I < nu; ++I)
            for (int J = 0; J < nv; ++J) {
                const std::size_t k = std::size_t(I) * std::size_t(nv) + std::size_t(J);
                for (int dI = -p; dI <= p; ++dI) {
                    const int I2 = I + dI;
                    if (I2 < 0 || I2 >= nu) continue;
                    for (int dJ = -q; dJ <= q; ++dJ) {
                        const int J2 = J + dJ;
                        if (J2 < 0 || J2 >= nv) continue;
                        const double val = band[k * std::size_t(stencil) + std::size_t((dI + p) * bwV + dJ + q)];
                        if (val != 0.0) trip.emplace_back(int(k), I2 * nv + J2, val);
                    }
                }
            }
        Eigen::SparseMatrix<double> A(static_cast<long>(unknowns), static_cast<long>(unknowns));
        A.setFromTriplets(trip.begin(), trip.end());
        Eigen::MatrixX3d R(static_cast<long>(unknowns), 3);
        for (std::size_t k = 0; k < unknowns; ++k) R.row(long(k)) = rhs[k].transpose();
        if (prm.solver == LsqSolver::SparseLdlt) {
            Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(A);
            if (ldlt.info() != Eigen::Success) throw InvalidArgument(noData);
            const auto& D = ldlt.vectorD();
            if (!(D.minCoeff() > 1e-13 * D.maxCoeff())) throw InvalidArgument(noData);
            X = ldlt.solve(R);
            out.solver = "Eigen SimplicialLDLT";
        } else {
            Eigen::MatrixX3d X0(static_cast<long>(unknowns), 3);
            for (std::size_t k = 0; k < unknowns; ++k) X0.row(long(k)) = x0[k].transpose();
            Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg(A);
            cg.setTolerance(prm.cgTolerance);
            cg.setMaxIterations(prm.cgMaxIterations);
            for (int d = 0; d < 3; ++d) {
                X.col(d) = cg.solveWithGuess(R.col(d), X0.col(d));
                out.iterations = std::max(out.iterations, int(cg.iterations()));
            }
            out.solver = "Eigen ConjugateGradient (" + std::to_string(out.iterations) + " iterations)";
        }
    }
    if (!X.allFinite()) throw InvalidArgument(noData);
    std::vector<Eigen::Vector3d> poles(unknowns);
    for (std::size_t k = 0; k < unknowns; ++k) poles[k] = X.row(long(k)).transpose();
    out.surface = NurbsSurface(ku, kv, std::move(poles));
    return out;
}

std::vector<std::uint8_t> dataSpanMask(const NurbsSurface& s, const SurfaceFit& fit) {
    const auto su = s.knotsU().nonEmptySpans(), sv = s.knotsV().nonEmptySpans();
    std::vector<int> mapU(fit.rowParams.size()), mapV(fit.colParams.size());
    for (std::size_t r = 0; r < mapU.size(); ++r)
        mapU[r] = int(std::lower_bound(su.begin(), su.end(), s.knotsU().findSpan(fit.rowParams[r])) - su.begin());
    for (std::size_t c = 0; c < mapV.size(); ++c)
        mapV[c] = int(std::lower_bound(sv.begin(), sv.end(), s.knotsV().findSpan(fit.colParams[c])) - sv.begin());
    std::vector<int> used(su.size() * sv.size(), 0), total(su.size() * sv.size(), 0);
    for (int r = 0; r < fit.gridRows; ++r)
        for (int c = 0; c < fit.gridCols; ++c) {
            const std::size_t k = std::size_t(mapU[std::size_t(r)]) * sv.size() + std::size_t(mapV[std::size_t(c)]);
            ++total[k];
            used[k] += fit.knotMask[std::size_t(r) * std::size_t(fit.gridCols) + std::size_t(c)];
        }
    std::vector<std::uint8_t> m(used.size());
    for (std::size_t k = 0; k < m.size(); ++k) m[k] = used[k] == 0 ? 0 : (used[k] == total[k] ? 2 : 1);
    return m;
}

}  // namespace

SurfaceFit fitLeastSquares(const QuadGrid& grid, const LsqFitParams& params, ProgressSink* progress) {
    const int rows = grid.rows(), cols = grid.cols();
    const int p = params.degreeU, q = params.degreeV;
    if (p < 1 || q < 1 || p > KnotVector::kMaxDegree || q > KnotVector::kMaxDegree)
        throw InvalidArgument("least-squares fit: degrees must be in [1, " + std::to_string(KnotVector::kMaxDegree) +
                              "], got " + std::to_string(p) + ", " + std::to_string(q));
    if (rows < p + 1 || cols < q + 1)
        throw InvalidArgument("least-squares fit: a " + std::to_string(rows) + " x " + std::to_string(cols) +
                              " grid is too small for degree (" + std::to_string(p) + ", " + std::to_string(q) + ")");
    auto autoCtrl = [](int n, int deg) { return std::clamp(n / 6, deg + 1, std::max(deg + 1, std::min(160, n))); };
    int ctrlU = params.ctrlU > 0 ? params.ctrlU : autoCtrl(rows, p);
    int ctrlV = params.ctrlV > 0 ? params.ctrlV : autoCtrl(cols, q);
    // Automatic nets get square patches in mm: a scan grid is often strongly anisotropic (2048
    // columns across 100 mm, a few hundred rows along the sweep), and a net four knots per pole in
    // both directions then follows the noise along the fine direction (K on a 50 mm sphere varied
    // by +-90 % with 0.01 mm noise). Both directions take the coarser of the two pole spacings.
    std::optional<GridParameters> gpEarly;
    if (params.ctrlU <= 0 || params.ctrlV <= 0) {
        gpEarly = gridParameters(grid);
        const double lu = gpEarly->rowLengthMm, lv = gpEarly->colLengthMm;
        if (lu > 0.0 && lv > 0.0 && std::isfinite(lu) && std::isfinite(lv)) {
            const double spacing = std::max(lu / ctrlU, lv / ctrlV);
            auto isotropic = [&](double len, int n, int deg, int current) {
                const int c = int(std::lround(len / spacing));
                return std::clamp(c, deg + 1, std::max(deg + 1, std::min(current, n)));
            };
            if (params.ctrlU <= 0) ctrlU = isotropic(lu, rows, p, ctrlU);
            if (params.ctrlV <= 0) ctrlV = isotropic(lv, cols, q, ctrlV);
        }
    }
    if (ctrlU <= p || ctrlV <= q || ctrlU > rows || ctrlV > cols)
        throw InvalidArgument("least-squares fit: control net " + std::to_string(ctrlU) + " x " + std::to_string(ctrlV) +
                              " must exceed the degree (" + std::to_string(p) + ", " + std::to_string(q) +
                              ") and fit in the " + std::to_string(rows) + " x " + std::to_string(cols) + " grid");
    if (!(params.smoothing >= 0.0) || !std::isfinite(params.smoothing))
        throw InvalidArgument("least-squares fit: smoothing must be >= 0, got " + std::to_string(params.smoothing));
    if (params.toleranceMm > 0.0 && !(params.growth > 1.0))
        throw InvalidArgument("least-squares fit: growth must be > 1, got " + std::to_string(params.growth));

    SurfaceFit fit;
    fit.method = FitMethod::LeastSquares;
    fit.gridRows = rows;
    fit.gridCols = cols;
    const std::size_t n = grid.knotCount();
    std::vector<float> w(n, 0.0f);
    fit.knotMask.assign(n, 0);
    std::size_t used = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const bool ok = grid.validity()[i] && grid.positions()[i].allFinite() &&
                        (!params.useKnotWeights || grid.weights()[i] > 0.0f);
        w[i] = ok ? (params.useKnotWeights ? std::min(grid.weights()[i], 1.0f) : 1.0f) : 0.0f;
        fit.knotMask[i] = ok ? 1 : 0;
        used += ok ? 1 : 0;
    }
    if (used < std::size_t(ctrlU) * std::size_t(ctrlV) && params.smoothing == 0.0)
        throw InvalidArgument("least-squares fit: " + std::to_string(used) + " valid knots for " +
                              std::to_string(ctrlU * ctrlV) + " poles; use smoothing > 0 or a smaller control net");
    if (used == 0) throw InvalidArgument("least-squares fit: the grid has no valid knot");
    const GridParameters gp = gpEarly ? std::move(*gpEarly) : gridParameters(grid);
    fit.rowParams = gp.rowParams;
    fit.colParams = gp.colParams;

    std::string solver;
    for (int round = 0;; ++round) {
        reportProgress(progress, std::min(0.95, round / double(params.maxRefinements + 1)), "least-squares fit");
        std::optional<SingleFit> attempt;
        try {
            attempt = solveOnce(grid, gp, w, ctrlU, ctrlV, params, progress);
        } catch (const OperationCancelled&) {
            if (round == 0) throw;  // no complete fit to return
            fit.stop = FitStop::Cancelled;  // the previous round's fit stays
            break;
        }
        SingleFit& once = *attempt;
        fit.surface = std::move(once.surface);
        solver = once.solver;
        fit.refinements = round;
        measureDeviation(grid, fit);
        if (params.toleranceMm <= 0.0) {
            fit.stop = FitStop::Done;
            break;
        }
        if (fit.maxDevMm <= params.toleranceMm) {
            fit.stop = FitStop::ToleranceReached;
            break;
        }
        if (ctrlU >= rows && ctrlV >= cols) {
            fit.stop = FitStop::NetLimit;
            break;
        }
        if (round >= params.maxRefinements) {
            fit.stop = FitStop::MaxRefinements;
            break;
        }
        if (isCancelled(progress)) {
            fit.stop = FitStop::Cancelled;
            break;
        }
        ctrlU = std::min(rows, std::max(ctrlU + 1, int(std::lround(ctrlU * params.growth))));
        ctrlV = std::min(cols, std::max(ctrlV + 1, int(std::lround(ctrlV * params.growth))));
    }
    fit.spanMask = dataSpanMask(fit.surface, fit);
    fit.message = "lsq " + std::to_string(fit.surface.poleCountU()) + " x " + std::to_string(fit.surface.poleCountV()) +
                  " poles, degree (" + std::to_string(p) + ", " + std::to_string(q) + "), " + solver + ", " +
                  std::to_string(fit.refinements) + " refinement(s), stop: " + fitStopName(fit.stop);
    reportProgress(progress, 1.0, "least-squares fit");
    return fit;
}

}  // namespace qs
