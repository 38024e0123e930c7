// mergeMeshes: two simulated sensors of one object, weight preference, identity, poses, bad input.

#include "MergeTestScenes.h"

#include "core/common/Error.h"
#include "core/mesh/GridTriangulation.h"
#include "core/mesh/MeshBoundary.h"
#include "core/mesh/MeshMerge.h"
#include "core/scene/Bvh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

using namespace qs;
using namespace qs::test;

namespace {

/// Number of surface layers a vertical ray at (x, y) crosses.
int layersAt(const Bvh& bvh, double x, double y) {
    Ray ray;
    ray.origin = {x, y, 200.0};
    ray.direction = {0.0, 0.0, -1.0};
    int n = 0;
    double tMin = 0.0;
    RayHit hit;
    while (n < 10 && bvh.intersect(ray, tMin, 1e9, hit)) {
        ++n;
        tMin = hit.t + 1e-3;
        hit = RayHit{};
    }
    return n;
}

struct LayerCount {
    int rays = 0, zero = 0, multiple = 0;
};

/// Vertical rays on an irregular lattice over [x0, x1] x [y0, y1] (offsets avoid mesh edges).
LayerCount countLayers(const TriangleMesh& mesh, double x0, double x1, double y0, double y1) {
    const Bvh bvh(mesh);
    LayerCount c;
    for (double y = y0; y <= y1; y += 0.737)
        for (double x = x0; x <= x1; x += 0.391) {
            const int n = layersAt(bvh, x + 0.0123 * std::sin(7.0 * y), y);
            ++c.rays;
            c.zero += n == 0;
            c.multiple += n > 1;
        }
    return c;
}

/// Boundary edges whose midpoint lies in the box (|x| <= halfWidth, y0 <= y <= y1).
std::size_t boundaryEdgesIn(const TriangleMesh& mesh, double halfWidth, double y0, double y1) {
    const MeshBoundary b = meshBoundary(mesh.faces, mesh.vertices.size());
    std::size_t n = 0;
    for (const auto& loop : b.loops)
        for (std::size_t k = 0; k < loop.size(); ++k) {
            const Eigen::Vector3f m = 0.5f * (mesh.vertices[loop[k]] + mesh.vertices[loop[(k + 1) % loop.size()]]);
            n += std::abs(m.x()) <= halfWidth && m.y() >= y0 && m.y() <= y1;
        }
    return n;
}

void setWeights(QuadGrid& g, float w) {
    for (std::size_t i = 0; i < g.knotCount(); ++i)
        if (g.validity()[i]) g.weights()[i] = w;
}

std::pair<double, double> xRangeOfPart(const MergeResult& r, std::uint32_t part) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t v = 0; v < r.mesh.vertices.size(); ++v)
        if (r.part[v] == part) {
            lo = std::min(lo, double(r.mesh.vertices[v].x()));
            hi = std::max(hi, double(r.mesh.vertices[v].x()));
        }
    return {lo, hi};
}

std::vector<MergeInput> pair(QuadGrid a, QuadGrid b) {
    std::vector<MergeInput> in(2);
    in[0].grid = std::move(a);
    in[1].grid = std::move(b);
    return in;
}

// Inner edges of the two strips on the floor: sensor A reaches x = +12.9, sensor B x = -12.9.
const double kEdgeMm = kStandoffMm * std::tan(kFanHalfDeg * M_PI / 180.0) - kSensorXMm;

}  // namespace

