// Inputs that are valid by their format's specification but that our writers never produce
// (other tools' conventions: CR line ends, byte order marks, element order, triangle strips,
// comments glued to values, quoted CSV headers ...). Each file is generated here; the expected
// geometry is the same small reference shape for every variant.

#include "core/common/Error.h"
#include "core/io/InputLoader.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace qs {
namespace {

// Reference shape: a unit square (quad 0 1 2 3) and a triangle (0 1 4) with an apex at z = 1.
const float kV[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 1}};

std::string vertexLines(const std::string& sep = " ", const std::string& eol = "\n") {
    std::string s;
    for (const auto& v : kV) {
        char b[96];
        std::snprintf(b, sizeof b, "%g%s%g%s%g", double(v[0]), sep.c_str(), double(v[1]), sep.c_str(), double(v[2]));
        s += b + eol;
    }
    return s;
}

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
    for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
    return s;
}

/// The reference points, in order.
void expectReferencePoints(const CloudMesh& c, const std::string& what) {
    ASSERT_EQ(c.points.size(), 5u) << what;
    for (int i = 0; i < 5; ++i)
        for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(c.points[std::size_t(i)][k], kV[i][k]) << what << " point " << i;
}

/// The quad fan-triangulated and the triangle: (0 1 2) (0 2 3) (0 1 4).
void expectReferenceTriangles(const CloudMesh& c, const std::string& what) {
    const std::vector<std::array<std::uint32_t, 3>> want{{0, 1, 2}, {0, 2, 3}, {0, 1, 4}};
    EXPECT_EQ(c.triangles, want) << what;
}

LoadedInput parse(const std::string& bytes, const std::string& name) { return parseAnyInput(bytes, name); }

std::string plyHeader(const std::string& format, const std::string& elements) {
    return "ply\nformat " + format + " 1.0\n" + elements + "end_header\n";
}
const std::string kVertexElement = "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n";
const std::string kFaceElement = "element face 2\nproperty list uchar int vertex_indices\n";
const std::string kFaceRows = "4 0 1 2 3\n3 0 1 4\n";

// ---------------------------------------------------------------- problems found (regressions)

TEST(ForeignInputs, CrOnlyLineEndsAreLinesNotOneLongRow) {
    // Classic Mac OS line ends: the XYZ reader read ONE point with 12 extra columns, columns 4-6
    // taken as a normal; the OBJ reader one vertex; the PLY reader refused the magic line.
    const LoadedInput xyz = parse(replaceAll(vertexLines(), "\n", "\r"), "cr.xyz");
    ASSERT_EQ(xyz.format, InputFormat::Xyz);
    expectReferencePoints(xyz.cloud, "xyz");
    EXPECT_TRUE(xyz.cloud.normals.empty());
    std::string obj;
    for (const auto& v : kV) obj += "v " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
    obj += "f 1 2 3 4\nf 1 2 5\n";
    const LoadedInput o = parse(replaceAll(obj, "\n", "\r"), "cr.obj");
    ASSERT_EQ(o.format, InputFormat::Obj);
    expectReferencePoints(o.cloud, "obj");
    expectReferenceTriangles(o.cloud, "obj");
    const LoadedInput ply = parse(replaceAll(plyHeader("ascii", kVertexElement + kFaceElement) + vertexLines() + kFaceRows, "\n", "\r"),
                                  "cr.ply");
    ASSERT_EQ(ply.format, InputFormat::PlyCloud);
    expectReferencePoints(ply.cloud, "ply");
    expectReferenceTriangles(ply.cloud, "ply");
}

TEST(ForeignInputs, Utf8ByteOrderMarkBeforeTextFormats) {
    const std::string bom = "\xEF\xBB\xBF";
    const LoadedInput csv = parse(bom + "x,y,z\n" + vertexLines(","), "bom.csv");
    ASSERT_EQ(csv.format, InputFormat::Xyz);
    expectReferencePoints(csv.cloud, "csv");
    const LoadedInput obj = parse(bom + "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nf 1 2 3 4\nf 1 2 5\n", "bom.obj");
    ASSERT_EQ(obj.format, InputFormat::Obj);
    expectReferenceTriangles(obj.cloud, "obj");
    const LoadedInput stl = parse(bom + "solid part\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
                                        "endloop\nendfacet\nendsolid part\n",
                                  "bom.stl");
    ASSERT_EQ(stl.format, InputFormat::Stl);
    EXPECT_EQ(stl.cloud.triangles.size(), 1u);
}

