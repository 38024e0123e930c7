#include "core/io/TriangleMeshWriters.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/io/ByteSink.h"
#include "core/io/FileBytes.h"
#include "core/scene/TriangleMeshIo.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

namespace qs {

namespace {

const char* typeName(VertexScalar::Type t) {
    switch (t) {
        case VertexScalar::Type::Float32: return "float";
        case VertexScalar::Type::UInt8: return "uchar";
        case VertexScalar::Type::Int32: return "int";
    }
    return "float";
}

void checkScalars(const TriangleMesh& mesh, const std::vector<VertexScalar>& scalars) {
    std::set<std::string> names{"x", "y", "z"};
    for (const VertexScalar& s : scalars) {
        const std::string who = "writeTriangleMesh: vertex scalar '" + s.name + "'";
        bool okName = !s.name.empty() && (std::isalpha(static_cast<unsigned char>(s.name[0])) || s.name[0] == '_');
        for (char c : s.name) okName = okName && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
        if (!okName) throw InvalidArgument(who + ": the name must match [A-Za-z_][A-Za-z0-9_]*");
        if (!names.insert(s.name).second) throw InvalidArgument(who + ": the name is used twice (or is x, y or z)");
        if (s.values.size() != mesh.vertices.size())
            throw InvalidArgument(who + ": " + std::to_string(s.values.size()) + " values for " +
                                  std::to_string(mesh.vertices.size()) + " vertices");
        for (std::size_t i = 0; i < s.values.size(); ++i) {
            const double v = s.values[i];
            bool ok = true;
            if (s.type == VertexScalar::Type::UInt8) ok = v >= 0.0 && v <= 255.0 && v == std::floor(v);
            if (s.type == VertexScalar::Type::Int32)
                ok = v >= double(std::numeric_limits<std::int32_t>::min()) &&
                     v <= double(std::numeric_limits<std::int32_t>::max()) && v == std::floor(v);
            if (!ok)
                throw InvalidArgument(who + ": vertex " + std::to_string(i) + " has value " + formatNumber(v, 9) +
                                      ", not a " + typeName(s.type));
        }
    }
}

std::string lowerExtension(const std::string& path) {
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot);
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

}  // namespace

std::optional<MeshFileFormat> meshFileFormatFromPath(const std::string& path) {
    const std::string e = lowerExtension(path);
    if (e == ".ply") return MeshFileFormat::Ply;
    if (e == ".stl") return MeshFileFormat::Stl;
    if (e == ".obj") return MeshFileFormat::Obj;
    return std::nullopt;
}

std::string formatTriangleMeshPly(const TriangleMesh& mesh, const std::vector<VertexScalar>& scalars, PlyEncoding encoding) {
    mesh.validate();
    checkScalars(mesh, scalars);
    const bool binary = encoding == PlyEncoding::BinaryLittleEndian;
    ByteSink s;
    s.text(binary ? "ply\nformat binary_little_endian 1.0\n" : "ply\nformat ascii 1.0\n");
    s.text("comment quadscan triangle mesh (mm)\nelement vertex ");
    s.num(mesh.vertices.size());
    s.text("\nproperty float x\nproperty float y\nproperty float z\n");
    for (const VertexScalar& sc : scalars) {
        s.text("property ");
        s.text(typeName(sc.type));
        s.ch(' ');
        s.text(sc.name);
        s.ch('\n');
    }
    s.text("element face ");
    s.num(mesh.faces.size());
    s.text("\nproperty list uchar int vertex_indices\nend_header\n");
    if (binary) s.reserve(s.size() + mesh.vertices.size() * (12 + 4 * scalars.size()) + mesh.faces.size() * 13);
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        const Eigen::Vector3f& p = mesh.vertices[i];
        if (binary) {
            s.raw(p.data(), 12);
        } else {
            s.num(p.x());
            s.ch(' ');
            s.num(p.y());
            s.ch(' ');
            s.num(p.z());
        }
        for (const VertexScalar& sc : scalars) {
            const double v = sc.values[i];
            if (binary) {
                if (sc.type == VertexScalar::Type::Float32) s.le(float(v));
                else if (sc.type == VertexScalar::Type::UInt8) s.le(std::uint8_t(v));
                else s.le(std::int32_t(v));
            } else {
                s.ch(' ');
                if (sc.type == VertexScalar::Type::Float32) s.num(float(v));
                else s.num(std::int64_t(v));
            }
        }
        if (!binary) s.ch('\n');
    }
    for (const auto& f : mesh.faces) {
        if (binary) {
            s.le(std::uint8_t(3));
            for (std::uint32_t k : f) s.le(std::int32_t(k));
        } else {
            s.ch('3');
            for (std::uint32_t k : f) {
                s.ch(' ');
                s.num(k);
            }
            s.ch('\n');
        }
    }
    return std::move(s.bytes());
}

std::string formatTriangleMeshObj(const TriangleMesh& mesh) {
    mesh.validate();
    ByteSink s;
    s.text("# quadscan triangle mesh: ");
    s.num(mesh.vertices.size());
    s.text(" vertices, ");
    s.num(mesh.faces.size());
    s.text(" triangles (mm)\n");
    for (const auto& p : mesh.vertices) {
        s.text("v ");
        s.num(p.x());
        s.ch(' ');
        s.num(p.y());
        s.ch(' ');
        s.num(p.z());
        s.ch('\n');
    }
    for (const auto& f : mesh.faces) {
        s.ch('f');
        for (std::uint32_t k : f) {
            s.ch(' ');
            s.num(std::uint64_t(k) + 1);
        }
        s.ch('\n');
    }
    return std::move(s.bytes());
}

void writeTriangleMesh(const TriangleMesh& mesh, const std::string& path, const std::vector<VertexScalar>& scalars,
                       bool ascii) {
    const auto format = meshFileFormatFromPath(path);
    if (!format)
        throw InvalidArgument("writeTriangleMesh: " + path + ": unknown mesh format '" + lowerExtension(path) +
                              "' (use .ply, .stl or .obj)");
    if (mesh.vertices.size() > std::size_t(std::numeric_limits<std::int32_t>::max()))
        throw InvalidArgument("writeTriangleMesh: " + std::to_string(mesh.vertices.size()) +
                              " vertices exceed the int32 indices of PLY/OBJ");
    switch (*format) {
        case MeshFileFormat::Ply:
            writeFileBytes(path, formatTriangleMeshPly(mesh, scalars, ascii ? PlyEncoding::Ascii : PlyEncoding::BinaryLittleEndian));
            break;
        case MeshFileFormat::Stl: saveMeshStlBinary(mesh, path, "quadscan triangle mesh"); break;
        case MeshFileFormat::Obj: writeFileBytes(path, formatTriangleMeshObj(mesh)); break;
    }
}

}  // namespace qs
