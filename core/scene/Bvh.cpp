#include "core/scene/Bvh.h"

#include "core/common/Error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace qs {

namespace {

struct BuildBox {
    Eigen::Array3f lo = Eigen::Array3f::Constant(std::numeric_limits<float>::infinity());
    Eigen::Array3f hi = Eigen::Array3f::Constant(-std::numeric_limits<float>::infinity());
    void extend(const Eigen::Array3f& p) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    void extend(const BuildBox& b) {
        lo = lo.min(b.lo);
        hi = hi.max(b.hi);
    }
    float area() const {
        const Eigen::Array3f e = (hi - lo).max(0.0f);
        return 2.0f * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
    }
};

constexpr int kBins = 16;

}  // namespace

Bvh::Bvh(const TriangleMesh& mesh, const BvhParams& params) {
    mesh.validate();
    if (params.maxLeafSize < 1)
        throw InvalidArgument("BvhParams::maxLeafSize must be >= 1, got " + std::to_string(params.maxLeafSize));
    const std::size_t n = mesh.faces.size();
    if (n == 0) return;
    if (n >= std::numeric_limits<std::uint32_t>::max() / 2)
        throw InvalidArgument("Bvh: too many triangles (" + std::to_string(n) + ")");

    std::vector<BuildBox> boxes(n);
    std::vector<Eigen::Array3f> centres(n);
    for (std::size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) boxes[i].extend(mesh.vertices[mesh.faces[i][k]].array());
        centres[i] = 0.5f * (boxes[i].lo + boxes[i].hi);
    }
    std::vector<std::uint32_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);

    m_nodes.reserve(2 * n / std::size_t(params.maxLeafSize) + 2);
    struct Task {
        std::uint32_t node, first, count;
        int depth;
    };
    std::vector<Task> stack;
    m_nodes.push_back(Node{});
    stack.push_back({0, 0, static_cast<std::uint32_t>(n), 0});
    const float travCost = static_cast<float>(params.traversalCost);

    while (!stack.empty()) {
        const Task task = stack.back();
        stack.pop_back();
        BuildBox box, cbox;
        for (std::uint32_t i = task.first; i < task.first + task.count; ++i) {
            box.extend(boxes[order[i]]);
            cbox.extend(centres[order[i]]);
        }
        Node& node = m_nodes[task.node];
        for (int k = 0; k < 3; ++k) {
            node.bmin[k] = box.lo[k];
            node.bmax[k] = box.hi[k];
        }
        m_depth = std::max(m_depth, task.depth);
        auto makeLeaf = [&] {
            m_nodes[task.node].leftOrFirst = task.first;
            m_nodes[task.node].count = task.count;
        };
        // Depth cap keeps the traversal stack (128 entries) sufficient.
        if (task.count <= static_cast<std::uint32_t>(params.maxLeafSize) || task.depth >= 100) {
            makeLeaf();
            continue;
        }
        // Binned SAH over the axis-aligned centroid bins of all three axes.
        int bestAxis = -1;
        int bestSplit = -1;
        float bestCost = std::numeric_limits<float>::infinity();
        for (int axis = 0; axis < 3; ++axis) {
            const float lo = cbox.lo[axis], hi = cbox.hi[axis];
            if (!(hi > lo)) continue;
            const float scale = kBins / (hi - lo);
            std::array<BuildBox, kBins> bb;
            std::array<std::uint32_t, kBins> bc{};
            for (std::uint32_t i = task.first; i < task.first + task.count; ++i) {
                const std::uint32_t t = order[i];
                const int b = std::min(kBins - 1, static_cast<int>((centres[t][axis] - lo) * scale));
                bb[b].extend(boxes[t]);
                ++bc[b];
            }
            std::array<float, kBins - 1> leftArea{}, rightArea{};
            std::array<std::uint32_t, kBins - 1> leftCount{}, rightCount{};
            BuildBox acc;
            std::uint32_t cnt = 0;
            for (int b = 0; b < kBins - 1; ++b) {
                acc.extend(bb[b]);
                cnt += bc[b];
                leftArea[b] = acc.area();
                leftCount[b] = cnt;
            }
            acc = BuildBox{};
            cnt = 0;
            for (int b = kBins - 1; b > 0; --b) {
                acc.extend(bb[b]);
                cnt += bc[b];
                rightArea[b - 1] = acc.area();
                rightCount[b - 1] = cnt;
            }
            for (int b = 0; b < kBins - 1; ++b) {
                if (leftCount[b] == 0 || rightCount[b] == 0) continue;
                const float cost = leftArea[b] * leftCount[b] + rightArea[b] * rightCount[b];
                if (cost < bestCost) {
                    bestCost = cost;
                    bestAxis = axis;
                    bestSplit = b;
                }
            }
        }
        const float parentArea = box.area();
        const float leafCost = static_cast<float>(task.count);
        const float splitCost = parentArea > 0.0f ? travCost + bestCost / parentArea : leafCost + 1.0f;
        std::uint32_t mid = 0;
        if (bestAxis < 0 || (splitCost >= leafCost && task.count <= 16u)) {
            if (bestAxis < 0 && task.count > static_cast<std::uint32_t>(params.maxLeafSize)) {
                // All centroids coincide: split by count so leaves stay small.
                mid = task.first + task.count / 2;
            } else {
                makeLeaf();
                continue;
            }
        } else {
            const float lo = cbox.lo[bestAxis];
            const float scale = kBins / (cbox.hi[bestAxis] - lo);
            auto it = std::partition(order.begin() + task.first, order.begin() + task.first + task.count,
                                     [&](std::uint32_t t) {
                                         const int b = std::min(kBins - 1, static_cast<int>((centres[t][bestAxis] - lo) * scale));
                                         return b <= bestSplit;
                                     });
            mid = static_cast<std::uint32_t>(it - order.begin());
            if (mid == task.first || mid == task.first + task.count) mid = task.first + task.count / 2;
        }
        if (m_nodes.size() == 1) m_nodes.push_back(Node{});  // the filler (see Bvh::Node)
        const auto left = static_cast<std::uint32_t>(m_nodes.size());
        m_nodes.push_back(Node{});
        m_nodes.push_back(Node{});
        m_nodes[task.node].leftOrFirst = left;
        m_nodes[task.node].count = 0;
        stack.push_back({left + 1, mid, task.first + task.count - mid, task.depth + 1});
        stack.push_back({left, task.first, mid - task.first, task.depth + 1});
    }

    m_nodes.shrink_to_fit();  // the reserve above guesses low (leaves average ~3 triangles): no doubled slack
    // Padding (see the header): covers the barycentric tolerance (2 kBaryEps times an edge, at most
    // the box diagonal) and the float round-off of the slab test (~1e-7 of the coordinates).
    for (Node& node : m_nodes) {
        float diag2 = 0.0f, big = 0.0f;
        for (int k = 0; k < 3; ++k) {
            const float e = node.bmax[k] - node.bmin[k];
            diag2 += e * e;
            big = std::max({big, std::fabs(node.bmin[k]), std::fabs(node.bmax[k])});
        }
        const float pad = 1e-4f * std::sqrt(diag2) + 4e-6f * big + 1e-30f;
        for (int k = 0; k < 3; ++k) {
            node.bmin[k] -= pad;
            node.bmax[k] += pad;
        }
    }
    m_tris.resize(n);
    m_triIndex = order;
    double maxEdge2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& f = mesh.faces[order[i]];
        const Eigen::Vector3f& a = mesh.vertices[f[0]];
        const Eigen::Vector3f e1 = mesh.vertices[f[1]] - a;
        const Eigen::Vector3f e2 = mesh.vertices[f[2]] - a;
        for (int k = 0; k < 3; ++k) {
            m_tris[i].v0[k] = a[k];
            m_tris[i].e1[k] = e1[k];
            m_tris[i].e2[k] = e2[k];
        }
        const Eigen::Vector3d ea = e1.cast<double>(), eb = e2.cast<double>();
        maxEdge2 = std::max({maxEdge2, ea.squaredNorm(), eb.squaredNorm(), (eb - ea).squaredNorm()});
    }
    m_maxEdge = std::sqrt(maxEdge2);
    buildWide();
}

