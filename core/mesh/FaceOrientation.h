#pragma once
/// \file FaceOrientation.h
/// One decision per grid of which way its faces are wound, so that every face writer (quadFaces,
/// triangulateGrid and through it STL/OBJ, the mesh PLY, the scalar-field PLY, the VTK preview)
/// gives normals pointing towards the sensor, as CloudCompare/MeshLab users expect.
///
/// Why a decision is needed: the winding normal of the grid order (r, c), (r, c+1), (r+1, c+1),
/// (r+1, c) is (p(r, c+1) - p(r, c)) x (p(r+1, c) - p(r, c)) = s * d for a surface seen from the
/// front (columns run along n x d, rows advance by s * n), with d pointing from the laser to the
/// surface: a sweep along +n gives faces pointing away from the sensor, a sweep along -n towards
/// it. No fixed winding is right for both.
///
/// The rule (decideFaceWinding): a majority vote of sign(normal . (view - p)) over up to about
/// 1000 valid cells sampled evenly over the grid (all valid cells when the sample holds fewer
/// than 16), with view = the mean laser origin of the cell's two rows (GridRowInfo::laserOrigin).
/// Grids without laser origins use what their rows hold: organized range grids are in the
/// sensor frame with the viewpoint as the rows' origin (organized PCD: its VIEWPOINT translation,
/// the camera centre, so their faces point towards the camera; the Stanford range-grid PLY has
/// no viewpoint and its rows hold (0, 0, 0), which is not the scanner: see docs/mesher.md).
/// A tie or a grid without valid cells keeps the grid order (Forward).

#include "core/mesh/QuadGrid.h"

#include <array>
#include <cstdint>

namespace qs {

/// The vote above (ignores the stored winding). O(sampled cells), reads no row in full.
FaceWinding decideFaceWinding(const QuadGrid& grid);

/// The winding the face writers use: the stored one (QuadGrid::storedFaceWinding(): set by
/// QuadMesher::finish() and by the mesh PLY reader) or, when Auto, decideFaceWinding(grid).
/// Never returns Auto.
FaceWinding faceWinding(const QuadGrid& grid);

/// Corner knot indices of the quad over the cell whose first knot (r, c) has row-major index i,
/// in a grid of `cols` columns: Forward (r, c), (r, c+1), (r+1, c+1), (r+1, c); Reversed (r, c),
/// (r+1, c), (r+1, c+1), (r, c+1).
inline std::array<std::uint32_t, 4> cellQuad(std::uint32_t i, std::uint32_t cols, FaceWinding w) noexcept {
    if (w == FaceWinding::Reversed) return {i, i + cols, i + cols + 1, i + 1};
    return {i, i + 1, i + cols + 1, i + cols};
}

/// A triangle given in the grid order, wound as w (Reversed swaps its last two corners).
inline std::array<std::uint32_t, 3> orientTriangle(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                                                   FaceWinding w) noexcept {
    if (w == FaceWinding::Reversed) return {a, c, b};
    return {a, b, c};
}

}  // namespace qs
