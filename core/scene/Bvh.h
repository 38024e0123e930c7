#pragma once
/// \file Bvh.h
/// Bounding-volume hierarchy over a triangle mesh for fast ray casting.
///
/// Build: binary tree, binned surface-area heuristic (Wald 2007, "On fast construction of
/// SAH-based bounding volume hierarchies"), 16 bins per axis, leaves of at most
/// `maxLeafSize` triangles. Triangles are stored re-ordered as (v0, e1, e2) in float for a
/// Moeller-Trumbore test (Moeller & Trumbore 1997). Traversal: closest-hit, near child first,
/// explicit stack. Memory: 32 bytes per node + 36 bytes per triangle.
/// Typical figures (bench_sensor): 1 M triangles build in about 1 s; one ray ~0.2 us.

#include "core/scene/Aabb.h"
#include "core/scene/Ray.h"
#include "core/scene/TriangleMesh.h"

#include <cstdint>
#include <vector>

namespace qs {

struct BvhParams {
    /// Largest number of triangles in a leaf (>= 1). Default 4.
    int maxLeafSize = 4;
    /// SAH cost of one node traversal relative to one triangle test. Default 1.
    double traversalCost = 1.0;
};

class Bvh {
public:
    Bvh() = default;
    /// Builds over `mesh` (validated first: throws qs::InvalidArgument on bad indices).
    /// Degenerate (zero-area) triangles are kept but can never be hit.
    explicit Bvh(const TriangleMesh& mesh, const BvhParams& params = {});

    /// Closest hit with t in (tMin, tMax). On a hit fills hit.t, hit.point, hit.normal
    /// (unit, from the triangle winding) and hit.primitiveIndex (index into the mesh's faces);
    /// hit.objectIndex is left to the caller. Returns whether something was hit. Of triangles
    /// with the same float t (a ray through a shared edge) the one stored first wins.
    bool intersect(const Ray& ray, double tMin, double tMax, RayHit& hit) const;
    /// Any hit with t in (tMin, tMax) (shadow / visibility rays; stops at the first one).
    bool occluded(const Ray& ray, double tMin, double tMax) const;

    /// Stored-triangle indices (see triangleVertices()) of every leaf whose box passes
    /// `boxTest(bmin, bmax)` (float[3] each, mesh frame), descending only into nodes that pass it.
    /// A conservative `boxTest` (true for every box a query could touch) makes the candidate
    /// functions below exact.
    template <class BoxTest>
    void collectLeafTriangles(BoxTest&& boxTest, std::vector<std::uint32_t>& out) const {
        if (m_nodes.empty()) return;
        std::uint32_t stack[128];
        int sp = 0;
        stack[sp++] = 0;
        while (sp > 0) {
            const Node& node = m_nodes[stack[--sp]];
            if (!boxTest(node.bmin, node.bmax)) continue;
            if (node.count > 0) {
                for (std::uint32_t i = node.leftOrFirst; i < node.leftOrFirst + node.count; ++i) out.push_back(i);
            } else if (sp + 2 <= 128) {
                stack[sp++] = node.leftOrFirst + 1;
                stack[sp++] = node.leftOrFirst;
            }
        }
    }
    /// Vertices of stored triangle `i` (< triangleCount()), mesh frame, as stored (float).
    void triangleVertices(std::uint32_t i, Eigen::Vector3d& a, Eigen::Vector3d& b, Eigen::Vector3d& c) const;
    /// intersect() restricted to the stored triangles `tris[0..n)`: the same per-triangle test
    /// and hit computation (ties included), so when `tris` holds every triangle the ray can hit
    /// the result equals intersect().
    bool intersectTriangles(const Ray& ray, double tMin, double tMax, const std::uint32_t* tris, std::size_t n,
                            RayHit& hit) const;
    /// occluded() restricted to the stored triangles `tris[0..n)` (exactly equal to occluded()
    /// when `tris` holds every triangle the ray can hit).
    bool occludedTriangles(const Ray& ray, double tMin, double tMax, const std::uint32_t* tris, std::size_t n) const;

    Aabb bounds() const;
    std::size_t nodeCount() const noexcept { return m_nodes.size(); }
    std::size_t triangleCount() const noexcept { return m_tris.size(); }
    /// Depth of the deepest leaf (root = 0).
    int depth() const noexcept { return m_depth; }

private:
    struct Node {
        float bmin[3];
        std::uint32_t leftOrFirst;  // interior: left child index (right = left + 1); leaf: first triangle
        float bmax[3];
        std::uint32_t count;  // 0 for interior nodes
    };
    struct Tri {
        float v0[3];
        float e1[3];
        float e2[3];
    };
    struct RayF {
        float o[3], d[3];
    };
    /// Moeller-Trumbore in float with the barycentric tolerance; t in (tMin, tBest].
    inline bool testTriangle(const RayF& r, std::uint32_t i, float tMin, float tBest, float& t, float& u,
                             float& v) const;
    void fillHit(const Ray& ray, std::uint32_t tri, float tBest, float u, float v, RayHit& hit) const;
    template <bool AnyHit>
    bool traverse(const Ray& ray, double tMin, double tMax, RayHit* hit) const;

    std::vector<Node> m_nodes;
    std::vector<Tri> m_tris;
    std::vector<std::uint32_t> m_triIndex;  // original face index of each stored triangle
    int m_depth = 0;
};

}  // namespace qs
