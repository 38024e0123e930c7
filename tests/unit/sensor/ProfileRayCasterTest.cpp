// The batched profile casts (qs::castFan, qs::occludedTowards, LaserFanCaster::cast) against
// the per-ray Scene / BVH path they replace: same hits, same points.
#include "core/scene/MeshShape.h"
#include "core/scene/PlaneShape.h"
#include "core/scene/ProfileRayCaster.h"
#include "core/scene/SphereShape.h"
#include "core/scene/TriangleMeshIo.h"
#include "hardware/sensorsim/LaserFanCaster.h"
#include "hardware/sensorsim/SimSensorConfig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace qs;
using namespace qs::hw;

namespace {

/// A wavy height field over 200 x 200 mm (2 n^2 triangles) with random vertex jitter in z.
TriangleMesh wavyField(int n, std::uint64_t seed, double jitterMm = 0.3) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jit(-jitterMm, jitterMm);
    TriangleMesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = -100 + 200.0 * i / n, y = -100 + 200.0 * j / n;
            m.vertices.emplace_back(float(x), float(y), float(20 + 8 * std::sin(x / 13) * std::cos(y / 17) + jit(rng)));
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            m.faces.push_back({a, b, d});
            m.faces.push_back({a, d, c});
        }
    return m;
}

/// Random triangles (occluders in odd places, slivers, both windings) in a box above the field.
TriangleMesh randomTriangles(int count, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> pos(-80, 80), hgt(25, 120), d(-6, 6);
    TriangleMesh m;
    for (int k = 0; k < count; ++k) {
        const Eigen::Vector3f a(float(pos(rng)), float(pos(rng)), float(hgt(rng)));
        const auto base = std::uint32_t(m.vertices.size());
        m.vertices.push_back(a);
        m.vertices.push_back(a + Eigen::Vector3f(float(d(rng)), float(d(rng)), float(d(rng))));
        m.vertices.push_back(a + Eigen::Vector3f(float(d(rng)), float(d(rng)), float(d(rng))));
        m.faces.push_back({base, base + 1, base + 2});
    }
    return m;
}

std::shared_ptr<Scene> testScene() {
    auto scene = std::make_shared<Scene>();
    scene->add("table", std::make_shared<PlaneShape>(300.0, 300.0));
    scene->add("field", std::make_shared<MeshShape>(wavyField(120, 7)));
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(3, -4, 10);
    scene->add("debris", std::make_shared<MeshShape>(randomTriangles(400, 11)), pose);
    scene->add("ball", std::make_shared<SphereShape>(12.0), Eigen::Isometry3d(Eigen::Translation3d(-30, 20, 45)));
    return scene;
}

}  // namespace

TEST(ProfileRayCaster, FanEqualsPerRayIntersect) {
    const auto scene = testScene();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    ProfileRayCasterWorkspace ws;
    int total = 0;
    for (int trial = 0; trial < 20; ++trial) {
        const Eigen::Vector3d origin(40 * u(rng), 40 * u(rng), 200 + 40 * u(rng));
        const Eigen::Vector3d down = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), -1).normalized();
        const Eigen::Vector3d lat = down.unitOrthogonal();
        std::vector<Eigen::Vector3d> dirs;
        for (int i = 0; i < 1024; ++i) {
            const double a = (-30 + 60.0 * i / 1023) * M_PI / 180;
            dirs.push_back(std::cos(a) * down + std::sin(a) * lat);
        }
        std::vector<RayHit> hits;
        const int n = castFan(*scene, origin, dirs, 1e-6, 1e7, hits, ws);
        int expected = 0;
        for (std::size_t i = 0; i < dirs.size(); ++i) {
            RayHit ref;
            const bool h = scene->intersect(Ray{origin, dirs[i]}, 1e-6, 1e7, ref);
            expected += h;
            ASSERT_EQ(hits[i].hit(), h) << "trial " << trial << " ray " << i;
            if (!h) continue;
            EXPECT_EQ(hits[i].objectIndex, ref.objectIndex) << "trial " << trial << " ray " << i;
            EXPECT_EQ(hits[i].primitiveIndex, ref.primitiveIndex) << "trial " << trial << " ray " << i;
            EXPECT_LE((hits[i].point - ref.point).norm(), 1e-9 * ref.point.norm()) << "trial " << trial << " ray " << i;
            EXPECT_LE((hits[i].normal - ref.normal).norm(), 1e-12);
        }
        EXPECT_EQ(n, expected);
        total += expected;
    }
    EXPECT_GT(total, 15000);  // the fans really hit the scene
}

