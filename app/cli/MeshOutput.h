#pragma once
/// \file MeshOutput.h
/// Output helpers shared by the CLI commands: mesh files chosen by extension, JSON files.

#include "core/common/Json.h"
#include "core/mesh/QuadGrid.h"

#include <string>

namespace qs::cli {

/// .ply (quad mesh, every knot, binary unless `ascii`), .stl (triangulated, binary unless
/// `ascii`) or .obj (triangulated): core/io/MeshFileWriter.h. Other extensions: UsageError
/// naming the path (exit code 2), before anything is written.
void writeMeshFile(const QuadGrid& grid, const std::string& path, bool ascii);
/// Writes json pretty-printed; FormatError naming the path when it cannot.
void writeJsonFile(const std::string& path, const Json& json);

}  // namespace qs::cli
