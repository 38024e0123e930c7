// The exchange-format readers (generic PLY, STL, OBJ, XYZ/CSV) and their content sniffing.

#include "core/io/FileBytes.h"
#include "core/io/InputLoader.h"
#include "core/io/ObjReader.h"
#include "core/io/PlyCloud.h"
#include "core/io/StlReader.h"
#include "core/io/XyzReader.h"
#include "core/scene/TriangleMeshIo.h"

#include "ExchangeTestUtil.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cstring>

namespace qs {
namespace {

using exchangetest::dataPath;
using exchangetest::expectError;
using exchangetest::tempPath;

void put(std::string& s, const void* p, std::size_t n, bool bigEndian = false) {
    const char* c = static_cast<const char*>(p);
    std::string b(c, n);
    if (bigEndian) std::reverse(b.begin(), b.end());
    s += b;
}

/// A unit square in z = 0 as one quad face plus a lone point, with normals +z, in the given encoding.
std::string squarePly(const std::string& format) {
    std::string s = "ply\nformat " + format + " 1.0\ncomment written by a test\nelement vertex 5\n"
                    "property double x\nproperty double y\nproperty double z\nproperty float nx\nproperty float ny\n"
                    "property float nz\nproperty uchar red\nelement face 1\nproperty uchar flags\n"
                    "property list uchar uint vertex_indices\nelement extra 1\nproperty int n\nend_header\n";
    const double xy[5][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 2}};
    const bool be = format == "binary_big_endian";
    if (format == "ascii") {
        for (const auto& v : xy) s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " 0 0 0 1 200\n";
        s += "7 4 0 1 2 3\n42\n";
        return s;
    }
    for (const auto& v : xy) {
        const double z = 0.0;
        const float n[3] = {0, 0, 1};
        put(s, &v[0], 8, be);
        put(s, &v[1], 8, be);
        put(s, &z, 8, be);
        for (float c : n) put(s, &c, 4, be);
        s += char(200);
    }
    s += char(7);
    s += char(4);
    for (std::uint32_t i = 0; i < 4; ++i) put(s, &i, 4, be);
    const std::int32_t extra = 42;
    put(s, &extra, 4, be);
    return s;
}

TEST(PlyCloud, ReadsAsciiAndBothBinaryEncodingsAlike) {
    for (const std::string f : {"ascii", "binary_little_endian", "binary_big_endian"}) {
        SCOPED_TRACE(f);
        const CloudMesh m = parsePlyCloud(squarePly(f), "square.ply");
        ASSERT_EQ(m.pointCount(), 5u);
        EXPECT_EQ(m.points[2], Eigen::Vector3f(1, 1, 0));
        EXPECT_EQ(m.points[4], Eigen::Vector3f(0.5f, 2, 0));
        ASSERT_TRUE(m.hasNormals());
        EXPECT_EQ(m.normals[3], Eigen::Vector3f(0, 0, 1));
        ASSERT_EQ(m.triangles.size(), 2u) << "the quad is fan-triangulated";
        EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
        EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
    }
}

TEST(PlyCloud, RealCiclopPointCloudIsTheKnownPlane) {
    // scans/ciclop_laser_plane_on_pattern.ply: 5975 real laser points on a flat pattern, binary,
    // x y z float + r g b uchar, element face with 0 rows. SOURCES.md: the PCA plane is
    // n = (0.85111, -0.00123, 0.52499), d = 159.527 mm, rms 0.088 mm.
    const CloudMesh m = readPlyCloud(dataPath("scans/ciclop_laser_plane_on_pattern.ply"));
    ASSERT_EQ(m.pointCount(), 5975u);
    EXPECT_FALSE(m.hasTriangles());
    EXPECT_FALSE(m.hasNormals());
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : m.points) c += p.cast<double>();
    c /= double(m.pointCount());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : m.points) cov += (p.cast<double>() - c) * (p.cast<double>() - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov / double(m.pointCount()));
    Eigen::Vector3d n = es.eigenvectors().col(0);
    if (n.x() < 0) n = -n;
    EXPECT_NEAR(n.x(), 0.85111, 5e-5);
    EXPECT_NEAR(n.y(), -0.00123, 5e-5);
    EXPECT_NEAR(n.z(), 0.52499, 5e-5);
    EXPECT_NEAR(n.dot(c), 159.527, 5e-3);
    EXPECT_NEAR(std::sqrt(es.eigenvalues()[0]), 0.088, 1e-3);
    // The same file through the scene loader (which now uses this reader).
    EXPECT_EQ(loadMeshPly(dataPath("scans/ciclop_laser_plane_on_pattern.ply")).vertexCount(), 5975u);
}

