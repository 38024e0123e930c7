#pragma once
/// \file MeshCurvature.h
/// Curvature on the raw quad mesh, without a NURBS surface: at every valid knot a quadric height
/// function h(x, y) = a x^2 + b xy + c y^2 + d x + e y + f is fitted by least squares to the
/// valid knots of the (2 radius + 1)^2 grid neighbourhood, in a local frame whose z axis is the
/// grid normal (P(r+1,c) - P(r-1,c)) x (P(r,c+1) - P(r,c-1)) — the same orientation as Su x Sv of
/// the surface fits (u along rows). The curvature of the Monge patch (x, y, h) at the knot follows
/// Curvature.h, so signs agree with the surface-based values. For comparison with the surface
/// methods and for areas where no surface is defined.

#include "core/analysis/CurvatureField.h"
#include "core/common/ProgressSink.h"
#include "core/mesh/QuadGrid.h"

namespace qs {

struct MeshCurvatureParams {
    int radius = 2;          ///< neighbourhood half-width in knots (>= 1): 5 x 5 by default
    int minNeighbours = 8;   ///< valid knots needed in the window (>= 6, the quadric's unknowns)
    CurvatureOptions options;
    int threads = 1;         ///< rows are split across threads; 0 = hardware concurrency
};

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