// One mesh 36 m from the origin (float round-off of coordinates ~2e-3 mm): the fan's float
// straddle query and float ray ranges must still hold every ray the exact test accepts. A scene
// of one mesh also takes the path that writes misses itself: `hits` comes in with stale hits.
TEST(ProfileRayCaster, FanEqualsPerRayFarFromTheOrigin) {
    const Eigen::Vector3f shiftF(30000.0f, -20000.0f, 0.0f);
    const Eigen::Vector3d shift = shiftF.cast<double>();
    TriangleMesh field = wavyField(150, 23);
    for (auto& v : field.vertices) v += shiftF;
    std::vector<double> gridX;  // the x of the mesh's grid columns (float values, exact in double)
    for (int i = 0; i <= 150; ++i) gridX.push_back(double(field.vertices[std::size_t(i)].x()));
    Scene scene;
    scene.add("field", std::make_shared<MeshShape>(std::move(field)));
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<double> u(-1, 1);
    ProfileRayCasterWorkspace ws;
    std::vector<RayHit> hits(3000);
    for (RayHit& h : hits) {  // stale contents from an earlier call
        h.t = 1.0;
        h.objectIndex = 5;
        h.primitiveIndex = 7;
    }
    int total = 0, misses = 0;
    for (int trial = 0; trial < 16; ++trial) {
        Eigen::Vector3d origin = shift + Eigen::Vector3d(60 * u(rng), 60 * u(rng), 150 + 100 * u(rng));
        // Steep and grazing fans; the wide ones reach past the field's edge (misses). Every
        // third fan lies in a grid column's plane x = const, so its rays meet the mesh on shared
        // edges and vertices, where the tie rule needs every accepting triangle in the ranges.
        const bool onGrid = trial % 3 == 0;
        Eigen::Vector3d down = Eigen::Vector3d(0.8 * u(rng), 0.8 * u(rng), -1).normalized();
        Eigen::Vector3d lat = down.unitOrthogonal();
        if (onGrid) {
            origin.x() = gridX[std::size_t(40 + 5 * trial)];
            down = Eigen::Vector3d(0, 0.6 * u(rng), -1).normalized();
            lat = Eigen::Vector3d(0, -down.z(), down.y());
        }
        const double half = trial % 2 ? 40.0 : 15.0;
        std::vector<Eigen::Vector3d> dirs;
        for (int i = 0; i < 2048; ++i) {
            const double a = (-half + 2 * half * i / 2047) * M_PI / 180;
            dirs.push_back(std::cos(a) * down + std::sin(a) * lat);
            if (onGrid) dirs.back().x() = 0.0;  // exactly in the column's plane
        }
        const int n = castFan(scene, origin, dirs, 1e-6, 1e7, hits, ws);
        ASSERT_EQ(hits.size(), dirs.size());
        int expected = 0;
        for (std::size_t i = 0; i < dirs.size(); ++i) {
            RayHit ref;
            const bool h = scene.intersect(Ray{origin, dirs[i]}, 1e-6, 1e7, ref);
            expected += h;
            ASSERT_EQ(hits[i].hit(), h) << "trial " << trial << " ray " << i;
            if (!h) {
                EXPECT_EQ(hits[i].primitiveIndex, -1) << "trial " << trial << " ray " << i;
                EXPECT_TRUE(std::isinf(hits[i].t)) << "trial " << trial << " ray " << i;
                ++misses;
                continue;
            }
            EXPECT_EQ(hits[i].primitiveIndex, ref.primitiveIndex) << "trial " << trial << " ray " << i;
            EXPECT_LE((hits[i].point - ref.point).norm(), 1e-9 * ref.point.norm()) << "trial " << trial << " ray " << i;
            EXPECT_LE((hits[i].normal - ref.normal).norm(), 1e-12);
        }
        EXPECT_EQ(n, expected);
        total += expected;
    }
    EXPECT_GT(total, 20000);
    EXPECT_GT(misses, 100);
}