TEST(MeshMerge, TwoSimulatedSensorsGiveOneLayerWithoutSeamHoles) {
    const SyntheticSurface object = bumpyObject();
    const MergeResult r = mergeMeshes(pair(sensorGrid(object, -kSensorXMm), sensorGrid(object, kSensorXMm)), MergeParams{});
    ASSERT_EQ(r.stop, MergeResult::Stop::Completed);
    ASSERT_EQ(r.parts.size(), 2u);
    // Equal weights: the earlier input keeps the whole overlap, the later one loses its copy of it.
    EXPECT_EQ(r.parts[0].duplicatesRemoved, 0u);
    EXPECT_GT(r.parts[1].duplicatesRemoved, 0u);
    EXPECT_GT(r.seamTriangles, 0u);
    // No duplicated surface: exactly one layer under every ray through the overlap band, and no ray
    // through a hole anywhere inside the union of the two strips.
    const LayerCount band = countLayers(r.mesh, -kEdgeMm - 3.0, kEdgeMm + 3.0, 2.0, 77.0);
    EXPECT_GT(band.rays, 5000);
    EXPECT_EQ(band.multiple, 0);
    EXPECT_EQ(band.zero, 0);
    const LayerCount all = countLayers(r.mesh, -85.0, 85.0, 2.0, 77.0);
    EXPECT_EQ(all.multiple, 0);
    EXPECT_EQ(all.zero, 0);
    // No hole at the seam: no open edge inside the band (away from the strips' ends in y).
    EXPECT_EQ(boundaryEdgesIn(r.mesh, kEdgeMm + 3.0, 1.0, 78.5), 0u);
    EXPECT_EQ(r.holes, 0u);
    // Part B kept only what part A does not cover.
    // (A's edge moves in to x = 11.5 mm where the bump lifts the surface by 8 mm.)
    EXPECT_GT(xRangeOfPart(r, 1).first, 10.0);
    EXPECT_NEAR(xRangeOfPart(r, 0).second, kEdgeMm, 1.0);
    // Bookkeeping.
    ASSERT_EQ(r.part.size(), r.mesh.vertices.size());
    ASSERT_EQ(r.weight.size(), r.mesh.vertices.size());
    ASSERT_EQ(r.synthetic.size(), r.mesh.vertices.size());
    EXPECT_EQ(r.mesh.faces.size(), r.parts[0].keptTriangles + r.parts[1].keptTriangles + r.seamTriangles);
    EXPECT_EQ(r.parts[0].keptTriangles, r.parts[0].gridTriangles);
}

TEST(MeshMerge, OverlapFractionMatchesTheSensorGeometry) {
    // On the floor plane, knot columns are equally spaced in fan angle: sensor A's knots with
    // x >= x0 are those with angle <= atan((-40 - x0) / 300), i.e. a fraction (that + 10) / 20.
    // The overlap reaches from B's edge (-12.9) to overlapDistanceMm beyond it.
    const SyntheticSurface floor = SyntheticSurface::plane({0, 0, 0}, {0, 0, 1});
    const MergeParams p;
    const MergeResult r = mergeMeshes(pair(sensorGrid(floor, -kSensorXMm), sensorGrid(floor, kSensorXMm)), p);
    auto fraction = [](double x0) {
        return (std::atan((-kSensorXMm - x0) / kStandoffMm) * 180.0 / M_PI + kFanHalfDeg) / (2.0 * kFanHalfDeg);
    };
    const double lo = fraction(-kEdgeMm), hi = fraction(-kEdgeMm - p.overlapDistanceMm);
    EXPECT_NEAR(lo, 0.2419, 1e-3);
    const double column = 1.0 / 255.0;
    for (int part = 0; part < 2; ++part) {
        EXPECT_GE(r.parts[std::size_t(part)].overlapFraction, lo - column) << part;
        EXPECT_LE(r.parts[std::size_t(part)].overlapFraction, hi + column) << part;
    }
    EXPECT_EQ(r.parts[1].duplicatesRemoved, r.parts[1].overlapKnots);
    EXPECT_EQ(countLayers(r.mesh, -80.0, 80.0, 2.0, 77.0).multiple, 0);
    EXPECT_EQ(boundaryEdgesIn(r.mesh, kEdgeMm + 3.0, 1.0, 78.5), 0u);
}

