// quadscan-cli with exchange formats: register --method kdtree on XYZ/OBJ clouds, mesh refusing an
// unstructured cloud, export of a fitted surface to IGES/STEP (run as child processes).

#include "tests/common/CliRunner.h"

#include "core/common/Json.h"
#include "core/io/FileBytes.h"
#include "core/mesh/QuadGrid.h"
#include "core/nurbs/ControlNetApproximation.h"
#include "core/nurbs/LeastSquaresFit.h"
#include "core/nurbs/SurfaceJson.h"

#include "ExchangeTestUtil.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace qs {
namespace {

using exchangetest::tempPath;

using RunResult = test::CliRun;
using test::runCli;

/// A wavy, non-symmetric patch (mm) as "x y z" lines, optionally moved by t.
std::string patchXyz(const Eigen::Isometry3d& t, char sep) {
    std::ostringstream s;
    s.precision(9);
    s << "# synthetic patch\n";
    for (int r = 0; r < 60; ++r)
        for (int c = 0; c < 60; ++c) {
            const double x = c, y = r, z = 6.0 * std::sin(0.11 * x) * std::cos(0.07 * y) + 0.002 * x * y;
            const Eigen::Vector3d p = t * Eigen::Vector3d(x, y, z);
            s << p.x() << sep << p.y() << sep << p.z() << '\n';
        }
    return s.str();
}

TEST(ExchangeCli, RegisterKdtreeRecoversAKnownMotionBetweenXyzClouds) {
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    motion.linear() = Eigen::AngleAxisd(1.5 * M_PI / 180.0, Eigen::Vector3d(0.2, 0.3, 1).normalized()).toRotationMatrix();
    motion.translation() = Eigen::Vector3d(0.4, -0.3, 0.2);
    const std::string src = tempPath("src.csv"), tgt = tempPath("tgt.xyz");
    writeFileBytes(src, patchXyz(Eigen::Isometry3d::Identity(), ','));
    writeFileBytes(tgt, patchXyz(motion, ' '));
    const RunResult r = runCli("register " + src + " " + tgt + " --method kdtree --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_EQ(j.at("stop_reason").asString(), "converged");
    Eigen::Matrix4d m;
    for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 4; ++k) m(i, k) = j.at("transform")[std::size_t(i)][std::size_t(k)].asNumber();
    EXPECT_LE((m - motion.matrix()).cwiseAbs().maxCoeff(), 1e-5) << m;
    EXPECT_LT(j.at("rms").asNumber(), 1e-5);

    const RunResult grid = runCli("register " + src + " " + tgt);
    EXPECT_EQ(grid.exitCode, 2);
    EXPECT_NE(grid.err.find("is an unstructured XYZ/CSV"), std::string::npos) << grid.err;
    EXPECT_NE(grid.err.find("--method kdtree"), std::string::npos) << grid.err;

    const RunResult mesh = runCli("mesh " + src + " --out " + tempPath("m.ply"));
    EXPECT_EQ(mesh.exitCode, 1);
    EXPECT_NE(mesh.err.find("a XYZ/CSV (3600 points) is an unstructured cloud/mesh"), std::string::npos) << mesh.err;
}

TEST(ExchangeCli, ExportWritesIgesAndStepThatReadBackExactly) {
    QuadGrid g(30, 30);
    for (int r = 0; r < 30; ++r)
        for (int c = 0; c < 30; ++c) g.setKnot(r, c, Eigen::Vector3f(float(c), float(r), float(3 * std::sin(0.2 * c + 0.1 * r))));
    const std::string surf = tempPath("s.json");
    writeSurfaceFile(fitLeastSquares(g), surf);
    const RunResult igs = runCli("export " + surf + " --out " + tempPath("p.igs") + " --verify --json");
    ASSERT_EQ(igs.exitCode, 0) << igs.err;
    const Json ji = Json::parse(igs.out);
    EXPECT_EQ(ji.at("format").asString(), "IGES 5.3 entity 128");
    EXPECT_EQ(ji.at("zero_weight_poles").asInt(), 0);
    if (ji.at("opencascade").asString() != "none") {
        EXPECT_LE(ji.at("verify_max_deviation_mm").asNumber(), 1e-9);
        const RunResult stp = runCli("export " + surf + " --out " + tempPath("p.step") + " --verify --json");
        ASSERT_EQ(stp.exitCode, 0) << stp.err;
        EXPECT_LE(Json::parse(stp.out).at("verify_max_deviation_mm").asNumber(), 1e-9);
    }
    const RunResult ext = runCli("export " + surf + " --out " + tempPath("p.dxf"));
    EXPECT_EQ(ext.exitCode, 2);
    EXPECT_NE(ext.err.find("unknown CAD format '.dxf'"), std::string::npos) << ext.err;
    writeFileBytes(tempPath("bad.json"), "{\"format\": \"quadscan-surface\", \"version\": 1}");
    const RunResult bad = runCli("export " + tempPath("bad.json") + " --out " + tempPath("p.igs"));
    EXPECT_EQ(bad.exitCode, 1);
    EXPECT_NE(bad.err.find("bad.json"), std::string::npos) << bad.err;

    // A control-net surface of a grid with a hole has zero-weight poles: refused, then exported on request.
    for (int r = 10; r < 16; ++r)
        for (int c = 10; c < 18; ++c) g.invalidate(r, c);
    writeSurfaceFile(approximateControlNet(g), surf);
    const RunResult zero = runCli("export " + surf + " --out " + tempPath("z.igs"));
    EXPECT_EQ(zero.exitCode, 1);
    EXPECT_NE(zero.err.find("zero-weight (dummy) poles"), std::string::npos) << zero.err;
    EXPECT_NE(zero.err.find("--zero-weight"), std::string::npos) << zero.err;
    const RunResult ok = runCli("export " + surf + " --out " + tempPath("z.igs") + " --zero-weight 1e-6 --json");
    ASSERT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_GT(Json::parse(ok.out).at("zero_weight_poles").asInt(), 0);
}

}  // namespace
}  // namespace qs
