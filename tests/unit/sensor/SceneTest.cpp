#include "core/common/Error.h"
#include "core/scene/Bvh.h"
#include "core/scene/CylinderShape.h"
#include "core/scene/MeshShape.h"
#include "core/scene/PlaneShape.h"
#include "core/scene/Scene.h"
#include "core/scene/SphereShape.h"
#include "core/scene/TorusShape.h"
#include "core/scene/TriangleMeshIo.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

using namespace qs;

namespace {

TriangleMesh uvSphere(double r, int nu, int nv) {
    TriangleMesh m;
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const double th = M_PI * j / nv, ph = 2 * M_PI * i / nu;
            m.vertices.emplace_back(float(r * std::sin(th) * std::cos(ph)), float(r * std::sin(th) * std::sin(ph)),
                                    float(r * std::cos(th)));
        }
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const std::uint32_t a = j * nu + i, b = j * nu + (i + 1) % nu, c = (j + 1) * nu + i, d = (j + 1) * nu + (i + 1) % nu;
            m.faces.push_back({a, c, b});
            m.faces.push_back({b, c, d});
        }
    return m;
}

std::string tempPath(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("qs_sensor_" + name)).string();
}

}  // namespace

TEST(Scene, SphereHitIsAtRadiusWithOutwardNormal) {
    SphereShape s(10.0);
    RayHit h;
    ASSERT_TRUE(s.intersect({{0, 0, -50}, {0, 0, 1}}, 0, 1e9, h));
    EXPECT_NEAR(h.t, 40.0, 1e-12);
    EXPECT_NEAR(h.normal.z(), -1.0, 1e-12);
    // From inside: the far wall.
    ASSERT_TRUE(s.intersect({{0, 0, 0}, {1, 0, 0}}, 0, 1e9, h));
    EXPECT_NEAR(h.t, 10.0, 1e-12);
    EXPECT_FALSE(s.intersect({{0, 20, -50}, {0, 0, 1}}, 0, 1e9, h));
    EXPECT_THROW(SphereShape(-1.0), InvalidArgument);
}

TEST(Scene, CylinderSideAndCap) {
    CylinderShape c(5.0, 20.0, true);
    RayHit h;
    ASSERT_TRUE(c.intersect({{-30, 0, 10}, {1, 0, 0}}, 0, 1e9, h));
    EXPECT_NEAR(h.point.x(), -5.0, 1e-12);
    EXPECT_NEAR(h.normal.x(), -1.0, 1e-12);
    ASSERT_TRUE(c.intersect({{1, 1, 100}, {0, 0, -1}}, 0, 1e9, h));
    EXPECT_NEAR(h.point.z(), 20.0, 1e-12);
    EXPECT_NEAR(h.normal.z(), 1.0, 1e-12);
    CylinderShape open(5.0, 20.0, false);
    EXPECT_FALSE(open.intersect({{1, 1, 100}, {0, 0, -1}}, 0, 1e9, h)) << "open tube: the ray passes inside";
}

TEST(Scene, TorusHitsOuterTubeAnalytically) {
    TorusShape t(30.0, 5.0);
    RayHit h;
    ASSERT_TRUE(t.intersect({{-100, 0, 0}, {1, 0, 0}}, 0, 1e9, h));
    EXPECT_NEAR(h.point.x(), -35.0, 1e-7);
    EXPECT_NEAR(h.normal.x(), -1.0, 1e-6);
    // Vertical ray through the tube centre circle hits at z = +5.
    ASSERT_TRUE(t.intersect({{30, 0, 50}, {0, 0, -1}}, 0, 1e9, h));
    EXPECT_NEAR(h.point.z(), 5.0, 1e-7);
    // Through the hole: no hit.
    EXPECT_FALSE(t.intersect({{0, 0, 50}, {0, 0, -1}}, 0, 1e9, h));
    EXPECT_THROW(TorusShape(5.0, 5.0), InvalidArgument);
}

TEST(Scene, BoundedPlaneAndTransformedObjects) {
    Scene scene;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(0, 0, 10);
    scene.add("plate", std::make_shared<PlaneShape>(20.0, 20.0), pose);
    Eigen::Isometry3d sp = Eigen::Isometry3d::Identity();
    sp.translation() = Eigen::Vector3d(50, 0, 5);
    scene.add("ball", std::make_shared<SphereShape>(5.0), sp);
    RayHit h;
    ASSERT_TRUE(scene.intersect({{0, 0, 100}, {0, 0, -1}}, 0, 1e9, h));
    EXPECT_EQ(h.objectIndex, 0);
    EXPECT_NEAR(h.point.z(), 10.0, 1e-12);
    ASSERT_TRUE(scene.intersect({{50, 0, 100}, {0, 0, -1}}, 0, 1e9, h));
    EXPECT_EQ(h.objectIndex, 1);
    EXPECT_NEAR(h.point.z(), 10.0, 1e-12);
    EXPECT_FALSE(scene.intersect({{30, 0, 100}, {0, 0, -1}}, 0, 1e9, h)) << "outside the 40 x 40 plate";
    EXPECT_TRUE(scene.occluded({{50, 0, 100}, {0, 0, -1}}, 0, 1e9));
    EXPECT_THROW(scene.add("none", nullptr), InvalidArgument);
}