void Bvh::buildWide() {
    m_nodes4.clear();
    if (m_nodes.empty()) return;
    auto area = [&](std::uint32_t i) {
        const Node& b = m_nodes[i];
        const float e0 = b.bmax[0] - b.bmin[0], e1 = b.bmax[1] - b.bmin[1], e2 = b.bmax[2] - b.bmin[2];
        return e0 * e1 + e1 * e2 + e2 * e0;
    };
    m_nodes4.reserve(m_nodes.size() / 2 + 1);
    m_nodes4.emplace_back();
    struct Item {
        std::uint32_t binary, wide;
    };
    std::vector<Item> todo{{0, 0}};
    while (!todo.empty()) {
        const Item it = todo.back();
        todo.pop_back();
        // The children: open the largest interior child until there are 4 (or only leaves);
        // the opened node's children take its place, so the order stays the binary tree's.
        std::uint32_t kids[4];
        int nk = 0;
        const Node& top = m_nodes[it.binary];
        if (top.count > 0) {
            kids[nk++] = it.binary;  // a root leaf (a mesh of a few triangles)
        } else {
            kids[nk++] = top.leftOrFirst;
            kids[nk++] = top.leftOrFirst + 1;
            while (nk < 4) {
                int open = -1;
                float openArea = -1.0f;
                for (int k = 0; k < nk; ++k)
                    if (m_nodes[kids[k]].count == 0 && area(kids[k]) > openArea) {
                        open = k;
                        openArea = area(kids[k]);
                    }
                if (open < 0) break;
                const std::uint32_t l = m_nodes[kids[open]].leftOrFirst;
                for (int k = nk; k > open + 1; --k) kids[k] = kids[k - 1];
                kids[open] = l;
                kids[open + 1] = l + 1;
                ++nk;
            }
        }
        Node4 w;
        Item inner[4];
        int ni = 0;
        for (int k = 0; k < 4; ++k) {
            if (k >= nk) {
                for (int a = 0; a < 3; ++a) {
                    w.bmin[a][k] = 1e30f;
                    w.bmax[a][k] = -1e30f;
                }
                w.child[k] = 0;
                w.count[k] = 0;
                continue;
            }
            const Node& b = m_nodes[kids[k]];
            for (int a = 0; a < 3; ++a) {
                w.bmin[a][k] = b.bmin[a];
                w.bmax[a][k] = b.bmax[a];
            }
            if (b.count > 0) {
                w.child[k] = b.leftOrFirst;
                w.count[k] = b.count;
            } else {
                w.child[k] = static_cast<std::uint32_t>(m_nodes4.size());
                w.count[k] = kInner;
                m_nodes4.emplace_back();
                inner[ni++] = {kids[k], w.child[k]};
            }
        }
        m_nodes4[it.wide] = w;
        // Depth first, the first child next (so the array follows the traversal order).
        while (ni > 0) todo.push_back(inner[--ni]);
    }
    m_nodes4.shrink_to_fit();
}