TEST(PlyCloud, NonFinitePointsAreDroppedOnlyWithoutFaces) {
    const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
    const CloudMesh m = parsePlyCloud(head + "end_header\n0 0 0\nnan 1 1\n1 1 1\n", "nan.ply");
    EXPECT_EQ(m.pointCount(), 2u);
    EXPECT_EQ(m.droppedNonFinite, 1u);
    expectError<FormatError>(
        [&] {
            (void)parsePlyCloud(head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\nnan 1 1\n1 1 1\n3 0 1 2\n",
                                "nanface.ply");
        },
        {"nanface.ply", "element vertex row 1 (line 11)", "not finite"});
}

TEST(PlyCloud, BadInputNamesFileRowAndValue) {
    const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                             "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
    expectError<FormatError>([&] { (void)parsePlyCloud(head + "3 0 1 7\n", "f.ply"); },
                             {"f.ply", "element face row 0 (line 13)", "vertex index 7", "outside [0, 3)"});
    expectError<FormatError>([&] { (void)parsePlyCloud(head + "2 0 1\n", "f.ply"); }, {"at least 3 vertex indices, got 2"});
    expectError<FormatError>([&] { (void)parsePlyCloud(head + "3 0 1 x\n", "f.ply"); }, {"line 13", "\"x\" is not an integer"});
    expectError<FormatError>([&] { (void)parsePlyCloud(head, "f.ply"); }, {"f.ply", "element face (line 13)", "truncated file"});
    expectError<FormatError>(
        [&] { (void)parsePlyCloud("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n", "xy.ply"); },
        {"xy.ply", "header line 3", "x, y and z"});
    expectError<FormatError>(
        [&] { (void)parsePlyCloud("ply\nformat ascii 1.0\nelement point 1\nproperty float x\nend_header\n0\n", "p.ply"); },
        {"p.ply", "no element vertex"});
    std::string bin = squarePly("binary_little_endian");
    bin.resize(bin.size() - 10);
    expectError<FormatError>([&] { (void)parsePlyCloud(bin, "cut.ply"); }, {"cut.ply", "byte offset"});
}

/// A regular tetrahedron's 4 faces as binary STL bytes (header given).
std::string tetraStl(const std::string& header) {
    const float v[4][3] = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
    const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    std::string s = header;
    s.resize(80, ' ');
    const std::uint32_t n = 4;
    put(s, &n, 4);
    for (const auto& t : f) {
        const float normal[3] = {0, 0, 0};
        put(s, normal, 12);
        for (int k : t) put(s, v[k], 12);
        s += std::string(2, '\0');
    }
    return s;
}

