#include "core/scene/TriangleMeshIo.h"

#include "core/common/Error.h"
#include "core/io/ObjReader.h"
#include "core/io/PlyCloud.h"
#include "core/io/StlReader.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

namespace qs {

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

void writeU32le(std::ostream& out, std::uint32_t u) {
    const char b[4] = {char(u & 0xff), char((u >> 8) & 0xff), char((u >> 16) & 0xff), char((u >> 24) & 0xff)};
    out.write(b, 4);
}
void writeF32le(std::ostream& out, float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    writeU32le(out, u);
}

TriangleMesh toTriangleMesh(CloudMesh c) {
    TriangleMesh m;
    m.vertices = std::move(c.points);
    m.faces = std::move(c.triangles);
    return m;
}

}  // namespace

TriangleMesh loadMeshStl(const std::string& path) { return toTriangleMesh(readStl(path)); }

TriangleMesh loadMeshPly(const std::string& path) { return toTriangleMesh(readPlyCloud(path)); }

TriangleMesh loadMeshObj(const std::string& path) { return toTriangleMesh(readObj(path)); }

TriangleMesh loadTriangleMesh(const std::string& path) {
    const std::string l = lower(path);
    auto ends = [&](const std::string& s) { return l.size() >= s.size() && l.compare(l.size() - s.size(), s.size(), s) == 0; };
    if (ends(".stl")) return loadMeshStl(path);
    if (ends(".ply")) return loadMeshPly(path);
    if (ends(".obj")) return loadMeshObj(path);
    throw FormatError(path, "", "unknown mesh file extension (expected .stl, .ply or .obj)");
}

void saveMeshStlBinary(const TriangleMesh& mesh, const std::string& path, const std::string& header) {
    mesh.validate();
    if (header.size() > 80 || lower(header.substr(0, std::min<std::size_t>(5, header.size()))) == "solid")
        throw InvalidArgument("saveMeshStlBinary: header must be <= 80 characters and not start with 'solid'");
    std::ofstream out(path, std::ios::binary);
    if (!out) throw FormatError(path, "", "cannot open file for writing");
    char h[80] = {};
    std::memcpy(h, header.data(), header.size());
    out.write(h, 80);
    writeU32le(out, static_cast<std::uint32_t>(mesh.faces.size()));
    for (const auto& f : mesh.faces) {
        const Eigen::Vector3f& a = mesh.vertices[f[0]];
        const Eigen::Vector3f& b = mesh.vertices[f[1]];
        const Eigen::Vector3f& c = mesh.vertices[f[2]];
        Eigen::Vector3f n = (b - a).cross(c - a);
        if (n.norm() > 0) n.normalize();
        for (int k = 0; k < 3; ++k) writeF32le(out, n[k]);
        for (const auto* v : {&a, &b, &c})
            for (int k = 0; k < 3; ++k) writeF32le(out, (*v)[k]);
        out.write("\0\0", 2);
    }
    if (!out) throw FormatError(path, "", "write failed (disk full?)");
}

}  // namespace qs
