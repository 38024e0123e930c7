#pragma once
/// \file Bvh.h
/// Bounding-volume hierarchy over a triangle mesh for fast ray casting.
///
/// Build: binary tree, binned surface-area heuristic (Wald 2007, "On fast construction of
/// SAH-based bounding volume hierarchies"), 16 bins per axis, leaves of at most
/// `maxLeafSize` triangles. Triangles are stored re-ordered as (v0, e1, e2) in float for a
/// Moeller-Trumbore test (Moeller & Trumbore 1997). Traversal: closest-hit, near child first,
/// explicit stack. Memory: 32 bytes per node + 36 bytes per triangle, and the 4-wide tree
/// collapsed from it for the batched profile casts (Node4: 128 bytes per node, ~1/4 as many).
/// Node boxes are padded (1e-4 of their diagonal + 4e-6 of their largest coordinate) so that
/// every triangle the float test accepts (it has a small barycentric tolerance) is reached, also
/// by a ray that runs in a box face (a laser plane on a mesh grid line): the closest hit is then
/// the minimum of (float t, stored index) over all accepting triangles, whatever the visiting
/// order, and batched casts over candidate sets (ProfileRayCaster) give the same triangle.
/// Typical figures (bench_sensor): 1 M triangles build in about 1 s; one ray ~0.2 us.

#include "core/scene/Aabb.h"
#include "core/scene/Ray.h"
#include "core/scene/TriangleMesh.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace qs {

struct BvhParams {
    /// Largest number of triangles in a leaf (>= 1). Default 4.
    int maxLeafSize = 4;
    /// SAH cost of one node traversal relative to one triangle test. Default 1.
    double traversalCost = 1.0;
};

/// std::allocator with 64-byte (cache-line) alignment, for the BVH nodes (see Bvh::Node).
template <class T>
struct CacheLineAllocator {
    using value_type = T;
    CacheLineAllocator() noexcept = default;
    template <class U>
    CacheLineAllocator(const CacheLineAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(64))); }
    void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t(64)); }
    template <class U>
    bool operator==(const CacheLineAllocator<U>&) const noexcept { return true; }
    template <class U>
    bool operator!=(const CacheLineAllocator<U>&) const noexcept { return false; }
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
#if defined(__GNUC__)
                // The caller reads these triangles next; start the (likely) cache miss now.
                __builtin_prefetch(&m_tris[node.leftOrFirst]);
                __builtin_prefetch(reinterpret_cast<const char*>(&m_tris[node.leftOrFirst]) + 64);
