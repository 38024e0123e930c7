#pragma once
/// \file StlReader.h
/// STL triangle meshes, binary and ascii. Binary is recognised by the size rule
/// (file size == 84 + 50 * uint32 count at byte 80), which also holds for binary files whose
/// 80-byte header starts with "solid"; ascii starts with "solid" and uses the keywords
/// facet normal / outer loop / vertex / endloop / endfacet / endsolid (case-insensitive, several
/// solids in one file allowed). Corners are welded into shared vertices by exact coordinate
/// equality; facet normals are not kept (STL has no per-vertex normals).

#include "core/io/CloudMesh.h"

#include <string>
#include <string_view>

namespace qs {

/// True when bytes satisfy the binary size rule and are not plausibly ascii STL.
bool looksLikeBinaryStl(std::string_view bytes) noexcept;
/// True when bytes start with "solid" (case-insensitive, leading blanks allowed) and an ascii
/// STL keyword (facet or endsolid) follows within the first 4 KiB.
bool looksLikeAsciiStl(std::string_view bytes) noexcept;
/// Either of the above (ascii also after a UTF-8 byte order mark), or binary content behind a
/// header that starts with "solid" (parseStl then reports the size mismatch).
bool looksLikeStl(std::string_view bytes) noexcept;

/// Throws FormatError naming the file and the triangle (byte offset) or line: a size that fits
/// neither encoding, non-finite coordinates, a facet with fewer than 3 vertices, a vertex line
/// without three numbers, an unknown keyword, a missing endsolid, or no triangle at all.
CloudMesh parseStl(std::string_view bytes, const std::string& name);
CloudMesh readStl(const std::string& path);

}  // namespace qs
