#include "core/io/MeshFileWriter.h"

#include "core/io/FileBytes.h"
#include "core/io/MeshObj.h"
#include "core/io/MeshPly.h"
#include "core/io/MeshStl.h"
#include "core/mesh/GridTriangulation.h"

#include "IoTestUtil.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace qs {
namespace {

using iotest::expectError;
using iotest::tempPath;

/// 3 x 4 grid with one invalid knot (so the triangulation skips cells).
QuadGrid smallGrid() {
    QuadGrid g(3, 4);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) g.setKnot(r, c, Eigen::Vector3f(float(c), float(r) * 1.5f, float(r * c) * 0.25f), 1.0f);
    g.invalidate(1, 3);
    return g;
}

TEST(MeshFileWriter, FormatFollowsTheExtensionCaseInsensitively) {
    EXPECT_EQ(meshFileFormatOf("a/b.ply"), MeshFileFormat::Ply);
    EXPECT_EQ(meshFileFormatOf("B.STL"), MeshFileFormat::Stl);
    EXPECT_EQ(meshFileFormatOf("x.y.Obj"), MeshFileFormat::Obj);
    EXPECT_FALSE(meshFileFormatOf("mesh.xyz"));
    EXPECT_FALSE(meshFileFormatOf("mesh"));
    EXPECT_FALSE(meshFileFormatOf("dir.ply/mesh"));  // a dot in a directory is no extension
    EXPECT_FALSE(meshFileFormatOf("mesh.ply.bak"));
}

// Each format writes exactly what its own writer writes.
TEST(MeshFileWriter, WritesTheSameBytesAsTheFormatWriters) {
    const QuadGrid g = smallGrid();
    const TriangleList tris = triangulateGrid(g);
    ASSERT_FALSE(tris.empty());
    std::vector<MeshScalar> extra{{"K", std::vector<float>(g.knotCount(), 0.5f)}};

    const std::string ply = tempPath("m.PLY");
    writeMeshFile(g, ply, extra);
    EXPECT_EQ(readFileBytes(ply), formatMeshPly(g, extra));
    MeshFileWriteOptions ascii;
    ascii.ascii = true;
    writeMeshFile(g, ply, {}, ascii);
    MeshPlyWriteOptions asciiPly;
    asciiPly.encoding = PlyEncoding::Ascii;
    EXPECT_EQ(readFileBytes(ply), formatMeshPly(g, {}, asciiPly));
    EXPECT_EQ(readMeshPly(ply).grid.knotCount(), g.knotCount());

    const std::string stl = tempPath("m.stl");
    writeMeshFile(g, stl);
    EXPECT_EQ(readFileBytes(stl), formatMeshStl(g, tris, StlEncoding::Binary));
    writeMeshFile(g, stl, {}, ascii);
    EXPECT_EQ(readFileBytes(stl), formatMeshStl(g, tris, StlEncoding::Ascii));

    const std::string obj = tempPath("m.obj");
    writeMeshFile(g, obj);
    EXPECT_EQ(readFileBytes(obj), formatMeshObj(g, tris));
}

TEST(MeshFileWriter, UnknownExtensionAndScalarsWithoutPlyAreErrorsAndWriteNothing) {
    const QuadGrid g = smallGrid();
    const std::string xyz = tempPath("mesh.xyz");
    expectError<FormatError>([&] { writeMeshFile(g, xyz); }, {xyz, "unknown extension '.xyz'", ".ply, .stl or .obj"});
    EXPECT_FALSE(std::filesystem::exists(xyz));
    const std::string none = tempPath("mesh");
    expectError<FormatError>([&] { writeMeshFile(g, none); }, {none, "no extension"});
    EXPECT_FALSE(std::filesystem::exists(none));

    const std::vector<MeshScalar> extra{{"H", std::vector<float>(g.knotCount(), 0.0f)}};
    const std::string stl = tempPath("mesh.stl");
    expectError<InvalidArgument>([&] { writeMeshFile(g, stl, extra); }, {stl, "'H'", ".ply"});
    EXPECT_FALSE(std::filesystem::exists(stl));
    // A bad scalar is the PLY writer's InvalidArgument.
    expectError<InvalidArgument>([&] { writeMeshFile(g, tempPath("bad.ply"), {{"K", {1.0f}}}); }, {"K"});
}

}  // namespace
}  // namespace qs
