#pragma once
/// \file GridTriangulation.h
/// Faces of a quad grid: quads over fully valid cells, and triangles for STL/OBJ output.

#include "core/mesh/QuadGrid.h"

#include <array>
#include <cstdint>
#include <vector>

namespace qs {

struct TriangulationParams {
    /// PCL's shadowed-edge test (pcl::OrganizedFastMesh::isShadowed): an edge is dropped when the
    /// angle between it and the laser ray to its midpoint (from the rows' laser origins) is below
    /// this threshold, i.e. the edge runs almost along the ray, which is how a depth jump looks.
    /// PCL's default is 12.5 deg. 0 disables the test.
    double shadowAngleDeg = 12.5;
    /// Edges longer than this are dropped (mm); 0 = no limit.
    double maxEdgeMm = 0.0;
    /// Cells with exactly 3 valid knots give one triangle over them (never across the invalid knot).
    bool partialCells = true;
};

/// Quad faces over cells whose 4 knots are valid; knot indices (row-major) in the order
/// (r, c), (r, c+1), (r+1, c+1), (r+1, c), or (r, c), (r+1, c), (r+1, c+1), (r, c+1) when
/// faceWinding(grid) is Reversed: the normals point towards the sensor (FaceOrientation.h). O(knots).
std::vector<std::array<std::uint32_t, 4>> quadFaces(const QuadGrid& grid);
/// Same into `quads` (cleared first; its capacity is reused).
void quadFaces(const QuadGrid& grid, std::vector<std::array<std::uint32_t, 4>>& quads);

/// Triangles of knot indices: each fully valid cell is split along its shorter diagonal; no
/// triangle uses an invalid knot or an edge failing the shadowed-edge / length tests. Winding as
/// quadFaces (towards the sensor, faceWinding(grid)). O(knots).
std::vector<std::array<std::uint32_t, 3>> triangulateGrid(const QuadGrid& grid,
                                                          const TriangulationParams& params = {});

}  // namespace qs
