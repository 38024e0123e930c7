#pragma once
/// \file MeshCurvature.h
/// Curvature on the raw quad mesh, without a NURBS surface: at every valid knot a quadric height
/// function h(x, y) = a x^2 + b xy + c y^2 + d x + e y + f is fitted by least squares to the
/// valid knots of the (2 radius + 1)^2 grid neighbourhood (every stride-th knot), in a local frame
/// whose z axis is the grid normal (P(r+s,c) - P(r-s,c)) x (P(r,c+s) - P(r,c-s)) at the window's
/// strides s — the same orientation as Su x Sv of
/// the surface fits (u along rows). The curvature of the Monge patch (x, y, h) at the knot follows
/// Curvature.h, so signs agree with the surface-based values. For comparison with the surface
/// methods and for areas where no surface is defined.

#include "core/analysis/CurvatureField.h"
#include "core/common/ProgressSink.h"
#include "core/mesh/QuadGrid.h"

namespace qs {

struct MeshCurvatureParams {
    int radius = 2;          ///< neighbourhood half-width in window samples (>= 1): 5 x 5 by default
    int minNeighbours = 8;   ///< valid knots needed in the window (>= 6, the quadric's unknowns)
    CurvatureOptions options;
    int threads = 1;         ///< rows are split across threads; 0 = hardware concurrency
    /// The window takes every rowStride-th row and colStride-th column (>= 1): (2 radius + 1)^2
    /// samples spanning radius x stride knots either way (about 1.4 x the CPU time of the adjacent
    /// window: its rows miss the cache; BM_MeshQuadricCurvatureStrided1000x1000). The
    /// curvature's noise falls with the window's span (the second derivatives' variance with about
    /// its 4th power), so a dense, noisy scan needs a span in millimetres, not in knots:
    /// meshCurvatureWindow() sets the strides from the grid's knot spacing.
    int rowStride = 1;
    int colStride = 1;
};

/// Knot spacing of a grid: medians of the distances between valid neighbours along a row
/// (columns c, c + 1) and across rows (rows r, r + 1), from at most about 20000 pairs spread over
/// the grid; 0 where no pair exists.
struct GridSpacing {
    double alongRowMm = 0.0;   ///< between neighbouring columns
    double acrossRowsMm = 0.0; ///< between neighbouring rows
};
GridSpacing gridSpacing(const QuadGrid& grid);

/// `base` with rowStride / colStride chosen so that the window spans at least `halfWidthMm` from
/// the knot in both grid directions (stride = ceil(halfWidthMm / (radius x spacing)); a direction
/// without a spacing keeps stride 1). Throws qs::InvalidArgument for halfWidthMm <= 0 or not
/// finite, or base.radius < 1.
MeshCurvatureParams meshCurvatureWindow(const QuadGrid& grid, double halfWidthMm, MeshCurvatureParams base = {});

/// The grid's measurement noise (mm, rms along the surface normal), from the second differences
/// P(r, c-1) - 2 P(r, c) + P(r, c+1) along the rows at about 20000 knots spread over the grid:
/// their normal components' median absolute value / (0.6745 sqrt 6), the rms of white noise (the
/// surface's own second difference, h^2 / radius, is far below it on a dense scan). 0 when no
/// three consecutive valid knots exist.
double gridNoiseMm(const QuadGrid& grid);

/// The automatic window: meshCurvatureWindow() with the half-width w at which the quadric's second
/// derivatives have a standard deviation of about kAutoWindowCurvatureNoise (1/mm) for the
/// grid's noise sigma (gridNoiseMm): a (2 radius + 1)^2 window over +-w has sd(h_xx) = 0.96 sigma /
/// w^2 for radius 2, so w = sqrt(0.96 sigma / 0.005); at least the knot window itself (strides 1),
/// at most 5 % of the valid knots' bounding-box diagonal. Demo sphere (sigma 0.02 mm, 0.1 x 0.35 mm
/// knots): w = 2 mm, strides 10 and 3 (columns, rows).
constexpr double kAutoWindowCurvatureNoise = 0.005;
MeshCurvatureParams meshCurvatureAuto(const QuadGrid& grid, MeshCurvatureParams base = {});

/// Invalid samples: invalid knots, too few neighbours, degenerate neighbourhoods (collinear).
/// Throws qs::InvalidArgument for radius < 1 or minNeighbours < 6.
/// Cancel: `progress` is polled (and given the fraction of rows done) once per block of about
/// 64 k knots per thread (about 25 ms); when it asks to stop, the computation ends at that block
/// and throws qs::OperationCancelled (ProgressSink.h); no partial field is returned (the `out`
/// overload leaves `out` empty, 0 x 0).
/// Implementation: per knot the 15 distinct window moments of (x^2, xy, y^2, x, y, 1) and the 6 of
/// z times them are summed in the local frame in one pass, and the 6 x 6 normal equations are solved
/// by an unpivoted LDL^T (a window is rejected as degenerate when a pivot is <= 1e-10 times the
/// largest diagonal entry). About 0.29 / 0.39 us CPU per knot for radius 1 / 2 on one core of the
/// 2-core VM (docs/benchmarks.md).
CurvatureField meshCurvature(const QuadGrid& grid, const MeshCurvatureParams& params = {},
                             ProgressSink* progress = nullptr);

/// The same into `out`, whose storage is reused when it already has the grid's size (repeated
/// evaluation skips the allocation and first touch of 53 bytes per knot). Every sample is overwritten.
void meshCurvature(const QuadGrid& grid, const MeshCurvatureParams& params, CurvatureField& out,
                   ProgressSink* progress = nullptr);

/// The quadric-fit curvature at one knot (row, col), in double precision (the field stores floats);
/// invalid for an invalid knot or a window as above. Throws qs::InvalidArgument for a knot outside
/// the grid or parameters as above.
CurvatureSample meshCurvatureAt(const QuadGrid& grid, int row, int col, const MeshCurvatureParams& params = {});

}  // namespace qs
