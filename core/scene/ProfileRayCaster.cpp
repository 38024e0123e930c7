#include "core/scene/ProfileRayCaster.h"

#include "core/scene/MeshShape.h"
#include "core/scene/RayCastDetail.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace qs {

namespace {

using raycast::hmax;
using raycast::hmin;
using raycast::isIdentity;
using raycast::ProjBounds;
using raycast::V4f;
using raycast::V4i;

/// The stored triangles of the leaves whose (padded) boxes pass |c.n - sOrigin| <= h.|n| + m with
/// m >= 2e-3 |h| + m0 (c, h: box centre and half extent; n: unit plane normal, mesh frame), i.e.
/// the boxes the plane (widened by m) cuts. In float, on doubled quantities (lo + hi = 2c,
/// hi - lo = 2h, exact scalings): 2e-3 (h0 + h1 + h2) >= 2e-3 |h| replaces the square root, and
/// `slack` bounds the float round-off of the sums (a few ulp of the coordinates times |n|_1 <= 2),
/// so every box the double test with 2e-3 |h| + m0 passes also passes here (a superset of the
/// candidates; the per-triangle tests after it decide). On the 4-wide tree: a Node4's 4 child
/// boxes in one 4-lane expression (the same float operations per box), leaf children's
/// triangles appended at once, interior ones pushed (and prefetched, both cache lines).
void straddleLeaves(const Bvh& bvh, const Eigen::Vector3d& nrm, double sOrigin, double m0,
                    std::vector<std::uint32_t>& out) {
    out.clear();
    if (bvh.node4Count() == 0) return;
    const Bvh::Node4* nodes = bvh.nodes4();
    const Aabb root = bvh.bounds();
    const double coordMax = std::max(root.min.cwiseAbs().maxCoeff(), root.max.cwiseAbs().maxCoeff());
    const double slack = 1e-6 * (4.0 * coordMax + 2.0 * std::fabs(sOrigin)) + 1e-30;
    const float n0 = float(nrm.x()), n1 = float(nrm.y()), n2 = float(nrm.z());
    const float a0 = std::fabs(n0), a1 = std::fabs(n1), a2 = std::fabs(n2);
    const float so2 = float(2.0 * sOrigin);
    const float lim2 = float(2.0 * (m0 + slack));
    {
        // The root box (the Node4s hold their children's boxes only).
        const Bvh::Node& b = bvh.nodes()[0];
        const float c0 = b.bmin[0] + b.bmax[0], c1 = b.bmin[1] + b.bmax[1], c2 = b.bmin[2] + b.bmax[2];
        const float h0 = b.bmax[0] - b.bmin[0], h1 = b.bmax[1] - b.bmin[1], h2 = b.bmax[2] - b.bmin[2];
        const float s = ((c0 * n0 + c1 * n1) + c2 * n2) - so2;
        const float r = ((h0 * a0 + h1 * a1) + h2 * a2) + (2e-3f * ((h0 + h1) + h2) + lim2);
        if (!(std::fabs(s) <= r)) return;
    }
    auto load4 = [](const float* p) {
        V4f v;
        std::memcpy(&v, p, sizeof v);
        return v;
    };
    const Bvh::StoredTriangle* st = bvh.storedTriangles();
    // Each pop pushes at most 4 and the tree is at most 100 levels deep (the build's cap).
    std::uint32_t stack[4 * 101];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const Bvh::Node4& w = nodes[stack[--sp]];
        const V4f lo0 = load4(w.bmin[0]), lo1 = load4(w.bmin[1]), lo2 = load4(w.bmin[2]);
        const V4f hi0 = load4(w.bmax[0]), hi1 = load4(w.bmax[1]), hi2 = load4(w.bmax[2]);
        const V4f c0 = lo0 + hi0, c1 = lo1 + hi1, c2 = lo2 + hi2;
        const V4f h0 = hi0 - lo0, h1 = hi1 - lo1, h2 = hi2 - lo2;
        const V4f sv = ((c0 * n0 + c1 * n1) + c2 * n2) - so2;
        const V4f r = ((h0 * a0 + h1 * a1) + h2 * a2) + (2e-3f * ((h0 + h1) + h2) + lim2);
        const V4f absS = reinterpret_cast<V4f>(reinterpret_cast<V4i>(sv) & 0x7fffffff);
        const V4i in = absS <= r;
#if defined(__SSE__)
        unsigned pass = unsigned(__builtin_ia32_movmskps(reinterpret_cast<V4f>(in)));
#else
        unsigned pass = unsigned(in[0] != 0) | unsigned(in[1] != 0) << 1 | unsigned(in[2] != 0) << 2 | unsigned(in[3] != 0) << 3;
#endif
        for (int k = 3; k >= 0; --k) {
            if (!(pass >> k & 1u)) continue;
            if (w.count[k] == Bvh::kInner) {
#if defined(__GNUC__)
                __builtin_prefetch(nodes + w.child[k]);
                __builtin_prefetch(reinterpret_cast<const char*>(nodes + w.child[k]) + 64);
#endif
                stack[sp++] = w.child[k];
                continue;
            }
            const std::uint32_t first = w.child[k];
#if defined(__GNUC__)
            __builtin_prefetch(st + first);
            __builtin_prefetch(reinterpret_cast<const char*>(st + first) + 64);
#endif
            for (std::uint32_t i = first; i < first + w.count[k]; ++i) out.push_back(i);
        }
    }
}

}  // namespace

