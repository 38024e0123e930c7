#include "core/registration/GridIcp.h"

#include "core/common/Error.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace qs {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

void checkParams(const IcpParams& p, const Eigen::Isometry3d& initial) {
    auto bad = [](const std::string& what) { throw InvalidArgument("registration: " + what); };
    if (!(p.maxDistanceMm > 0.0)) bad("maxDistanceMm must be > 0, got " + std::to_string(p.maxDistanceMm));
    if (!(p.maxNormalAngleDeg > 0.0 && p.maxNormalAngleDeg <= 180.0))
        bad("maxNormalAngleDeg must be in (0, 180], got " + std::to_string(p.maxNormalAngleDeg));
    if (p.maxIterations < 1) bad("maxIterations must be >= 1, got " + std::to_string(p.maxIterations));
    if (p.searchWindow < 1) bad("searchWindow must be >= 1, got " + std::to_string(p.searchWindow));
    if (p.sourceStride < 1) bad("sourceStride must be >= 1, got " + std::to_string(p.sourceStride));
    if (p.coarseStride < 1) bad("coarseStride must be >= 1, got " + std::to_string(p.coarseStride));
    if (!(p.minFitness >= 0.0 && p.minFitness <= 1.0)) bad("minFitness must be in [0, 1], got " + std::to_string(p.minFitness));
    if (!(p.rotationToleranceRad >= 0.0 && p.translationToleranceMm >= 0.0 && p.relativeStep >= 0.0 &&
          p.coarseRelativeStep >= 0.0))
        bad("convergence tolerances must be >= 0");
    if (!initial.matrix().allFinite()) bad("the initial transform has non-finite entries");
}

/// Source point with its normal (zero when unknown) and the previous match (warm start).
struct SourcePoint {
    Eigen::Vector3f p;
    Eigen::Vector3f n;
};

struct Pair {
    Eigen::Vector3d p;  ///< transformed source point
    Eigen::Vector3d q;  ///< target point
    Eigen::Vector3d n;  ///< target normal (unit, or zero for point-to-point)
    double r = 0.0;     ///< residual used for weighting
};