TEST(MeshMerge, KeepsTheBetterWeightedCopyWhateverTheOrder) {
    const SyntheticSurface object = bumpyObject();
    QuadGrid a = sensorGrid(object, -kSensorXMm), b = sensorGrid(object, kSensorXMm);
    setWeights(a, 0.4f);
    setWeights(b, 0.9f);
    for (bool bFirst : {false, true}) {
        const MergeResult r = bFirst ? mergeMeshes(pair(b, a), MergeParams{}) : mergeMeshes(pair(a, b), MergeParams{});
        const std::uint32_t ia = bFirst ? 1 : 0, ib = bFirst ? 0 : 1;
        EXPECT_EQ(r.parts[ib].duplicatesRemoved, 0u) << bFirst;
        EXPECT_GT(r.parts[ia].duplicatesRemoved, 1000u) << bFirst;
        // A's part stops where B's strip begins; B keeps its whole strip.
        EXPECT_LT(xRangeOfPart(r, ia).second, -10.0) << bFirst;
        EXPECT_NEAR(xRangeOfPart(r, ib).first, -kEdgeMm, 1.0) << bFirst;
        for (std::size_t v = 0; v < r.mesh.vertices.size(); ++v)
            ASSERT_FLOAT_EQ(r.weight[v], r.part[v] == ib ? 0.9f : 0.4f);
        const LayerCount band = countLayers(r.mesh, -kEdgeMm - 3.0, kEdgeMm + 3.0, 2.0, 77.0);
        EXPECT_EQ(band.multiple, 0) << bFirst;
        EXPECT_EQ(band.zero, 0) << bFirst;
        EXPECT_EQ(boundaryEdgesIn(r.mesh, kEdgeMm + 3.0, 1.0, 78.5), 0u) << bFirst;
    }
    // A tie goes to the earlier input.
    const MergeResult tie = mergeMeshes(pair(b, a), MergeParams{});
    EXPECT_EQ(tie.parts[0].duplicatesRemoved, 0u);
    EXPECT_GT(tie.parts[1].duplicatesRemoved, 0u);
}

TEST(MeshMerge, SingleInputIsItsGridTriangulation) {
    const QuadGrid g = sensorGrid(bumpyObject(), -kSensorXMm, 128, 60);
    std::vector<MergeInput> in(1);
    in[0].grid = g;
    const MergeResult r = mergeMeshes(in, MergeParams{});
    const auto tris = triangulateGrid(g);
    ASSERT_EQ(r.mesh.faces.size(), tris.size());
    EXPECT_EQ(r.seamTriangles, 0u);
    EXPECT_EQ(r.duplicatesRemoved(), 0u);
    EXPECT_EQ(r.parts[0].overlapKnots, 0u);
    for (std::size_t f = 0; f < tris.size(); ++f)
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t v = r.mesh.faces[f][std::size_t(c)];
            ASSERT_EQ(r.knot[v], tris[f][std::size_t(c)]);
            ASSERT_EQ(r.mesh.vertices[v], g.positions()[tris[f][std::size_t(c)]]);
            ASSERT_EQ(r.part[v], 0u);
            ASSERT_EQ(r.weight[v], g.weights()[tris[f][std::size_t(c)]]);
        }
    // The same grid stored in another frame with the pose back: the same mesh to float rounding.
    const Eigen::Isometry3d frame = testFrame();
    in[0].grid = movedGrid(g, frame);
    in[0].pose = frame.inverse();
    const MergeResult moved = mergeMeshes(in, MergeParams{});
    ASSERT_EQ(moved.mesh.vertices.size(), r.mesh.vertices.size());
    double worst = 0.0;
    for (std::size_t v = 0; v < r.mesh.vertices.size(); ++v)
        worst = std::max(worst, double((moved.mesh.vertices[v] - r.mesh.vertices[v]).norm()));
    EXPECT_LT(worst, 1e-4);
}

TEST(MeshMerge, PosesBringPartsIntoTheCommonFrame) {
    const SyntheticSurface object = bumpyObject();
    const Eigen::Isometry3d frame = testFrame();
    std::vector<MergeInput> in = pair(sensorGrid(object, -kSensorXMm), movedGrid(sensorGrid(object, kSensorXMm), frame));
    in[1].pose = frame.inverse();
    const MergeResult r = mergeMeshes(in, MergeParams{});
    EXPECT_GT(r.parts[1].duplicatesRemoved, 0u);
    const LayerCount band = countLayers(r.mesh, -kEdgeMm - 3.0, kEdgeMm + 3.0, 2.0, 77.0);
    EXPECT_EQ(band.multiple, 0);
    EXPECT_EQ(band.zero, 0);
    // Without the pose the parts do not meet: nothing is removed.
    in[1].pose = Eigen::Isometry3d::Identity();
    const MergeResult apart = mergeMeshes(in, MergeParams{});
    EXPECT_EQ(apart.duplicatesRemoved(), 0u);
    EXPECT_EQ(apart.seamTriangles, 0u);
}

