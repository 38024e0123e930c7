#pragma once
/// \file ProfileRayCaster.h
/// Batched ray casts of one laser profile against a Scene, with the same results as casting
/// each ray through Scene::intersect() / Scene::occluded().
///
/// Laser fan (castFan): all rays start at one origin and lie in one plane, so once per profile
/// the BVH collects the triangles whose boxes straddle that plane, each triangle's angular
/// interval in the plane (with a conservative margin) is mapped to the range of fan rays it can
/// meet, and each ray tests only its bucket with the BVH's own float Moeller-Trumbore test.
/// Visibility (occludedTowards): all rays end near one point (the camera centre C), so the
/// triangles are indexed by their gnomonic projection seen from C: a BVH query keeps the nodes
/// whose projected box overlaps a chunk of the rays' projections (and lies nearer to C than
/// those rays' far ends), and each ray tests only the triangles whose projected box contains
/// its own projection. The candidate sets are supersets of the triangles a ray can hit, so the
/// answers are those of the per-ray BVH traversal. Analytic shapes are cast per ray.

#include "core/scene/Ray.h"
#include "core/scene/Scene.h"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace qs {

/// Reusable scratch buffers (keep one per caller to avoid allocations per profile).
struct ProfileRayCasterWorkspace {
    std::vector<std::uint32_t> tris;
    std::vector<std::uint32_t> offsets;
    std::vector<std::uint32_t> entries;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    std::vector<double> key;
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
