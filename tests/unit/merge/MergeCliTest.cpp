// quadscan-cli merge end to end: two simulated sensors' meshes in, merged PLY/STL/OBJ and JSON out;
// transforms, --register, and bad input.

#include "tests/common/CliRunner.h"

#include "MergeTestScenes.h"

#include "core/common/Json.h"
#include "core/io/MeshPly.h"
#include "core/scene/TriangleMeshIo.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <string>

using namespace qs;
using namespace qs::test;
namespace fs = std::filesystem;

namespace {

using RunResult = test::CliRun;

std::string tmp(const std::string& name) { return (fs::path(testing::TempDir()) / name).string(); }

void writeMatrix(const std::string& path, const Eigen::Matrix4d& m) {
    std::ofstream f(path);
    f << std::setprecision(17);
    for (int r = 0; r < 4; ++r) f << m(r, 0) << ' ' << m(r, 1) << ' ' << m(r, 2) << ' ' << m(r, 3) << '\n';
}

/// The two sensors' meshes as mesh PLY files: A in the common frame, B in its own frame `frame`
/// (so its pose is frame^-1). Written once per test binary.
struct Files {
    std::string a, b, bLocal, poseA, poseB;
};
const Files& files() {
    static const Files f = [] {
        Files out{tmp("merge_a.ply"), tmp("merge_b.ply"), tmp("merge_b_local.ply"), tmp("merge_pose_a.txt"),
                  tmp("merge_pose_b.txt")};
        const SyntheticSurface object = bumpyObject();
        const QuadGrid a = sensorGrid(object, -kSensorXMm), b = sensorGrid(object, kSensorXMm);
        writeMeshPly(a, out.a);
        writeMeshPly(b, out.b);
        writeMeshPly(movedGrid(b, testFrame()), out.bLocal);
        writeMatrix(out.poseA, Eigen::Matrix4d::Identity());
        writeMatrix(out.poseB, testFrame().inverse().matrix());
        return out;
    }();
    return f;
}

}  // namespace