TEST(MeshMerge, ClosesUncoveredGapsWithTheNurbsSurface) {
    // Sensor A's strip has two planted holes: one at x = -60 that only A sees, one at x = 0 inside the
    // overlap, which sensor B covers. B has none.
    const SyntheticSurface object = bumpyObject();
    std::vector<PlantedHole> holes(2);
    holes[0].centerMm = {-60.0, 40.0, object.heightAt(-60.0, 40.0)};
    holes[0].radiusMm = 3.0;
    holes[1].centerMm = {0.0, 30.0, object.heightAt(0.0, 30.0)};
    holes[1].radiusMm = 3.0;
    for (auto& h : holes) h.normal = {0.0, 0.0, 1.0};
    const auto in = pair(sensorGrid(object, -kSensorXMm, 256, 160, 0.5, holes), sensorGrid(object, kSensorXMm));
    const MergeResult plain = mergeMeshes(in, MergeParams{});
    MergeParams p;
    p.closeGapsWithNurbs = true;
    const MergeResult closed = mergeMeshes(in, p);
    ASSERT_FALSE(closed.parts[0].gapFitFailed) << closed.parts[0].gapFitMessage;
    EXPECT_GT(closed.parts[0].gapKnotsFilled, 20u);
    EXPECT_EQ(closed.parts[1].gapKnotsFilled, 0u);
    // Without gap closing the hole at x = -60 stays open; with it, it is closed by synthetic vertices
    // on the surface (the height field to 0.05 mm), all inside that hole: the covered one is left to B.
    EXPECT_EQ(plain.holes, 1u);
    EXPECT_EQ(closed.holes, 0u);
    EXPECT_GT(countLayers(plain.mesh, -64.0, -56.0, 36.0, 44.0).zero, 0);
    EXPECT_EQ(countLayers(closed.mesh, -64.0, -56.0, 36.0, 44.0).zero, 0);
    EXPECT_EQ(countLayers(closed.mesh, -4.0, 4.0, 26.0, 34.0).zero, 0);
    EXPECT_EQ(countLayers(closed.mesh, -4.0, 4.0, 26.0, 34.0).multiple, 0);
    std::size_t synthetic = 0;
    for (std::size_t v = 0; v < closed.mesh.vertices.size(); ++v) {
        if (!closed.synthetic[v]) continue;
        ++synthetic;
        const Eigen::Vector3d q = closed.mesh.vertices[v].cast<double>();
        EXPECT_LT(std::abs(q.z() - object.heightAt(q.x(), q.y())), 0.05) << q.transpose();
        EXPECT_LT((q.head<2>() - holes[0].centerMm.head<2>()).norm(), 3.6) << q.transpose();
        EXPECT_EQ(closed.weight[v], 0.0f);
        EXPECT_EQ(closed.part[v], 0u);
    }
    EXPECT_EQ(synthetic, closed.parts[0].gapKnotsFilled);
    for (std::uint8_t s : plain.synthetic) EXPECT_EQ(s, 0);
}

TEST(MeshMerge, MarksInterpolatedKnotsSynthetic) {
    QuadGrid g(3, 3);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) g.setKnot(r, c, Eigen::Vector3f(float(c), float(r), 0.0f), 1.0f);
    g.setGapId(1, 1, 0);  // the centre knot was filled by gap closing
    g.weights()[g.index(1, 1)] = 0.5f;
    std::vector<MergeInput> in(1);
    in[0].grid = g;
    MergeParams p;
    p.triangulation.shadowAngleDeg = 0.0;  // the rows carry no laser geometry
    const MergeResult r = mergeMeshes(in, p);
    std::size_t synthetic = 0;
    for (std::size_t v = 0; v < r.mesh.vertices.size(); ++v) {
        EXPECT_EQ(r.synthetic[v], r.knot[v] == g.index(1, 1) ? 1 : 0);
        synthetic += r.synthetic[v];
    }
    EXPECT_EQ(synthetic, 1u);
    EXPECT_EQ(r.mesh.faces.size(), 8u);
    EXPECT_EQ(r.boundaryEdges, 8u);
    EXPECT_EQ(r.holes, 0u);
}

