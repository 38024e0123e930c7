// quadscan-cli end to end: real files in, JSON and files out, exit codes and messages.

#include "tests/common/CliRunner.h"

#include "core/common/Json.h"
#include "core/io/MeshPly.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using qs::Json;
namespace fs = std::filesystem;

namespace {

using RunResult = qs::test::CliRun;
using qs::test::runCli;

std::string data(const std::string& rel) { return std::string(QS_TEST_DATA_DIR) + "/" + rel; }
std::string tmp(const std::string& name) { return (fs::path(testing::TempDir()) / name).string(); }

}  // namespace

TEST(Cli, MeshesTheStanfordBunnyRangeGridWithJsonReport) {
    const std::string out = tmp("bun000_mesh.ply");
    const RunResult r = runCli("mesh " + data("organized/stanford_bunny/bun000.ply") + " --out " + out + " --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_EQ(j.at("format").asString(), "range-grid PLY");
    EXPECT_EQ(j.at("rows").asInt(), 400);
    EXPECT_EQ(j.at("cols").asInt(), 512);
    EXPECT_EQ(j.at("valid_knots").asInt(), 40256);
    EXPECT_EQ(j.at("invalid_knots").asInt(), 400 * 512 - 40256);
    ASSERT_TRUE(j.at("gaps").isArray());
    for (const Json& g : j.at("gaps").asArray()) {
        EXPECT_GT(g.at("knots").asInt(), 0);
        EXPECT_GE(g.at("area_mm2").asNumber(), 0.0);
        EXPECT_EQ(g.at("centroid").size(), 3u);
        EXPECT_TRUE(g.at("closable").isBool());
    }
    EXPECT_GE(j.at("read_ms").asNumber(), 0.0);
    EXPECT_GE(j.at("time_ms").asNumber(), 0.0);
    // The mesh file: a vertex per knot, validity as reported.
    const qs::MeshPlyData mesh = qs::readMeshPly(out);
    EXPECT_EQ(mesh.grid.rows(), 400);
    EXPECT_EQ(mesh.grid.validCount(), 40256u);
}

TEST(Cli, MeshesTheOrganizedPcdAndFillsSmallGaps) {
    const RunResult plain = runCli("mesh " + data("organized/pcl/table_scene_mug_stereo_textured.pcd") + " --out " +
                                   tmp("mug.ply") + " --json");
    ASSERT_EQ(plain.exitCode, 0) << plain.err;
    const Json a = Json::parse(plain.out);
    EXPECT_EQ(a.at("valid_knots").asInt(), 209280);
    const RunResult filled = runCli("mesh " + data("organized/pcl/table_scene_mug_stereo_textured.pcd") + " --out " +
                                    tmp("mug_filled.stl") + " --fill-gaps 4 --gaps " + tmp("mug_gaps.json") + " --json");
    ASSERT_EQ(filled.exitCode, 0) << filled.err;
    const Json b = Json::parse(filled.out);
    EXPECT_GT(b.at("gaps_closed").asInt(), 0);
    EXPECT_GT(b.at("valid_knots").asInt(), 209280);
    EXPECT_EQ(b.at("valid_knots").asInt(), 209280 + b.at("knots_filled").asInt());
    const Json gapsFile = Json::parseFile(tmp("mug_gaps.json"));
    EXPECT_EQ(gapsFile.size(), b.at("gaps").size());
    EXPECT_GT(fs::file_size(tmp("mug_filled.stl")), 84u);
}

TEST(Cli, BadInputGivesAClearMessageAndNonZeroExit) {
    const RunResult missing = runCli("mesh /nonexistent/scan.ply --out " + tmp("x.ply"));
    EXPECT_EQ(missing.exitCode, 1);
    EXPECT_NE(missing.err.find("/nonexistent/scan.ply"), std::string::npos) << missing.err;

    const RunResult plainPly = runCli("mesh " + data("scans/ciclop_laser_plane_on_pattern.ply") + " --out " + tmp("x.ply"));
    EXPECT_EQ(plainPly.exitCode, 1);
    EXPECT_NE(plainPly.err.find("ciclop_laser_plane_on_pattern.ply"), std::string::npos) << plainPly.err;

    const RunResult badOpt = runCli("mesh " + data("organized/stanford_bunny/bun000.ply") + " --out " + tmp("x.ply") +
                                    " --smooth 2:5");
    EXPECT_EQ(badOpt.exitCode, 2);
    EXPECT_NE(badOpt.err.find("lambda must be in (0, 1)"), std::string::npos) << badOpt.err;

    const RunResult badExt = runCli("mesh " + data("organized/stanford_bunny/bun000.ply") + " --out " + tmp("x.xyz"));
    EXPECT_EQ(badExt.exitCode, 2);
    EXPECT_NE(badExt.err.find("unknown mesh format"), std::string::npos) << badExt.err;

    const RunResult unknown = runCli("frobnicate");
    EXPECT_EQ(unknown.exitCode, 2);
}

TEST(Cli, DemoWritesMeshGapsAndCurvature) {
    const std::string dir = tmp("qs_demo");
    fs::remove_all(dir);
    const RunResult r = runCli("demo --out " + dir + " --sensors 1 --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_EQ(j.at("state").asString(), "completed");
    for (const char* f : {"mesh.ply", "mesh.stl", "gaps.json", "curvature.json", "scan.ply", "summary.json"})
        EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
    // The demo object is a sphere of radius 50 mm: the mean curvature of the scanned cap is 1/r.
    const Json c = Json::parseFile((fs::path(dir) / "curvature.json").string());
    // The demo object is a sphere of radius 50 mm: K = 1/r^2 and |H| = 1/r on the scanned cap
    // (least-squares NURBS fit of a scan with 0.01 mm noise).
    EXPECT_NEAR(c.at("K").at("median").asNumber(), 1.0 / 2500.0, 0.03 / 2500.0);
    EXPECT_NEAR(std::abs(c.at("H").at("median").asNumber()), 0.02, 0.02 * 0.02);
    // Not only the median: K at (almost) every knot of the cap, from the automatic least-squares
    // net of this anisotropic 2048-column scan (a net that followed the noise gave +-90 %).
    const std::string mesh = (fs::path(dir) / "mesh.ply").string();
    const std::string curv = tmp("demo_curv.ply"), cc = tmp("demo_curv_cc.ply");
    const RunResult cr = runCli("curvature " + mesh + " --out " + curv + " --scalar-fields " + cc + " --json");
    ASSERT_EQ(cr.exitCode, 0) << cr.err;
    const qs::MeshPlyData cd = qs::readMeshPly(curv);
    const qs::MeshScalar* kScalar = cd.scalar("K");
    const qs::MeshScalar* kValid = cd.scalar("curvature_valid");
    ASSERT_TRUE(kScalar && kValid);
    std::vector<float> ks;
    for (std::size_t i = 0; i < kScalar->values.size(); ++i)
        if (kValid->values[i] > 0.5f && std::hypot(cd.grid.positions()[i].x(), cd.grid.positions()[i].y()) < 40.0f)
            ks.push_back(kScalar->values[i]);
    ASSERT_GT(ks.size(), 10000u);
    std::sort(ks.begin(), ks.end());
    EXPECT_NEAR(ks[ks.size() / 20], 1.0 / 2500.0, 0.15 / 2500.0);       // 5th percentile
    EXPECT_NEAR(ks[ks.size() * 19 / 20], 1.0 / 2500.0, 0.15 / 2500.0);  // 95th percentile
    // The mesh quadric with its automatic window (from the scan's noise) agrees on the sphere;
    // the 5 x 5 adjacent knots (--window-mm 0) do not on this dense scan.
    const Json mq = c.at("mesh_quadric");
    EXPECT_NEAR(mq.at("K").at("median").asNumber(), 1.0 / 2500.0, 0.05 / 2500.0);
    EXPECT_NEAR(std::abs(mq.at("H").at("median").asNumber()), 0.02, 0.01 * 0.02);
    EXPECT_GT(mq.at("noise_mm").asNumber(), 0.002);
    const RunResult qm = runCli("curvature " + mesh + " --out " + tmp("demo_curv_mesh.ply") + " --method mesh --json");
    ASSERT_EQ(qm.exitCode, 0) << qm.err;
    const Json qj = Json::parse(qm.out);
    EXPECT_NE(qj.at("source").asString().find("automatic window"), std::string::npos) << qj.at("source").asString();
    EXPECT_NEAR(qj.at("K").at("median").asNumber(), 1.0 / 2500.0, 0.05 / 2500.0);
    const RunResult q0 = runCli("curvature " + mesh + " --out " + tmp("demo_curv_mesh0.ply") + " --method mesh --window-mm 0 --json");
    ASSERT_EQ(q0.exitCode, 0) << q0.err;
    EXPECT_GT(std::abs(Json::parse(q0.out).at("K").at("median").asNumber() - 1.0 / 2500.0), 0.2 / 2500.0);
    const RunResult bad = runCli("curvature " + mesh + " --out " + tmp("demo_curv_bad.ply") + " --window-mm 2");
    EXPECT_NE(bad.exitCode, 0);
    EXPECT_NE(bad.err.find("--window-mm: only used with --method mesh"), std::string::npos) << bad.err;
    // The CloudCompare/MeshLab copy: valid knots only, the values as scalar_<name> fields.
    std::ifstream ccIn(cc, std::ios::binary);
    std::string header, line;
    while (std::getline(ccIn, line) && line != "end_header") header += line + "\n";
    EXPECT_NE(header.find("property float scalar_K"), std::string::npos) << header;
    EXPECT_NE(header.find("property float scalar_k2"), std::string::npos) << header;
    EXPECT_NE(header.find("element vertex " + std::to_string(cd.grid.validCount())), std::string::npos) << header;
    // The raw scan written by the demo meshes again through the CLI.
    const RunResult again = runCli("mesh " + (fs::path(dir) / "scan.ply").string() + " --out " + tmp("again.ply") + " --json");
    ASSERT_EQ(again.exitCode, 0) << again.err;
    EXPECT_EQ(Json::parse(again.out).at("format").asString(), "raw-scan PLY");
}

#include "core/io/QscanReader.h"

#include <csignal>
#include <random>
#include <thread>
#include <unistd.h>

TEST(Cli, KillDashNineMidScanThenResumeEqualsAnUninterruptedScan) {
    const std::string dir = tmp("qs_killed"), ref = tmp("qs_uninterrupted");
    fs::remove_all(dir);
    fs::remove_all(ref);
    const std::string journal = (fs::path(dir) / "journal.qscan").string();
    // A random moment: after a random number of journal bytes (about 5 to 60 scanlines).
    std::random_device rd;
    const std::uintmax_t killAt = std::uniform_int_distribution<std::uintmax_t>(30'000, 350'000)(rd);

    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        freopen("/dev/null", "w", stdout);
        freopen("/dev/null", "w", stderr);
        execl(QS_CLI_PATH, QS_CLI_PATH, "scan", "--out", dir.c_str(), "--sensors", "1", "--noise", "0", "--step", "1",
              "--json", static_cast<char*>(nullptr));
        _exit(127);
    }
    // Poll the journal size (no sleep): the scan writes it as it goes.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    std::error_code ec;
    while (std::chrono::steady_clock::now() < deadline) {
        if (fs::exists(journal, ec) && fs::file_size(journal, ec) >= killAt) break;
        std::this_thread::yield();
    }
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the scan finished before it could be killed";

    const qs::QscanReadResult before = qs::readQscan(journal);
    ASSERT_EQ(before.passes.size(), 1u);
    const std::size_t recorded = before.passes[0].lines.size();
    ASSERT_GT(recorded, 0u);

    const RunResult resumed = runCli("resume " + dir + " --sensors 1 --noise 0 --json");
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    const qs::QscanReadResult after = qs::readQscan(journal);
    ASSERT_EQ(after.passes.size(), 1u);
    const auto& lines = after.passes[0].lines;
    const Json summary = Json::parse(resumed.out);
    ASSERT_EQ(lines.size(), std::size_t(summary.at("scanlines_planned").asInt()));
    for (std::size_t i = 0; i < lines.size(); ++i) ASSERT_EQ(lines[i].id, std::int64_t(i)) << "line " << i;
    // Every line journaled before the kill is still there, unchanged, exactly once.
    for (std::size_t i = 0; i < recorded; ++i) {
        ASSERT_EQ(lines[i].points.size(), before.passes[0].lines[i].points.size());
        for (std::size_t k = 0; k < lines[i].points.size(); ++k)
            ASSERT_EQ(lines[i].points[k], before.passes[0].lines[i].points[k]);
    }

    const RunResult full = runCli("scan --out " + ref + " --sensors 1 --noise 0 --step 1 --json");
    ASSERT_EQ(full.exitCode, 0) << full.err;
    const qs::MeshPlyData a = qs::readMeshPly((fs::path(dir) / "mesh_pass0_sensor0.ply").string());
    const qs::MeshPlyData b = qs::readMeshPly((fs::path(ref) / "mesh_pass0_sensor0.ply").string());
    ASSERT_EQ(a.grid.rows(), b.grid.rows());
    ASSERT_EQ(a.grid.cols(), b.grid.cols());
    std::size_t differing = 0;
    double maxDiff = 0.0;
    for (std::size_t i = 0; i < a.grid.knotCount(); ++i) {
        if (a.grid.validity()[i] != b.grid.validity()[i]) {
            ++differing;
            continue;
        }
        if (a.grid.validity()[i])
            maxDiff = std::max(maxDiff, double((a.grid.positions()[i] - b.grid.positions()[i]).norm()));
    }
    // Settled stage positions agree to the in-position tolerance (2 um).
    EXPECT_LT(maxDiff, 0.005);
    EXPECT_LE(differing, a.grid.knotCount() / 10000) << "validity differs at " << differing << " knots";
}

TEST(Cli, ProcessReMeshesASessionFromItsJournal) {
    const std::string dir = tmp("qs_process");
    fs::remove_all(dir);
    const RunResult scan = runCli("scan --out " + dir + " --sensors 1 --noise 0 --step 2 --json");
    ASSERT_EQ(scan.exitCode, 0) << scan.err;
    const Json s = Json::parse(scan.out);
    const RunResult p = runCli("process " + dir + " --out " + dir + "/reprocessed --cols 512 --fill-gaps 50 --json");
    ASSERT_EQ(p.exitCode, 0) << p.err;
    const Json j = Json::parse(p.out);
    ASSERT_EQ(j.at("meshes").size(), 1u);
    EXPECT_EQ(j.at("scanlines").asInt(), s.at("scanlines").asInt());
    EXPECT_EQ(j.at("meshes")[0].at("rows").asInt(), s.at("meshes")[0].at("rows").asInt());
    EXPECT_EQ(j.at("meshes")[0].at("cols").asInt(), 512);
    const qs::MeshPlyData m = qs::readMeshPly(dir + "/reprocessed/mesh_pass0_sensor0.ply");
    EXPECT_EQ(m.grid.cols(), 512);
    EXPECT_EQ(runCli("process /nonexistent_session").exitCode, 1);
}

TEST(Cli, BadPlanOrDeviceFileStartsNothing) {
    const std::string dir = tmp("qs_badplan");
    fs::remove_all(dir);
    const std::string plan = tmp("bad_plan.json");
    { std::FILE* f = std::fopen(plan.c_str(), "w"); std::fputs("{\"passes\":[{\"step_mm\":0}]}", f); std::fclose(f); }
    const RunResult r = runCli("scan --plan " + plan + " --out " + dir);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("passes[0].step_mm: must be > 0, got 0"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(fs::path(dir) / "journal.qscan"));
    const std::string dev = tmp("bad_devices.json");
    { std::FILE* f = std::fopen(dev.c_str(), "w"); std::fputs("{\"stage\":{\"config\":\"s.json\"},\"sensors\":[{\"kind\":\"usb\",\"calibration\":\"c.json\"}]}", f); std::fclose(f); }
    const RunResult d = runCli("scan --devices " + dev + " --plan " + dir + "_none.json --out " + dir);
    EXPECT_EQ(d.exitCode, 1);
    const RunResult d2 = runCli("scan --devices " + dev + " --out " + dir);
    EXPECT_EQ(d2.exitCode, 1);
    EXPECT_NE(d2.err.find("sensors[0].kind: expected \"uvc\", \"v4l2\" or \"replay\", got \"usb\""), std::string::npos) << d2.err;
    EXPECT_FALSE(fs::exists(fs::path(dir) / "journal.qscan"));
}

#include <Eigen/Geometry>
#include <fstream>

namespace {
/// bun.conf pose of a scan (metres in the file, mm here): p_common = R^T p + t (SOURCES.md).
Eigen::Isometry3d bunnyPose(double tx, double ty, double tz, double qx, double qy, double qz, double qw) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix().transpose();
    t.translation() = 1000.0 * Eigen::Vector3d(tx, ty, tz);
    return t;
}
}  // namespace

