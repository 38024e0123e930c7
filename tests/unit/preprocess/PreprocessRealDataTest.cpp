// Scanline pre-processing on real scans: the Ciclop laser-plane scan (points on a known plane)
// and the rows of the Stanford bunny range grids.
#include "core/preprocess/ScanlinePreprocess.h"

#include "core/io/InputLoader.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

namespace qs {
namespace {

/// The Ciclop file is a vertex-only PLY of the laser line on a flat pattern in acquisition
/// order: ~340 points per line, and consecutive lines are > 3 mm apart (the median point
/// spacing is 0.19 mm). A new scanline starts wherever consecutive points are > 3 mm apart.
std::vector<Scanline> ciclopLines(const Eigen::Vector3d& n, double d) {
    // A plain point-cloud PLY (no scanline element), so read it here: binary little endian,
    // x y z float + red green blue uchar per vertex.
    const std::string path = std::string(QS_TEST_DATA_DIR) + "/scans/ciclop_laser_plane_on_pattern.ply";
    std::ifstream f(path, std::ios::binary);
    EXPECT_TRUE(f.good()) << path;
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const std::size_t h = bytes.find("end_header\n");
    const std::size_t v = bytes.find("element vertex ");
    EXPECT_NE(h, std::string::npos);
    EXPECT_NE(bytes.find("binary_little_endian"), std::string::npos);
    const std::size_t count = std::size_t(std::stoul(bytes.substr(v + 15, 16)));
    EXPECT_GE(bytes.size(), h + 11 + count * 15);
    std::vector<Eigen::Vector3f> all(count);
    for (std::size_t i = 0; i < count && h + 11 + (i + 1) * 15 <= bytes.size(); ++i)
        std::memcpy(all[i].data(), bytes.data() + h + 11 + i * 15, 12);
    std::vector<Scanline> lines;
    for (std::size_t i = 0; i < all.size(); ++i) {
        if (lines.empty() || (all[i] - all[i - 1]).norm() > 3.0f) {
            Scanline l;
            l.id = std::int64_t(lines.size());
            l.planeNormal = n;
            l.laserOrigin = n * d;  // camera frame: the laser plane's foot point from the camera
            l.fanDirection = (Eigen::Vector3d(0, 1, 0) - n * n.y()).normalized().cross(n);
            lines.push_back(l);
        }
        lines.back().points.push_back(all[i]);
    }
    return lines;
}

TEST(PreprocessRealData, CiclopPlaneLinesSmoothedAndResampled) {
    const Eigen::Vector3d n = Eigen::Vector3d(0.85111, -0.00123, 0.52499).normalized();
    const double d = 159.527;
    const auto lines = ciclopLines(n, d);
    ASSERT_GE(lines.size(), 15u);
    PreprocessParams pp;
    pp.weights.enabled = pp.outliers.enabled = pp.smoothing.enabled = pp.resample.enabled = true;
    pp.weights.cameraPositionMm = Eigen::Vector3d::Zero();  // Horus points are in the camera frame
    pp.smoothing.toleranceMm = 0.3;
    pp.resample.maxDeviationMm = 0.3;
    pp.resample.spacing = 0.2;
    double inSq = 0, outSq = 0;
    std::size_t inN = 0, outN = 0, longLines = 0;
    for (const auto& l : lines) {
        for (const auto& p : l.points) { inSq += std::pow(n.dot(p.cast<double>()) - d, 2); ++inN; }
        if (l.points.size() < 50) continue;  // short fragments at the pattern border
        ++longLines;
        const PreprocessResult r = preprocessScanline(l, pp);
        EXPECT_LE(r.maxDisplacementMm, 0.3 + 1e-9);
        if (r.fitStop == ResampleStop::Converged) {
            EXPECT_LE(r.maxFitDeviationMm, 0.3);
        }
        ASSERT_EQ(r.line.quality.size(), r.line.points.size());
        for (std::size_t i = 0; i < r.line.points.size(); ++i) {
            outSq += std::pow(n.dot(r.line.points[i].cast<double>()) - d, 2);
            ++outN;
            EXPECT_GT(r.line.quality[i], 0.0f);
            EXPECT_LE(r.line.quality[i], 1.0f);
        }
    }
    const double inRms = std::sqrt(inSq / double(inN)), outRms = std::sqrt(outSq / double(outN));
    std::printf("[ info ] ciclop: %zu lines (%zu long), plane rms %.4f -> %.4f mm, %zu -> %zu points\n", lines.size(),
                longLines, inRms, outRms, inN, outN);
    EXPECT_NEAR(inRms, 0.088, 0.01);  // the file's documented fit
    EXPECT_LT(outRms, inRms);
}

TEST(PreprocessRealData, BunnyRowsAsScanlines) {
    for (const char* f : {"bun000.ply", "bun045.ply"}) {
        LoadedInput in = loadAnyInput(std::string(QS_TEST_DATA_DIR) + "/organized/stanford_bunny/" + f);
        ASSERT_EQ(in.passes.size(), 1u);
        ScanPass& pass = in.passes[0];
        ASSERT_TRUE(pass.isOrganized());
        std::size_t finite = 0;
        for (const auto& l : pass.lines)
            for (const auto& p : l.points) finite += p.allFinite() ? 1 : 0;
        const std::size_t cells = pass.pointCount();
        PreprocessParams pp;
        pp.weights.enabled = pp.outliers.enabled = pp.smoothing.enabled = pp.resample.enabled = true;
        pp.smoothing.toleranceMm = 0.2;
        pp.resample.maxDeviationMm = 0.1;
        const PassPreprocessResult r = preprocessPass(pass, pp);
        std::printf("[ info ] %s: %zu cells, %zu finite, %zu isolated, %zu spikes removed, max move %.3f mm, max dev %.3f mm, %zu out, fit converged on %zu of %zu lines\n",
                    f, cells, finite, r.removedIsolated, r.removedSpikes, r.maxDisplacementMm, r.maxFitDeviationMm,
                    r.outputPoints, r.linesConverged, r.linesConverged + r.linesNotConverged);
        EXPECT_EQ(r.removedNotFinite, cells - finite);
        EXPECT_LT(r.removedIsolated + r.removedSpikes, finite / 50);  // a few per cent at most
        EXPECT_LE(r.maxDisplacementMm, 0.2 + 1e-9);
        EXPECT_LE(r.linesConverged + r.linesNotConverged, pass.lines.size());
        EXPECT_LE(r.linesNotConverged, pass.lines.size() / 100);  // passed through unchanged
        EXPECT_LE(r.maxFitDeviationMm, 0.1);
        // The pass stays organized: one point per cell, removed points are NaN cells (weight 0).
        const int cols = pass.gridCols;
        ASSERT_TRUE(pass.isOrganized());
        std::size_t outFinite = 0;
        for (const auto& l : pass.lines) {
            ASSERT_EQ(l.points.size(), std::size_t(cols));
            ASSERT_EQ(l.quality.size(), l.points.size());
            for (std::size_t i = 0; i < l.points.size(); ++i) {
                ASSERT_GE(l.quality[i], 0.0f);
                ASSERT_LE(l.quality[i], 1.0f);
                if (l.points[i].allFinite()) ++outFinite;
                else ASSERT_EQ(l.quality[i], 0.0f);
            }
        }
        EXPECT_EQ(outFinite, r.outputPoints);
        EXPECT_EQ(outFinite, finite - r.removedIsolated - r.removedSpikes);
    }
}

}  // namespace
}  // namespace qs