TEST(MeshMerge, BadInputIsRejectedWithANamedReason) {
    const QuadGrid g = sensorGrid(bumpyObject(), -kSensorXMm, 64, 40);
    auto message = [](const std::vector<MergeInput>& in, const MergeParams& p) -> std::string {
        try {
            mergeMeshes(in, p);
        } catch (const InvalidArgument& e) {
            return e.what();
        }
        return "no exception";
    };
    EXPECT_NE(message({}, MergeParams{}).find("no input"), std::string::npos);

    std::vector<MergeInput> in(2);
    in[0].grid = g;
    in[1].grid = QuadGrid(4, 4);
    EXPECT_NE(message(in, MergeParams{}).find("input 1 (4 x 4 grid, 0 valid knots) has no triangle"), std::string::npos)
        << message(in, MergeParams{});

    in[1].grid = g;
    in[1].pose.linear() *= 2.0;
    EXPECT_NE(message(in, MergeParams{}).find("input 1: the pose is not a rigid motion"), std::string::npos);
    in[1].pose = Eigen::Isometry3d::Identity();
    in[1].pose.translation().x() = std::nan("");
    EXPECT_NE(message(in, MergeParams{}).find("non-finite"), std::string::npos);
    in[1].pose = Eigen::Isometry3d::Identity();

    // The same scan in metres next to one in mm.
    QuadGrid metres = g;
    for (auto& p : metres.positions()) p *= 0.001f;
    in[1].grid = metres;
    const std::string units = message(in, MergeParams{});
    EXPECT_NE(units.find("different units"), std::string::npos) << units;
    EXPECT_NE(units.find("inputs 1 and 0"), std::string::npos) << units;
    MergeParams noCheck;
    noCheck.maxScaleRatio = 0.0;
    EXPECT_EQ(mergeMeshes(in, noCheck).stop, MergeResult::Stop::Completed);
    in[1].grid = g;

    MergeParams p;
    p.overlapDistanceMm = 0.0;
    EXPECT_NE(message(in, p).find("overlapDistanceMm must be > 0, got 0"), std::string::npos);
    p = MergeParams{};
    p.normalAngleDeg = 120.0;
    EXPECT_NE(message(in, p).find("normalAngleDeg must be in (0, 90], got 120"), std::string::npos);
    p = MergeParams{};
    p.seamMaxGapMm = -1.0;
    EXPECT_NE(message(in, p).find("seamMaxGapMm"), std::string::npos);
    p = MergeParams{};
    p.maxScaleRatio = 0.5;
    EXPECT_NE(message(in, p).find("maxScaleRatio"), std::string::npos);
}

TEST(MeshMerge, CancelStopsWithAnEmptyResult) {
    const QuadGrid g = sensorGrid(bumpyObject(), -kSensorXMm, 64, 40);
    std::vector<MergeInput> in(2);
    in[0].grid = g;
    in[1].grid = g;
    CancelFlag cancel;
    cancel.cancel();
    const MergeResult r = mergeMeshes(in, MergeParams{}, &cancel);
    EXPECT_EQ(r.stop, MergeResult::Stop::Cancelled);
    EXPECT_STREQ(mergeStopName(r.stop), "cancelled");
    EXPECT_TRUE(r.mesh.faces.empty());
}

TEST(MeshBoundary, CountsLoopsHolesAndComponents) {
    // A 4 x 4 knot square (3 x 3 cells, 18 triangles) with the centre cell removed: one outer loop of 12
    // edges, one hole of 4 edges.
    std::vector<std::array<std::uint32_t, 3>> faces;
    for (std::uint32_t r = 0; r < 3; ++r)
        for (std::uint32_t c = 0; c < 3; ++c) {
            if (r == 1 && c == 1) continue;
            const std::uint32_t a = r * 4 + c;
            faces.push_back({a, a + 1, a + 5});
            faces.push_back({a, a + 5, a + 4});
        }
    MeshBoundary b = meshBoundary(faces, 16);
    EXPECT_EQ(b.boundaryEdges, 16u);
    EXPECT_EQ(b.loops.size(), 2u);
    EXPECT_EQ(b.components, 1u);
    EXPECT_EQ(b.holes, 1u);
    EXPECT_EQ(b.nonManifoldEdges, 0u);
    faces.push_back({20, 21, 22});  // a separate triangle: a second component, no hole
    b = meshBoundary(faces, 23);
    EXPECT_EQ(b.components, 2u);
    EXPECT_EQ(b.holes, 1u);
    EXPECT_THROW(meshBoundary(faces, 22), InvalidArgument);
}
