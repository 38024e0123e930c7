#pragma once
/// \file MeshPly.h
/// QuadScan's mesh PLY: the whole QuadGrid with quad faces. Header (binary_little_endian by
/// default, or ascii):
///
///     ply / format ... 1.0 / comment quadscan mesh rows R cols C
///     element vertex R*C      (row-major knots: index = row * C + col)
///     property float x, y, z  (mm, world frame; invalid knots keep their stored position)
///     property uchar valid    (1 = measured/interpolated knot, 0 = dummy knot)
///     property float weight   (in [0, 1]; 0 for invalid knots)
///     property int gap_id     (gap of an invalid knot inside the scanned region, else -1)
///     property float <name>   (optional extra per-knot scalars, e.g. K H k1 k2)
///     element face F          (one quad per cell whose 4 knots are valid)
///     property list uchar int vertex_indices   ((r,c) (r,c+1) (r+1,c+1) (r+1,c), or
///                             (r,c) (r+1,c) (r+1,c+1) (r,c+1): wound towards the sensor,
///                             faceWinding() of core/mesh/FaceOrientation.h)
///     end_header

#include "core/io/RawScanPly.h"
#include "core/mesh/QuadGrid.h"

#include <string>
#include <string_view>
#include <vector>

namespace qs {

/// A named per-knot scalar array written as an extra vertex property (values.size() ==
/// grid.knotCount(), row-major). name: [A-Za-z_][A-Za-z0-9_]*, not one of the fixed properties.
struct MeshScalar {
    std::string name;
    std::vector<float> values;
};

struct MeshPlyWriteOptions {
    PlyEncoding encoding = PlyEncoding::BinaryLittleEndian;
};

/// The content read back from a mesh PLY.
struct MeshPlyData {
    QuadGrid grid;
    /// Extra scalar vertex properties, in file order.
    std::vector<MeshScalar> scalars;
    /// Number of faces in the file (they are validated, not stored: the grid implies them; the
    /// grid keeps their winding, QuadGrid::storedFaceWinding(), Auto when the file has no quads).
    std::size_t faceCount = 0;

    /// The scalar called name, or nullptr.
    const MeshScalar* scalar(std::string_view name) const noexcept;
};

/// Throws InvalidArgument for a bad extra scalar (name, size), FormatError on I/O errors.
void writeMeshPly(const QuadGrid& grid, const std::string& path, const std::vector<MeshScalar>& extra = {},
                  const MeshPlyWriteOptions& options = {});
std::string formatMeshPly(const QuadGrid& grid, const std::vector<MeshScalar>& extra = {},
                          const MeshPlyWriteOptions& options = {});

/// Number of quad faces writeMeshPly writes for grid (cells with 4 valid knots).
std::size_t countValidCells(const QuadGrid& grid) noexcept;

/// Reads a mesh PLY written by writeMeshPly (ascii or binary, extra scalars of any scalar type).
/// Throws FormatError for a missing "comment quadscan mesh rows R cols C", R*C != vertex count,
/// missing/misordered fixed properties, valid not 0/1, a non-finite position or weight of a valid
/// knot, a face with an index outside the vertices, truncation or wrong counts.
MeshPlyData readMeshPly(const std::string& path);
MeshPlyData parseMeshPly(std::string_view bytes, const std::string& name);

}  // namespace qs