Aabb Bvh::bounds() const {
    Aabb b;
    if (m_nodes.empty()) return b;
    for (int k = 0; k < 3; ++k) {
        b.min[k] = m_nodes[0].bmin[k];
        b.max[k] = m_nodes[0].bmax[k];
    }
    return b;
}

namespace {

inline bool slab(const float* bmin, const float* bmax, const float* o, const float* inv, float tMin, float tMax,
                 float& tEnter) {
    // inv[k] is +-inf for a zero direction component: then the ray's coordinate is constant and
    // must lie inside [bmin, bmax] (0 * inf = NaN must not decide, e.g. for a vertical ray through
    // a box face).
    float tn = tMin, tf = tMax;
    tEnter = tMin;
    for (int k = 0; k < 3; ++k) {
        if (std::isinf(inv[k])) {
            if (o[k] < bmin[k] || o[k] > bmax[k]) return false;
            continue;
        }
        const float t0 = (bmin[k] - o[k]) * inv[k], t1 = (bmax[k] - o[k]) * inv[k];
        tn = std::max(tn, std::min(t0, t1));
        tf = std::min(tf, std::max(t0, t1));
    }
    tEnter = tn;
    return tn <= tf;
}

}  // namespace

template <bool AnyHit>
bool Bvh::traverse(const Ray& ray, double tMinD, double tMaxD, RayHit* hit) const {
    if (m_nodes.empty()) return false;
    RayF rf;
    float* o = rf.o;
    float* d = rf.d;
    float inv[3];
    for (int k = 0; k < 3; ++k) {
        o[k] = static_cast<float>(ray.origin[k]);
        d[k] = static_cast<float>(ray.direction[k]);
        inv[k] = d[k] != 0.0f ? 1.0f / d[k] : std::numeric_limits<float>::infinity();  // see slab()
    }
    const float tMin = static_cast<float>(tMinD);
    float tBest = static_cast<float>(std::min(tMaxD, double(std::numeric_limits<float>::max())));
    std::int64_t bestTri = -1;
    float bestU = 0, bestV = 0;

    std::uint32_t stack[128];
    float stackT[128];
    int sp = 0;
    std::uint32_t nodeIdx = 0;
    float tEnter;
    if (!slab(m_nodes[0].bmin, m_nodes[0].bmax, o, inv, tMin, tBest, tEnter)) return false;
    for (;;) {
        const Node& node = m_nodes[nodeIdx];
        if (node.count > 0) {
            for (std::uint32_t i = node.leftOrFirst; i < node.leftOrFirst + node.count; ++i) {
                float t, u, v;
                if (!testTriangle(rf, i, tMin, tBest, t, u, v)) continue;
                // Exact float ties (a ray through a shared edge) go to the lower stored index, so
                // the answer does not depend on the visiting order (see intersectTriangles()).
                if (!(t < tBest || (bestTri >= 0 && i < bestTri))) continue;
                if (AnyHit) return true;
                tBest = t;
                bestTri = i;
                bestU = u;
                bestV = v;
            }
        } else {
            const std::uint32_t l = node.leftOrFirst, r = l + 1;
            float tl = 0.0f, tr = 0.0f;
            // Cull with a little slack: a triangle whose float t ties tBest must still be reached
            // (slab and triangle round differently), or the tie rule above would depend on order.
            const float tCull = tBest + 1e-5f * (std::fabs(tBest) + 1.0f);
            const bool hl = slab(m_nodes[l].bmin, m_nodes[l].bmax, o, inv, tMin, tCull, tl);
            const bool hr = slab(m_nodes[r].bmin, m_nodes[r].bmax, o, inv, tMin, tCull, tr);
            if (hl && hr) {
                const bool leftFirst = tl <= tr;
                if (sp < 128) {
                    stack[sp] = leftFirst ? r : l;
                    stackT[sp++] = leftFirst ? tr : tl;
                }
                nodeIdx = leftFirst ? l : r;
                continue;
            }
            if (hl) {
                nodeIdx = l;
                continue;
            }
            if (hr) {
                nodeIdx = r;
                continue;
            }
        }
        // Pop, skipping nodes that now lie beyond the best hit.
        bool found = false;
        while (sp > 0) {
            --sp;
            if (stackT[sp] <= tBest + 1e-5f * (std::fabs(tBest) + 1.0f)) {
                nodeIdx = stack[sp];
                found = true;
                break;
            }
        }
        if (!found) break;
    }
    if (bestTri < 0) return false;
    if (hit) fillHit(ray, static_cast<std::uint32_t>(bestTri), tBest, bestU, bestV, *hit);
    return true;
}

