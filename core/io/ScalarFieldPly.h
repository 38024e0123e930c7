#pragma once
/// \file ScalarFieldPly.h
/// A QuadGrid with per-knot scalars (curvature K H k1 k2, deviation, weight, ...) as a PLY that
/// CloudCompare and MeshLab open with the scalars as scalar fields: only the valid knots as vertices
/// (x y z float, mm), each scalar as `property float scalar_<name>` on the vertex element (the
/// prefix CloudCompare writes itself and the only one it maps to scalar fields without its import
/// dialog, e.g. in command-line mode; it shows them named <name>), the knot weight as
/// `scalar_weight`, and one quad per cell with 4 valid knots as `property list uchar int
/// vertex_indices`, wound towards the sensor like every face writer (faceWinding(),
/// core/mesh/FaceOrientation.h). Unlike the mesh PLY (MeshPly.h) it does not keep the grid
/// structure, so QuadScan reads it back as a generic PLY mesh.

#include "core/io/MeshPly.h"
#include "core/io/RawScanPly.h"
#include "core/mesh/QuadGrid.h"

#include <string>
#include <vector>

namespace qs {

/// PLY bytes (binary_little_endian by default). Throws InvalidArgument for a scalar whose size is
/// not grid.knotCount() or whose name is not [A-Za-z_][A-Za-z0-9_]* or is "weight" (written anyway).
std::string formatScalarFieldPly(const QuadGrid& grid, const std::vector<MeshScalar>& scalars,
                                 PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);
/// Writes formatScalarFieldPly to path; FormatError on I/O errors.
void writeScalarFieldPly(const QuadGrid& grid, const std::vector<MeshScalar>& scalars, const std::string& path,
                         PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

}  // namespace qs
