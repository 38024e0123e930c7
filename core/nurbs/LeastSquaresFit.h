#pragma once
/// \file LeastSquaresFit.h
/// Weighted least-squares B-spline surface fit to the valid knots of a QuadGrid (beyond the paper;
/// NURBS Book 9.4.3 with a smoothness term). Knot (r, c) has parameter (u_r, v_c) from the
/// averaged chord lengths (GridParameterisation.h); the knot vectors follow NURBS Book eq. 9.69.
/// Minimises
///     sum_rc w_rc |S(u_r, v_c) - P_rc|^2  +  lambda * integral (|S_ss|^2 + 2 |S_st|^2 + |S_tt|^2) ds dt
/// over the poles (weights 1: a non-rational surface), where s = u L_u, t = v L_v are arc-length
/// parameters in mm and w_rc the knot weight (0 for dummies). lambda = smoothing * rho * h^4 with
/// rho = sum w / (L_u L_v) the data density and h^2 = L_u L_v / (rows cols) the mean cell area,
/// which makes `smoothing` independent of units and grid size. The normal equations are sparse
/// (a (2p+1)(2q+1) stencil over the control net) and are assembled using the tensor structure of
/// the grid (per row: a banded v-Gram, then a Kronecker update), then solved piecewise (LsqSolver).

#include "core/common/ProgressSink.h"
#include "core/mesh/QuadGrid.h"
#include "core/nurbs/SurfaceFit.h"

namespace qs {

/// How the sparse normal equations are solved.
enum class LsqSolver {
    /// Piecewise: the control net is split into tiles of at most tileSize x tileSize poles; each
    /// tile is factored once by a dense band Cholesky, and block Gauss-Seidel sweeps couple the
    /// tiles until the poles stop moving. The surface is one B-spline, C^(p-1) across tile
    /// borders. Fast for large nets (fill stays inside the tiles).
    TiledCholesky,
    SparseLdlt,         ///< Eigen::SimplicialLDLT (AMD ordering); slow beyond ~5000 poles
    ConjugateGradient,  ///< Eigen::ConjugateGradient (Jacobi preconditioner), Shepard start
};

struct LsqFitParams {
    int degreeU = 3;
    int degreeV = 3;
    /// Control-net size; 0 = automatic: clamp(rows / 6, degree + 1, 160) (same for columns), then
    /// both automatic directions take the coarser pole spacing in mm (square patches), so an
    /// anisotropic scan grid does not get a net that follows the noise along its fine direction.
    int ctrlU = 0;
    int ctrlV = 0;
    /// Dimensionless weight of the second-derivative energy (see the file comment). Bridges gaps
    /// and keeps the system regular where no data is; 1e-3 bends a 50 mm sphere by far less than
    /// 0.01 %. Must be >= 0; 0 is allowed when every control point has data.
    double smoothing = 1e-3;
    /// Optional refinement: when > 0, the control net grows by `growth` in both directions
    /// (capped at the grid size) until maxDevMm <= toleranceMm or maxRefinements is used up.
    double toleranceMm = 0.0;
    int maxRefinements = 6;
    double growth = 1.5;
    /// Use the grid's per-knot weights; false = 1 for every valid knot.
    bool useKnotWeights = true;
    /// Linear solver for the normal equations (see LsqSolver).
    LsqSolver solver = LsqSolver::TiledCholesky;
    /// TiledCholesky: tile edge in poles, sweep cap and convergence (max pole change per sweep,
    /// mm; 0 = 1e-8 of the grid extent).
    int tileSize = 192;
    int maxSweeps = 200;
    double solverToleranceMm = 0.0;
    /// ConjugateGradient: relative residual and iteration cap.
    double cgTolerance = 1e-12;
    int cgMaxIterations = 5000;
};

/// Cancel (`progress`): polled between refinement rounds and, with the default TiledCholesky
/// solver, inside a round (per block of about 64 k knots of the assembly, every few tens of ms
/// of a tile factorisation, per tile of every sweep), so a raised flag takes effect within about
/// 100 ms. Cancelled after a complete round: the last complete fit is returned with stop =
/// FitStop::Cancelled. Cancelled during the first round (no complete fit yet): throws
/// qs::OperationCancelled (ProgressSink.h). The Eigen solvers (SparseLdlt, ConjugateGradient)
/// are not interrupted inside their solve.
/// Throws qs::InvalidArgument for bad parameters (degree < 1, ctrl <= degree or > grid size,
/// negative smoothing, growth <= 1), a grid smaller than (degree + 1)^2 or with fewer valid knots
/// than poles, and when the normal equations are singular (smoothing 0 with control points that
/// have no data: the message says so).
SurfaceFit fitLeastSquares(const QuadGrid& grid, const LsqFitParams& params = {}, ProgressSink* progress = nullptr);

}  // namespace qs