TEST(Scene, BvhMatchesBruteForceOnRandomRays) {
    const TriangleMesh mesh = uvSphere(20.0, 64, 32);
    const Bvh bvh(mesh);
    EXPECT_GT(bvh.nodeCount(), 1u);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    int hits = 0;
    for (int k = 0; k < 2000; ++k) {
        const Eigen::Vector3d o(u(rng) * 50, u(rng) * 50, 60);
        const Eigen::Vector3d target(u(rng) * 25, u(rng) * 25, u(rng) * 25);
        const Ray ray{o, (target - o).normalized()};
        // Brute force (double precision Moeller-Trumbore).
        double best = 1e300;
        for (const auto& f : mesh.faces) {
            const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                                  c = mesh.vertices[f[2]].cast<double>();
            const Eigen::Vector3d e1 = b - a, e2 = c - a, p = ray.direction.cross(e2);
            const double det = e1.dot(p);
            if (std::fabs(det) < 1e-15) continue;
            const Eigen::Vector3d s = ray.origin - a;
            const double uu = s.dot(p) / det;
            const Eigen::Vector3d q = s.cross(e1);
            const double vv = ray.direction.dot(q) / det;
            const double t = e2.dot(q) / det;
            if (uu >= 0 && vv >= 0 && uu + vv <= 1 && t > 0 && t < best) best = t;
        }
        RayHit h;
        const bool got = bvh.intersect(ray, 0, 1e9, h);
        ASSERT_EQ(got, best < 1e300) << "ray " << k;
        if (got) {
            ++hits;
            EXPECT_NEAR(h.t, best, 1e-3) << "ray " << k;
            EXPECT_TRUE(bvh.occluded(ray, 0, 1e9));
        }
    }
    EXPECT_GT(hits, 500);
}

// The 4-wide tree collapsed from the binary one (the batched profile casts traverse it): every
// stored triangle in exactly one leaf, every box holding what lies below it (the padded binary
// boxes), unused slots empty leaves with boxes the tests reject, about a third of the nodes.
TEST(Scene, Bvh4HoldsEveryTriangleOnceInsideItsBoxes) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-50.0f, 50.0f);
    TriangleMesh soup;  // random triangles of every size and orientation
    for (int k = 0; k < 3000; ++k) {
        const auto base = std::uint32_t(soup.vertices.size());
        const Eigen::Vector3f a(u(rng), u(rng), u(rng));
        soup.vertices.push_back(a);
        soup.vertices.push_back(a + 0.1f * Eigen::Vector3f(u(rng), u(rng), u(rng)));
        soup.vertices.push_back(a + 0.02f * Eigen::Vector3f(u(rng), u(rng), u(rng)));
        soup.faces.push_back({base, base + 1, base + 2});
    }
    TriangleMesh one;  // a root leaf
    one.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    one.faces = {{0, 1, 2}};
    const TriangleMesh sphere = uvSphere(20.0, 64, 32);
    for (const TriangleMesh* m : std::vector<const TriangleMesh*>{&soup, &one, &sphere}) {
        const Bvh bvh(*m);
        ASSERT_GT(bvh.node4Count(), 0u);
        if (m->faces.size() > 100) {
            EXPECT_LT(bvh.node4Count(), bvh.nodeCount() / 2);
        }
        const Bvh::Node4* nodes = bvh.nodes4();
        std::vector<int> seen(bvh.triangleCount(), 0);
        std::vector<std::uint32_t> todo{0};
        std::vector<int> visits(bvh.node4Count(), 0);
        while (!todo.empty()) {
            const std::uint32_t i = todo.back();
            todo.pop_back();
            ASSERT_LT(i, bvh.node4Count());
            ASSERT_EQ(visits[i]++, 0) << "node4 " << i << " reached twice";
            const Bvh::Node4& w = nodes[i];
            for (int k = 0; k < 4; ++k) {
                auto inBox = [&](const Eigen::Vector3d& p) {
                    for (int a = 0; a < 3; ++a)
                        if (!(p[a] >= w.bmin[a][k] && p[a] <= w.bmax[a][k])) return false;
                    return true;
                };
                if (w.count[k] == Bvh::kInner) {
                    const Bvh::Node4& c = nodes[w.child[k]];
                    for (int j = 0; j < 4; ++j) {
                        if (c.count[j] == 0) continue;
                        for (int a = 0; a < 3; ++a) {
                            EXPECT_GE(c.bmin[a][j], w.bmin[a][k]);
                            EXPECT_LE(c.bmax[a][j], w.bmax[a][k]);
                        }
                    }
                    todo.push_back(w.child[k]);
                } else if (w.count[k] == 0) {
                    for (int a = 0; a < 3; ++a) EXPECT_GT(w.bmin[a][k], w.bmax[a][k]) << "unused slot " << k;
                } else {
                    for (std::uint32_t t = w.child[k]; t < w.child[k] + w.count[k]; ++t) {
                        ASSERT_LT(t, bvh.triangleCount());
                        ++seen[t];
                        Eigen::Vector3d a, b, c;
                        bvh.triangleVertices(t, a, b, c);
                        EXPECT_TRUE(inBox(a) && inBox(b) && inBox(c)) << "triangle " << t << " outside its leaf box";
                    }
                }
            }
        }
        for (std::size_t t = 0; t < seen.size(); ++t) ASSERT_EQ(seen[t], 1) << "stored triangle " << t;
        for (std::size_t i = 0; i < visits.size(); ++i) ASSERT_EQ(visits[i], 1) << "node4 " << i << " unreachable";
    }
    // An empty mesh has no tree.
    EXPECT_EQ(Bvh(TriangleMesh{}).node4Count(), 0u);
}