/// The shared ICP loop. match(i, p, n, &targetIndex) returns the squared distance of the accepted
/// nearest target point of transformed source point i (or kInf).
template <class Match>
RegistrationResult runIcp(const std::vector<SourcePoint>& src, const std::vector<Eigen::Vector3f>& tgtPos,
                          const std::vector<Eigen::Vector3f>& tgtNrm, const Eigen::Isometry3d& initial,
                          const IcpParams& params, ProgressSink* progress, Match&& match) {
    RegistrationResult res;
    res.transform = initial;
    const double maxD2 = params.maxDistanceMm * params.maxDistanceMm;
    const double minCos = std::cos(params.maxNormalAngleDeg * M_PI / 180.0);
    const bool usePlane = params.metric == IcpParams::Metric::PointToPlane;
    std::vector<Pair> pairs;
    pairs.reserve(src.size());
    std::vector<double> absR;
    // RMS distance of the source points from their centroid: converts a rotation step into mm.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const SourcePoint& sp : src) centroid += sp.p.cast<double>();
    centroid /= double(std::max<std::size_t>(src.size(), 1));
    double radius2 = 0.0;
    for (const SourcePoint& sp : src) radius2 += (sp.p.cast<double>() - centroid).squaredNorm();
    const double radius = std::sqrt(radius2 / double(std::max<std::size_t>(src.size(), 1)));
    // Coarse to fine: every coarseStride-th point until the coarse problem has converged, then all.
    std::size_t stride = std::size_t(params.coarseStride);
    if (src.size() < 64 * stride) stride = 1;
    double previousStep = -1.0;  // step of the previous iteration in this phase (mm), < 0 = none
    for (int it = 0; it < params.maxIterations; ++it) {
        if (isCancelled(progress)) {
            res.stop = RegistrationResult::Stop::Cancelled;
            return res;
        }
        reportProgress(progress, double(it) / params.maxIterations, "registering");
        const Eigen::Matrix3f rf = res.transform.linear().cast<float>();
        const Eigen::Vector3f tf = res.transform.translation().cast<float>();
        pairs.clear();
        std::size_t considered = 0;
        for (std::size_t i = 0; i < src.size(); i += stride) {
            ++considered;
            const Eigen::Vector3f p = rf * src[i].p + tf;
            std::uint32_t j = 0;
            const float d2 = match(i, p, &j);
            if (!(d2 <= maxD2)) continue;
            const Eigen::Vector3f& nt = tgtNrm[j];
            if (minCos > -1.0 && src[i].n.squaredNorm() > 0.0f && nt.squaredNorm() > 0.0f) {
                if (std::abs(double((rf * src[i].n).dot(nt))) < minCos) continue;
            }
            if (usePlane && nt.squaredNorm() == 0.0f) continue;
            Pair pr;
            // Double precision from the original source point so that a noise-free problem reaches 1e-6.
            pr.p = res.transform * src[i].p.cast<double>();
            pr.q = tgtPos[j].cast<double>();
            pr.n = usePlane ? Eigen::Vector3d(nt.cast<double>()) : Eigen::Vector3d::Zero();
            pr.r = usePlane ? (pr.p - pr.q).dot(pr.n) : (pr.p - pr.q).norm();
            pairs.push_back(pr);
        }
        res.iterations = it + 1;
        res.correspondences = pairs.size();
        res.fitness = considered == 0 ? 0.0 : double(pairs.size()) / double(considered);
        if (pairs.size() < 6 || res.fitness < params.minFitness) {
            if (stride > 1) {  // the coarse subset may miss a small overlap: decide on all points
                stride = 1;
                continue;
            }
            res.stop = RegistrationResult::Stop::NoOverlap;
            res.rmsMm = 0.0;
            return res;
        }
        double sum2 = 0.0;
        absR.resize(pairs.size());
        for (std::size_t k = 0; k < pairs.size(); ++k) {
            sum2 += pairs[k].r * pairs[k].r;
            absR[k] = std::abs(pairs[k].r);
        }
        const double rms = std::sqrt(sum2 / double(pairs.size()));
        res.rmsMm = rms;
        double kScale = params.kernelScaleMm;
        if (params.kernel != IcpParams::Kernel::None && kScale <= 0.0) {
            auto mid = absR.begin() + std::ptrdiff_t(absR.size() / 2);
            std::nth_element(absR.begin(), mid, absR.end());
            const double sigma = std::max(1.4826 * *mid, 1e-9);
            kScale = (params.kernel == IcpParams::Kernel::Huber ? 1.5 : 4.685) * sigma;
        }
        auto weight = [&](double r) {
            const double a = std::abs(r);
            switch (params.kernel) {
            case IcpParams::Kernel::Huber: return a <= kScale ? 1.0 : kScale / a;
            case IcpParams::Kernel::Tukey: {
                if (a >= kScale) return 0.0;
                const double u = 1.0 - (a / kScale) * (a / kScale);
                return u * u;
            }
            case IcpParams::Kernel::None: break;
            }
            return 1.0;
        };

        Eigen::Isometry3d inc = Eigen::Isometry3d::Identity();
        if (usePlane) {
            // Gauss-Newton on the linearised motion p' = p + w x p + t (Chen & Medioni).
            Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
            Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
            for (const Pair& pr : pairs) {
                const double w = weight(pr.r);
                if (w <= 0.0) continue;
                Eigen::Matrix<double, 6, 1> jac;
                jac.head<3>() = pr.p.cross(pr.n);
                jac.tail<3>() = pr.n;
                // Fixed-size outer product: unrolled, unlike a rankUpdate through the generic product.
                const Eigen::Matrix<double, 6, 1> wj = w * jac;
                a.noalias() += wj * jac.transpose();
                b += pr.r * wj;
            }
            // Pseudo-inverse: directions the geometry does not constrain (a plane's in-plane motion)
            // stay at the current estimate instead of drifting.
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(a);
            const auto& ev = es.eigenvalues();
            const double emax = std::max(ev(5), 1e-300);
            Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
            res.degenerate = false;
            for (int k = 0; k < 6; ++k) {
                if (ev(k) > 1e-9 * emax) {
                    x -= es.eigenvectors().col(k) * (es.eigenvectors().col(k).dot(b) / ev(k));
                } else {
                    res.degenerate = true;
                }
            }
            const Eigen::Vector3d w = x.head<3>();
            const double angle = w.norm();
            if (angle > 0.0) inc.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
            inc.translation() = x.tail<3>();
        } else {
            // Weighted closed form (Kabsch / Umeyama without scale).
            double ws = 0.0;
            Eigen::Vector3d pc = Eigen::Vector3d::Zero(), qc = Eigen::Vector3d::Zero();
            for (const Pair& pr : pairs) {
                const double w = weight(pr.r);
                ws += w;
                pc += w * pr.p;
                qc += w * pr.q;
            }
            if (!(ws > 0.0)) {
                res.stop = RegistrationResult::Stop::NoOverlap;
                return res;
            }
            pc /= ws;
            qc /= ws;
            Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
            for (const Pair& pr : pairs) h += weight(pr.r) * (pr.p - pc) * (pr.q - qc).transpose();
            Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
            Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
            if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
            const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
            res.degenerate = svd.singularValues()(1) <= 1e-12 * std::max(svd.singularValues()(0), 1e-300);
            inc.linear() = r;
            inc.translation() = qc - r * pc;
        }
        res.transform = inc * res.transform;
        // Re-orthonormalise against drift from many small steps.
        const Eigen::Quaterniond qn(res.transform.linear());
        res.transform.linear() = qn.normalized().toRotationMatrix();

        const double stepRot = Eigen::AngleAxisd(inc.linear()).angle();
        const double stepT = inc.translation().norm();
        const bool smallStep = stepRot <= params.rotationToleranceRad && stepT <= params.translationToleranceMm;
        // Relative change: a step that moves the points by a small fraction of the residual level is
        // below what the data resolve (with noise the pairs keep flickering at that level).
        const double relLimit = params.relativeStep * rms;
        const bool relSmall = stepT <= relLimit && stepRot * radius <= relLimit;
        const double coarseLimit = std::max(params.coarseRelativeStep, params.relativeStep) * rms;
        const bool coarseSmall = stepT <= coarseLimit && stepRot * radius <= coarseLimit;
        // Stalled: below coarseRelativeStep x RMS and no longer shrinking (less than halved): the nearest
        // knots flicker and the steps jitter at a level far below the sampling error. A converging
        // Gauss-Newton step jumps most of the remaining misalignment, which is of the order of the RMS.
        const double step = std::max(stepT, stepRot * radius);
        const bool stalled = coarseSmall && previousStep >= 0.0 && step >= 0.5 * previousStep;
        previousStep = step;
        if ((smallStep || coarseSmall) && stride > 1) {
            stride = 1;
            previousStep = -1.0;
            continue;
        }
        if (smallStep || relSmall || stalled) {
            res.stop = RegistrationResult::Stop::Converged;
            reportProgress(progress, 1.0, "registering");
            return res;
        }
    }
    res.stop = RegistrationResult::Stop::MaxIterations;
    return res;
}

