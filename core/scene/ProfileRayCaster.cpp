#include "core/scene/ProfileRayCaster.h"

#include "core/scene/MeshShape.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace qs {

namespace {

/// Compressed lists: offsets[r]..offsets[r + 1] index `entries` for ray r; built from (ray, tri) pairs.
void buildLists(std::size_t rays, std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs,
                std::vector<std::uint32_t>& offsets, std::vector<std::uint32_t>& entries) {
    offsets.assign(rays + 1, 0);
    for (const auto& p : pairs) ++offsets[p.first + 1];
    for (std::size_t r = 0; r < rays; ++r) offsets[r + 1] += offsets[r];
    entries.resize(pairs.size());
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (const auto& p : pairs) entries[fill[p.first]++] = p.second;
}

struct BoxD {
    Eigen::Vector3d c, h;
};
inline BoxD boxOf(const float* bmin, const float* bmax) {
    const Eigen::Vector3d lo(bmin[0], bmin[1], bmin[2]), hi(bmax[0], bmax[1], bmax[2]);
    return {0.5 * (lo + hi), 0.5 * (hi - lo)};
}

}  // namespace

int castFan(const Scene& scene, const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3d>& dirs,
            double tMin, double tMax, std::vector<RayHit>& hits, ProfileRayCasterWorkspace& ws) {
    const std::size_t n = dirs.size();
    hits.assign(n, RayHit{});
    bool fast = n >= 2;
    Eigen::Vector3d nrm, e1, e2;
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
    int count = 0;
    if (!fast) {
        for (std::size_t i = 0; i < n; ++i) count += scene.intersect(Ray{origin, dirs[i]}, tMin, tMax, hits[i]);
        return count;
    }
    std::vector<double> best(n, tMax);
    for (std::size_t j = 0; j < scene.size(); ++j) {
        const SceneObject& ob = scene.object(j);
        const Eigen::Isometry3d inv = ob.pose.inverse();  // as in Scene::add, so local rays are bit-identical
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
        ws.tris.clear();
        bvh.collectLeafTriangles(
            [&](const float* bmin, const float* bmax) {
                const BoxD b = boxOf(bmin, bmax);
                const double s = (b.c - ol).dot(nl);
                const double r = nl.cwiseAbs().dot(b.h);
                const double m = 2e-3 * b.h.norm() + m0;
                return s - r <= m && s + r >= -m;
            },
            ws.tris);
        ws.pairs.clear();
        for (const std::uint32_t t : ws.tris) {
            std::array<Eigen::Vector3d, 3> v;
            bvh.triangleVertices(t, v[0], v[1], v[2]);
            double sLo = 1e300, sHi = -1e300, xLo = 1e300, xHi = -1e300;
            std::array<double, 3> x{}, y{};
            for (int k = 0; k < 3; ++k) {
                const Eigen::Vector3d q = v[k] - ol;
                const double s = q.dot(nl);
                sLo = std::min(sLo, s);
                sHi = std::max(sHi, s);
                x[k] = q.dot(e1l);
                y[k] = q.dot(e2l);
                xLo = std::min(xLo, x[k]);
                xHi = std::max(xHi, x[k]);
            }
            const double edge = std::max({(v[1] - v[0]).norm(), (v[2] - v[0]).norm(), (v[2] - v[1]).norm()});
            const double m = 1e-3 * edge + m0;
            if (sLo > m || sHi < -m || xHi < -m) continue;
            std::size_t lo = 0, hi = n;
            if (xLo > m) {
                double aLo = 1e300, aHi = -1e300;
                for (int k = 0; k < 3; ++k) {
                    const double a = y[k] / x[k];
                    aLo = std::min(aLo, a);
                    aHi = std::max(aHi, a);
                }
                // An angle margin of 1e-6 + m / xLo rad, in tan units.
                const double margin = (1e-6 + m / xLo) * (1.0 + 2.0 * std::max(aLo * aLo, aHi * aHi)) + 1e-12;
                lo = std::size_t(std::lower_bound(ws.key.begin(), ws.key.end(), aLo - margin) - ws.key.begin());
                hi = std::size_t(std::upper_bound(ws.key.begin(), ws.key.end(), aHi + margin) - ws.key.begin());
            }
            for (std::size_t i = lo; i < hi; ++i) ws.pairs.emplace_back(std::uint32_t(i), t);
        }
        buildLists(n, ws.pairs, ws.offsets, ws.entries);
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t b = ws.offsets[i], e = ws.offsets[i + 1];
            if (b == e) continue;
            RayHit h;
            if (bvh.intersectTriangles(Ray{ol, inv.linear() * dirs[i]}, tMin, best[i], ws.entries.data() + b, e - b, h))
                record(i, h);
        }
    }
    for (const RayHit& h : hits) count += h.hit();
    return count;
}