TEST(ProfileRayCaster, OccludedTowardsEqualsPerRayOccluded) {
    const auto scene = testScene();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    ProfileRayCasterWorkspace ws;
    int blocked = 0, free = 0;
    for (int trial = 0; trial < 20; ++trial) {
        const Eigen::Vector3d cam(-120 + 30 * u(rng), 30 * u(rng), 250 + 30 * u(rng));
        std::vector<Ray> rays;
        std::vector<double> tMin, tMax;
        for (int i = 0; i < 1000; ++i) {
            // Points on the field along a line, as a laser profile gives them.
            const Eigen::Vector3d a(30 * u(rng), -90 + 0.18 * i, 200);
            RayHit h;
            if (!scene->intersect(Ray{a, Eigen::Vector3d(0, 0, -1)}, 0, 1e7, h)) continue;
            const Eigen::Vector3d toCam = cam - h.point;
            const double dist = toCam.norm();
            rays.push_back(Ray{h.point + 1e-4 * toCam / dist, toCam / dist});
            tMin.push_back(0.0);
            tMax.push_back(dist - 2e-4);
        }
        std::vector<char> occ;
        occludedTowards(*scene, cam, rays, tMin, tMax, occ, ws);
        ASSERT_EQ(occ.size(), rays.size());
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const bool ref = scene->occluded(rays[i], tMin[i], tMax[i]);
            ASSERT_EQ(bool(occ[i]), ref) << "trial " << trial << " ray " << i;
            (ref ? blocked : free)++;
        }
    }
    EXPECT_GT(blocked, 1000);  // both outcomes are exercised
    EXPECT_GT(free, 1000);
}

// The visibility traversal's node tests are float with a round-off slack: with the geometry 3 m
// from the origin (float ulp 2.4e-4 mm at the vertices) they must still keep every triangle a ray
// can hit, so the answers stay those of the per-ray traversal (both outcomes exercised).
TEST(ProfileRayCaster, OccludedTowardsEqualsPerRayFarFromTheOrigin) {
    const Eigen::Vector3f shiftF(3000.0f, -2000.0f, 0.0f);
    const Eigen::Vector3d shift = shiftF.cast<double>();
    TriangleMesh field = wavyField(120, 13), debris = randomTriangles(400, 17);
    for (auto& v : field.vertices) v += shiftF;
    for (auto& v : debris.vertices) v += shiftF;
    auto scene = std::make_shared<Scene>();
    scene->add("field", std::make_shared<MeshShape>(std::move(field)));
    scene->add("debris", std::make_shared<MeshShape>(std::move(debris)));
    std::mt19937_64 rng(19);
    std::uniform_real_distribution<double> u(-1, 1);
    ProfileRayCasterWorkspace ws;
    int blocked = 0, free = 0;
    for (int trial = 0; trial < 12; ++trial) {
        const Eigen::Vector3d cam = shift + Eigen::Vector3d(-120 + 30 * u(rng), 30 * u(rng), 250 + 30 * u(rng));
        std::vector<Ray> rays;
        std::vector<double> tMin, tMax;
        for (int i = 0; i < 1000; ++i) {
            const Eigen::Vector3d a = shift + Eigen::Vector3d(30 * u(rng), -90 + 0.18 * i, 200);
            RayHit h;
            if (!scene->intersect(Ray{a, Eigen::Vector3d(0, 0, -1)}, 0, 1e7, h)) continue;
            const Eigen::Vector3d toCam = cam - h.point;
            const double dist = toCam.norm();
            // Start 1e-3 mm off the surface (4 ulp here), end 1e-4 mm before the camera.
            rays.push_back(Ray{h.point + 1e-3 * toCam / dist, toCam / dist});
            tMin.push_back(0.0);
            tMax.push_back(dist - 1.1e-3);
        }
        std::vector<char> occ;
        occludedTowards(*scene, cam, rays, tMin, tMax, occ, ws);
        ASSERT_EQ(occ.size(), rays.size());
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const bool ref = scene->occluded(rays[i], tMin[i], tMax[i]);
            ASSERT_EQ(bool(occ[i]), ref) << "trial " << trial << " ray " << i;
            (ref ? blocked : free)++;
        }
    }
    EXPECT_GT(blocked, 500);
    EXPECT_GT(free, 500);
}