int castFan(const Scene& scene, const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3d>& dirs,
            double tMin, double tMax, std::vector<RayHit>& hits, ProfileRayCasterWorkspace& ws) {
    const std::size_t n = dirs.size();
    // The fan frame, the keys and their table (below) from the previous call when the
    // directions are the same bits (a memcmp of 24 bytes per ray against ~60 instructions per ray).
    const bool reuse = n >= 2 && ws.keyDirs.size() == n &&
                       std::memcmp(ws.keyDirs.data(), dirs.data(), n * sizeof(Eigen::Vector3d)) == 0;
    bool fast = n >= 2;
    Eigen::Vector3d nrm = Eigen::Vector3d::Zero(), e1 = nrm, e2 = nrm;
    if (reuse) {
        fast = ws.keyFast;
        nrm = ws.keyNrm;
        e1 = ws.keyE1;
        e2 = ws.keyE2;
    } else {
        if (fast) {
            const Eigen::Vector3d a = dirs.front().normalized(), b = dirs.back().normalized();
            nrm = a.cross(b);
            fast = nrm.norm() > 1e-9;
            if (fast) {
                nrm.normalize();
                e1 = (a + b).normalized();
                e2 = nrm.cross(e1);
            }
        }
        if (fast) {
            ws.key.resize(n);
            for (std::size_t i = 0; i < n && fast; ++i) {
                const double len = dirs[i].norm();
                const double x = dirs[i].dot(e1), y = dirs[i].dot(e2);
                // Key: tan of the angle in the plane (monotone for |angle| < 90 deg, cheaper than atan2).
                fast = std::fabs(dirs[i].dot(nrm)) <= 1e-9 * len && x > 1e-3 * len;
                ws.key[i] = fast ? y / x : 0.0;
                fast = fast && (i == 0 || ws.key[i] >= ws.key[i - 1]);
            }
        }
        ws.keyDirs.clear();  // invalid until the table below is built
    }
    // A scene of one mesh: the mesh's pass below writes every entry (a miss as RayHit{}), so the
    // 2048 x 72 bytes are not filled with defaults first.
    const bool oneMesh = fast && scene.size() == 1 && dynamic_cast<const MeshShape*>(scene.object(0).shape.get());
    if (oneMesh) hits.resize(n);
    else hits.assign(n, RayHit{});
    int count = 0;
    if (!fast) {
        for (std::size_t i = 0; i < n; ++i) count += scene.intersect(Ray{origin, dirs[i]}, tMin, tMax, hits[i]);
        return count;
    }
    // Lookup table over the keys: table[c] = first ray whose key >= key0 + c * cellW, so a
    // lower/upper bound is one look-up (one cell back against round-off) plus a short scan.
    const double key0 = ws.key.front(), keyN = ws.key.back();
    const std::size_t cells = 2 * n;
    const double cellW = keyN > key0 ? (keyN - key0) / double(cells) : 1.0;
    const double invCellW = 1.0 / cellW;
    if (!reuse) {
        ws.keyTable.resize(cells + 1);
        for (std::size_t c = 0, i = 0; c <= cells; ++c) {
            const double start = key0 + double(c) * cellW;
            while (i < n && ws.key[i] < start) ++i;
            ws.keyTable[c] = std::uint32_t(i);
        }
        ws.keyDirs.assign(dirs.begin(), dirs.end());
        ws.keyFast = true;
        ws.keyNrm = nrm;
        ws.keyE1 = e1;
        ws.keyE2 = e2;
    }
    const std::uint32_t* keyTable = ws.keyTable.data();
    const double* keys = ws.key.data();
    const double lastCell = double(cells) + 1.0;
    auto firstCandidate = [=](double x) -> std::size_t {
        // Cell floor(c) - 1; truncation is the floor for c >= 2 (and no std::floor call on SSE2).
        const double c = (x - key0) * invCellW;
        if (!(c >= 2.0)) return 0;  // also NaN
        return keyTable[c >= lastCell ? cells : std::size_t(c) - 1];
    };
    auto lowerBound = [=](double x) {
        std::size_t i = firstCandidate(x);
        while (i < n && keys[i] < x) ++i;
        return i;
    };
    auto upperBound = [=](double x) {
        std::size_t i = firstCandidate(x);
        while (i < n && keys[i] <= x) ++i;
        return i;
    };
    std::vector<double>& best = ws.best;
    best.assign(n, tMax);
    for (std::size_t j = 0; j < scene.size(); ++j) {
        const SceneObject& ob = scene.object(j);
        const Eigen::Isometry3d inv = ob.pose.inverse();  // as in Scene::add, so local rays are bit-identical
        const bool identity = isIdentity(ob.pose);
        auto record = [&](std::size_t i, const RayHit& h) {
            best[i] = h.t;
            hits[i].t = h.t;
            hits[i].point = origin + h.t * dirs[i];
            hits[i].normal = (ob.pose.linear() * h.normal).normalized();
            hits[i].primitiveIndex = h.primitiveIndex;
            hits[i].objectIndex = static_cast<int>(j);
        };
        const auto* mesh = dynamic_cast<const MeshShape*>(ob.shape.get());
        const Eigen::Vector3d ol = inv * origin;
        if (!mesh) {
            for (std::size_t i = 0; i < n; ++i) {
                RayHit h;
                if (ob.shape->intersect(Ray{ol, inv.linear() * dirs[i]}, tMin, best[i], h)) record(i, h);
            }
            continue;
        }
        const Bvh& bvh = mesh->bvh();
        const Eigen::Vector3d nl = inv.linear() * nrm, e1l = inv.linear() * e1, e2l = inv.linear() * e2;
        const Aabb rootBox = bvh.bounds();
        // Absolute slack for float round-off (constant, so node tests stay monotone down the tree).
        const double m0 = 1e-5 * ((rootBox.centre() - ol).norm() + rootBox.extent().norm() + ol.norm()) + 1e-9;
        const double sOrigin = ol.dot(nl);
        // A triangle's round-off margin: 1e-3 of the mesh's longest edge (at least 1e-3 of the
        // triangle's own, which covers the float test's tolerance) + the absolute slack.
        const double mTri = 1e-3 * bvh.maxEdgeLength() + m0;
        // The leaves whose boxes straddle the plane (within m = 2e-3 |h| + m0 of it, h the box's half
        // extent): straddleLeaves() in float, both children per step, with the margin widened
        // so that it passes every box the double test passes.
        straddleLeaves(bvh, nl, sOrigin, m0, ws.tris);
        // Per-ray state of the float closest-hit search, as Bvh::intersect() keeps it: the rays
        // as the traversal converts them (one origin; directions as float arrays, padded by a
        // lane group so the 4-ray tests below may read past the last ray).
        constexpr std::size_t kLanes = 4;
        const Bvh::FloatRay o = Bvh::toFloat(Ray{ol, Eigen::Vector3d::UnitZ()});
        ws.dirX.resize(n + kLanes);
        ws.dirY.resize(n + kLanes);
        ws.dirZ.resize(n + kLanes);
        ws.bestT.resize(n + kLanes);
        ws.bestU.resize(n);
        ws.bestV.resize(n);
        ws.bestTri.assign(n, -1);
        for (std::size_t i = 0; i < n; ++i) {
            const Eigen::Vector3d d = identity ? dirs[i] : Eigen::Vector3d(inv.linear() * dirs[i]);
            ws.dirX[i] = static_cast<float>(d.x());
            ws.dirY[i] = static_cast<float>(d.y());
            ws.dirZ[i] = static_cast<float>(d.z());
            ws.bestT[i] = static_cast<float>(std::min(best[i], double(std::numeric_limits<float>::max())));
        }
        for (std::size_t k = n; k < n + kLanes; ++k) ws.dirX[k] = ws.dirY[k] = ws.dirZ[k] = ws.bestT[k] = 0.0f;
        const float tMinF = static_cast<float>(tMin);
        const float* dX = ws.dirX.data();
        const float* dY = ws.dirY.data();
        const float* dZ = ws.dirZ.data();
        float* bestT = ws.bestT.data();
        const Bvh::StoredTriangle* st = bvh.storedTriangles();
        // Float copies for the candidates' ray ranges. The vertex-minus-origin coordinates and
        // their dot products with these unit vectors err by less than ~1e-6 C in float (C: the
        // largest coordinate of the mesh or the origin); mTriF adds 4e-6 C to mTri, which covers
        // that error in the s and x tests and, through the 1 + 2 k^2 factor, in the keys' margin.
        const float olF[3] = {float(ol.x()), float(ol.y()), float(ol.z())};
        const float nlF[3] = {float(nl.x()), float(nl.y()), float(nl.z())};
        const float e1F[3] = {float(e1l.x()), float(e1l.y()), float(e1l.z())};
        const float e2F[3] = {float(e2l.x()), float(e2l.y()), float(e2l.z())};
        const double coordC = std::max(rootBox.min.cwiseAbs().maxCoeff(), rootBox.max.cwiseAbs().maxCoeff()) +
                              ol.cwiseAbs().maxCoeff();
        const float mTriF = float(mTri + 4e-6 * coordC);
        for (std::size_t c = 0; c < ws.tris.size(); ++c) {
            const std::uint32_t t = ws.tris[c];
            const Bvh::StoredTriangle& tr = st[t];
            // The triangle's three vertices relative to the origin in the lanes of one float
            // vector (lane 3 repeats vertex 0): their plane distances s, fan-axis coordinates x and
            // tan keys y / x, each a few vector operations. Float is enough: the range lo..hi only
            // has to hold every ray the exact test below can accept, and mTriF adds a bound on the
            // float round-off (see its definition) to the double margins.
            const V4f vx = V4f{tr.v0[0], tr.v0[0] + tr.e1[0], tr.v0[0] + tr.e2[0], tr.v0[0]} - olF[0];
            const V4f vy = V4f{tr.v0[1], tr.v0[1] + tr.e1[1], tr.v0[1] + tr.e2[1], tr.v0[1]} - olF[1];
            const V4f vz = V4f{tr.v0[2], tr.v0[2] + tr.e1[2], tr.v0[2] + tr.e2[2], tr.v0[2]} - olF[2];
            const V4f sv = (vx * nlF[0] + vy * nlF[1]) + vz * nlF[2];
            if (hmin(sv) > mTriF || hmax(sv) < -mTriF) continue;
            const V4f xv = (vx * e1F[0] + vy * e1F[1]) + vz * e1F[2];
            const float xLo = hmin(xv), xHi = hmax(xv);
            if (xHi < -mTriF) continue;
            std::size_t lo = 0, hi = n;
            if (xLo > mTriF) {
                const V4f kv = ((vx * e2F[0] + vy * e2F[1]) + vz * e2F[2]) / xv;
                const float aLo = hmin(kv), aHi = hmax(kv);
                // An angle margin of 1e-6 + m / xLo rad, in tan units.
                const float margin = (1e-6f + mTriF / xLo) * (1.0f + 2.0f * std::max(aLo * aLo, aHi * aHi)) + 1e-12f;
                lo = lowerBound(double(aLo - margin));
                hi = upperBound(double(aHi + margin));
            }
            if (lo >= hi) continue;
            // Bvh::testTriangle() on rays lo..hi, 4 at a time and branch-free (the same float
            // operations in SSE2 vectors of 4 floats, so the same values). The rays
            // share their origin, so s = o - v0, q = s x e1 and e2.q are the triangle's.
            const float e1x = tr.e1[0], e1y = tr.e1[1], e1z = tr.e1[2];
            const float e2x = tr.e2[0], e2y = tr.e2[1], e2z = tr.e2[2];
            const float sx = o.o[0] - tr.v0[0], sy = o.o[1] - tr.v0[1], sz = o.o[2] - tr.v0[2];
            const float qx = sy * e1z - sz * e1y;
            const float qy = sz * e1x - sx * e1z;
            const float qz = sx * e1y - sy * e1x;
            const float tNum = e2x * qx + e2y * qy + e2z * qz;
            constexpr float eps = Bvh::kBaryEps;
            const V4f tMinV = {tMinF, tMinF, tMinF, tMinF};
            for (std::size_t i0 = lo; i0 < hi; i0 += kLanes) {
                V4f dx, dy, dz, bt;
                std::memcpy(&dx, dX + i0, sizeof dx);
                std::memcpy(&dy, dY + i0, sizeof dy);
                std::memcpy(&dz, dZ + i0, sizeof dz);
                std::memcpy(&bt, bestT + i0, sizeof bt);
                const V4f px = dy * e2z - dz * e2y;
                const V4f py = dz * e2x - dx * e2z;
                const V4f pz = dx * e2y - dy * e2x;
                const V4f det = e1x * px + e1y * py + e1z * pz;
                const V4f invDet = 1.0f / det;
                const V4f u = (sx * px + sy * py + sz * pz) * invDet;
                const V4f v = (dx * qx + dy * qy + dz * qz) * invDet;
                const V4f tv = tNum * invDet;
                const V4f absDet = reinterpret_cast<V4f>(reinterpret_cast<V4i>(det) & 0x7fffffff);
                const V4i ok = ~(absDet < 1e-20f) & ~(u < -eps) & ~(u > 1.0f + eps) & ~(v < -eps) & ~(u + v > 1.0f + eps) &
                               ~(tv <= tMinV) & ~(tv > bt);
                if (!(ok[0] | ok[1] | ok[2] | ok[3])) continue;
                const std::size_t lanes = std::min(kLanes, hi - i0);
                for (std::size_t k = 0; k < lanes; ++k) {
                    if (!ok[k]) continue;
                    const std::size_t i = i0 + k;
                    // The traversal's rule: exact float ties go to the lower stored index.
                    if (!(tv[k] < bestT[i] || (ws.bestTri[i] >= 0 && t < ws.bestTri[i]))) continue;
                    bestT[i] = tv[k];
                    ws.bestTri[i] = t;
                    ws.bestU[i] = u[k];
                    ws.bestV[i] = v[k];
                }
            }
        }
        // Neighbouring rays mostly hit the same triangle: its normals (mesh and stage frame) are
        // computed once per run of rays, with the operations of fillHit() and record().
        std::int64_t lastTri = -1;
        Eigen::Vector3d meshNormal = Eigen::Vector3d::UnitZ(), stageNormal = meshNormal;
        for (std::size_t i = 0; i < n; ++i) {
            if (ws.bestTri[i] < 0) {
                if (oneMesh) hits[i] = RayHit{};
                continue;
            }
            const auto tri = std::uint32_t(ws.bestTri[i]);
            if (ws.bestTri[i] != lastTri) {
                lastTri = ws.bestTri[i];
                meshNormal = bvh.triangleNormal(tri);
                stageNormal = (ob.pose.linear() * meshNormal).normalized();
            }
            // Bvh::fillHit()'s t (the same operations, inline), the point in the stage frame.
            const double th = bvh.hitT(ol, identity ? dirs[i] : Eigen::Vector3d(inv.linear() * dirs[i]), tri, ws.bestT[i],
                                       ws.bestU[i], ws.bestV[i], meshNormal);
            best[i] = th;
            RayHit& out = hits[i];
            out.t = th;
            out.point = origin + th * dirs[i];
            out.normal = stageNormal;
            out.primitiveIndex = bvh.faceIndex(tri);
            out.objectIndex = static_cast<int>(j);
        }
    }
    for (const RayHit& h : hits) count += h.hit();
    return count;
}

}  // namespace qs