Eigen::Vector3f safeNormal(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    Eigen::Vector3f n = a.cross(b);
    const float len = n.norm();
    if (!(len > 1e-12f * std::max(a.squaredNorm(), b.squaredNorm()) && len > 0.0f)) return Eigen::Vector3f::Zero();
    return n / len;
}

/// Median distance between horizontally adjacent valid knots (a sample of up to ~20 000 cells).
double knotSpacing(const QuadGrid& g) {
    std::vector<float> d;
    const std::size_t step = std::max<std::size_t>(1, g.knotCount() / 20000);
    for (std::size_t i = 0; i + 1 < g.knotCount(); i += step) {
        if (int(i % std::size_t(g.cols())) + 1 >= g.cols()) continue;
        if (g.validity()[i] && g.validity()[i + 1]) d.push_back((g.positions()[i + 1] - g.positions()[i]).norm());
    }
    if (d.empty()) return 1.0;
    auto mid = d.begin() + std::ptrdiff_t(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    return std::max(double(*mid), 1e-6);
}

std::int64_t voxelKey(std::int64_t x, std::int64_t y, std::int64_t z) {
    return ((x & 0x1fffff) << 42) | ((y & 0x1fffff) << 21) | (z & 0x1fffff);
}

struct CloudAdaptor {
    const std::vector<Eigen::Vector3f>* pts;
    std::size_t kdtree_get_point_count() const { return pts->size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*pts)[i][int(dim)]; }
    template <class Bbox>
    bool kdtree_get_bbox(Bbox&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3,
                                                   std::uint32_t>;

std::vector<Eigen::Vector3f> pcaNormals(const std::vector<Eigen::Vector3f>& pts, const KdTree& tree) {
    std::vector<Eigen::Vector3f> normals(pts.size(), Eigen::Vector3f::Zero());
    constexpr std::size_t k = 10;
    std::uint32_t idx[k];
    float d2[k];
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const std::size_t n = tree.knnSearch(pts[i].data(), k, idx, d2);
        if (n < 3) continue;
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (std::size_t m = 0; m < n; ++m) c += pts[idx[m]].cast<double>();
        c /= double(n);
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::size_t m = 0; m < n; ++m) {
            const Eigen::Vector3d e = pts[idx[m]].cast<double>() - c;
            cov += e * e.transpose();
        }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
        if (!(es.eigenvalues()(1) > 1e-12 * std::max(es.eigenvalues()(2), 1e-300))) continue;  // collinear
        normals[i] = es.eigenvectors().col(0).cast<float>().normalized();
    }
    return normals;
}

}  // namespace