// Visibility rays through the shared edges and vertices of an occluding grid plate 3 m from the
// origin (grid vertices, edge midpoints, the plate's boundary, and points just inside and
// outside it): there the float triangle test decides by its tolerance, and the 4-wide
// traversal's float node tests must still reach every triangle the per-ray traversal tests.
TEST(ProfileRayCaster, OccludedTowardsThroughSharedEdgesFarFromTheOrigin) {
    const Eigen::Vector3f shiftF(3000.0f, -2000.0f, 0.0f);
    const Eigen::Vector3d shift = shiftF.cast<double>();
    const int n = 40;  // 2 mm grid over [-40, 40]^2 at z = 60
    TriangleMesh plate;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) plate.vertices.emplace_back(shiftF + Eigen::Vector3f(-40.0f + 2.0f * i, -40.0f + 2.0f * j, 60.0f));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            plate.faces.push_back({a, b, d});
            plate.faces.push_back({a, d, c});
        }
    Scene scene;
    scene.add("plate", std::make_shared<MeshShape>(std::move(plate)));
    ProfileRayCasterWorkspace ws;
    int blocked = 0, free = 0;
    for (const Eigen::Vector3d& camOff : {Eigen::Vector3d(0, 0, 250), Eigen::Vector3d(-120, 15, 240)}) {
        const Eigen::Vector3d cam = shift + camOff;
        std::vector<Ray> rays;
        std::vector<double> tMin, tMax;
        // Points on the plate (grid vertices and edge midpoints, the boundary included, and the
        // boundary's x moved by +-1e-4 and +-1e-3 mm); each ray starts on the z = 0 plane below and
        // ends 1.1e-3 mm before the camera.
        for (double y = -42.0; y <= 42.0; y += 1.0)
            for (const double x : {-42.0, -41.0, -40.001, -40.0001, -40.0, -39.9999, -39.999, -39.0, -38.0, -1.0, 0.0, 1.0,
                                   39.0, 39.999, 40.0, 40.0001, 40.001, 41.0}) {
                const Eigen::Vector3d q = shift + Eigen::Vector3d(x, y, 60.0);
                const Eigen::Vector3d o = cam + (q - cam) * (cam.z() / (cam.z() - q.z()));
                const Eigen::Vector3d toCam = cam - o;
                const double dist = toCam.norm();
                rays.push_back(Ray{o, toCam / dist});
                tMin.push_back(0.0);
                tMax.push_back(dist - 1.1e-3);
            }
        std::vector<char> occ;
        occludedTowards(scene, cam, rays, tMin, tMax, occ, ws);
        ASSERT_EQ(occ.size(), rays.size());
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const bool ref = scene.occluded(rays[i], tMin[i], tMax[i]);
            ASSERT_EQ(bool(occ[i]), ref) << "ray " << i << " from " << rays[i].origin.transpose();
            (ref ? blocked : free)++;
        }
    }
    EXPECT_GT(blocked, 1500);  // both outcomes, at the boundary too
    EXPECT_GT(free, 500);
}

