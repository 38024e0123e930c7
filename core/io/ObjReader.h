#pragma once
/// \file ObjReader.h
/// Wavefront OBJ geometry: "v x y z [w]" (w and trailing colour columns ignored), "vn x y z",
/// "f" with any number of corners in the forms i, i/t, i//n, i/t/n (1-based, negative = relative
/// to the elements defined so far), polygons fan-triangulated. vt, vp, o, g, s, l, p, usemtl,
/// mtllib and any other statement are skipped; a trailing backslash continues a line.
/// Per-vertex normals: the normal of the first face corner that names one for that vertex; for a
/// point-cloud OBJ without faces, vn number k belongs to v number k when the counts agree.
/// Normals are kept only if every vertex got one.

#include "core/io/CloudMesh.h"

#include <string>
#include <string_view>

namespace qs {

/// True when the first statement (blank lines and # comments skipped, at most 64 lines looked at)
/// is an OBJ geometry/grouping keyword (v, vn, vt, f, o, g, mtllib, usemtl, s).
bool looksLikeObj(std::string_view bytes) noexcept;

/// Throws FormatError(name, "line N", ...) for a v/vn with fewer than 3 numbers or a non-number,
/// a non-finite coordinate, a face with fewer than 3 corners, a malformed corner ("1/2/3/4", "x"),
/// an index 0 or outside the elements defined before the face, or a file without any vertex.
CloudMesh parseObj(std::string_view bytes, const std::string& name);
CloudMesh readObj(const std::string& path);

}  // namespace qs