TEST(Cli, RegisterAlignsTheBunnyScansFromAPerturbedStart) {
    // bun045 -> bun000 (bun000 is the identity in bun.conf).
    const Eigen::Isometry3d truth =
        bunnyPose(-0.0520211, -0.000383981, -0.0109223, 0.00548449, -0.294635, -0.0038555, 0.955586);
    Eigen::Isometry3d init = truth;
    init.prerotate(Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d(0.3, 1.0, 0.2).normalized()));
    init.pretranslate(Eigen::Vector3d(2.0, -1.5, 1.0));
    const std::string initFile = tmp("bun_init.txt"), outFile = tmp("bun_out.txt");
    {
        std::ofstream f(initFile);
        const Eigen::Matrix4d m = init.matrix();
        for (int r = 0; r < 4; ++r) f << m(r, 0) << ' ' << m(r, 1) << ' ' << m(r, 2) << ' ' << m(r, 3) << '\n';
    }
    const RunResult r = runCli("register " + data("organized/stanford_bunny/bun045.ply") + " " +
                               data("organized/stanford_bunny/bun000.ply") + " --init " + initFile + " --out " +
                               outFile + " --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_EQ(j.at("stop_reason").asString(), "converged");
    Eigen::Matrix4d got;
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) got(a, b) = j.at("transform")[std::size_t(a)][std::size_t(b)].asNumber();
    const Eigen::Isometry3d err = Eigen::Isometry3d(got) * truth.inverse();
    EXPECT_LT(Eigen::AngleAxisd(err.linear()).angle() * 180.0 / M_PI, 0.5);
    EXPECT_LT((got.block<3, 1>(0, 3) - truth.translation()).norm(), 1.0);
    EXPECT_TRUE(fs::exists(outFile));
    // A malformed initial matrix is named with its file.
    { std::ofstream f(initFile); f << "1 0 0\n"; }
    const RunResult bad = runCli("register " + data("organized/stanford_bunny/bun045.ply") + " " +
                                 data("organized/stanford_bunny/bun000.ply") + " --init " + initFile);
    EXPECT_NE(bad.exitCode, 0);
    EXPECT_NE(bad.err.find("bun_init.txt"), std::string::npos) << bad.err;
}

