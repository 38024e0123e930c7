#include "ui/models/Exports.h"

#include "core/common/Error.h"
#include "core/io/MeshFileWriter.h"
#include "core/io/MeshPly.h"
#include "core/nurbs/SurfaceJson.h"

#include <cmath>
#include <limits>

namespace qs::ui {

void exportMesh(const QuadGrid& grid, const std::string& path) { writeMeshFile(grid, path); }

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
