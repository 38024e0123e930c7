#pragma once
/// \file GridPolyData.h
/// Conversion of a QuadGrid into VTK poly data for the views. VTK stays out of this header.

class vtkPolyData;

namespace qs {
class QuadGrid;

namespace ui {

/// Fills `out` with one point per knot (row-major, invalid knots at their stored position) and
/// one quad per cell whose four knots are valid. Adds point arrays "valid" (uint8) and
/// "gap_id" (int32) and point normals (fillGridNormals, on the quads' side). `out` must not be null.
void fillPolyData(const QuadGrid& grid, vtkPolyData* out);

}  // namespace ui
}  // namespace qs