Eigen::Vector3d Bvh::triangleNormal(std::uint32_t tri) const {
    const Tri& tr = m_tris[tri];
    const Eigen::Vector3d e1(tr.e1[0], tr.e1[1], tr.e1[2]);
    const Eigen::Vector3d e2(tr.e2[0], tr.e2[1], tr.e2[2]);
    const Eigen::Vector3d nrm = e1.cross(e2);
    const double len = nrm.norm();
    return len > 0 ? Eigen::Vector3d(nrm / len) : Eigen::Vector3d::UnitZ();
}

void Bvh::fillHit(const Ray& ray, std::uint32_t tri, float tBest, float bestU, float bestV, RayHit& out) const {
    fillHit(ray, tri, tBest, bestU, bestV, triangleNormal(tri), out);
}

void Bvh::fillHit(const Ray& ray, std::uint32_t tri, float tBest, float bestU, float bestV, const Eigen::Vector3d& normal,
                  RayHit& hit) const {
    // Recompute t in double from the barycentrics for a precise point on the triangle: the exact
    // ray/plane intersection (the float t is only accurate to ~1e-7 relative).
    const double t = hitT(ray.origin, ray.direction, tri, tBest, bestU, bestV, normal);
    hit.normal = normal;
    hit.t = t;
    hit.point = ray.origin + t * ray.direction;
    hit.primitiveIndex = m_triIndex[tri];
}

