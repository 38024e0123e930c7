#include "core/io/InputLoader.h"

#include "core/common/Json.h"
#include "core/io/FileBytes.h"
#include "core/io/Pcd.h"
#include "core/io/QscanReader.h"
#include "core/io/QscanWriter.h"
#include "core/io/RawScanPly.h"

#include "IoTestUtil.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace qs {
namespace {

using iotest::dataPath;
using iotest::expectError;
using iotest::tempPath;

/// Copies a file under a misleading name: detection must look at the content only.
std::string disguise(const std::string& from, const std::string& as) {
    const std::string to = tempPath(as);
    std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
    return to;
}

TEST(InputLoader, DetectsEveryFormatByContentNotName) {
    const LoadedInput bunny = loadAnyInput(disguise(dataPath("organized/stanford_bunny/bun045.ply"), "bunny.pcd"));
    EXPECT_EQ(bunny.format, InputFormat::RangeGridPly);
    EXPECT_STREQ(bunny.formatName(), "range-grid PLY");
    ASSERT_EQ(bunny.passes.size(), 1u);
    EXPECT_EQ(iotest::finiteCount(bunny.passes[0]), 40097u);

    const LoadedInput mug = loadAnyInput(disguise(dataPath("organized/pcl/table_scene_mug_stereo_textured.pcd"), "mug.ply"));
    EXPECT_EQ(mug.format, InputFormat::Pcd);
    EXPECT_EQ(iotest::finiteCount(mug.passes.at(0)), 209280u);

    const ScanPass scan = iotest::syntheticPass(5, 3, 9, false);
    const std::string raw = tempPath("raw.qscan");
    writeRawScanPly(scan, raw);
    const LoadedInput r = loadAnyInput(raw);
    EXPECT_EQ(r.format, InputFormat::RawScanPly);
    EXPECT_EQ(r.passes.at(0).pointCount(), scan.pointCount());

    const std::string journal = tempPath("journal.ply");
    {
        QscanWriter w(journal);
        w.writePass(scan);
    }
    std::filesystem::resize_file(journal, std::filesystem::file_size(journal) - 3);
    const LoadedInput q = loadAnyInput(journal);
    EXPECT_EQ(q.format, InputFormat::Qscan);
    EXPECT_EQ(q.passes.at(0).lines.size(), 4u);
    EXPECT_GT(q.droppedTailBytes, 0u);

    QuadGrid g(3, 3);
    g.setKnot(1, 1, Eigen::Vector3f(1, 2, 3));
    const std::string mesh = tempPath("mesh.pcd");
    writeMeshPly(g, mesh);
    const LoadedInput m = loadAnyInput(mesh);
    EXPECT_EQ(m.format, InputFormat::MeshPly);
    EXPECT_TRUE(m.hasMesh);
    EXPECT_TRUE(m.passes.empty());
    EXPECT_EQ(m.mesh.grid.validCount(), 1u);

    const std::string small = tempPath("small.bin");
    writeFileBytes(small, formatPcd(iotest::organizedPass(3, 3), PcdEncoding::Ascii).substr(43));  // no "# .PCD" line
    EXPECT_EQ(loadAnyInput(small).format, InputFormat::Pcd);
}

TEST(InputLoader, PlainPointCloudPlyAndUnknownContentGiveClearErrors) {
    // A plain point-cloud PLY is read by the exchange reader (core/io/PlyCloud.h), without scan structure.
    const LoadedInput ciclop = loadAnyInput(dataPath("scans/ciclop_laser_plane_on_pattern.ply"));
    EXPECT_EQ(ciclop.format, InputFormat::PlyCloud);
    EXPECT_TRUE(ciclop.passes.empty());
    EXPECT_EQ(ciclop.cloud.pointCount(), 5975u);
    const std::string junk = tempPath("junk.ply");
    writeFileBytes(junk, std::string("GIF89a\x01\x02", 8));
    expectError([&] { (void)loadAnyInput(junk); }, {junk, "byte offset 0", "unknown content starting with \"GIF89a\\x01\\x02\""});
    writeFileBytes(junk, "");
    expectError([&] { (void)loadAnyInput(junk); }, {junk, "empty file"});
    expectError([&] { (void)loadAnyInput(tempPath("missing.ply")); }, {"missing.ply", "cannot open"});
    // A directory (fopen opens it on Linux, and ftell reports a huge size) is named as such.
    const std::string dir = tempPath("a_directory.ply");
    std::filesystem::create_directories(dir);
    expectError([&] { (void)loadAnyInput(dir); }, {dir, "is a directory"});
    expectError([&] { (void)readFileBytes(dir); }, {dir, "is a directory"});
    expectError([&] { (void)readQscan(dir); }, {dir, "is a directory"});
    expectError([&] { (void)Json::parseFile(dir); }, {dir, "is a directory"});
    // Errors of the chosen reader come through with the file name.
    writeFileBytes(junk, "ply\nformat ascii 1.0\ncomment quadscan raw scan v1\nelement scanline 1\nend_header\n");
    expectError([&] { (void)loadAnyInput(junk); }, {junk, "header", "missing element \"vertex\" in raw-scan PLY"});
}

}  // namespace
}  // namespace qs