#endif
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

    /// A ray converted to float as the traversal does it (the input of testTriangle()).
    struct FloatRay {
        float o[3], d[3];
    };
    static FloatRay toFloat(const Ray& ray) noexcept {
        FloatRay r;
        for (int k = 0; k < 3; ++k) {
            r.o[k] = static_cast<float>(ray.origin[k]);
            r.d[k] = static_cast<float>(ray.direction[k]);
        }
        return r;
    }
    /// A stored triangle: first vertex and the two edges from it (float, mesh frame).
    struct StoredTriangle {
        float v0[3];
        float e1[3];
        float e2[3];
    };
    /// The stored triangles (triangleCount() of them; index = stored-triangle index).
    const StoredTriangle* storedTriangles() const noexcept { return m_tris.data(); }
    /// Barycentric tolerance of testTriangle().
    static constexpr float kBaryEps = 2e-5f;  // float round-off of u, v is ~1e-6 relative to |o - v0|
    /// The float Moeller-Trumbore test of the traversal: true when stored triangle `i` is hit
    /// with t in (tMin, tBest]; fills t and the barycentrics u, v. Batched callers that run it
    /// on a superset of the reachable triangles and keep the minimum (t, i) get intersect()'s hit.
    inline bool testTriangle(const FloatRay& r, std::uint32_t i, float tMin, float tBest, float& t, float& u,
                             float& v) const;
    /// The hit intersect() reports for stored triangle `tri` found at float t `tBest` with
    /// barycentrics (u, v) (double t from the triangle plane, point, unit normal, face index).
    void fillHit(const Ray& ray, std::uint32_t tri, float tBest, float u, float v, RayHit& hit) const;
    /// fillHit() with the triangle's unit normal `normal` = triangleNormal(tri) already at hand
    /// (batched callers whose consecutive rays hit the same triangle); the same values.
    void fillHit(const Ray& ray, std::uint32_t tri, float tBest, float u, float v, const Eigen::Vector3d& normal,
                 RayHit& hit) const;
    /// The (double) t fillHit() reports for ray (o, d) on stored triangle `tri` (unit normal
    /// `normal`) found at float t `tBest` with barycentrics (u, v): the exact ray/plane
    /// intersection in double through the barycentric point (inline for batched callers).
    double hitT(const Eigen::Vector3d& o, const Eigen::Vector3d& d, std::uint32_t tri, float tBest, float u, float v,
                const Eigen::Vector3d& normal) const {
        const Tri& tr = m_tris[tri];
        // p = v0 + u e1 + v e2 (double), then n.(p - o) / n.d, the operations of Eigen's expressions.
        const double du = double(u), dv = double(v);
        const double px = (double(tr.v0[0]) + du * double(tr.e1[0])) + dv * double(tr.e2[0]);
        const double py = (double(tr.v0[1]) + du * double(tr.e1[1])) + dv * double(tr.e2[1]);
        const double pz = (double(tr.v0[2]) + du * double(tr.e1[2])) + dv * double(tr.e2[2]);
        const double denom = (normal.x() * d.x() + normal.y() * d.y()) + normal.z() * d.z();
        if (!(std::fabs(denom) > 1e-12)) return double(tBest);
        return ((normal.x() * (px - o.x()) + normal.y() * (py - o.y())) + normal.z() * (pz - o.z())) / denom;
    }
    /// Original face index of stored triangle `tri`.
    std::int64_t faceIndex(std::uint32_t tri) const { return m_triIndex[tri]; }
    /// The unit geometric normal (winding e1 x e2, mesh frame) fillHit() reports for stored
    /// triangle `tri`; +z for a degenerate triangle.
    Eigen::Vector3d triangleNormal(std::uint32_t tri) const;

    Aabb bounds() const;
    std::size_t nodeCount() const noexcept { return m_nodes.size(); }
    std::size_t triangleCount() const noexcept { return m_tris.size(); }
    /// Depth of the deepest leaf (root = 0).
    int depth() const noexcept { return m_depth; }
    /// Length of the longest stored edge (double, from the stored floats); 0 when empty.
    double maxEdgeLength() const noexcept { return m_maxEdge; }

    /// A node (32 bytes): padded box, and for a leaf (count > 0) its stored triangles
    /// [leftOrFirst, leftOrFirst + count), for an interior node its children leftOrFirst and
    /// leftOrFirst + 1. Node 0 is the root; node 1 is an unused filler when the root has
    /// children, so that every pair of siblings starts at an even index: with the array
    /// 64-byte aligned, the two boxes a traversal step reads share one cache line.
    struct Node {
        float bmin[3];
        std::uint32_t leftOrFirst;  // interior: left child index (right = left + 1); leaf: first triangle
        float bmax[3];
        std::uint32_t count;  // 0 for interior nodes
    };
    /// The nodes (nodeCount() of them), for custom traversals (packets, frusta).
    const Node* nodes() const noexcept { return m_nodes.data(); }
    static_assert(sizeof(Node) == 32, "two sibling nodes per 64-byte cache line");

    /// A node of the 4-wide tree (128 bytes, 64-byte aligned: two cache lines), collapsed from
    /// the binary tree after the build: up to 4 children, each a binary descendant up to three
    /// levels down (the largest-area interior child is opened first), with their padded boxes
    /// structure-of-arrays (bmin[axis][child], the binary nodes' floats, so every test on a
    /// child box is the test the binary traversal makes on that node). For child k:
    /// count[k] == kInner: an interior node, child[k] its Node4 index; otherwise a leaf of
    /// count[k] stored triangles from child[k]. An unused slot is a leaf of 0 triangles with
    /// an inverted box (bmin 1e30, bmax -1e30) that the box tests reject (and that would add
    /// nothing if one passed it). Node4 0 is the root (its box: bounds()).
    struct alignas(64) Node4 {
        float bmin[3][4];
        float bmax[3][4];
        std::uint32_t child[4];
        std::uint32_t count[4];
    };
    static constexpr std::uint32_t kInner = 0xffffffffu;
    static_assert(sizeof(Node4) == 128, "a 4-wide node is two cache lines");
    /// The 4-wide nodes (node4Count() of them; empty for an empty mesh).
    const Node4* nodes4() const noexcept { return m_nodes4.data(); }
    std::size_t node4Count() const noexcept { return m_nodes4.size(); }
    /// Bytes held by the binary nodes, the 4-wide nodes, the triangles and their face indices.
    std::size_t memoryBytes() const noexcept {
        return m_nodes.capacity() * sizeof(Node) + m_nodes4.capacity() * sizeof(Node4) + m_tris.capacity() * sizeof(Tri) +
               m_triIndex.capacity() * sizeof(std::uint32_t);
    }

private:
    using Tri = StoredTriangle;
    using RayF = FloatRay;
    template <bool AnyHit>
    bool traverse(const Ray& ray, double tMin, double tMax, RayHit* hit) const;

    void buildWide();

    std::vector<Node, CacheLineAllocator<Node>> m_nodes;
    std::vector<Node4, CacheLineAllocator<Node4>> m_nodes4;
    std::vector<Tri> m_tris;
    std::vector<std::uint32_t> m_triIndex;  // original face index of each stored triangle
    int m_depth = 0;
    double m_maxEdge = 0.0;
};

inline bool Bvh::testTriangle(const FloatRay& r, std::uint32_t i, float tMin, float tBest, float& t, float& u,
                              float& v) const {
    const float* o = r.o;
    const float* d = r.d;
    const Tri& tr = m_tris[i];
    // Moeller-Trumbore.
    const float px = d[1] * tr.e2[2] - d[2] * tr.e2[1];
    const float py = d[2] * tr.e2[0] - d[0] * tr.e2[2];
    const float pz = d[0] * tr.e2[1] - d[1] * tr.e2[0];
    const float det = tr.e1[0] * px + tr.e1[1] * py + tr.e1[2] * pz;
    if (std::fabs(det) < 1e-20f) return false;
    const float invDet = 1.0f / det;
    const float sx = o[0] - tr.v0[0], sy = o[1] - tr.v0[1], sz = o[2] - tr.v0[2];
    u = (sx * px + sy * py + sz * pz) * invDet;
    // A small tolerance keeps rays through shared edges/vertices from slipping between triangles.
    if (u < -kBaryEps || u > 1.0f + kBaryEps) return false;
    const float qx = sy * tr.e1[2] - sz * tr.e1[1];
    const float qy = sz * tr.e1[0] - sx * tr.e1[2];
    const float qz = sx * tr.e1[1] - sy * tr.e1[0];
    v = (d[0] * qx + d[1] * qy + d[2] * qz) * invDet;
    if (v < -kBaryEps || u + v > 1.0f + kBaryEps) return false;
    t = (tr.e2[0] * qx + tr.e2[1] * qy + tr.e2[2] * qz) * invDet;
    return !(t <= tMin || t > tBest);
}

}  // namespace qs