TEST(ForeignInputs, QuotedCsvHeaderNames) {
    const LoadedInput c = parse("\"X\",\"Y\",\"Z\",\"Nx\",\"Ny\",\"Nz\"\n" + replaceAll(vertexLines(","), "\n", ",0,0,1\n"), "q.csv");
    expectReferencePoints(c.cloud, "quoted");
    ASSERT_EQ(c.cloud.normals.size(), 5u);
    EXPECT_FLOAT_EQ(c.cloud.normals[3].z(), 1.0f);
}

TEST(ForeignInputs, XyzSlashCommentLinesBeforeTheHeader) {
    // "// exported by ..." was taken for the header line ("names no x, y and z columns"), and with
    // a CloudCompare "//X Y Z" header after it the file was not even recognised as XYZ.
    const LoadedInput x = parse("// exported by ScanTool 2.1\n// units: mm\n//X Y Z Nx Ny Nz\n" +
                                    replaceAll(vertexLines(), "\n", " 0 0 1\n"),
                                "slash.xyz");
    ASSERT_EQ(x.format, InputFormat::Xyz);
    expectReferencePoints(x.cloud, "xyz");
    ASSERT_EQ(x.cloud.normals.size(), 5u);
    const LoadedInput y = parse("// no header at all\n" + vertexLines(), "slash2.xyz");
    expectReferencePoints(y.cloud, "xyz without header");
}

TEST(ForeignInputs, ObjCommentRightAfterAValue) {
    const LoadedInput o = parse("v 0 0 0# origin\nv 1 0 0\nv 1 1 0 #\nv 0 1 0\nv 0.5 0.5 1\nf 1 2 3 4# quad\nf 1 2 5#tri\n", "c.obj");
    expectReferencePoints(o.cloud, "obj");
    expectReferenceTriangles(o.cloud, "obj");
}

TEST(ForeignInputs, RangeGridElementBeforeVertexElement) {
    // PLY allows the elements in any order; a 2 x 3 grid whose cell 1 is empty.
    const std::string body = "1 0\n0\n1 1\n1 2\n1 3\n1 4\n" + std::string("0 0 0\n2 0 0.2\n0 1 0.1\n1 1 0.2\n2 1 0.3\n");
    const std::string hdr = "ply\nformat ascii 1.0\nobj_info num_cols 3\nobj_info num_rows 2\n"
                            "element range_grid 6\nproperty list uchar int vertex_indices\n"
                            "element vertex 5\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    const LoadedInput g = parse(hdr + body, "gridfirst.ply");
    ASSERT_EQ(g.format, InputFormat::RangeGridPly);
    ASSERT_EQ(g.passes.size(), 1u);
    ASSERT_EQ(g.passes[0].lines.size(), 2u);
    EXPECT_EQ(g.passes[0].gridCols, 3);
    EXPECT_FLOAT_EQ(g.passes[0].lines[0].points[0].x(), 0.0f);
    EXPECT_FALSE(g.passes[0].lines[0].points[1].allFinite());
    EXPECT_FLOAT_EQ(g.passes[0].lines[0].points[2].x(), 2000.0f);  // metres to mm
    EXPECT_FLOAT_EQ(g.passes[0].lines[1].points[2].z(), 300.0f);
    // An index beyond the vertex element is still named, with the cell.
    try {
        parse(hdr + replaceAll(body, "1 4\n", "1 9\n"), "bad.ply");
        FAIL() << "accepted a cell naming vertex 9 of 5";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("element range_grid row 5"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("outside element vertex [0, 5)"), std::string::npos) << e.what();
    }
}

TEST(ForeignInputs, PlyFaceElementBeforeVertexElement) {
    const LoadedInput p = parse(plyHeader("ascii", kFaceElement + kVertexElement) + kFaceRows + vertexLines(), "facefirst.ply");
    expectReferencePoints(p.cloud, "ply");
    expectReferenceTriangles(p.cloud, "ply");
}