void occludedTowards(const Scene& scene, const Eigen::Vector3d& target, const std::vector<Ray>& rays,
                     const std::vector<double>& tMin, const std::vector<double>& tMax,
                     std::vector<char>& occluded, ProfileRayCasterWorkspace& ws) {
    const std::size_t n = rays.size();
    occluded.assign(n, 0);
    if (n == 0) return;
    // Cone axis from the target towards the rays' origins.
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    for (const Ray& r : rays) axis -= r.direction.normalized();
    std::vector<char> slow(n, 0);
    if (axis.norm() < 1e-6) {
        std::fill(slow.begin(), slow.end(), 1);
    } else {
        axis.normalize();
        for (std::size_t i = 0; i < n; ++i) {
            const double len = rays[i].direction.norm();
            const Eigen::Vector3d end = rays[i].origin + tMax[i] * rays[i].direction;
            slow[i] = !(-rays[i].direction.dot(axis) > std::cos(80.0 * 3.14159265358979323846 / 180.0) * len) ||
                      !((end - target).norm() <= 1e-3 + 1e-6 * len * tMax[i]) || !(tMin[i] >= 0.0);
        }
    }
    for (std::size_t i = 0; i < n; ++i)
        if (slow[i]) occluded[i] = scene.occluded(rays[i], tMin[i], tMax[i]);
    constexpr std::size_t kChunk = 16;
    for (std::size_t j = 0; j < scene.size(); ++j) {
        const SceneObject& ob = scene.object(j);
        const Eigen::Isometry3d inv = ob.pose.inverse();
        const auto* mesh = dynamic_cast<const MeshShape*>(ob.shape.get());
        if (!mesh) {
            for (std::size_t i = 0; i < n; ++i)
                if (!slow[i] && !occluded[i])
                    occluded[i] = ob.shape->occluded(Ray{inv * rays[i].origin, inv.linear() * rays[i].direction}, tMin[i], tMax[i]);
            continue;
        }
        const Bvh& bvh = mesh->bvh();
        const Eigen::Vector3d cl = inv * target, az = inv.linear() * axis;
        const Eigen::Vector3d ax = az.unitOrthogonal(), ay = az.cross(ax);
        // Gnomonic coordinates seen from the target: (q - C).(ax, ay) / (q - C).az.
        std::vector<Eigen::Vector2d> proj(n);
        std::vector<double> farZ(n, 0.0);
        double dev = 0.0;  // how far the rays' lines pass from the target, mm (plus float round-off)
        for (std::size_t i = 0; i < n; ++i) {
            if (slow[i] || occluded[i]) continue;
            const Eigen::Vector3d o = inv * rays[i].origin, d = inv.linear() * rays[i].direction;
            const Eigen::Vector3d q = o - cl;
            farZ[i] = q.dot(az) + std::fabs(tMin[i]) * d.norm();
            const Eigen::Vector3d du = d.normalized();
            dev = std::max(dev, (q - q.dot(du) * du).norm() + 1e-6 * (o.norm() + cl.norm()));
            proj[i] = Eigen::Vector2d(q.dot(ax), q.dot(ay)) / q.dot(az);
        }
        struct Chunk {
            Eigen::Vector2d lo, hi;
            double farZ;
            std::size_t first, last;
        };
        std::vector<Chunk> chunks;
        for (std::size_t c = 0; c < n; c += kChunk) {
            Chunk ch{Eigen::Vector2d::Constant(1e300), Eigen::Vector2d::Constant(-1e300), -1e300, c, std::min(n, c + kChunk)};
            bool any = false;
            for (std::size_t i = ch.first; i < ch.last; ++i) {
                if (slow[i] || occluded[i]) continue;
                any = true;
                ch.lo = ch.lo.cwiseMin(proj[i]);
                ch.hi = ch.hi.cwiseMax(proj[i]);
                ch.farZ = std::max(ch.farZ, farZ[i]);
            }
            if (any) chunks.push_back(ch);
        }
        if (chunks.empty()) continue;
        // Groups of kGroup consecutive chunks with their union, so a node is tested against
        // n / (kChunk * kGroup) group boxes first and only then against the chunks of a hit group.
        constexpr std::size_t kGroup = 8;
        std::vector<Chunk> groups;
        Chunk all = chunks.front();
        for (const Chunk& ch : chunks) {
            all.lo = all.lo.cwiseMin(ch.lo);
            all.hi = all.hi.cwiseMax(ch.hi);
            all.farZ = std::max(all.farZ, ch.farZ);
        }
        for (std::size_t g = 0; g < chunks.size(); g += kGroup) {
            Chunk u = chunks[g];
            u.first = g;
            u.last = std::min(chunks.size(), g + kGroup);
            for (std::size_t c = g + 1; c < u.last; ++c) {
                u.lo = u.lo.cwiseMin(chunks[c].lo);
                u.hi = u.hi.cwiseMax(chunks[c].hi);
                u.farZ = std::max(u.farZ, chunks[c].farZ);
            }
            groups.push_back(u);
        }
        const Aabb rootBox = bvh.bounds();
        const double mz0 = 1e-5 * ((rootBox.centre() - cl).norm() + rootBox.extent().norm() + cl.norm() + 1.0);
        const double zNear = 100.0 * dev + 1e-6;  // closer to the target than this: no cheap bound, test everywhere
        // Projected bounds of points p (all with (p - C).az > zNear), with margin for the rays' offset.
        auto project = [&](const Eigen::Vector3d* p, int count, Eigen::Vector2d& lo, Eigen::Vector2d& hi, double& zMin) {
            lo.setConstant(1e300);
            hi.setConstant(-1e300);
            zMin = 1e300;
            for (int k = 0; k < count; ++k) {
                const Eigen::Vector3d q = p[k] - cl;
                const double z = q.dot(az);
                zMin = std::min(zMin, z);
                if (z <= zNear) return false;
                const Eigen::Vector2d u(q.dot(ax) / z, q.dot(ay) / z);
                lo = lo.cwiseMin(u);
                hi = hi.cwiseMax(u);
            }
            const double m = 1e-3 * (hi - lo).maxCoeff() + 4.0 * dev / zMin * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff())) + 1e-9;
            lo.array() -= m;
            hi.array() += m;
            return true;
        };
        auto overlaps = [](const Chunk& ch, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double zMin, double mz) {
            return lo.x() <= ch.hi.x() && hi.x() >= ch.lo.x() && lo.y() <= ch.hi.y() && hi.y() >= ch.lo.y() &&
                   zMin <= ch.farZ + mz;
        };
        ws.tris.clear();
        bvh.collectLeafTriangles(
            [&](const float* bmin, const float* bmax) {
                // Interval bounds of the gnomonic coordinates N / D over the box (D = depth > 0):
                // looser than projecting the corners but a handful of dot products.
                const BoxD b = boxOf(bmin, bmax);
                const Eigen::Vector3d q = b.c - cl;
                const double zc = q.dot(az), zr = az.cwiseAbs().dot(b.h);
                const double zMin = zc - zr, zMax = zc + zr;
                if (zMin <= zNear) return true;  // near / behind the target: keep
                const double mz = 2e-3 * b.h.norm() + mz0;
                if (zMin > all.farZ + mz) return false;
                const double nx = q.dot(ax), rx = ax.cwiseAbs().dot(b.h), ny = q.dot(ay), ry = ay.cwiseAbs().dot(b.h);
                auto lowQ = [&](double lo) { return lo >= 0 ? lo / zMax : lo / zMin; };
                auto highQ = [&](double hi) { return hi >= 0 ? hi / zMin : hi / zMax; };
                Eigen::Vector2d lo(lowQ(nx - rx), lowQ(ny - ry)), hi(highQ(nx + rx), highQ(ny + ry));
                const double m = 1e-3 * (hi - lo).maxCoeff() +
                                 4.0 * dev / zMin * (1.0 + std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff())) + 1e-9;
                lo.array() -= m;
                hi.array() += m;
                if (!overlaps(all, lo, hi, zMin, mz)) return false;
                for (const Chunk& g : groups) {
                    if (!overlaps(g, lo, hi, zMin, mz)) continue;
                    for (std::size_t k = g.first; k < g.last; ++k)
                        if (overlaps(chunks[k], lo, hi, zMin, mz)) return true;
                }
                return false;
            },
            ws.tris);
        ws.pairs.clear();
        for (const std::uint32_t t : ws.tris) {
            std::array<Eigen::Vector3d, 3> v;
            bvh.triangleVertices(t, v[0], v[1], v[2]);
            Eigen::Vector2d lo, hi;
            double zMin;
            const bool bounded = project(v.data(), 3, lo, hi, zMin);
            const double edge = std::max({(v[1] - v[0]).norm(), (v[2] - v[0]).norm(), (v[2] - v[1]).norm()});
            const double mz = 1e-3 * edge + mz0;
            for (std::size_t c = 0; c < chunks.size(); ++c) {
                const Chunk& ch = chunks[c];
                if (c % kGroup == 0 && bounded && !overlaps(groups[c / kGroup], lo, hi, zMin, mz)) {
                    c += kGroup - 1;
                    continue;
                }
                if (bounded && !overlaps(ch, lo, hi, zMin, mz)) continue;
                for (std::size_t i = ch.first; i < ch.last; ++i) {
                    if (slow[i] || occluded[i]) continue;
                    if (bounded && !(proj[i].x() >= lo.x() && proj[i].x() <= hi.x() && proj[i].y() >= lo.y() &&
                                     proj[i].y() <= hi.y() && zMin <= farZ[i] + mz))
                        continue;
                    ws.pairs.emplace_back(std::uint32_t(i), t);
                }
            }
        }
        buildLists(n, ws.pairs, ws.offsets, ws.entries);
        for (std::size_t i = 0; i < n; ++i) {
            const std::uint32_t b = ws.offsets[i], e = ws.offsets[i + 1];
            if (b == e || slow[i] || occluded[i]) continue;
            occluded[i] = bvh.occludedTriangles(Ray{inv * rays[i].origin, inv.linear() * rays[i].direction}, tMin[i],
                                                tMax[i], ws.entries.data() + b, e - b);
        }
    }
}

}  // namespace qs
