#pragma once
/// \file TriangleMeshIo.h
/// Triangle-mesh files for scene objects, read by the core/io exchange readers (StlReader.h,
/// PlyCloud.h, ObjReader.h, which document the accepted forms and errors) and converted to a
/// TriangleMesh (normals dropped). Units are whatever the file holds (QuadScan uses mm).

#include "core/scene/TriangleMesh.h"

#include <string>

namespace qs {

/// Reads STL; binary is detected by the size rule 84 + 50 * count, otherwise ASCII "solid".
TriangleMesh loadMeshStl(const std::string& path);
/// Reads PLY (see file comment). A PLY without faces gives a mesh with zero faces (points only).
TriangleMesh loadMeshPly(const std::string& path);
/// Reads Wavefront OBJ (v/f with n-gons, negative indices, v/vt/vn corner forms).
TriangleMesh loadMeshObj(const std::string& path);
/// Dispatches on the extension (.stl / .ply / .obj, case-insensitive); throws FormatError otherwise.
TriangleMesh loadTriangleMesh(const std::string& path);
/// Writes binary STL with per-face normals; `header` (<= 80 chars, must not start with "solid").
void saveMeshStlBinary(const TriangleMesh& mesh, const std::string& path, const std::string& header = "QuadScan");

}  // namespace qs
