#include "core/io/MeshFileWriter.h"

#include "core/common/Error.h"
#include "core/io/MeshObj.h"
#include "core/io/MeshStl.h"
#include "core/mesh/GridTriangulation.h"

#include <algorithm>
#include <cctype>

namespace qs {

namespace {

std::string lowerExtension(const std::string& path) {
    const std::size_t dot = path.find_last_of('.');
    const std::size_t slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
    std::string ext = path.substr(dot);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

}  // namespace

std::optional<MeshFileFormat> meshFileFormatOf(const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext == ".ply") return MeshFileFormat::Ply;
    if (ext == ".stl") return MeshFileFormat::Stl;
    if (ext == ".obj") return MeshFileFormat::Obj;
    return std::nullopt;
}

void writeMeshFile(const QuadGrid& grid, const std::string& path, const std::vector<MeshScalar>& extra,
                   const MeshFileWriteOptions& options) {
    const std::optional<MeshFileFormat> format = meshFileFormatOf(path);
    if (!format) {
        const std::string ext = lowerExtension(path);
        throw FormatError(path, "",
                          (ext.empty() ? std::string("no extension") : "unknown extension '" + ext + "'") +
                              ": not a mesh format (use .ply, .stl or .obj)");
    }
    if (*format != MeshFileFormat::Ply && !extra.empty())
        throw InvalidArgument("writeMeshFile: " + path + ": " + std::to_string(extra.size()) + " extra scalar(s) ('" +
                              extra.front().name + "'...) need a .ply path; STL and OBJ cannot carry them");
    switch (*format) {
        case MeshFileFormat::Ply: {
            MeshPlyWriteOptions o;
            if (options.ascii) o.encoding = PlyEncoding::Ascii;
            writeMeshPly(grid, path, extra, o);
            return;
        }
        case MeshFileFormat::Stl:
            writeMeshStl(grid, triangulateGrid(grid), path, options.ascii ? StlEncoding::Ascii : StlEncoding::Binary);
            return;
        case MeshFileFormat::Obj:
            writeMeshObj(grid, triangulateGrid(grid), path);
            return;
    }
}

}  // namespace qs
