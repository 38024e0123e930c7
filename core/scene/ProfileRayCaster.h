#pragma once
/// \file ProfileRayCaster.h
/// Batched ray casts of one laser profile against a Scene, with the same results as casting
/// each ray through Scene::intersect() / Scene::occluded().
///
/// Laser fan (castFan): all rays start at one origin and lie in one plane, so once per profile
/// the 4-wide BVH collects the triangles whose boxes straddle that plane (the plane cuts the mesh in a
/// polyline: O(sqrt(N)) leaves), each triangle's angular interval in the plane (with a
/// conservative margin) is mapped through a uniform lookup table to the fan rays it can meet,
/// and those rays run the BVH's own float Moeller-Trumbore test (Bvh::testTriangle), keeping the
/// minimum (t, stored index) per ray: O(crossings + rays) instead of one traversal per ray.
/// Visibility (occludedTowards): all rays end near one point (the camera centre C). Packets of
/// 8 consecutive rays are bounded by a frustum with its apex at C (four planes through C from
/// the rays' gnomonic projections, widened by how far the rays pass from C, and a depth plane
/// behind the farthest ray origin); groups of 32 packets share one traversal of the BVH's 4-wide
/// tree (an active-packet mask; a node's 4 child boxes per test; big boxes against the group's
/// frustum), and a leaf's triangles are tested against a
/// packet's rays in a branch-free loop (the same float operations as Bvh::testTriangle; 8 lanes
/// in the traversal's AVX2 clone, 4 in the SSE2 one, no FMA in either).
/// The candidate sets are supersets of the triangles a ray can hit, so the answers are those of
/// the per-ray BVH traversal (bit-identical points and normals). Analytic shapes are cast per ray.

#include "core/scene/Bvh.h"
#include "core/scene/Ray.h"
#include "core/scene/Scene.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace qs {

/// Reusable scratch buffers (keep one per caller to avoid allocations per profile).
struct ProfileRayCasterWorkspace {
    std::vector<std::uint32_t> tris;
    std::vector<double> key;
    std::vector<std::uint32_t> keyTable;
    /// castFan's fan frame, keys and key table depend on the directions only: they are kept
    /// with the directions they were computed for and reused while the next call's directions
    /// are bit-identical (a translation-only stage move keeps them).
    std::vector<Eigen::Vector3d> keyDirs;
    Eigen::Vector3d keyNrm = Eigen::Vector3d::Zero(), keyE1 = Eigen::Vector3d::Zero(), keyE2 = Eigen::Vector3d::Zero();
    bool keyFast = false;
    std::vector<float> dirX, dirY, dirZ;  // the fan rays' float directions (mesh frame), padded
    std::vector<double> best;
    std::vector<float> bestT, bestU, bestV;
    std::vector<std::int64_t> bestTri;
    std::vector<std::uint32_t> live;
    std::vector<char> slow;
};

/// Closest hit of every ray `origin + t * dirs[i]`, t in (tMin, tMax), stage frame; hits[i]
/// equals what scene.intersect() reports (hits[i].objectIndex = -1 for a miss). The fast path
/// needs the directions coplanar (within 1e-9 relative) and in increasing angle over less than
/// 180 degrees; otherwise every ray is cast through scene.intersect(). Returns the hit count.
int castFan(const Scene& scene, const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3d>& dirs,
            double tMin, double tMax, std::vector<RayHit>& hits, ProfileRayCasterWorkspace& ws);

/// occluded[i] = scene.occluded(rays[i], tMin[i], tMax[i]) for rays that all pass within
/// about 1e-3 mm of `target` at t = tMax[i] + ~eps (visibility rays from surface points to the
/// camera centre `target`). Rays whose direction points away from the common cone (more than
/// 80 degrees off its axis) or that do not pass by `target` are cast one by one.
void occludedTowards(const Scene& scene, const Eigen::Vector3d& target, const std::vector<Ray>& rays,
                     const std::vector<double>& tMin, const std::vector<double>& tMax,
                     std::vector<char>& occluded, ProfileRayCasterWorkspace& ws);

}  // namespace qs