const char* stopReasonName(RegistrationResult::Stop stop) noexcept {
    switch (stop) {
    case RegistrationResult::Stop::Converged: return "converged";
    case RegistrationResult::Stop::MaxIterations: return "max_iterations";
    case RegistrationResult::Stop::NoOverlap: return "no_overlap";
    case RegistrationResult::Stop::Cancelled: return "cancelled";
    }
    return "unknown";
}

std::vector<Eigen::Vector3f> gridNormals(const QuadGrid& g) {
    std::vector<Eigen::Vector3f> n(g.knotCount(), Eigen::Vector3f::Zero());
    for (int r = 0; r < g.rows(); ++r) {
        for (int c = 0; c < g.cols(); ++c) {
            if (!g.valid(r, c)) continue;
            auto diff = [&](int dr, int dc) -> Eigen::Vector3f {
                const bool plus = g.inside(r + dr, c + dc) && g.valid(r + dr, c + dc);
                const bool minus = g.inside(r - dr, c - dc) && g.valid(r - dr, c - dc);
                if (plus && minus) return g.position(r + dr, c + dc) - g.position(r - dr, c - dc);
                if (plus) return g.position(r + dr, c + dc) - g.position(r, c);
                if (minus) return g.position(r, c) - g.position(r - dr, c - dc);
                return Eigen::Vector3f::Zero();
            };
            n[g.index(r, c)] = safeNormal(diff(0, 1), diff(1, 0));
        }
    }
    return n;
}

RegistrationResult registerGrids(const QuadGrid& source, const QuadGrid& target, const Eigen::Isometry3d& initial,
                                 const IcpParams& params, ProgressSink* progress) {
    checkParams(params, initial);
    if (source.validCount() == 0) throw InvalidArgument("registerGrids: the source grid has no valid knot");
    if (target.validCount() == 0) throw InvalidArgument("registerGrids: the target grid has no valid knot");

    const std::vector<Eigen::Vector3f> srcNrm = gridNormals(source);
    std::vector<SourcePoint> src;
    src.reserve(source.validCount() / std::size_t(params.sourceStride) + 1);
    std::size_t seen = 0;
    for (std::size_t i = 0; i < source.knotCount(); ++i) {
        if (!source.validity()[i]) continue;
        if (seen++ % std::size_t(params.sourceStride) != 0) continue;
        src.push_back({source.positions()[i], srcNrm[i]});
    }
    const std::vector<Eigen::Vector3f> tgtNrm = gridNormals(target);

    // Coarse (row, col) lookup: a voxel hash of every second target knot in rows and columns, voxels of
    // 3 knot spacings; each voxel remembers one knot, the seed of the window walk on the grid. It is only
    // needed where no neighbouring source point has a match yet (see match below).
    const double h = 3.0 * knotSpacing(target);
    const double inv = 1.0 / h;
    const double seedFar2 = (2.0 * h) * (2.0 * h);
    std::unordered_map<std::int64_t, std::uint32_t> voxels;
    voxels.reserve(target.validCount() / 16 + 16);
    auto cell = [&](const Eigen::Vector3f& p, int axis) { return std::int64_t(std::floor(double(p[axis]) * inv)); };
    for (int r = 0; r < target.rows(); r += 2)
        for (int c = 0; c < target.cols(); c += 2) {
            const std::size_t i = target.index(r, c);
            if (!target.validity()[i]) continue;
            const Eigen::Vector3f& p = target.positions()[i];
            voxels.emplace(voxelKey(cell(p, 0), cell(p, 1), cell(p, 2)), std::uint32_t(i));
        }
    const int cols = target.cols();
    const int w = params.searchWindow;
    const auto& tp = target.positions();
    const auto& tv = target.validity();
    std::vector<std::uint8_t> border(target.knotCount(), 0);
    for (int r = 0; r < target.rows(); ++r)
        for (int c = 0; c < cols; ++c) {
            if (!target.valid(r, c)) continue;
            auto open = [&](int rr, int cc) { return !target.inside(rr, cc) || !target.valid(rr, cc); };
            border[target.index(r, c)] = open(r - 1, c) || open(r + 1, c) || open(r, c - 1) || open(r, c + 1);
        }
    std::vector<std::uint32_t> previous(src.size(), std::numeric_limits<std::uint32_t>::max());

    auto walk = [&](std::uint32_t seed, const Eigen::Vector3f& p, float* bestD2) {
        int r0 = int(seed / std::uint32_t(cols)), c0 = int(seed % std::uint32_t(cols));
        std::uint32_t best = seed;
        float bd = (tp[seed] - p).squaredNorm();
        for (int step = 0; step < 64; ++step) {
            const int rb = r0, cb = c0;
            for (int r = std::max(0, rb - w); r <= std::min(target.rows() - 1, rb + w); ++r) {
                const std::size_t rowBase = std::size_t(r) * std::size_t(cols);
                for (int c = std::max(0, cb - w); c <= std::min(cols - 1, cb + w); ++c) {
                    const std::size_t k = rowBase + std::size_t(c);
                    if (!tv[k]) continue;
                    const float d = (tp[k] - p).squaredNorm();
                    if (d < bd) {
                        bd = d;
                        best = std::uint32_t(k);
                        r0 = r;
                        c0 = c;
                    }
                }
            }
            if (r0 == rb && c0 == cb) break;
        }
        *bestD2 = bd;
        return best;
    };

    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    std::size_t lastMatched = std::numeric_limits<std::size_t>::max();
    auto match = [&](std::size_t i, const Eigen::Vector3f& p, std::uint32_t* j) -> float {
        float d2 = kInf;
        std::uint32_t seed = previous[i];
        // No warm start yet: start from the match of the source point handled just before (the previous
        // valid knot of the row, or a coarse-phase neighbour), which is a few target knots away on a
        // grid; fall back to the voxel lookup when that walk ends far from p (a row start, a gap).
        if (seed == kNone && lastMatched != std::numeric_limits<std::size_t>::max() && previous[lastMatched] != kNone) {
            const std::uint32_t best = walk(previous[lastMatched], p, &d2);
            if (d2 <= seedFar2) seed = best;
        }
        if (seed == kNone) {
            const std::int64_t x = cell(p, 0), y = cell(p, 1), z = cell(p, 2);
            auto it = voxels.find(voxelKey(x, y, z));
            if (it != voxels.end()) {
                seed = it->second;
            } else {
                float bestSeed = kInf;
                for (int dx = -1; dx <= 1; ++dx)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dz = -1; dz <= 1; ++dz) {
                            auto jt = voxels.find(voxelKey(x + dx, y + dy, z + dz));
                            if (jt == voxels.end()) continue;
                            const float d = (tp[jt->second] - p).squaredNorm();
                            if (d < bestSeed) {
                                bestSeed = d;
                                seed = jt->second;
                            }
                        }
                if (seed == std::numeric_limits<std::uint32_t>::max()) return kInf;
            }
        }
        const std::uint32_t best = walk(seed, p, &d2);
        previous[i] = best;
        lastMatched = i;
        *j = best;
        // The closest knot on the target's border stands for all the surface beyond it: no pair.
        return params.rejectBoundary && border[best] ? kInf : d2;
    };
    return runIcp(src, tp, tgtNrm, initial, params, progress, match);
}

