#pragma once
/// \file PreviewGapOverlay.h
/// The live preview's gap overlay geometry (PreviewMeshLayer): fill quads and outline edges of
/// the open gaps at full resolution. VTK types are forward-declared only.

#include "core/mesh/Gap.h"

#include <vector>

class vtkPolyData;

namespace qs {
class QuadGrid;

namespace ui {

/// Fills `gapFill` with the quads of every open gap of `grid` (cells whose corners are valid or
/// knots of that gap, with at least one gap knot) and `gapOutline` with their boundary edges.
/// Gap knots are placed on the straight line between the valid knots bracketing them in their
/// row. Gaps that are closed or outside the grid are skipped. Throws InvalidArgument for a null
/// output.
void fillGapOverlay(const QuadGrid& grid, const std::vector<Gap>& gaps, vtkPolyData* gapFill, vtkPolyData* gapOutline);

}  // namespace ui
}  // namespace qs
