#include "core/io/RangeGridPly.h"

#include "IoTestUtil.h"

#include <gtest/gtest.h>

namespace qs {
namespace {

using iotest::dataPath;
using iotest::expectError;
using iotest::finiteCount;

struct Bunny {
    const char* file;
    std::size_t valid;
};

TEST(RangeGridPly, StanfordBunnyScansGiveTheirGridAndValidCells) {
    for (const Bunny& b : {Bunny{"bun000.ply", 40256}, Bunny{"bun045.ply", 40097}, Bunny{"bun090.ply", 30379}}) {
        const ScanPass p = readRangeGridPly(dataPath(std::string("organized/stanford_bunny/") + b.file));
        EXPECT_EQ(p.gridCols, 512) << b.file;
        ASSERT_EQ(p.lines.size(), 400u) << b.file;
        for (const auto& l : p.lines) ASSERT_EQ(l.points.size(), 512u);
        EXPECT_EQ(finiteCount(p), b.valid) << b.file;
        EXPECT_EQ(p.lines[17].id, 17);
        // No sensor geometry in the file: the viewpoint is put on the scanner's side (+z), ten
        // extents above the data (the bunny is ~150-200 mm across), the same for every row.
        EXPECT_GT(p.lines[0].laserOrigin.z(), 1000.0) << b.file;
        EXPECT_LT(p.lines[0].laserOrigin.head<2>().norm(), 250.0) << b.file;
        EXPECT_EQ(p.lines[399].laserOrigin, p.lines[0].laserOrigin) << b.file;
        EXPECT_EQ(p.lines[0].fanDirection, -Eigen::Vector3d::UnitZ());
        EXPECT_EQ(p.lines[0].planeNormal, Eigen::Vector3d::UnitY());
        // In mm: the bunny is about 15 cm across.
        for (const auto& l : p.lines)
            for (const auto& q : l.points)
                if (q.allFinite()) { ASSERT_LT(q.cwiseAbs().maxCoeff(), 250.0f); }
    }
}

TEST(RangeGridPly, UnitScaleAndFirstVertexPlacement) {
    // bun000's first vertex is (-0.06325 0.0359793 0.0420873) m; it must land in some cell.
    for (double scale : {1000.0, 1.0}) {
        ReadOptions o;
        o.unitScaleToMm = scale;
        const ScanPass p = readRangeGridPly(dataPath("organized/stanford_bunny/bun000.ply"), o);
        const Eigen::Vector3f v = Eigen::Vector3f(-0.06325f, 0.0359793f, 0.0420873f) * float(scale);
        int hits = 0;
        for (const auto& l : p.lines)
            for (const auto& q : l.points)
                if (q.allFinite() && (q - v).norm() < 1e-6f * float(scale)) ++hits;
        EXPECT_EQ(hits, 1) << scale;
    }
    ReadOptions bad;
    bad.unitScaleToMm = 0.0;
    expectError<InvalidArgument>([&] { (void)parseRangeGridPly("ply\n", "x.ply", bad); }, {"unitScaleToMm"});
}

TEST(RangeGridPly, RoundTripAsciiAndBinary) {
    const ScanPass p = iotest::organizedPass(9, 13);
    for (PlyEncoding enc : {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian}) {
        ReadOptions mm;
        mm.unitScaleToMm = 1.0;
        const ScanPass q = parseRangeGridPly(formatRangeGridPly(p, enc, mm), "grid.ply", mm);
        ASSERT_EQ(q.lines.size(), 9u);
        EXPECT_EQ(q.gridCols, 13);
        for (std::size_t r = 0; r < 9; ++r)
            for (std::size_t c = 0; c < 13; ++c) {
                const auto& a = p.lines[r].points[c];
                const auto& b = q.lines[r].points[c];
                EXPECT_EQ(a.allFinite(), b.allFinite());
                if (a.allFinite()) { EXPECT_EQ(a, b); }
            }
    }
}

TEST(RangeGridPly, Errors) {
    const std::string head =
        "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 2\nelement vertex 2\nproperty float x\n"
        "property float y\nproperty float z\n";
    const std::string verts = "0 0 1\n1 0 1\n";
    const std::string grid4 = "element range_grid 4\nproperty list uchar int vertex_indices\nend_header\n";
    EXPECT_EQ(finiteCount(parseRangeGridPly(head + grid4 + verts + "1 0\n0\n0\n1 1\n", "ok.ply")), 2u);
    expectError([&] { (void)parseRangeGridPly(head + grid4 + verts + "1 0\n0\n0\n1 5\n", "a.ply"); },
                {"a.ply", "element range_grid row 3", "line 17", "vertex index 5", "outside element vertex [0, 2)"});
    expectError([&] { (void)parseRangeGridPly(head + "element range_grid 5\nproperty list uchar int vertex_indices\nend_header\n" +
                                                  verts + "0\n0\n0\n0\n0\n", "b.ply"); },
                {"b.ply", "range_grid has 5 rows", "2 * 2 = 4"});
    std::string noCols = head;
    noCols.replace(noCols.find("obj_info num_cols 2\n"), 20, "");
    expectError([&] { (void)parseRangeGridPly(noCols + grid4 + verts + "0\n0\n0\n0\n", "c.ply"); },
                {"c.ply", "missing \"obj_info num_cols\""});
    expectError([&] { (void)parseRangeGridPly(head + "end_header\n" + verts, "d.ply"); },
                {"d.ply", "missing element \"range_grid\""});
    expectError([&] { (void)parseRangeGridPly(head + grid4 + verts + "1 0\n0\n", "e.ply"); },
                {"e.ply", "range_grid"});
    expectError([&] { (void)parseRangeGridPly(head + grid4 + "0 0 1\nnan 0 1\n1 1\n0\n0\n0\n", "f.ply"); },
                {"f.ply", "row 0", "non-finite"});
    const std::string bin = formatRangeGridPly(iotest::organizedPass(4, 4), PlyEncoding::BinaryLittleEndian);
    expectError([&] { (void)parseRangeGridPly(bin.substr(0, bin.size() - 2), "g.ply"); },
                {"g.ply", "element range_grid", "byte offset"});
}

}  // namespace
}  // namespace qs