TEST(Stl, BinaryIsRecognisedBySizeEvenWithSolidHeaderAndCornersAreWelded) {
    for (const std::string h : {"QuadScan test", "solid tetra (a binary file whose header starts with solid)"}) {
        SCOPED_TRACE(h);
        const std::string b = tetraStl(h);
        EXPECT_TRUE(looksLikeBinaryStl(b));
        const CloudMesh m = parseStl(b, "t.stl");
        EXPECT_EQ(m.pointCount(), 4u) << "12 corners welded into 4 vertices";
        ASSERT_EQ(m.triangles.size(), 4u);
        EXPECT_EQ(m.points[m.triangles[3][2]], Eigen::Vector3f(0, 0, 10));
        const LoadedInput in = parseAnyInput(b, "t.bin");
        EXPECT_EQ(in.format, InputFormat::Stl);
        EXPECT_TRUE(in.hasCloud);
        EXPECT_TRUE(in.passes.empty());
    }
}

TEST(Stl, AsciiWithSeveralSolidsAndMixedCase) {
    const std::string a = "solid one\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
                          "  endloop\n endfacet\nendsolid one\nSOLID two\nFACET NORMAL 0 0 1\nOUTER LOOP\nVERTEX 1 0 0\n"
                          "VERTEX 1 1 0\nVERTEX 0 1 0\nVERTEX 0 0.5 0\nENDLOOP\nENDFACET\nENDSOLID two\n";
    EXPECT_TRUE(looksLikeAsciiStl(a));
    const CloudMesh m = parseStl(a, "a.stl");
    EXPECT_EQ(m.pointCount(), 5u);
    EXPECT_EQ(m.triangles.size(), 3u) << "the 4-corner facet is fan-triangulated";
    EXPECT_EQ(parseAnyInput(a, "a.txt").format, InputFormat::Stl);
}

TEST(Stl, BadInputNamesFileLocationAndValue) {
    std::string b = tetraStl("x");
    expectError<FormatError>([&] { (void)parseStl(b.substr(0, b.size() - 7), "cut.stl"); },
                             {"cut.stl", "byte offset 80", "announces 4 triangles", "284 bytes", "file has 277"});
    const float nan = std::nanf("");
    std::memcpy(&b[84 + 50 + 12 + 4], &nan, 4);
    expectError<FormatError>([&] { (void)parseStl(b, "nan.stl"); }, {"nan.stl", "triangle 1 (byte offset 134)", "not finite"});
    expectError<FormatError>([&] { (void)parseStl("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n", "v.stl"); },
                             {"v.stl", "line 4", "\"zero\" is not a number"});
    expectError<FormatError>([&] { (void)parseStl("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n", "two.stl"); },
                             {"two.stl", "line 6", "at least 3 vertices, got 2"});
    expectError<FormatError>([&] { (void)parseStl("solid x\nfacet normal 0 0 1\nbogus\n", "k.stl"); }, {"line 3", "unexpected keyword \"bogus\""});
    expectError<FormatError>(
        [&] { (void)parseStl("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n", "e.stl"); },
        {"e.stl", "without \"endsolid\""});
    expectError<FormatError>([&] { (void)parseStl("solid x\nendsolid x\n", "empty.stl"); }, {"empty.stl", "without any facet"});
}

