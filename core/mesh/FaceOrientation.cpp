#include "core/mesh/FaceOrientation.h"

#include <Eigen/Geometry>

#include <algorithm>

namespace qs {
namespace {

/// Sign of normal . (view - p) of cell (r, c) in the grid order, 0 for an invalid or degenerate cell.
int cellVote(const QuadGrid& g, int r, int c) noexcept {
    if (!g.valid(r, c) || !g.valid(r, c + 1) || !g.valid(r + 1, c) || !g.valid(r + 1, c + 1)) return 0;
    const Eigen::Vector3d p = g.position(r, c).cast<double>();
    const Eigen::Vector3d ec = g.position(r, c + 1).cast<double>() - p;
    const Eigen::Vector3d er = g.position(r + 1, c).cast<double>() - p;
    const Eigen::Vector3d view = 0.5 * (g.rowInfo(r).laserOrigin + g.rowInfo(r + 1).laserOrigin);
    const double dot = ec.cross(er).dot(view - p);
    return dot > 0.0 ? 1 : dot < 0.0 ? -1 : 0;
}

}  // namespace

FaceWinding decideFaceWinding(const QuadGrid& grid) {
    const int cellRows = grid.rows() - 1, cellCols = grid.cols() - 1;
    if (cellRows < 1 || cellCols < 1) return FaceWinding::Forward;
    // About 32 x 32 cells on an even lattice: a few hundred cache lines of a grid that may be
    // 100 MB, so deciding costs nothing next to writing the faces.
    constexpr int kPerAxis = 32;
    const int rs = std::max(1, cellRows / kPerAxis), cs = std::max(1, cellCols / kPerAxis);
    long long vote = 0, votes = 0;
    for (int r = rs / 2; r < cellRows; r += rs)
        for (int c = cs / 2; c < cellCols; c += cs) {
            const int v = cellVote(grid, r, c);
            vote += v;
            votes += v != 0 ? 1 : 0;
        }
    if (votes < 16 && (rs > 1 || cs > 1)) {
        // Sparse grid (most sampled cells invalid): every cell votes.
        vote = 0;
        for (int r = 0; r < cellRows; ++r)
            for (int c = 0; c < cellCols; ++c) vote += cellVote(grid, r, c);
    }
    return vote < 0 ? FaceWinding::Reversed : FaceWinding::Forward;
}

FaceWinding faceWinding(const QuadGrid& grid) {
    const FaceWinding w = grid.storedFaceWinding();
    return w == FaceWinding::Auto ? decideFaceWinding(grid) : w;
}

}  // namespace qs
