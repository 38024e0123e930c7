#pragma once
/// \file CloudMesh.h
/// An unstructured point cloud or triangle mesh read from a foreign exchange format (generic PLY,
/// STL, OBJ, XYZ/CSV): points, optional per-point normals, optional triangles. It has no scanline
/// or grid structure (unlike ScanPass / QuadGrid), so it can be registered with a k-d tree but not
/// meshed into a regular quad grid. Units are the file's; QuadScan takes them as mm.

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace qs {

struct CloudMesh {
    /// Point / vertex positions (file units, taken as mm). Always finite.
    std::vector<Eigen::Vector3f> points;
    /// Unit-less per-point normals as stored in the file: empty, or exactly points.size() entries.
    std::vector<Eigen::Vector3f> normals;
    /// 0-based vertex indices (all < points.size()); empty for a point cloud. Polygons of the file
    /// are fan-triangulated (v0, v_k, v_k+1), orientation kept.
    std::vector<std::array<std::uint32_t, 3>> triangles;
    /// Points the reader dropped because a coordinate was not finite (NaN marks a missing sample
    /// in some clouds; only allowed when the file has no faces, whose indices would shift).
    std::size_t droppedNonFinite = 0;

    std::size_t pointCount() const noexcept { return points.size(); }
    bool hasNormals() const noexcept { return !normals.empty(); }
    bool hasTriangles() const noexcept { return !triangles.empty(); }
};

}  // namespace qs
