#pragma once
/// \file MeshBoundary.h
/// The open border of a triangle mesh: boundary edges (an undirected edge used by exactly one
/// triangle), the loops they form, and the holes (loops beyond the outer border of each connected
/// component). Used by mergeMeshes for stitching and statistics, and by tests.

#include <array>
#include <cstdint>
#include <vector>

namespace qs {

struct MeshBoundary {
    /// Closed loops of boundary vertices, each in the direction of its edges in their triangles
    /// (the last vertex connects to the first). A vertex where several loops touch appears in each.
    std::vector<std::vector<std::uint32_t>> loops;
    /// Number of boundary edges (each belongs to exactly one loop).
    std::size_t boundaryEdges = 0;
    /// Undirected edges used by three or more triangles.
    std::size_t nonManifoldEdges = 0;
    /// Connected components (triangles sharing a vertex are connected).
    std::size_t components = 0;
    /// Sum over components of (its loops - 1): the loops other than the longest of a component,
    /// i.e. holes in a disc-like patch. A closed surface has 0 loops and 0 holes.
    std::size_t holes = 0;
};

/// Boundary of `faces` (vertex indices < vertexCount; InvalidArgument otherwise). O(F log F).
MeshBoundary meshBoundary(const std::vector<std::array<std::uint32_t, 3>>& faces, std::size_t vertexCount);

}  // namespace qs
