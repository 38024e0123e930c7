// TriangleMeshWriters: PLY with vertex scalars (exact text and binary layout), OBJ, STL, bad input.

#include "core/common/Error.h"
#include "core/io/TriangleMeshWriters.h"
#include "core/scene/TriangleMeshIo.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

using namespace qs;

namespace {

TriangleMesh square() {
    TriangleMesh m;
    m.vertices = {{0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}, {1.f, 1.f, 0.5f}, {0.f, 1.f, 0.f}};
    m.faces = {{0, 1, 2}, {0, 2, 3}};
    return m;
}

std::vector<VertexScalar> scalars() {
    return {{"part", VertexScalar::Type::UInt8, {0, 0, 1, 1}},
            {"weight", VertexScalar::Type::Float32, {1.0, 0.5, 0.25, 0.125}},
            {"synthetic", VertexScalar::Type::UInt8, {0, 1, 0, 0}}};
}

std::string tmp(const std::string& name) { return (std::filesystem::path(testing::TempDir()) / name).string(); }

}  // namespace

TEST(TriangleMeshWriters, AsciiPlyHasScalarPropertiesAndVertexIndices) {
    const std::string ply = formatTriangleMeshPly(square(), scalars(), PlyEncoding::Ascii);
    EXPECT_EQ(ply,
              "ply\nformat ascii 1.0\ncomment quadscan triangle mesh (mm)\nelement vertex 4\n"
              "property float x\nproperty float y\nproperty float z\n"
              "property uchar part\nproperty float weight\nproperty uchar synthetic\n"
              "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
              "0 0 0 0 1 0\n1 0 0 0 0.5 1\n1 1 0.5 1 0.25 0\n0 1 0 1 0.125 0\n3 0 1 2\n3 0 2 3\n");
}

TEST(TriangleMeshWriters, BinaryPlyLayout) {
    const std::string ply = formatTriangleMeshPly(square(), scalars());
    const std::size_t body = ply.find("end_header\n") + 11;
    ASSERT_NE(body, std::string::npos + 11);
    EXPECT_EQ(ply.compare(0, 36, "ply\nformat binary_little_endian 1.0\n"), 0);
    // 4 vertices of 3 floats + uchar + float + uchar, 2 faces of uchar + 3 ints.
    ASSERT_EQ(ply.size() - body, 4u * (12 + 1 + 4 + 1) + 2u * 13);
    float z2 = 0.f, w3 = 0.f;
    std::memcpy(&z2, ply.data() + body + 2 * 18 + 8, 4);
    std::memcpy(&w3, ply.data() + body + 3 * 18 + 13, 4);
    EXPECT_EQ(z2, 0.5f);
    EXPECT_EQ(w3, 0.125f);
    EXPECT_EQ(std::uint8_t(ply[body + 2 * 18 + 12]), 1u);  // part of vertex 2
    std::int32_t last = 0;
    std::memcpy(&last, ply.data() + ply.size() - 4, 4);
    EXPECT_EQ(last, 3);
    // Read back through the scene's PLY reader: geometry intact.
    const std::string path = tmp("merge_writer.ply");
    writeTriangleMesh(square(), path, scalars());
    const TriangleMesh back = loadMeshPly(path);
    ASSERT_EQ(back.vertices.size(), 4u);
    ASSERT_EQ(back.faces.size(), 2u);
    EXPECT_EQ(back.vertices[2], Eigen::Vector3f(1.f, 1.f, 0.5f));
    EXPECT_EQ(back.faces[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
}

TEST(TriangleMeshWriters, ObjAndStl) {
    EXPECT_EQ(formatTriangleMeshObj(square()),
              "# quadscan triangle mesh: 4 vertices, 2 triangles (mm)\nv 0 0 0\nv 1 0 0\nv 1 1 0.5\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
    const std::string stl = tmp("merge_writer.stl");
    writeTriangleMesh(square(), stl, scalars());
    EXPECT_EQ(std::filesystem::file_size(stl), 84u + 2u * 50u);
    const TriangleMesh back = loadMeshStl(stl);
    EXPECT_EQ(back.faces.size(), 2u);
    EXPECT_EQ(back.vertices.size(), 4u);  // welded
    const std::string obj = tmp("MERGE_WRITER.OBJ");
    writeTriangleMesh(square(), obj);
    EXPECT_GT(std::filesystem::file_size(obj), 0u);
}

TEST(TriangleMeshWriters, BadInputNamesTheProblem) {
    auto message = [](const TriangleMesh& m, const std::vector<VertexScalar>& s, const std::string& path) -> std::string {
        try {
            writeTriangleMesh(m, path, s);
        } catch (const Error& e) {
            return e.what();
        }
        return "no exception";
    };
    const std::string ply = tmp("merge_bad.ply");
    std::vector<VertexScalar> s = scalars();
    s[1].values.pop_back();
    EXPECT_NE(message(square(), s, ply).find("'weight': 3 values for 4 vertices"), std::string::npos);
    s = scalars();
    s[0].values[2] = 300;
    EXPECT_NE(message(square(), s, ply).find("'part': vertex 2 has value 300, not a uchar"), std::string::npos);
    s = scalars();
    s[2].name = "x";
    EXPECT_NE(message(square(), s, ply).find("used twice"), std::string::npos);
    s[2].name = "9lives";
    EXPECT_NE(message(square(), s, ply).find("must match"), std::string::npos);
    TriangleMesh m = square();
    m.faces[1][2] = 7;
    EXPECT_NE(message(m, {}, ply).find("face 1 refers to vertex 7"), std::string::npos);
    EXPECT_NE(message(square(), {}, tmp("mesh.xyz")).find("unknown mesh format '.xyz'"), std::string::npos);
    EXPECT_NE(message(square(), {}, "/nonexistent/dir/m.ply").find("/nonexistent/dir/m.ply"), std::string::npos);
    EXPECT_EQ(meshFileFormatFromPath("a/b.c/MESH.Stl"), MeshFileFormat::Stl);
    EXPECT_FALSE(meshFileFormatFromPath("a.ply/mesh").has_value());
}