TEST(Obj, NgonsNegativeIndicesAndAllCornerForms) {
    const std::string obj = "# a test\nmtllib m.mtl\no square\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0 0.5 0.5 0.5\n"
                            "vt 0 0\nvt 1 1\nvn 0 0 1\nvn 0 0 -1\ng part\nusemtl red\ns 1\n"
                            "f 1/1/1 2/2/1 3//1 4/1/1\nv 2 0 0\nv 2 1 0 \\\n\nf -1 -4 -5\nf -2/1 -1 -4\nl 1 2\n";
    EXPECT_TRUE(looksLikeObj(obj));
    const CloudMesh m = parseObj(obj, "sq.obj");
    ASSERT_EQ(m.pointCount(), 6u);
    EXPECT_EQ(m.points[5], Eigen::Vector3f(2, 1, 0)) << "a trailing backslash continues the line";
    ASSERT_EQ(m.triangles.size(), 4u);
    EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
    EXPECT_EQ(m.triangles[2], (std::array<std::uint32_t, 3>{5, 2, 1})) << "negative indices count back from the last v";
    EXPECT_EQ(m.triangles[3], (std::array<std::uint32_t, 3>{4, 5, 2}));
    EXPECT_FALSE(m.hasNormals()) << "vertices 5 and 6 have no normal, so none are kept";

    const CloudMesh c = parseObj("v 0 0 0\nvn 1 0 0\nv 1 0 0\nvn 0 1 0\n", "cloud.obj");
    ASSERT_TRUE(c.hasNormals()) << "a point-cloud OBJ: vn k belongs to v k";
    EXPECT_EQ(c.normals[1], Eigen::Vector3f(0, 1, 0));
    const CloudMesh t = parseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n", "t.obj");
    ASSERT_TRUE(t.hasNormals());
    EXPECT_EQ(t.normals[2], Eigen::Vector3f(0, 0, 1));
    EXPECT_EQ(parseAnyInput(obj, "sq.dat").format, InputFormat::Obj);
    // The scene loader reads OBJ too now.
    const std::string path = tempPath("sq.obj");
    writeFileBytes(path, obj);
    EXPECT_EQ(loadTriangleMesh(path).faceCount(), 4u);
}

TEST(Obj, BadInputNamesFileLineAndValue) {
    const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    expectError<FormatError>([&] { (void)parseObj(v + "f 1 2 4\n", "o.obj"); },
                             {"o.obj", "line 4", "\"4\"", "3 vertices defined so far"});
    expectError<FormatError>([&] { (void)parseObj(v + "f 0 1 2\n", "o.obj"); }, {"line 4", "\"0\"", "non-zero"});
    expectError<FormatError>([&] { (void)parseObj(v + "f -4 1 2\n", "o.obj"); }, {"line 4", "\"-4\""});
    expectError<FormatError>([&] { (void)parseObj(v + "f 1 2\n", "o.obj"); }, {"line 4", "at least 3 corners, got 2"});
    expectError<FormatError>([&] { (void)parseObj(v + "f 1/1/1/1 2 3\n", "o.obj"); }, {"line 4", "more than three parts"});
    expectError<FormatError>([&] { (void)parseObj(v + "f 1//2 2 3\n", "o.obj"); }, {"line 4", "normal index", "0 normals"});
    expectError<FormatError>([&] { (void)parseObj("v 0 0\n", "o.obj"); }, {"o.obj", "line 1", "needs 3 numbers, got 2"});
    expectError<FormatError>([&] { (void)parseObj("v 0 a 0\n", "o.obj"); }, {"line 1", "\"a\" is not a number", "coordinate 1"});
    expectError<FormatError>([&] { (void)parseObj("v 0 1e39 0\n", "o.obj"); }, {"line 1", "not finite"});
    expectError<FormatError>([&] { (void)parseObj("o nothing\ng here\n", "o.obj"); }, {"o.obj", "without any \"v\""});
}