RegistrationResult registerClouds(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& initial,
                                  const IcpParams& params, ProgressSink* progress) {
    checkParams(params, initial);
    if (source.empty()) throw InvalidArgument("registerClouds: the source cloud is empty");
    if (target.empty()) throw InvalidArgument("registerClouds: the target cloud is empty");
    for (const auto* cloud : {&source, &target})
        for (std::size_t i = 0; i < cloud->size(); ++i)
            if (!(*cloud)[i].allFinite())
                throw InvalidArgument(std::string("registerClouds: ") + (cloud == &source ? "source" : "target") +
                                      " point " + std::to_string(i) + " is not finite");
    CloudAdaptor ta{&target};
    KdTree tgtTree(3, ta, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tgtTree.buildIndex();
    CloudAdaptor sa{&source};
    KdTree srcTree(3, sa, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    srcTree.buildIndex();
    const std::vector<Eigen::Vector3f> tgtNrm = pcaNormals(target, tgtTree);
    const std::vector<Eigen::Vector3f> srcNrmAll = pcaNormals(source, srcTree);
    std::vector<SourcePoint> src;
    for (std::size_t i = 0; i < source.size(); i += std::size_t(params.sourceStride)) src.push_back({source[i], srcNrmAll[i]});
    auto match = [&](std::size_t, const Eigen::Vector3f& p, std::uint32_t* j) -> float {
        std::uint32_t idx = 0;
        float d2 = kInf;
        if (tgtTree.knnSearch(p.data(), 1, &idx, &d2) == 0) return kInf;
        *j = idx;
        return d2;
    };
    return runIcp(src, target, tgtNrm, initial, params, progress, match);
}

}  // namespace qs
