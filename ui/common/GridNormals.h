#pragma once
/// \file GridNormals.h
/// Point normals of a quad grid for smooth shading in the views (no VTK here).

#include "core/mesh/FaceOrientation.h"

#include <vector>

namespace qs {
class QuadGrid;

namespace ui {

/// Unit normals of the knots (firstRow + r, c) for r in `rows`, c in `cols` (row-major, 3 floats
/// each, into `out`): the cross product of the grid's central differences along the row and
/// across rows, `stride` knots either side (a one-sided difference where a neighbour is invalid
/// or outside the grid), oriented like the quads of cellQuad(..., winding) (Forward: dc x dr).
/// A knot without a usable neighbour pair (invalid, or isolated) is in no quad; it gets the
/// previous knot's normal (never a zero vector). `out` must hold 3 * rows.size() * cols.size().
void fillGridNormals(const QuadGrid& grid, int firstRow, const std::vector<int>& rows, const std::vector<int>& cols,
                     int stride, FaceWinding winding, float* out);

}  // namespace ui
}  // namespace qs