TEST(Xyz, SeparatorsHeaderCommentsAndNormals) {
    const CloudMesh ws = parseXyz("# scanner export\n\n1 2 3\n4\t5  6 # trailing comment\n-7 8e1 +9\n", "p.xyz");
    ASSERT_EQ(ws.pointCount(), 3u);
    EXPECT_EQ(ws.points[2], Eigen::Vector3f(-7, 80, 9));
    EXPECT_FALSE(ws.hasNormals());
    const CloudMesh csv = parseXyz("X,Y,Z,Nx,Ny,Nz,label\n1, 2, 3, 0, 0, 1, 7\n4,5,6,0,1,0,8\n", "p.csv");
    ASSERT_EQ(csv.pointCount(), 2u);
    ASSERT_TRUE(csv.hasNormals());
    EXPECT_EQ(csv.normals[1], Eigen::Vector3f(0, 1, 0));
    const CloudMesh semi = parseXyz("//X;Y;Z\n1;2;3;\n4;5;6;\n", "p.txt");
    ASSERT_EQ(semi.pointCount(), 2u);
    EXPECT_EQ(semi.points[1], Eigen::Vector3f(4, 5, 6));
    // No header: six columns are normals only when all of them have unit length.
    const CloudMesh n6 = parseXyz("0 0 0 0 0 1\n1 0 0 0.6 0.8 0\n", "n.xyz");
    ASSERT_TRUE(n6.hasNormals());
    EXPECT_NEAR(n6.normals[1].y(), 0.8f, 1e-7f);
    const CloudMesh rgb = parseXyz("0 0 0 255 0 0\n1 0 0 0 0 1\n", "rgb.xyz");
    EXPECT_FALSE(rgb.hasNormals()) << "r g b columns";
    EXPECT_TRUE(looksLikeXyz("x y z\n1 2 3\n"));
    EXPECT_FALSE(looksLikeXyz("hello world\nfoo bar\n"));
    EXPECT_EQ(parseAnyInput("1,2,3\n4,5,6\n", "p").format, InputFormat::Xyz);
}

TEST(Xyz, BadInputNamesFileLineColumnAndValue) {
    expectError<FormatError>([&] { (void)parseXyz("1 2 3\n4 5\n", "c.xyz"); }, {"c.xyz", "line 2", "expected 3 columns", "got 2"});
    expectError<FormatError>([&] { (void)parseXyz("1 2\n", "c.xyz"); }, {"line 1", "at least 3 columns"});
    expectError<FormatError>([&] { (void)parseXyz("x,y,z\n1,2,3\n4,five,6\n", "c.csv"); },
                             {"c.csv", "line 3", "column 2 (y)", "\"five\" is not a number"});
    expectError<FormatError>([&] { (void)parseXyz("a b c\n1 2 3\n", "h.xyz"); }, {"h.xyz", "line 1", "no x, y and z"});
    expectError<FormatError>([&] { (void)parseXyz("x y z\nu v w\n", "h.xyz"); }, {"line 2", "expected numbers after the header line 1"});
    expectError<FormatError>([&] { (void)parseXyz("x y z nx\n1 2 3\n", "h.xyz"); }, {"line 2", "names 4 columns", "has 3"});
    expectError<FormatError>([&] { (void)parseXyz("1 2 inf\n", "i.xyz"); }, {"line 1", "not finite"});
    expectError<FormatError>([&] { (void)parseXyz("# only a comment\n", "e.xyz"); }, {"e.xyz", "no data line"});
}

TEST(InputLoaderExchange, SniffsExchangeFormatsByContentAndMeshCommandsGetTheCloud) {
    const LoadedInput ciclop = loadAnyInput(dataPath("scans/ciclop_laser_plane_on_pattern.ply"));
    EXPECT_EQ(ciclop.format, InputFormat::PlyCloud);
    EXPECT_STREQ(ciclop.formatName(), "PLY point cloud/mesh");
    EXPECT_TRUE(ciclop.hasCloud);
    EXPECT_FALSE(ciclop.hasMesh);
    EXPECT_EQ(ciclop.cloud.pointCount(), 5975u);
    // QuadScan's own PLY kinds keep their readers.
    const LoadedInput bunny = loadAnyInput(dataPath("organized/stanford_bunny/bun000.ply"));
    EXPECT_EQ(bunny.format, InputFormat::RangeGridPly);
    EXPECT_FALSE(bunny.hasCloud);
    expectError<FormatError>([&] { (void)parseAnyInput("ply\nformat ascii 1.0\nelement edge 0\nproperty int a\nend_header\n", "e.ply"); },
                             {"e.ply", "element edge (0 rows: a)", "element vertex with x y z"});
    expectError<FormatError>([&] { (void)parseAnyInput("GIF89a...", "g.bin"); }, {"g.bin", "STL", "OBJ", "XYZ/CSV"});
}

}  // namespace
}  // namespace qs
