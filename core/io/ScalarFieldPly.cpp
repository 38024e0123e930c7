#include "core/io/ScalarFieldPly.h"

#include "core/common/Error.h"
#include "core/io/ByteSink.h"
#include "core/io/FileBytes.h"
#include "core/mesh/FaceOrientation.h"

#include <cstdint>
#include <limits>

namespace qs {

std::string formatScalarFieldPly(const QuadGrid& grid, const std::vector<MeshScalar>& scalars, PlyEncoding encoding) {
    for (const MeshScalar& s : scalars) {
        bool ok = !s.name.empty() && !(s.name[0] >= '0' && s.name[0] <= '9') && s.name != "weight";
        for (char c : s.name) ok = ok && ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_');
        if (!ok) throw InvalidArgument("writeScalarFieldPly: bad scalar name \"" + s.name + "\" (expected [A-Za-z_][A-Za-z0-9_]*, not weight)");
        if (s.values.size() != grid.knotCount())
            throw InvalidArgument("writeScalarFieldPly: scalar " + s.name + " has " + std::to_string(s.values.size()) +
                                  " values, the grid " + std::to_string(grid.knotCount()) + " knots");
    }
    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> vertexOf(grid.knotCount(), kNone);
    std::uint32_t n = 0;
    for (std::size_t i = 0; i < grid.knotCount(); ++i)
        if (grid.validity()[i] && grid.positions()[i].allFinite()) vertexOf[i] = n++;
    std::vector<std::array<std::uint32_t, 4>> quads;
    const FaceWinding winding = faceWinding(grid);
    for (int r = 0; r + 1 < grid.rows(); ++r)
        for (int c = 0; c + 1 < grid.cols(); ++c) {
            const auto k = cellQuad(std::uint32_t(grid.index(r, c)), std::uint32_t(grid.cols()), winding);
            const std::array<std::uint32_t, 4> q{vertexOf[k[0]], vertexOf[k[1]], vertexOf[k[2]], vertexOf[k[3]]};
            if (q[0] != kNone && q[1] != kNone && q[2] != kNone && q[3] != kNone) quads.push_back(q);
        }
    const bool ascii = encoding == PlyEncoding::Ascii;
    ByteSink out;
    out.text(std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") + " 1.0\n");
    out.text("comment QuadScan scalar fields of a " + std::to_string(grid.rows()) + " x " + std::to_string(grid.cols()) +
             " grid (valid knots only)\n");
    out.text("element vertex " + std::to_string(n) + "\nproperty float x\nproperty float y\nproperty float z\n");
    out.text("property float scalar_weight\n");
    for (const MeshScalar& s : scalars) out.text("property float scalar_" + s.name + "\n");
    out.text("element face " + std::to_string(quads.size()) + "\nproperty list uchar int vertex_indices\nend_header\n");
    for (std::size_t i = 0; i < grid.knotCount(); ++i) {
        if (vertexOf[i] == kNone) continue;
        const Eigen::Vector3f& p = grid.positions()[i];
        if (ascii) {
            out.num(p.x()), out.ch(' '), out.num(p.y()), out.ch(' '), out.num(p.z()), out.ch(' '), out.num(grid.weights()[i]);
            for (const MeshScalar& s : scalars) out.ch(' '), out.num(s.values[i]);
            out.ch('\n');
        } else {
            out.le(p.x()), out.le(p.y()), out.le(p.z()), out.le(grid.weights()[i]);
            for (const MeshScalar& s : scalars) out.le(s.values[i]);
        }
    }
    for (const auto& q : quads) {
        if (ascii) {
            out.text("4");
            for (std::uint32_t v : q) out.ch(' '), out.num(v);
            out.ch('\n');
        } else {
            out.le(std::uint8_t(4));
            for (std::uint32_t v : q) out.le(std::int32_t(v));
        }
    }
    return std::move(out.bytes());
}

void writeScalarFieldPly(const QuadGrid& grid, const std::vector<MeshScalar>& scalars, const std::string& path,
                         PlyEncoding encoding) {
    writeFileBytes(path, formatScalarFieldPly(grid, scalars, encoding));
}

}  // namespace qs
