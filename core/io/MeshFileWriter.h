#pragma once
/// \file MeshFileWriter.h
/// Writes a QuadGrid to a mesh file whose format the path's extension names, for the CLI's
/// `--out` and the GUI's File > Export > Mesh.

#include "core/io/MeshPly.h"
#include "core/mesh/QuadGrid.h"

#include <optional>
#include <string>
#include <vector>

namespace qs {

/// Mesh file formats writeMeshFile writes.
enum class MeshFileFormat {
    Ply,  ///< QuadScan mesh PLY: every knot, quad faces, extra scalars (core/io/MeshPly.h)
    Stl,  ///< triangulated (triangulateGrid), core/io/MeshStl.h
    Obj,  ///< triangulated (triangulateGrid), core/io/MeshObj.h
};

/// The format named by the extension of `path` (".ply", ".stl", ".obj", case-insensitive; the
/// extension is what follows the last '.' of the file name), or nullopt for any other or none.
std::optional<MeshFileFormat> meshFileFormatOf(const std::string& path);

struct MeshFileWriteOptions {
    /// ascii PLY / ascii STL instead of binary (OBJ is always text).
    bool ascii = false;
};

/// Writes `grid` to `path` in the format its extension names (meshFileFormatOf).
/// `extra`: per-knot scalars (e.g. K, H, k1, k2) written as PLY vertex properties; only PLY
/// carries them.
/// Throws FormatError naming the path for an unknown extension ("unknown extension '.xyz'") or an
/// I/O error; InvalidArgument for a bad extra scalar (see writeMeshPly) or extra scalars with an
/// STL/OBJ path (nothing is written then).
void writeMeshFile(const QuadGrid& grid, const std::string& path, const std::vector<MeshScalar>& extra = {},
                   const MeshFileWriteOptions& options = {});

}  // namespace qs