TEST(ProfileRayCaster, LaserFanCasterBatchedEqualsPerRay) {
    const auto scene = testScene();
    const SimSensorConfig cfg = SimSensorConfig::standard(0);
    LaserFanCaster caster(scene, cfg.truth);
    std::vector<FanHit> fast, ref;
    std::size_t total = 0;
    // Stage steps off the field's 5/3 mm grid: with the laser plane exactly on a grid line every
    // ray runs along a shared edge and the two paths may report either neighbour's normal.
    for (double x = -60.1; x <= 60; x += 7.3) {
        const StagePose pose{x, 0, 0};
        const int nFast = caster.cast(pose, 2048, fast);
        const int nRef = caster.castPerRay(pose, 2048, ref);
        EXPECT_EQ(nFast, nRef) << "x " << x;
        ASSERT_EQ(fast.size(), ref.size()) << "x " << x;
        for (std::size_t k = 0; k < ref.size(); ++k) {
            EXPECT_EQ(fast[k].fanAngleDeg, ref[k].fanAngleDeg);
            EXPECT_EQ(fast[k].objectIndex, ref[k].objectIndex);
            EXPECT_LE((fast[k].pointMachine - ref[k].pointMachine).norm(), 1e-9 * ref[k].pointMachine.norm());
            EXPECT_LE((fast[k].pixel - ref[k].pixel).norm(), 1e-9 * ref[k].pixel.norm());
            EXPECT_NEAR(fast[k].brightness, ref[k].brightness, 1e-12) << "x " << x << " k " << k;
        }
        total += ref.size();
    }
    EXPECT_GT(total, 10000u);
}

// castFan keeps its keys with the directions they were computed for: a workspace reused across
// fans (the same directions from other origins, other directions of the same count, a
// non-coplanar set of that count, the first fan again) gives what a fresh workspace and the
// per-ray intersect give (fails when stale keys are reused for other directions).
TEST(ProfileRayCaster, FanWorkspaceReuseFollowsTheDirections) {
    const auto scene = testScene();
    auto fan = [](const Eigen::Vector3d& down, double a0, double a1) {
        const Eigen::Vector3d lat = down.unitOrthogonal();
        std::vector<Eigen::Vector3d> dirs;
        for (int i = 0; i < 512; ++i) {
            const double a = (a0 + (a1 - a0) * i / 511) * M_PI / 180;
            dirs.push_back(std::cos(a) * down + std::sin(a) * lat);
        }
        return dirs;
    };
    const auto dirsA = fan(Eigen::Vector3d(0, 0, -1), -30, 30);
    const auto dirsB = fan(Eigen::Vector3d(0.2, -0.1, -1).normalized(), -20, 25);
    auto dirsC = dirsA;  // not coplanar: the per-ray fallback
    for (std::size_t i = 0; i < dirsC.size(); i += 3) dirsC[i].x() += 0.05;
    const std::vector<std::pair<Eigen::Vector3d, const std::vector<Eigen::Vector3d>*>> casts = {
        {{0, 0, 200}, &dirsA}, {{15, -10, 210}, &dirsA}, {{-20, 5, 190}, &dirsB},
        {{-20, 5, 190}, &dirsC}, {{5, 30, 205}, &dirsA}};
    ProfileRayCasterWorkspace ws;
    int total = 0;
    for (std::size_t c = 0; c < casts.size(); ++c) {
        const auto& [origin, dirs] = casts[c];
        std::vector<RayHit> hits, fresh;
        ProfileRayCasterWorkspace ws1;
        const int n = castFan(*scene, origin, *dirs, 1e-6, 1e7, hits, ws);
        EXPECT_EQ(n, castFan(*scene, origin, *dirs, 1e-6, 1e7, fresh, ws1)) << "cast " << c;
        for (std::size_t i = 0; i < dirs->size(); ++i) {
            ASSERT_EQ(hits[i].hit(), fresh[i].hit()) << "cast " << c << " ray " << i;
            RayHit ref;
            ASSERT_EQ(hits[i].hit(), scene->intersect(Ray{origin, (*dirs)[i]}, 1e-6, 1e7, ref)) << "cast " << c << " ray " << i;
            if (!hits[i].hit()) continue;
            EXPECT_EQ(hits[i].t, fresh[i].t) << "cast " << c << " ray " << i;
            EXPECT_EQ(hits[i].primitiveIndex, fresh[i].primitiveIndex) << "cast " << c << " ray " << i;
            EXPECT_EQ(hits[i].objectIndex, ref.objectIndex) << "cast " << c << " ray " << i;
            EXPECT_EQ(hits[i].primitiveIndex, ref.primitiveIndex) << "cast " << c << " ray " << i;
        }
        total += n;
    }
    EXPECT_GT(total, 2000);
}