TEST(MergeCli, MergesTwoSensorsIntoOnePlyWithScalars) {
    const Files& f = files();
    const std::string out = tmp("merged.ply");
    const RunResult r = runCli("merge " + f.a + " " + f.b + " --out " + out + " --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_EQ(j.at("parts").asInt(), 2);
    EXPECT_EQ(j.at("stop_reason").asString(), "completed");
    EXPECT_GT(j.at("duplicates_removed").asInt(), 0);
    EXPECT_GT(j.at("seam_triangles").asInt(), 0);
    EXPECT_EQ(j.at("holes_left").asInt(), 0);
    EXPECT_EQ(j.at("synthetic_vertices").asInt(), 0);
    EXPECT_GE(j.at("time_ms").asNumber(), 0.0);
    EXPECT_GE(j.at("cpu_ms").asNumber(), 0.0);
    ASSERT_EQ(j.at("part_stats").size(), 2u);
    EXPECT_EQ(j.at("part_stats")[0].at("duplicates_removed").asInt(), 0);
    EXPECT_NEAR(j.at("part_stats")[1].at("overlap_fraction").asNumber(), 0.24, 0.03);
    // The file: the reported counts, and the scalar fields in the header.
    const TriangleMesh mesh = loadMeshPly(out);
    EXPECT_EQ(std::int64_t(mesh.vertices.size()), j.at("vertices").asInt());
    EXPECT_EQ(std::int64_t(mesh.faces.size()), j.at("triangles").asInt());
    std::ifstream in(out, std::ios::binary);
    std::string header(400, '\0');
    in.read(&header[0], 400);
    EXPECT_NE(header.find("property uchar part\nproperty float weight\nproperty uchar synthetic\n"), std::string::npos);
    EXPECT_NE(header.find("property list uchar int vertex_indices"), std::string::npos);
}

TEST(MergeCli, TransformsAndRegisterBringALocalFrameScanIn) {
    const Files& f = files();
    const RunResult ref = runCli("merge " + f.a + " " + f.b + " --out " + tmp("ref.obj") + " --json");
    ASSERT_EQ(ref.exitCode, 0) << ref.err;
    const Json jr = Json::parse(ref.out);
    // B stored in its own frame with the exact pose: the same merge (to float rounding).
    const RunResult posed =
        runCli("merge " + f.a + " " + f.bLocal + " --out " + tmp("posed.stl") + " --transforms " + f.poseA + "," + f.poseB + " --json");
    ASSERT_EQ(posed.exitCode, 0) << posed.err;
    const Json jp = Json::parse(posed.out);
    EXPECT_NEAR(double(jp.at("duplicates_removed").asInt()), double(jr.at("duplicates_removed").asInt()),
                0.01 * double(jr.at("duplicates_removed").asInt()));
    EXPECT_EQ(jp.at("holes_left").asInt(), 0);
    EXPECT_EQ(loadMeshStl(tmp("posed.stl")).faces.size(), std::size_t(jp.at("triangles").asInt()));
    // A pose 0.5 deg and 0.4 mm off, corrected by --register.
    Eigen::Isometry3d off = Eigen::Isometry3d::Identity();
    off.linear() = Eigen::AngleAxisd(0.5 * M_PI / 180.0, Eigen::Vector3d(0.2, 1.0, 0.3).normalized()).toRotationMatrix();
    off.translation() = Eigen::Vector3d(0.3, -0.2, 0.15);
    const std::string poseOff = tmp("merge_pose_b_off.txt");
    writeMatrix(poseOff, (off * testFrame().inverse()).matrix());
    const RunResult reg = runCli("merge " + f.a + " " + f.bLocal + " --out " + tmp("reg.ply") + " --transforms " + f.poseA +
                                 "," + poseOff + " --register --json");
    ASSERT_EQ(reg.exitCode, 0) << reg.err;
    const Json jg = Json::parse(reg.out);
    ASSERT_EQ(jg.at("registration").size(), 1u);
    EXPECT_EQ(jg.at("registration")[0].at("stop_reason").asString(), "converged");
    EXPECT_LT(jg.at("registration")[0].at("rms").asNumber(), 0.01);
    EXPECT_NEAR(double(jg.at("duplicates_removed").asInt()), double(jr.at("duplicates_removed").asInt()),
                0.02 * double(jr.at("duplicates_removed").asInt()));
    EXPECT_EQ(jg.at("holes_left").asInt(), 0);
}

TEST(MergeCli, BadInputGivesAClearMessage) {
    const Files& f = files();
    const RunResult missing = runCli("merge " + f.a + " /nonexistent/b.ply --out " + tmp("x.ply"));
    EXPECT_EQ(missing.exitCode, 1);
    EXPECT_NE(missing.err.find("/nonexistent/b.ply"), std::string::npos) << missing.err;

    const RunResult none = runCli("merge --out " + tmp("x.ply"));
    EXPECT_EQ(none.exitCode, 2);
    EXPECT_NE(none.err.find("at least one INPUT"), std::string::npos) << none.err;

    const RunResult ext = runCli("merge " + f.a + " --out " + tmp("x.xyz"));
    EXPECT_EQ(ext.exitCode, 2);
    EXPECT_NE(ext.err.find("unknown mesh format"), std::string::npos) << ext.err;

    const RunResult count = runCli("merge " + f.a + " " + f.b + " --out " + tmp("x.ply") + " --transforms " + f.poseA);
    EXPECT_EQ(count.exitCode, 2);
    EXPECT_NE(count.err.find("1 file(s) for 2 inputs"), std::string::npos) << count.err;

    Eigen::Matrix4d scaled = Eigen::Matrix4d::Identity();
    scaled.topLeftCorner<3, 3>() *= 1.5;
    const std::string bad = tmp("merge_scaled.txt");
    writeMatrix(bad, scaled);
    const RunResult rigid = runCli("merge " + f.a + " " + f.b + " --out " + tmp("x.ply") + " --transforms " + f.poseA + "," + bad);
    EXPECT_EQ(rigid.exitCode, 1);
    EXPECT_NE(rigid.err.find("merge_scaled.txt"), std::string::npos) << rigid.err;
    EXPECT_NE(rigid.err.find("not a rotation"), std::string::npos) << rigid.err;

    // B written in metres next to A in mm.
    QuadGrid metres = sensorGrid(bumpyObject(), kSensorXMm, 128, 80);
    for (auto& p : metres.positions()) p *= 0.001f;
    const std::string m = tmp("merge_b_metres.ply");
    writeMeshPly(metres, m);
    const RunResult units = runCli("merge " + f.a + " " + m + " --out " + tmp("x.ply"));
    EXPECT_EQ(units.exitCode, 1);
    EXPECT_NE(units.err.find("different units"), std::string::npos) << units.err;

    QuadGrid empty(4, 4);
    const std::string e = tmp("merge_empty.ply");
    writeMeshPly(empty, e);
    const RunResult emptyRun = runCli("merge " + f.a + " " + e + " --out " + tmp("x.ply"));
    EXPECT_EQ(emptyRun.exitCode, 1);
    EXPECT_NE(emptyRun.err.find("merge_empty.ply"), std::string::npos) << emptyRun.err;
    EXPECT_NE(emptyRun.err.find("no valid point"), std::string::npos) << emptyRun.err;
}