TEST(Scene, BinaryStlRoundTripAndAsciiStl) {
    const TriangleMesh m = uvSphere(5.0, 12, 6);
    const std::string path = tempPath("rt.stl");
    saveMeshStlBinary(m, path);
    const TriangleMesh r = loadMeshStl(path);
    EXPECT_EQ(r.faceCount(), m.faceCount());
    EXPECT_NEAR(r.area(), m.area(), 1e-6 * m.area());
    std::filesystem::remove(path);

    const std::string ascii = tempPath("a.stl");
    std::ofstream(ascii) << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                            "endloop\nendfacet\nendsolid t\n";
    const TriangleMesh a = loadTriangleMesh(ascii);
    EXPECT_EQ(a.faceCount(), 1u);
    EXPECT_EQ(a.vertexCount(), 3u);
    EXPECT_NEAR(a.area(), 0.5, 1e-12);
    std::ofstream(ascii) << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n";
    try {
        loadMeshStl(ascii);
        FAIL() << "expected FormatError";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("line 4"), std::string::npos) << e.what();
    }
    std::filesystem::remove(ascii);
}

TEST(Scene, PlyAsciiAndBinaryMeshes) {
    const std::string path = tempPath("q.ply");
    std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                           "0 0 0\n2 0 0\n2 1 0\n0 1 0\n4 0 1 2 3\n";
    const TriangleMesh m = loadMeshPly(path);
    EXPECT_EQ(m.faceCount(), 2u) << "quad fan-triangulated";
    EXPECT_NEAR(m.area(), 2.0, 1e-12);
    std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n3 0 1 7\n";
    EXPECT_THROW(loadMeshPly(path), FormatError);
    std::filesystem::remove(path);
    // The real binary PLY of the Ciclop laser plane (points only).
    const TriangleMesh pts = loadMeshPly(QS_TEST_DATA_DIR "/scans/ciclop_laser_plane_on_pattern.ply");
    EXPECT_EQ(pts.vertexCount(), 5975u);
    EXPECT_EQ(pts.faceCount(), 0u);
    EXPECT_THROW(loadTriangleMesh("/nonexistent/file.stl"), FormatError);
    EXPECT_THROW(loadTriangleMesh("x.obj"), FormatError);
}

TEST(Scene, AxisParallelRaysOnBoxFacesHit) {
    // Regression: with a zero direction component the slab test must not decide through
    // 0 * inf (NaN) or 0 * huge (0) when the ray runs exactly in a bounding-box face plane.
    TriangleMesh m;
    for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1) ? 0.f : -10.f, (i & 2) ? 5.f : -5.f, (i & 4) ? 3.f : 0.f);
    const std::uint32_t f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (auto& q : f) m.faces.push_back({q[0], q[1], q[2]});
    const Bvh bvh(m, BvhParams{1, 1.0});
    RayHit h;
    ASSERT_TRUE(bvh.intersect({{0, 0, 50}, {0, 0, -1}}, 0, 1e9, h)) << "ray in the plane x = bmax.x";
    EXPECT_NEAR(h.t, 47.0, 1e-5);
    ASSERT_TRUE(bvh.intersect({{-10, 5, 50}, {0, 0, -1}}, 0, 1e9, h)) << "ray on the box edge (bmin.x, bmax.y)";
    EXPECT_NEAR(h.t, 47.0, 1e-5);
    EXPECT_FALSE(bvh.intersect({{0.001, 0, 50}, {0, 0, -1}}, 0, 1e9, h));
    // A vertical ray through the exact pole vertex of a sphere cap (as in the rivet heads).
    const TriangleMesh sphere = uvSphere(10.0, 32, 16);  // its top pole is exactly (0, 0, 10)
    const Bvh sb(sphere);
    ASSERT_TRUE(sb.intersect({{0, 0, 50}, {0, 0, -1}}, 0, 1e9, h));
    EXPECT_NEAR(h.t, 40.0, 1e-4);
}