TEST(ProfileRayCaster, NonCoplanarFanFallsBackToPerRay) {
    const auto scene = testScene();
    ProfileRayCasterWorkspace ws;
    std::vector<Eigen::Vector3d> dirs = {{0, 0, -1}, {0.1, 0.2, -1}, {-0.2, 0.1, -1}, {0.05, -0.3, -1}};
    std::vector<RayHit> hits;
    castFan(*scene, Eigen::Vector3d(0, 0, 200), dirs, 1e-6, 1e7, hits, ws);
    for (std::size_t i = 0; i < dirs.size(); ++i) {
        RayHit ref;
        ASSERT_TRUE(scene->intersect(Ray{Eigen::Vector3d(0, 0, 200), dirs[i]}, 1e-6, 1e7, ref));
        EXPECT_EQ(hits[i].primitiveIndex, ref.primitiveIndex);
        EXPECT_EQ(hits[i].point, ref.point);
    }
}

namespace {

/// LaserFanCaster::cast() against castPerRay() at `poses`: same rays hit, same visible points,
/// pixels and brightness (which carries the normal). Returns the number of visible points.
std::size_t expectCasterPathsEqual(const std::shared_ptr<const Scene>& scene, const std::vector<StagePose>& poses) {
    const SimSensorConfig cfg = SimSensorConfig::standard(0);
    LaserFanCaster caster(scene, cfg.truth);
    std::vector<FanHit> fast, ref;
    std::size_t total = 0;
    for (const StagePose& pose : poses) {
        const int nFast = caster.cast(pose, 2048, fast);
        const int nRef = caster.castPerRay(pose, 2048, ref);
        EXPECT_EQ(nFast, nRef) << "pose " << pose.xMm << " " << pose.yMm << " " << pose.aDeg;
        EXPECT_EQ(fast.size(), ref.size()) << "pose " << pose.xMm << " " << pose.yMm << " " << pose.aDeg;
        if (fast.size() != ref.size()) continue;
        for (std::size_t k = 0; k < ref.size(); ++k) {
            EXPECT_EQ(fast[k].fanAngleDeg, ref[k].fanAngleDeg);
            EXPECT_EQ(fast[k].objectIndex, ref[k].objectIndex);
            EXPECT_EQ(fast[k].pointMachine, ref[k].pointMachine) << "pose x " << pose.xMm << " k " << k;
            EXPECT_EQ(fast[k].pixel, ref[k].pixel);
            EXPECT_EQ(fast[k].brightness, ref[k].brightness) << "pose x " << pose.xMm << " k " << k;
        }
        total += ref.size();
    }
    return total;
}

std::vector<StagePose> randomPoses(int count, double xRange, double yRange, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1), a(0, 360);
    std::vector<StagePose> poses;
    for (int k = 0; k < count; ++k) poses.push_back({xRange * u(rng), yRange * u(rng), a(rng)});
    return poses;
}

}  // namespace

