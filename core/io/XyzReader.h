#pragma once
/// \file XyzReader.h
/// XYZ / CSV point clouds: one point per line, columns separated by blanks, commas or semicolons
/// (the separator is chosen from the first data line: ';' if present, else ',' if present, else
/// blanks; decimal point only). Lines starting with '#' are comments, text after a '#' is ignored.
/// An optional header line of column names (first non-comment line that is not all numbers; a
/// leading "//" as CloudCompare writes it is dropped; case-insensitive) names the columns x y z
/// and optionally nx ny nz (also normal_x normal_y normal_z). Without a header the columns are
/// x y z, and columns 4-6 are taken as normals nx ny nz when every row has them of unit length
/// (|n| within 1e-3 of 1; colour columns such as r g b 0..255 are thus never normals). Other
/// columns are ignored. Units are the file's, taken as mm.

#include "core/io/CloudMesh.h"

#include <string>
#include <string_view>

namespace qs {

/// True when the first non-comment line has at least 3 numeric columns, or is a header line
/// followed by such a line (at most 64 lines looked at).
bool looksLikeXyz(std::string_view bytes) noexcept;

/// Throws FormatError(name, "line N", ...) for a header without x, y and z, a non-numeric value
/// (naming the column and the text), a row with a different number of columns than the first,
/// fewer than 3 columns, non-finite coordinates, or no point at all.
CloudMesh parseXyz(std::string_view bytes, const std::string& name);
CloudMesh readXyz(const std::string& path);

}  // namespace qs
