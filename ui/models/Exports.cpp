#include "ui/models/Exports.h"

#include "core/common/Error.h"
#include "core/io/MeshObj.h"
#include "core/io/MeshPly.h"
#include "core/io/MeshStl.h"
#include "core/mesh/GridTriangulation.h"
#include "core/nurbs/SurfaceJson.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

namespace qs::ui {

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

void exportMesh(const QuadGrid& grid, const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext == ".ply") writeMeshPly(grid, path);
    else if (ext == ".stl") writeMeshStl(grid, triangulateGrid(grid), path);
    else if (ext == ".obj") writeMeshObj(grid, triangulateGrid(grid), path);
    else
        throw InvalidArgument("export mesh: " + path + ": unknown extension '" + ext + "' (use .ply, .stl or .obj)");
}

void exportCurvaturePly(const QuadGrid& grid, const CurvatureField& field, const std::string& path) {
    if (field.rows != grid.rows() || field.cols != grid.cols())
        throw InvalidArgument("export curvature: the field is " + std::to_string(field.rows) + " x " +
                              std::to_string(field.cols) + " but the mesh is " + std::to_string(grid.rows()) + " x " +
                              std::to_string(grid.cols()));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    auto scalar = [&](const char* name, const std::vector<float>& values) {
        MeshScalar s{name, std::vector<float>(field.size(), nan)};
        for (std::size_t i = 0; i < field.size() && i < values.size(); ++i)
            if (field.valid[i]) s.values[i] = values[i];
        return s;
    };
    writeMeshPly(grid, path, {scalar("K", field.gaussian), scalar("H", field.mean), scalar("k1", field.k1), scalar("k2", field.k2)});
}

void exportSurfaceJson(const SurfaceFit& fit, const std::string& path) { writeSurfaceFile(fit, path); }

}  // namespace qs::ui