TEST(Cli, MeshWithPreprocessingRunsTheChainAndRejectsUnknownSteps) {
    const RunResult r = runCli("mesh " + data("organized/stanford_bunny/bun000.ply") + " --out " + tmp("pre.ply") +
                               " --preprocess outliers,smooth=0.05 --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_GT(Json::parse(r.out).at("valid_knots").asInt(), 20000);
    const RunResult bad = runCli("mesh " + data("organized/stanford_bunny/bun000.ply") + " --out " + tmp("pre.ply") +
                                 " --preprocess sharpen");
    EXPECT_EQ(bad.exitCode, 2);
    EXPECT_NE(bad.err.find("sharpen"), std::string::npos) << bad.err;
}

namespace {

/// A binary STL of an axis-aligned box sx x sy x sz mm (12 triangles, outward winding).
void writeBoxStl(const std::string& path, float sx, float sy, float sz) {
    const float v[8][3] = {{0, 0, 0}, {0, 0, sz}, {0, sy, 0}, {0, sy, sz}, {sx, 0, 0}, {sx, 0, sz}, {sx, sy, 0}, {sx, sy, sz}};
    const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    std::ofstream f(path, std::ios::binary);
    char header[80] = "box";
    f.write(header, 80);
    const std::uint32_t n = 12;
    f.write(reinterpret_cast<const char*>(&n), 4);
    for (const auto& qq : q)
        for (const std::array<int, 3>& t : {std::array<int, 3>{qq[0], qq[1], qq[2]}, std::array<int, 3>{qq[0], qq[2], qq[3]}}) {
            const float normal[3] = {0, 0, 0};
            f.write(reinterpret_cast<const char*>(normal), 12);
            for (int k : t) f.write(reinterpret_cast<const char*>(v[k]), 12);
            f.write("\0\0", 2);
        }
}

}  // namespace

TEST(Cli, ObjectsUnlikeOurSamplesGiveClearOutcomes) {
    // A 0.01 mm part: the scan completes, too few knots for the surface fit. The demo failed
    // with "grid parameterisation: no two valid neighbouring knots along the rows (u)" and
    // wrote no mesh; now it writes the scan and the mesh and says why there is no curvature.
    const std::string tiny = tmp("tiny_box.stl");
    writeBoxStl(tiny, 0.01f, 0.01f, 0.01f);
    const std::string out = tmp("demo_tiny");
    fs::remove_all(out);
    const RunResult t = runCli("demo --object " + tiny + " --sensors 1 --step 2 --out " + out);
    EXPECT_EQ(t.exitCode, 0) << t.err;
    EXPECT_NE(t.err.find("no curvature"), std::string::npos) << t.err;
    EXPECT_NE(t.err.find("try a smaller --step or a larger object"), std::string::npos) << t.err;
    EXPECT_TRUE(fs::exists(fs::path(out) / "mesh.ply"));
    EXPECT_TRUE(fs::exists(fs::path(out) / "scan.ply"));
    const Json curv = Json::parseFile((fs::path(out) / "curvature.json").string());
    EXPECT_TRUE(curv.find("skipped") != nullptr);

    // A 1e5 mm part: refused before anything moves (it faulted at the first move after homing).
    const std::string huge = tmp("huge_box.stl");
    writeBoxStl(huge, 1e5f, 1e5f, 1e5f);
    const RunResult h = runCli("demo --object " + huge + " --sensors 1 --step 50 --out " + tmp("demo_huge"));
    EXPECT_EQ(h.exitCode, 1);
    EXPECT_NE(h.err.find("is outside the travel of axis X [-400, 400] mm"), std::string::npos) << h.err;
    EXPECT_EQ(h.err.find("session homing"), std::string::npos) << h.err;

    // A mesh file without triangles names the file.
    const std::string points = tmp("points_only.obj");
    std::ofstream(points) << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    const RunResult p = runCli("demo --object " + points + " --sensors 1 --out " + tmp("demo_points"));
    EXPECT_EQ(p.exitCode, 1);
    EXPECT_NE(p.err.find("points_only.obj has no triangles (3 vertices)"), std::string::npos) << p.err;

    // A plan that sweeps past the part: no point at all, a completed scan (exit 0, no crash:
    // the CLI's observer was destroyed while the session still called it, 3 runs in 4 aborted)
    // and a warning that says what to check.
    const std::string plan = tmp("plan_off.json");
    std::ofstream(plan) << R"({"format": "quadscan scan plan", "version": 1, "name": "off", "passes": [{"name": "off",
        "rotation_deg": 0, "sweep_axis": "X", "start_mm": 250, "end_mm": 290, "mode": "step_and_shoot", "step_mm": 4,
        "sensors": [0]}]})";
    for (int run = 0; run < 3; ++run) {
        const std::string dir = tmp("scan_off");
        fs::remove_all(dir);
        const RunResult s = runCli("scan --object " + tiny + " --plan " + plan + " --sensors 1 --out " + dir);
        EXPECT_EQ(s.exitCode, 0) << s.err;
        EXPECT_NE(s.err.find("no point was recorded: the part is outside the sensors' field of view"), std::string::npos)
            << s.err;
    }
}
