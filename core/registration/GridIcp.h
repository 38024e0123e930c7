#pragma once
/// \file GridIcp.h
/// Rigid registration of two scans by the iterative closest point method (Teutsch et al. 2005,
/// section 3.4, eq. 2: minimise sum_i w_i d(T s_i, target)^2 over rigid motions T). The grid variant
/// finds correspondences through the target's regular quad grid (a coarse voxel lookup gives a
/// (row, col) seed, a small window walk on the grid finds the closest knot) instead of a global
/// nearest-neighbour search; the k-d tree variant (nanoflann, header-only) serves clouds without grid.

#include "core/common/ProgressSink.h"
#include "core/mesh/QuadGrid.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace qs {

struct IcpParams {
    enum class Metric { PointToPlane, PointToPoint };
    enum class Kernel { None, Huber, Tukey };
    /// Point-to-plane (normals of the target grid; Chen & Medioni) or point-to-point (Besl & McKay, closed
    /// form by SVD).
    Metric metric = Metric::PointToPlane;
    /// Robust weight of a residual r: Huber w = min(1, k/|r|), Tukey w = (1 - (r/k)^2)^2 for |r| < k.
    Kernel kernel = Kernel::Huber;
    /// Kernel width k in mm; <= 0 = automatic: 1.5 (Huber) or 4.685 (Tukey) times the robust sigma
    /// 1.4826 * median|r| of the current residuals (floored at 1e-9 mm).
    double kernelScaleMm = 0.0;
    /// Pairs farther apart than this (mm, > 0) are rejected.
    double maxDistanceMm = 10.0;
    /// Pairs whose normal lines differ by more than this (degrees, in (0, 180]; orientation is ignored,
    /// so >= 90 = off) are rejected.
    double maxNormalAngleDeg = 60.0;
    /// Iteration limit (>= 1).
    int maxIterations = 50;
    /// Converged when one iteration moves the transform by less than both absolute tolerances
    /// (rotation in radians, translation in mm), or by less than relativeStep times the current RMS
    /// residual (translation, and rotation times the RMS radius of the source about its centroid):
    /// a change the data cannot resolve (with noise, the pairs keep flickering at that level).
    double rotationToleranceRad = 1e-9;
    double translationToleranceMm = 1e-7;
    double relativeStep = 0.05;
    /// Also converged when a step is below coarseRelativeStep times the RMS residual and not less than half
    /// the previous step (the iteration has stalled at the level where nearest-knot pairs flicker).
    /// Below this fraction of source points with an accepted pair the result is NoOverlap.
    double minFitness = 0.05;
    /// Grid variant: half width (knots) of the window searched around each grid seed, >= 1.
    int searchWindow = 1;
    /// Grid variant: pairs whose closest target knot lies on the grid border (a 4-neighbour missing)
    /// are rejected; such a knot is the closest point for all the surface beyond the border.
    bool rejectBoundary = true;
    /// Coarse to fine: iterate on every coarseStride-th source point (>= 1; 1 = off; ignored for fewer
    /// than 64 x coarseStride points) until that converges, then on all of them. Result fields refer
    /// to the full set whenever the full phase was reached.
    int coarseStride = 8;
    /// Coarse to fine: the coarse phase ends when one step is below this fraction of the RMS residual
    /// (same measure as relativeStep; >= relativeStep makes sense). The coarse subset only has to bring
    /// the full set into the basin; on a sampled surface its steps flicker at a few % of the RMS (nearest
    /// knots jump), so waiting there for relativeStep costs iterations and no accuracy.
    double coarseRelativeStep = 0.25;
    /// Use every n-th valid source knot (>= 1); 1 = all.
    int sourceStride = 1;
};

struct RegistrationResult {
    enum class Stop { Converged, MaxIterations, NoOverlap, Cancelled };
    Stop stop = Stop::NoOverlap;
    /// Maps source coordinates into target coordinates (mm).
    Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
    /// Root mean square of the residuals of the accepted pairs at the last correspondence search
    /// (point-to-plane or point-to-point distance by metric), mm; one step before `transform`,
    /// a step below the tolerances when converged.
    double rmsMm = 0.0;
    /// Fraction of the (strided) valid source points with an accepted pair: the overlap estimate.
    double fitness = 0.0;
    int iterations = 0;
    std::size_t correspondences = 0;
    /// The pairs of the last iteration did not constrain all six degrees of freedom (e.g. a plane:
    /// in-plane motion is free); the unconstrained directions kept their initial value.
    bool degenerate = false;
    bool converged() const noexcept { return stop == Stop::Converged; }
};

/// "converged", "max_iterations", "no_overlap", "cancelled".
const char* stopReasonName(RegistrationResult::Stop stop) noexcept;

/// ICP with grid correspondences. Both grids in mm, the same frame convention; `initial` maps source
/// into target coordinates. Throws InvalidArgument for parameters outside their ranges, an empty
/// source or target (no valid knot), or a non-finite initial transform. Progress stage "registering";
/// cancel is polled once per iteration (the result then holds the last transform, stop Cancelled).
RegistrationResult registerGrids(const QuadGrid& source, const QuadGrid& target, const Eigen::Isometry3d& initial,
                                 const IcpParams& params, ProgressSink* progress = nullptr);

/// Same metric and weighting with a k-d tree (nanoflann) nearest neighbour in the target cloud; normals
/// (for point-to-plane and the normal-angle test) by PCA of the 10 nearest target / source points.
/// Clouds in mm; throws as registerGrids. searchWindow is unused.
RegistrationResult registerClouds(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& initial,
                                  const IcpParams& params, ProgressSink* progress = nullptr);

/// Unit normals of the valid knots from central (or one-sided) grid differences; zero for invalid knots
/// and knots without two independent neighbour directions. Size knotCount(), row-major.
std::vector<Eigen::Vector3f> gridNormals(const QuadGrid& grid);

}  // namespace qs
