#pragma once
/// \file TriangleHashGrid.h
/// A uniform spatial hash over the triangles of a mesh for closest-point queries within a
/// distance bound (the overlap test of mergeMeshes). Each triangle is listed in every cell its
/// bounding box touches; a query visits the cells of the query ball's box and returns the closest
/// point on the candidate triangles (Ericson, Real-Time Collision Detection, 5.1.5).

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

namespace qs {

class TriangleHashGrid {
public:
    /// The closest point of a query, in barycentric coordinates of `face`.
    struct Hit {
        bool found = false;
        std::uint32_t face = 0;
        Eigen::Vector3d point = Eigen::Vector3d::Zero();
        /// Barycentric weights of the face's vertices 0, 1, 2 (sum 1, each >= 0).
        Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
        double distanceMm = 0.0;
    };

    TriangleHashGrid() = default;
    /// Indexes `faces` (indices into `vertices`, mm) with cubic cells of edge cellMm (> 0). The
    /// vectors are referenced, not copied: they must outlive the index. Throws InvalidArgument for
    /// cellMm <= 0, an index outside vertices, a non-finite vertex or coordinates beyond +-2^20 cells.
    TriangleHashGrid(const std::vector<Eigen::Vector3f>& vertices, const std::vector<std::array<std::uint32_t, 3>>& faces,
                     double cellMm);

    /// The closest point on any indexed triangle within maxDistanceMm of p (found = false if none).
    /// maxDistanceMm should not exceed a few cells (the query visits the cells of its box).
    Hit closest(const Eigen::Vector3d& p, double maxDistanceMm) const;

    std::size_t faceCount() const noexcept { return m_faces ? m_faces->size() : 0; }

private:
    std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) const noexcept;
    const std::vector<Eigen::Vector3f>* m_vertices = nullptr;
    const std::vector<std::array<std::uint32_t, 3>>* m_faces = nullptr;
    double m_cellMm = 1.0;
    /// Cell key -> [begin, end) in m_entries.
    std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> m_cells;
    std::vector<std::uint32_t> m_entries;
};

/// Closest point of the triangle (a, b, c) to p; barycentric weights in `bary`.
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c, Eigen::Vector3d& bary);

}  // namespace qs
