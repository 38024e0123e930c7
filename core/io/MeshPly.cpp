#include "core/io/MeshPly.h"

#include "core/common/Error.h"
#include "core/io/ByteSink.h"
#include "core/io/FileBytes.h"
#include "core/io/PlyBodyReader.h"
#include "core/io/PlyHeader.h"
#include "core/io/TextCursor.h"
#include "core/mesh/FaceOrientation.h"

#include <cmath>
#include <cstring>

namespace qs {
namespace {

const char* const kFixed[] = {"x", "y", "z", "valid", "weight", "gap_id"};

bool validName(const std::string& n) {
    if (n.empty() || n.size() > 64) return false;
    for (std::size_t i = 0; i < n.size(); ++i) {
        const char c = n[i];
        const bool alpha = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
        if (!(alpha || (i > 0 && c >= '0' && c <= '9'))) return false;
    }
    for (const char* f : kFixed)
        if (n == f) return false;
    return true;
}

bool cellValid(const QuadGrid& g, int r, int c) noexcept {
    return g.valid(r, c) && g.valid(r, c + 1) && g.valid(r + 1, c + 1) && g.valid(r + 1, c);
}

}  // namespace

const MeshScalar* MeshPlyData::scalar(std::string_view n) const noexcept {
    for (const auto& s : scalars)
        if (s.name == n) return &s;
    return nullptr;
}

std::size_t countValidCells(const QuadGrid& g) noexcept {
    std::size_t n = 0;
    for (int r = 0; r + 1 < g.rows(); ++r)
        for (int c = 0; c + 1 < g.cols(); ++c) n += cellValid(g, r, c) ? 1 : 0;
    return n;
}

std::string formatMeshPly(const QuadGrid& g, const std::vector<MeshScalar>& extra, const MeshPlyWriteOptions& options) {
    for (std::size_t i = 0; i < extra.size(); ++i) {
        if (!validName(extra[i].name))
            throw InvalidArgument("writeMeshPly: extra scalar name \"" + extra[i].name +
                                  "\" must match [A-Za-z_][A-Za-z0-9_]{0,63} and differ from x y z valid weight gap_id");
        if (extra[i].values.size() != g.knotCount())
            throw InvalidArgument("writeMeshPly: extra scalar \"" + extra[i].name + "\" has " +
                                  std::to_string(extra[i].values.size()) + " values, the grid has " +
                                  std::to_string(g.knotCount()) + " knots");
        for (std::size_t j = 0; j < i; ++j)
            if (extra[j].name == extra[i].name)
                throw InvalidArgument("writeMeshPly: extra scalar \"" + extra[i].name + "\" given twice");
    }
    const bool ascii = options.encoding == PlyEncoding::Ascii;
    const std::size_t faces = countValidCells(g);
    ByteSink s;
    s.reserve(512 + g.knotCount() * (ascii ? 48 : 21 + 4 * extra.size()) + faces * (ascii ? 40 : 17));
    s.text("ply\nformat ");
    s.text(ascii ? "ascii" : "binary_little_endian");
    s.text(" 1.0\ncomment quadscan mesh rows ");
    s.num(g.rows());
    s.text(" cols ");
    s.num(g.cols());
    s.text("\nelement vertex ");
    s.num(g.knotCount());
    s.text("\nproperty float x\nproperty float y\nproperty float z\nproperty uchar valid\nproperty float weight\n"
           "property int gap_id\n");
    for (const auto& e : extra) {
        s.text("property float ");
        s.text(e.name);
        s.ch('\n');
    }
    s.text("element face ");
    s.num(faces);
    s.text("\nproperty list uchar int vertex_indices\nend_header\n");

    const auto& pos = g.positions();
    const auto& w = g.weights();
    const auto& v = g.validity();
    const auto& gid = g.gapIds();
    for (std::size_t i = 0; i < g.knotCount(); ++i) {
        if (ascii) {
            s.num(pos[i].x());
            s.ch(' ');
            s.num(pos[i].y());
            s.ch(' ');
            s.num(pos[i].z());
            s.ch(' ');
            s.ch(v[i] ? '1' : '0');
            s.ch(' ');
            s.num(w[i]);
            s.ch(' ');
            s.num(gid[i]);
            for (const auto& e : extra) {
                s.ch(' ');
                s.num(e.values[i]);
            }
            s.ch('\n');
        } else {
            s.raw(pos[i].data(), 12);
            s.le(std::uint8_t(v[i] ? 1 : 0));
            s.le(w[i]);
            s.le(gid[i]);
            for (const auto& e : extra) s.le(e.values[i]);
        }
    }
    const FaceWinding winding = faceWinding(g);
    for (int r = 0; r + 1 < g.rows(); ++r)
        for (int c = 0; c + 1 < g.cols(); ++c) {
            if (!cellValid(g, r, c)) continue;
            const auto corners = cellQuad(std::uint32_t(g.index(r, c)), std::uint32_t(g.cols()), winding);
            const std::int32_t q[4] = {std::int32_t(corners[0]), std::int32_t(corners[1]), std::int32_t(corners[2]),
                                       std::int32_t(corners[3])};
            if (ascii) {
                s.ch('4');
                for (auto k : q) {
                    s.ch(' ');
                    s.num(k);
                }
                s.ch('\n');
            } else {
                s.le(std::uint8_t(4));
                s.raw(q, 16);
            }
        }
    return std::move(s.bytes());
}

void writeMeshPly(const QuadGrid& grid, const std::string& path, const std::vector<MeshScalar>& extra,
                  const MeshPlyWriteOptions& options) {
    if (grid.knotCount() > std::size_t(2147483647))
        throw InvalidArgument("writeMeshPly: grid of " + std::to_string(grid.knotCount()) + " knots exceeds int32 indices");
    writeFileBytes(path, formatMeshPly(grid, extra, options));
}

MeshPlyData parseMeshPly(std::string_view bytes, const std::string& name) {
    const PlyHeader h = parsePlyHeader(bytes, name);
    std::int64_t rows = -1;
    std::int64_t cols = -1;
    for (const auto& c : h.comments) {
        TokenSplitter t(c);
        std::string_view a, b, rk, rv, ck, cv;
        if (t.next(a) && a == "quadscan" && t.next(b) && b == "mesh") {
            if (!t.next(rk) || rk != "rows" || !t.next(rv) || !parseInt64(rv, rows) || !t.next(ck) || ck != "cols" ||
                !t.next(cv) || !parseInt64(cv, cols) || rows < 0 || cols < 0 || rows > (1 << 24) || cols > (1 << 24))
                throw FormatError(name, "header", "malformed \"comment quadscan mesh rows R cols C\": \"" + c + "\"");
        }
    }
    if (rows < 0) throw FormatError(name, "header", "missing \"comment quadscan mesh rows R cols C\": not a QuadScan mesh PLY");
    const int vi = h.find("vertex");
    if (vi < 0) throw FormatError(name, "header", "missing element \"vertex\"");
    const PlyElement& ve = h.elements[std::size_t(vi)];
    if (ve.count != std::uint64_t(rows) * std::uint64_t(cols))
        throw FormatError(name, "header line " + std::to_string(ve.headerLine),
                          "element vertex has " + std::to_string(ve.count) + " rows, expected rows * cols = " +
                              std::to_string(rows) + " * " + std::to_string(cols));
    for (std::size_t k = 0; k < 6; ++k)
        if (k >= ve.properties.size() || ve.properties[k].name != kFixed[k] || ve.properties[k].isList)
            throw FormatError(name, "header line " + std::to_string(ve.headerLine),
                              "vertex property " + std::to_string(k) + " must be scalar \"" + kFixed[k] +
                                  "\" (x y z valid weight gap_id, then extra scalars)");

    MeshPlyData out;
    PlyBodyReader r(bytes, h, name);
    for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
        const PlyElement& e = h.elements[ei];
        if (int(ei) == vi) {
            r.beginElement(e);  // checks the file can hold the rows before allocating them
            out.grid = QuadGrid(int(rows), int(cols));
            std::vector<int> extraSlot(e.properties.size(), -1);
            for (std::size_t k = 6; k < e.properties.size(); ++k)
                if (!e.properties[k].isList) {
                    extraSlot[k] = int(out.scalars.size());
                    out.scalars.push_back(MeshScalar{e.properties[k].name, std::vector<float>(std::size_t(e.count))});
                }
            auto& pos = out.grid.positions();
            auto& w = out.grid.weights();
            auto& v = out.grid.validity();
            auto& gid = out.grid.gapIds();
            for (std::uint64_t row = 0; row < e.count; ++row) {
                r.beginRow(row);
                const std::size_t i = std::size_t(row);
                float xyz[3];
                for (int k = 0; k < 3; ++k) xyz[k] = float(r.scalar(e.properties[std::size_t(k)].type));
                const double valid = r.scalar(e.properties[3].type);
                const double weight = r.scalar(e.properties[4].type);
                const double gap = r.scalar(e.properties[5].type);
                if (valid != 0.0 && valid != 1.0) r.fail("valid must be 0 or 1, got " + std::to_string(valid));
                if (!(std::fabs(gap) <= 2147483647.0) || gap != std::floor(gap))
                    r.fail("gap_id must be an int32, got " + std::to_string(gap));
                pos[i] = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
                w[i] = float(weight);
                v[i] = valid != 0.0 ? 1 : 0;
                gid[i] = std::int32_t(gap);
                if (v[i] && (!pos[i].allFinite() || !std::isfinite(w[i])))
                    r.fail("valid knot with non-finite position or weight");
                for (std::size_t k = 6; k < e.properties.size(); ++k) {
                    if (extraSlot[k] >= 0)
                        out.scalars[std::size_t(extraSlot[k])].values[i] = float(r.scalar(e.properties[k].type));
                    else
                        r.skip(e.properties[k]);
                }
                r.endRow();
            }
        } else if (e.name == "face") {
            r.beginElement(e);
            out.faceCount = std::size_t(e.count);
            // The faces' winding is kept with the grid, so that writing it again keeps it: a quad
            // whose second corner is (r, c+1) is Forward, (r+1, c) Reversed (majority of the quads).
            std::uint64_t forward = 0, reversed = 0;
            for (std::uint64_t row = 0; row < e.count; ++row) {
                r.beginRow(row);
                for (const auto& p : e.properties) {
                    if (!p.isList) {
                        r.skip(p);
                        continue;
                    }
                    const std::uint64_t n = r.listCount(p.countType);
                    double first = 0.0, second = 0.0;
                    for (std::uint64_t j = 0; j < n; ++j) {
                        const double idx = r.scalar(p.type);
                        if (!(idx >= 0.0 && idx < double(ve.count)))
                            r.fail("face index " + std::to_string(idx) + " is outside element vertex [0, " +
                                   std::to_string(ve.count) + ")");
                        if (j == 0) first = idx;
                        if (j == 1) second = idx;
                    }
                    if (n == 4) {
                        forward += second - first == 1.0 ? 1 : 0;
                        reversed += second - first == double(cols) && cols != 1 ? 1 : 0;
                    }
                }
                r.endRow();
            }
            if (forward + reversed > 0)
                out.grid.setFaceWinding(reversed > forward ? FaceWinding::Reversed : FaceWinding::Forward);
        } else {
            r.skipElement(e);
        }
    }
    r.finish();
    return out;
}

MeshPlyData readMeshPly(const std::string& path) { return parseMeshPly(readFileBytes(path), path); }

}  // namespace qs