void Bvh::triangleVertices(std::uint32_t i, Eigen::Vector3d& a, Eigen::Vector3d& b, Eigen::Vector3d& c) const {
    const Tri& tr = m_tris.at(i);
    a = Eigen::Vector3d(tr.v0[0], tr.v0[1], tr.v0[2]);
    b = a + Eigen::Vector3d(tr.e1[0], tr.e1[1], tr.e1[2]);
    c = a + Eigen::Vector3d(tr.e2[0], tr.e2[1], tr.e2[2]);
}

bool Bvh::intersectTriangles(const Ray& ray, double tMinD, double tMaxD, const std::uint32_t* tris, std::size_t n,
                             RayHit& hit) const {
    // Same float conversion as traverse().
    RayF rf;
    for (int k = 0; k < 3; ++k) {
        rf.o[k] = static_cast<float>(ray.origin[k]);
        rf.d[k] = static_cast<float>(ray.direction[k]);
    }
    const float tMin = static_cast<float>(tMinD);
    float tBest = static_cast<float>(std::min(tMaxD, double(std::numeric_limits<float>::max())));
    std::int64_t bestTri = -1;
    float bestU = 0, bestV = 0;
    for (std::size_t k = 0; k < n; ++k) {
        float t, u, v;
        if (!testTriangle(rf, tris[k], tMin, tBest, t, u, v)) continue;
        if (!(t < tBest || (bestTri >= 0 && tris[k] < bestTri))) continue;
        tBest = t;
        bestTri = tris[k];
        bestU = u;
        bestV = v;
    }
    if (bestTri < 0) return false;
    fillHit(ray, static_cast<std::uint32_t>(bestTri), tBest, bestU, bestV, hit);
    return true;
}

bool Bvh::occludedTriangles(const Ray& ray, double tMinD, double tMaxD, const std::uint32_t* tris,
                            std::size_t n) const {
    RayF rf;
    for (int k = 0; k < 3; ++k) {
        rf.o[k] = static_cast<float>(ray.origin[k]);
        rf.d[k] = static_cast<float>(ray.direction[k]);
    }
    const float tMin = static_cast<float>(tMinD);
    const float tMax = static_cast<float>(std::min(tMaxD, double(std::numeric_limits<float>::max())));
    float t, u, v;
    for (std::size_t k = 0; k < n; ++k)
        if (testTriangle(rf, tris[k], tMin, tMax, t, u, v) && t < tMax) return true;
    return false;
}

bool Bvh::intersect(const Ray& ray, double tMin, double tMax, RayHit& hit) const {
    return traverse<false>(ray, tMin, tMax, &hit);
}

bool Bvh::occluded(const Ray& ray, double tMin, double tMax) const {
    return traverse<true>(ray, tMin, tMax, nullptr);
}

}  // namespace qs
