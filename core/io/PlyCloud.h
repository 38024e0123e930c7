#pragma once
/// \file PlyCloud.h
/// Any PLY point cloud or polygon mesh (Turk 1994) that is not one of QuadScan's own PLY kinds:
/// ascii, binary_little_endian or binary_big_endian; element vertex with x y z of any scalar type,
/// optional nx ny nz (all three); optional element face with a list vertex_indices (or
/// vertex_index) of any integer type, polygons fan-triangulated; every other element and property
/// is skipped. Built on PlyHeader / PlyBodyReader, so errors name the element, row and line or byte.

#include "core/io/CloudMesh.h"

#include <string>
#include <string_view>

namespace qs {

/// Throws FormatError(name, location, ...) for: no element vertex or no x/y/z scalar property; a
/// face element without a vertex index list; a face with fewer than 3 indices or an index outside
/// [0, vertex count); a non-finite vertex in a file with faces (without faces such points are
/// dropped and counted in droppedNonFinite); non-finite normals; truncation or wrong counts.
CloudMesh parsePlyCloud(std::string_view bytes, const std::string& name);
/// Reads the whole file and parses it.
CloudMesh readPlyCloud(const std::string& path);

}  // namespace qs
