// Real organized range grids (Stanford bunny, PCL clouds; tests/data/SOURCES.md) mesh without
// error and keep exactly the input's valid cells as valid knots.
#include "core/io/InputLoader.h"
#include "core/mesh/GridTriangulation.h"
#include "core/mesh/MeshPass.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace qs;

namespace {

struct Expected {
    const char* file;
    int rows;
    int cols;
    std::size_t valid;
    bool viewpointIsCamera = true;  ///< the rows' origin is the camera (PCD VIEWPOINT)
};

std::size_t finiteCells(const ScanPass& pass) {
    std::size_t n = 0;
    for (const auto& l : pass.lines)
        for (const auto& p : l.points) n += std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) ? 1 : 0;
    return n;
}

void checkOrganized(const Expected& e) {
    SCOPED_TRACE(e.file);
    const LoadedInput in = loadAnyInput(std::string(QS_TEST_DATA_DIR) + "/" + e.file);
    ASSERT_EQ(in.passes.size(), 1u);
    const ScanPass& pass = in.passes[0];
    ASSERT_TRUE(pass.isOrganized());
    ASSERT_EQ(pass.gridCols, e.cols);
    ASSERT_EQ(int(pass.lines.size()), e.rows);
    EXPECT_EQ(finiteCells(pass), e.valid);

    MesherParams params;
    params.fillGapsMaxKnots = 0;
    const MeshResult r = meshPass(pass, params);
    EXPECT_EQ(r.stop, MeshResult::Stop::Completed);
    ASSERT_EQ(r.grid.rows(), e.rows);
    ASSERT_EQ(r.grid.cols(), e.cols);
    EXPECT_EQ(r.grid.validCount(), e.valid);
    // Knots are the input cells, unchanged.
    for (int row = 0; row < r.grid.rows(); row += 7)
        for (int c = 0; c < r.grid.cols(); c += 5)
            if (r.grid.valid(row, c)) {
                ASSERT_EQ(r.grid.position(row, c), pass.lines[std::size_t(row)].points[std::size_t(c)]);
            }
    // Every reported gap is interior and its knots are invalid; the faces use valid knots.
    std::size_t gapKnots = 0;
    for (const Gap& g : r.gaps) {
        EXPECT_GT(g.rowMin, 0);
        EXPECT_LT(g.rowMax, e.rows - 1);
        EXPECT_GT(g.colMin, 0);
        EXPECT_LT(g.colMax, e.cols - 1);
        EXPECT_GE(g.areaMm2, 0.0);
        gapKnots += g.knots;
    }
    EXPECT_LE(gapKnots, r.grid.knotCount() - r.grid.validCount());
    for (const auto& q : r.quads)
        for (const auto k : q) ASSERT_TRUE(r.grid.validity()[k]);
    const auto tris = triangulateGrid(r.grid);
    for (const auto& t : tris)
        for (const auto k : t) ASSERT_TRUE(r.grid.validity()[k]);
    EXPECT_GT(tris.size(), r.quads.size());  // two per quad, minus shadowed, plus partial cells
    // Face orientation: the PCD clouds are in the camera frame with the VIEWPOINT as the rows'
    // origin, and every triangle faces it. The Stanford range grids carry no viewpoint; the reader
    // puts one far along +z (the Cyberware scanner's side): >= 99.5 % of the triangles face it and
    // have a normal with z > 0 (the rest are edge-on at silhouettes), see docs/mesher.md.
    std::size_t facing = 0, zUp = 0;
    for (const auto& t : tris) {
        const Eigen::Vector3d a = r.grid.positions()[t[0]].cast<double>();
        const Eigen::Vector3d n = (r.grid.positions()[t[1]].cast<double>() - a).cross(r.grid.positions()[t[2]].cast<double>() - a);
        const Eigen::Vector3d view = r.grid.rowInfo(int(t[0] / std::uint32_t(e.cols))).laserOrigin;
        facing += n.dot(view - a) > 0.0 ? 1 : 0;
        zUp += n.z() > 0.0 ? 1 : 0;
    }
    if (e.viewpointIsCamera) {
        EXPECT_EQ(facing, tris.size());
    } else {
        EXPECT_GE(double(facing), 0.995 * double(tris.size()));
        EXPECT_GE(double(zUp), 0.995 * double(tris.size()));
    }
}

}  // namespace

TEST(RealData, StanfordBunny000) { checkOrganized({"organized/stanford_bunny/bun000.ply", 400, 512, 40256, false}); }
TEST(RealData, StanfordBunny045) { checkOrganized({"organized/stanford_bunny/bun045.ply", 400, 512, 40097, false}); }
TEST(RealData, StanfordBunny090) { checkOrganized({"organized/stanford_bunny/bun090.ply", 400, 512, 30379, false}); }
TEST(RealData, PclTableSceneMug) {
    checkOrganized({"organized/pcl/table_scene_mug_stereo_textured.pcd", 480, 640, 209280});
}
TEST(RealData, PclPairwiseCaptures) {
    checkOrganized({"organized/pcl/pairwise_capture0001.pcd", 480, 640, 249647});
    checkOrganized({"organized/pcl/pairwise_capture0002.pcd", 480, 640, 249931});
}
TEST(RealData, PclDerivedAscii) {
    checkOrganized({"organized/pcl/derived/table_scene_mug_160x120_ascii.pcd", 120, 160, 13085});
}
