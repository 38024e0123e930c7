#pragma once
/// \file TriangleMeshWriters.h
/// Output of a general indexed triangle mesh (TriangleMesh, e.g. the merged mesh of mergeMeshes) as
/// PLY with per-vertex scalar fields, binary STL or Wavefront OBJ. The PLY uses only plain vertex
/// properties and a "vertex_indices" face list, which CloudCompare and MeshLab show as scalar fields:
///
///     ply / format binary_little_endian 1.0 (or ascii 1.0) / comment quadscan triangle mesh
///     element vertex N:  property float x, y, z (mm), then one property per VertexScalar
///                        (float, uchar or int, in the given order)
///     element face F:    property list uchar int vertex_indices
///     end_header

#include "core/io/RawScanPly.h"
#include "core/scene/TriangleMesh.h"

#include <optional>
#include <string>
#include <vector>

namespace qs {

/// A named per-vertex scalar (values.size() == vertex count). name: [A-Za-z_][A-Za-z0-9_]*, unique,
/// not x/y/z. UInt8 values must be integers in [0, 255], Int32 values integers in int32 range.
struct VertexScalar {
    enum class Type { Float32, UInt8, Int32 };
    std::string name;
    Type type = Type::Float32;
    std::vector<double> values;
};

enum class MeshFileFormat { Ply, Stl, Obj };

/// The format named by the path's extension (.ply, .stl, .obj; case-insensitive), or nullopt.
std::optional<MeshFileFormat> meshFileFormatFromPath(const std::string& path);

/// PLY content (see the file comment). Throws InvalidArgument for a bad mesh (TriangleMesh::validate)
/// or a bad scalar (name, size, value outside its type), naming it and the vertex.
std::string formatTriangleMeshPly(const TriangleMesh& mesh, const std::vector<VertexScalar>& scalars = {},
                                  PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);
/// OBJ text: "v x y z" per vertex, "f a b c" (1-based) per triangle. Throws as TriangleMesh::validate.
std::string formatTriangleMeshObj(const TriangleMesh& mesh);

/// Writes by the path's extension: .ply (with scalars; binary unless ascii), .stl (binary, the
/// scalars are not stored: STL has no vertices; written by saveMeshStlBinary) or .obj (no scalars).
/// Throws InvalidArgument for another extension or bad content, FormatError on I/O errors.
void writeTriangleMesh(const TriangleMesh& mesh, const std::string& path, const std::vector<VertexScalar>& scalars = {},
                       bool ascii = false);

}  // namespace qs