TEST(ForeignInputs, PlyTriangleStripsBecomeTriangles) {
    // Stanford tristrips: the square as strip 0 1 3 2 (two triangles, the second flipped to
    // keep the winding), -1, then the side triangle 0 1 4; no face element at all. Read as 0
    // triangles (silently) before.
    const LoadedInput p = parse(plyHeader("ascii", kVertexElement + "element tristrips 1\nproperty list int int vertex_indices\n") +
                                    vertexLines() + "8 0 1 3 2 -1 0 1 4\n",
                                "strips.ply");
    expectReferencePoints(p.cloud, "strips");
    const std::vector<std::array<std::uint32_t, 3>> want{{0, 1, 3}, {3, 1, 2}, {0, 1, 4}};
    EXPECT_EQ(p.cloud.triangles, want);
}

TEST(ForeignInputs, BinaryStlWithSolidHeaderAndWrongSizeNamesTheSize) {
    std::string b(80, ' ');
    std::memcpy(b.data(), "solid exported by another tool", 30);
    const std::uint32_t n = 1;
    b.append(reinterpret_cast<const char*>(&n), 4);
    std::string tri(50, '\0');
    const float one = 1.0f;
    std::memcpy(&tri[12 + 12], &one, 4);
    std::memcpy(&tri[12 + 28], &one, 4);
    b += tri;
    EXPECT_EQ(parse(b, "ok.stl").cloud.triangles.size(), 1u);
    try {
        parse(b + std::string(4, '\0'), "padded.stl");
        FAIL() << "accepted a binary STL with 4 bytes too many";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("binary STL announces 1 triangles, i.e. 134 bytes, but the file has 138"),
                  std::string::npos)
            << e.what();
    }
}

// ---------------------------------------------------------------- variants that passed unchanged

TEST(ForeignInputs, PlyVariantsOfOtherWriters) {
    const std::string faces = kFaceElement + "element edge 1\nproperty int vertex1\nproperty int vertex2\n";
    struct Case {
        const char* what;
        std::string bytes;
    };
    const std::vector<Case> cases{
        {"CRLF", replaceAll(plyHeader("ascii", kVertexElement + kFaceElement) + vertexLines() + kFaceRows, "\n", "\r\n")},
        {"obj_info + comments", replaceAll(plyHeader("ascii", kVertexElement + kFaceElement), "format ascii 1.0\n",
                                           "format ascii 1.0\ncomment by someone\nobj_info scanner 1\n") +
                                    vertexLines() + kFaceRows},
        {"elements before and after", plyHeader("ascii", "element camera 1\nproperty float px\n" + kVertexElement + faces) +
                                          "1.5\n" + vertexLines() + kFaceRows + "0 1\n"},
        {"ushort/uint lists", replaceAll(plyHeader("ascii", kVertexElement + kFaceElement), "list uchar int", "list ushort uint") +
                                  vertexLines() + kFaceRows},
        {"int/int32 lists", replaceAll(plyHeader("ascii", kVertexElement + kFaceElement), "list uchar int", "list int int32") +
                                vertexLines() + kFaceRows},
        {"double", replaceAll(plyHeader("ascii", kVertexElement + kFaceElement), "float", "double") + vertexLines() + kFaceRows},
    };
    for (const auto& c : cases) {
        const LoadedInput p = parse(c.bytes, c.what);
        expectReferencePoints(p.cloud, c.what);
        expectReferenceTriangles(p.cloud, c.what);
    }
    // Properties in another order, with others between.
    std::string reordered = plyHeader("ascii",
                                      "element vertex 5\nproperty uchar red\nproperty float z\nproperty float nx\n"
                                      "property float x\nproperty float ny\nproperty float confidence\nproperty float y\n"
                                      "property float nz\n" + kFaceElement);
    for (const auto& v : kV)
        reordered += "7 " + std::to_string(v[2]) + " 0 " + std::to_string(v[0]) + " 0 0.5 " + std::to_string(v[1]) + " 1\n";
    const LoadedInput r = parse(reordered + kFaceRows, "reordered.ply");
    expectReferencePoints(r.cloud, "reordered");
    ASSERT_EQ(r.cloud.normals.size(), 5u);
    EXPECT_FLOAT_EQ(r.cloud.normals[4].z(), 1.0f);
    // Big-endian binary, double coordinates, ushort counts, uint indices.
    std::string be = plyHeader("binary_big_endian", replaceAll(kVertexElement, "float", "double") +
                                                        "element face 2\nproperty list ushort uint vertex_indices\n");
    auto putBe = [&](const void* p, int n) {
        for (int i = n - 1; i >= 0; --i) be.push_back(static_cast<const char*>(p)[i]);
    };
    for (const auto& v : kV)
        for (float f : v) {
            const double d = f;
            putBe(&d, 8);
        }
    for (const std::vector<std::uint32_t>& f : {std::vector<std::uint32_t>{0, 1, 2, 3}, std::vector<std::uint32_t>{0, 1, 4}}) {
        const std::uint16_t n = std::uint16_t(f.size());
        putBe(&n, 2);
        for (std::uint32_t i : f) putBe(&i, 4);
    }
    const LoadedInput b = parse(be, "be.ply");
    expectReferencePoints(b.cloud, "big endian");
    expectReferenceTriangles(b.cloud, "big endian");
}

