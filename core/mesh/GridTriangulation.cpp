#include "core/mesh/GridTriangulation.h"

#include "core/common/Error.h"
#include "core/mesh/FaceOrientation.h"

#include <Eigen/Geometry>

#include <cmath>
#include <string>

namespace qs {

std::vector<std::array<std::uint32_t, 4>> quadFaces(const QuadGrid& grid) {
    std::vector<std::array<std::uint32_t, 4>> quads;
    quadFaces(grid, quads);
    return quads;
}

void quadFaces(const QuadGrid& grid, std::vector<std::array<std::uint32_t, 4>>& quads) {
    quads.clear();
    const int rows = grid.rows(), cols = grid.cols();
    if (rows < 2 || cols < 2) return;
    const std::uint8_t* v = grid.validity().data();
    // Reserve the upper bound (address space only; untouched pages cost nothing). Faces are
    // written per run of fully valid cells (one size change per run, a branch-free inner loop):
    // a scanned surface has few, long runs per row.
    quads.reserve(std::size_t(rows - 1) * std::size_t(cols - 1));
    const FaceWinding w = faceWinding(grid);
    auto cellValid = [](const std::uint8_t* a, const std::uint8_t* b, int c) {
        return (a[c] & a[c + 1] & b[c] & b[c + 1]) != 0;
    };
    for (int r = 0; r + 1 < rows; ++r) {
        const std::uint32_t base = std::uint32_t(grid.index(r, 0));
        const std::uint8_t* a = v + base;
        const std::uint8_t* b = a + cols;
        int c = 0;
        while (c + 1 < cols) {
            while (c + 1 < cols && !cellValid(a, b, c)) ++c;
            const int c0 = c;
            while (c + 1 < cols && cellValid(a, b, c)) ++c;
            if (c == c0) continue;
            const std::size_t old = quads.size();
            quads.resize(old + std::size_t(c - c0));
            std::array<std::uint32_t, 4>* q = quads.data() + old;
            const std::uint32_t n = std::uint32_t(cols);
            if (w == FaceWinding::Reversed) {
                for (int k = c0; k < c; ++k) q[k - c0] = cellQuad(base + std::uint32_t(k), n, FaceWinding::Reversed);
            } else {
                for (int k = c0; k < c; ++k) q[k - c0] = cellQuad(base + std::uint32_t(k), n, FaceWinding::Forward);
            }
        }
    }
}

std::vector<std::array<std::uint32_t, 3>> triangulateGrid(const QuadGrid& grid, const TriangulationParams& params) {
    if (!(params.shadowAngleDeg >= 0.0 && params.shadowAngleDeg < 90.0))
        throw InvalidArgument("triangulateGrid: shadowAngleDeg must be in [0, 90), got " +
                              std::to_string(params.shadowAngleDeg));
    if (!(params.maxEdgeMm >= 0.0))
        throw InvalidArgument("triangulateGrid: maxEdgeMm must be >= 0, got " + std::to_string(params.maxEdgeMm));
    std::vector<std::array<std::uint32_t, 3>> tris;
    const int rows = grid.rows(), cols = grid.cols();
    if (rows < 2 || cols < 2) return tris;
    const double cosTol = std::cos(params.shadowAngleDeg * 3.14159265358979323846 / 180.0);
    const double cosTol2 = cosTol * cosTol;
    const bool shadow = params.shadowAngleDeg > 0.0;
    const double maxEdge2 = params.maxEdgeMm * params.maxEdgeMm;
    const auto& pos = grid.positions();
    const auto& val = grid.validity();

    Eigen::Vector3d view;
    // PCL's isShadowed: the edge is (nearly) parallel to the viewing ray through its midpoint.
    auto edgeOk = [&](std::uint32_t i, std::uint32_t j) {
        const Eigen::Vector3d a = pos[i].cast<double>(), b = pos[j].cast<double>();
        const Eigen::Vector3d e = b - a;
        const double len2 = e.squaredNorm();
        if (maxEdge2 > 0.0 && len2 > maxEdge2) return false;
        if (!shadow) return true;
        const Eigen::Vector3d ray = 0.5 * (a + b) - view;
        const double dot = ray.dot(e);
        return !(dot * dot > cosTol2 * ray.squaredNorm() * len2);
    };
    const FaceWinding w = faceWinding(grid);
    auto addTri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        if (edgeOk(a, b) && edgeOk(b, c) && edgeOk(c, a)) tris.push_back(orientTriangle(a, b, c, w));
    };
    for (int r = 0; r + 1 < rows; ++r) {
        view = 0.5 * (grid.rowInfo(r).laserOrigin + grid.rowInfo(r + 1).laserOrigin);
        for (int c = 0; c + 1 < cols; ++c) {
            const auto A = std::uint32_t(grid.index(r, c)), B = A + 1;
            const auto D = std::uint32_t(grid.index(r + 1, c)), C = D + 1;
            const int nValid = int(val[A]) + int(val[B]) + int(val[C]) + int(val[D]);
            if (nValid == 4) {
                const double ac = (pos[C] - pos[A]).squaredNorm();
                const double bd = (pos[D] - pos[B]).squaredNorm();
                if (ac <= bd) {
                    addTri(A, B, C);
                    addTri(A, C, D);
                } else {
                    addTri(A, B, D);
                    addTri(B, C, D);
                }
            } else if (nValid == 3 && params.partialCells) {
                if (!val[A]) addTri(B, C, D);
                else if (!val[B]) addTri(A, C, D);
                else if (!val[C]) addTri(A, B, D);
                else addTri(A, B, C);
            }
        }
    }
    return tris;
}

}  // namespace qs