// The benchmark's case: a 1 M-triangle mesh (a jittered 707 x 707 height field), random stage
// poses including rotations: the batched fan + visibility casts give bit-identical points.
TEST(ProfileRayCaster, MillionTriangleMeshBatchedEqualsPerRayAtRandomPoses) {
    auto scene = std::make_shared<Scene>();
    scene->add("part", std::make_shared<MeshShape>(wavyField(707, 21)));
    ASSERT_GE(scene->object(0).shape->bounds().extent().x(), 199.0);
    EXPECT_GT(expectCasterPathsEqual(scene, randomPoses(12, 60, 40, 4)), 12u * 1500u);
}

// The shipped sample objects (resources/objects) on a table, random poses.
TEST(ProfileRayCaster, SampleObjectsBatchedEqualsPerRayAtRandomPoses) {
    const std::string dir = std::string(QS_RESOURCES_DIR) + "/objects/";
    std::size_t total = 0;
    for (const char* name : {"calibration_sphere.stl", "rivet_plate.stl", "casting.stl"}) {
        auto scene = std::make_shared<Scene>();
        scene->add("table", std::make_shared<PlaneShape>(300.0, 300.0));
        scene->add(name, std::make_shared<MeshShape>(loadMeshStl(dir + name)));
        SCOPED_TRACE(name);
        total += expectCasterPathsEqual(scene, randomPoses(15, 30, 20, 9));
    }
    EXPECT_GT(total, 3u * 15u * 1000u);
}

// A laser plane exactly on a grid line of the mesh: every fan ray meets the mesh on a shared
// edge, where both neighbouring triangles pass the float test. Both paths must pick the same
// triangle (minimum float t, then lower stored index), so primitive and normal agree exactly,
// for planes in mesh-frame position (the plane x = const, directions with dx == 0) and for
// stage poses exactly on the grid lines (the plane moved through the stage transform).
TEST(ProfileRayCaster, SharedEdgeHitsPickTheSameTriangleBothWays) {
    const int n = 120;  // grid step 200 / 120 = 5/3 mm
    auto scene = std::make_shared<Scene>();
    scene->add("field", std::make_shared<MeshShape>(wavyField(n, 3, 0.0)));
    ProfileRayCasterWorkspace ws;
    int onEdge = 0;
    for (int line = 10; line <= 110; line += 7) {
        const double x = double(float(-100 + 200.0 * line / n));  // the vertices' float x
        const Eigen::Vector3d origin(x, 0.0, 250.0);
        std::vector<Eigen::Vector3d> dirs;
        for (int i = 0; i < 2048; ++i) {
            const double a = (-25 + 50.0 * i / 2047) * M_PI / 180;
            dirs.emplace_back(0.0, std::sin(a), -std::cos(a));
        }
        std::vector<RayHit> hits;
        castFan(*scene, origin, dirs, 1e-6, 1e7, hits, ws);
        for (std::size_t i = 0; i < dirs.size(); ++i) {
            RayHit ref;
            const bool h = scene->intersect(Ray{origin, dirs[i]}, 1e-6, 1e7, ref);
            ASSERT_EQ(hits[i].hit(), h) << "line " << line << " ray " << i;
            if (!h) continue;  // the outer rays pass beside the 200 mm field
            EXPECT_EQ(hits[i].primitiveIndex, ref.primitiveIndex) << "line " << line << " ray " << i;
            EXPECT_EQ(hits[i].normal, ref.normal) << "line " << line << " ray " << i;
            EXPECT_EQ(hits[i].point, ref.point) << "line " << line << " ray " << i;
            // The hit lies on the grid line (a shared edge between two triangles).
            onEdge += std::fabs(ref.point.x() - x) < 1e-9;
        }
    }
    EXPECT_GT(onEdge, 15 * 1500);
    std::vector<StagePose> poses;
    for (int line = 15; line <= 105; line += 9) poses.push_back({-100 + 200.0 * line / n, 0, 0});
    EXPECT_GT(expectCasterPathsEqual(scene, poses), 10000u);
}