TEST(ForeignInputs, StlObjXyzPcdVariantsOfOtherWriters) {
    // ascii STL: tabs, blank lines, a solid name with spaces, CRLF, a zero-area facet (kept:
    // the scene and the merge handle it), upper-case keywords.
    const std::string facets = "\tfacet normal 0 0 1\n\t\touter loop\n\t\t\tvertex 0 0 0\n\t\t\tvertex 1 0 0\n\t\t\tvertex 1 1 0\n"
                               "\t\tendloop\n\tendfacet\n\n\n\tfacet normal 0 0 0\n\t\touter loop\n\t\t\tvertex 0 0 0\n"
                               "\t\t\tvertex 0 0 0\n\t\t\tvertex 1 1 0\n\t\tendloop\n\tendfacet\n";
    for (const std::string& s : {"solid my part v2\n" + facets + "endsolid my part v2\n",
                                 replaceAll("SOLID A B\n" + facets + "ENDSOLID A B\n", "\n", "\r\n")}) {
        const LoadedInput st = parse(s, "a.stl");
        ASSERT_EQ(st.cloud.triangles.size(), 2u);
        EXPECT_EQ(st.cloud.points.size(), 3u);
    }
    // OBJ: quads and n-gons, negative indices, vt / vn, groups, w coordinates, comments after statements.
    const LoadedInput o = parse("# other tool\nmtllib a.mtl\no thing\ng g1\nv 0 0 0 1.0\nv 1 0 0 1.0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
                                "vt 0 0\nvt 1 0 0\nvn 0 0 1\nusemtl m\ns off\ng g2\nf -5/1/1 -4/2/1 -3/1/1 -2/2/1 # quad\nf 1//1 2//1 5//1\nl 1 2\n",
                                "o.obj");
    expectReferencePoints(o.cloud, "obj");
    expectReferenceTriangles(o.cloud, "obj");
    // XYZ: ';' with a header, tabs, CRLF with a header, comment lines.
    for (const std::string& s : {"x;y;z\n" + vertexLines(";"), vertexLines("\t"), "X,Y,Z\r\n" + vertexLines(",", "\r\n"),
                                 "# scanner export\n" + vertexLines(" ")}) {
        const LoadedInput x = parse(s, "x.xyz");
        ASSERT_EQ(x.format, InputFormat::Xyz);
        expectReferencePoints(x.cloud, s.substr(0, 8));
    }
    // PCD: "VERSION .7", no COUNT line, tabs, fields in another order, padding fields.
    const std::string pcd = "# .PCD v.7\nVERSION .7\nFIELDS intensity z y x _\nSIZE 4 4 4 4 1\nTYPE F F F F U\n"
                            "COUNT 1 1 1 1 4\nWIDTH 3\nHEIGHT 2\nPOINTS 6\nDATA ascii\n"
                            "1\t0\t0\t0\t0 0 0 0\n1 0.1 0 1 0 0 0 0\n1 0.2 0 2 0 0 0 0\n1 0.1 1 0 0 0 0 0\n1 0.2 1 1 0 0 0 0\n"
                            "1 0.3 1 2 0 0 0 0\n";
    const LoadedInput p = parse(pcd, "o.pcd");
    ASSERT_EQ(p.format, InputFormat::Pcd);
    ASSERT_EQ(p.passes.at(0).lines.size(), 2u);
    EXPECT_FLOAT_EQ(p.passes[0].lines[1].points[2].x(), 2000.0f);
    EXPECT_FLOAT_EQ(p.passes[0].lines[1].points[2].z(), 300.0f);
}

}  // namespace
}  // namespace qs
