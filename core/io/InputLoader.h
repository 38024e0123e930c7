#pragma once
/// \file InputLoader.h
/// Reads any input QuadScan understands, recognised by its content, never by its file name.

#include "core/io/CloudMesh.h"
#include "core/io/MeshPly.h"
#include "core/io/ReadOptions.h"
#include "core/scan/ScanPass.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace qs {

enum class InputFormat { RawScanPly, RangeGridPly, Pcd, Qscan, MeshPly, PlyCloud, Stl, Obj, Xyz };

/// "raw-scan PLY", "range-grid PLY", "PCD", "qscan", "mesh PLY", "PLY point cloud/mesh", "STL",
/// "OBJ", "XYZ/CSV".
const char* inputFormatName(InputFormat format) noexcept;

struct LoadedInput {
    InputFormat format = InputFormat::RawScanPly;
    /// Scan formats: the passes (one for PLY/PCD, every declared pass for .qscan). Empty for a mesh.
    std::vector<ScanPass> passes;
    /// Mesh PLY only: hasMesh is true and mesh holds the grid and its extra scalars.
    bool hasMesh = false;
    MeshPlyData mesh;
    /// Exchange formats without scan structure (PlyCloud, Stl, Obj, Xyz): hasCloud is true and cloud
    /// holds the points, optional normals and optional triangles (file units taken as mm).
    bool hasCloud = false;
    CloudMesh cloud;
    /// .qscan only: bytes of a cut-off tail that were dropped (see QscanReadResult).
    std::uint64_t droppedTailBytes = 0;

    const char* formatName() const noexcept { return inputFormatName(format); }
};

/// Sniffs the content of path and reads it with the matching reader:
///   magic "QSCAN\r\n\x1a"                 -> .qscan (readQscan, strict: corruption throws)
///   "ply" + comment "quadscan mesh ..."   -> mesh PLY
///   "ply" + element scanline              -> raw-scan PLY
///   "ply" + element range_grid            -> Stanford range-grid PLY (options.unitScaleToMm)
///   "# .PCD" / first keyword VERSION|FIELDS -> PCD (options.unitScaleToMm)
///   any other PLY with element vertex x y z  -> PLY point cloud / mesh (parsePlyCloud)
///   size == 84 + 50 * count (uint32 at 80)   -> binary STL (also when the header says "solid")
///   "solid" then facet/endsolid              -> ascii STL
///   first statement v/vn/vt/f/o/g/s/mtllib/usemtl -> OBJ
///   numeric columns (optional header line)   -> XYZ/CSV point cloud
/// The exchange formats ignore options.unitScaleToMm (their files carry no unit convention; taken
/// as mm). Unknown content throws FormatError naming the file and the first bytes found.
LoadedInput loadAnyInput(const std::string& path, const ReadOptions& options = {});
/// Same from an in-memory file; name is used in messages.
LoadedInput parseAnyInput(std::string_view bytes, const std::string& name, const ReadOptions& options = {});

}  // namespace qs
