#include "ui/common/GridNormals.h"

#include "core/mesh/QuadGrid.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>

namespace qs::ui {

void fillGridNormals(const QuadGrid& grid, int firstRow, const std::vector<int>& rows, const std::vector<int>& cols,
                     int stride, FaceWinding winding, float* out) {
    const auto& pos = grid.positions();
    const auto& valid = grid.validity();
    const int gridRows = grid.rows(), gridCols = grid.cols();
    auto at = [&](int r, int c, const Eigen::Vector3f& fallback) -> const Eigen::Vector3f& {
        if (r < 0 || r >= gridRows || c < 0 || c >= gridCols) return fallback;
        const std::size_t i = grid.index(r, c);
        return valid[i] ? pos[i] : fallback;
    };
    const float sign = winding == FaceWinding::Reversed ? -1.0f : 1.0f;
    Eigen::Vector3f last(0.0f, 0.0f, 1.0f);
    std::size_t o = 0;
    for (int br : rows) {
        const int r = firstRow + br;
        for (int c : cols) {
            const std::size_t i = grid.index(r, c);
            Eigen::Vector3f n = last;
            if (valid[i]) {
                const Eigen::Vector3f& p = pos[i];
                const Eigen::Vector3f dc = at(r, c + stride, p) - at(r, c - stride, p);
                const Eigen::Vector3f dr = at(r + stride, c, p) - at(r - stride, c, p);
                const Eigen::Vector3f m = dc.cross(dr);
                const float len = m.norm();
                if (len > 0.0f && std::isfinite(len)) n = m * (sign / len);
            }
            last = n;
            out[o++] = n.x();
            out[o++] = n.y();
            out[o++] = n.z();
        }
    }
}

}  // namespace qs::ui
