#include "core/io/RangeGridPly.h"

#include "core/common/Error.h"
#include "core/io/ByteSink.h"
#include "core/io/FileBytes.h"
#include "core/io/PlyBodyReader.h"
#include "core/io/PlyHeader.h"
#include "core/io/TextCursor.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace qs {
namespace {

void checkScale(double s, const std::string& name) {
    if (!(std::isfinite(s) && s > 0.0))
        throw InvalidArgument("reading " + name + ": ReadOptions::unitScaleToMm must be finite and > 0, got " +
                              std::to_string(s));
}

std::uint64_t objInfoCount(const PlyHeader& h, std::string_view key, const std::string& name) {
    for (const auto& info : h.objInfo) {
        TokenSplitter t(info);
        std::string_view k;
        std::string_view v;
        if (!t.next(k) || k != key) continue;
        std::uint64_t n = 0;
        if (!t.next(v) || !parseUInt64(v, n) || n == 0 || n > (1u << 24))
            throw FormatError(name, "header", "obj_info " + std::string(key) + " must be an integer in [1, 2^24], got \"" +
                                                  std::string(shortToken(v)) + "\"");
        return n;
    }
    throw FormatError(name, "header", "missing \"obj_info " + std::string(key) + "\": not a Stanford range-grid PLY");
}

}  // namespace

namespace {

// The file carries no sensor geometry. The Cyberware range grids of the Stanford repository are
// in the scanner's frame, seen from +z (the middle of each bunny scan lies 23-29 mm nearer +z than
// its silhouette): every row gets a viewpoint on the +z side, above the data's centre at ten
// times its extent (nearly orthographic, as the scanner's parallel sweep), and fan direction -z.
// Face writers then wind the faces towards the scanner and the triangulation's shadowed-edge test
// looks along the scanner's rays. A grid without finite points keeps the defaults.
void setRangeGridViewpoint(ScanPass& pass) {
    Eigen::AlignedBox3f box;
    for (const Scanline& l : pass.lines)
        for (const Eigen::Vector3f& p : l.points)
            if (p.allFinite()) box.extend(p);
    if (box.isEmpty()) return;
    const double extent = std::max(1.0, double(box.diagonal().norm()));
    const Eigen::Vector3d c = box.center().cast<double>();
    const Eigen::Vector3d view(c.x(), c.y(), double(box.max().z()) + 10.0 * extent);
    for (Scanline& l : pass.lines) {
        l.laserOrigin = view;
        l.fanDirection = -Eigen::Vector3d::UnitZ();
    }
}

}  // namespace

ScanPass parseRangeGridPly(std::string_view bytes, const std::string& name, const ReadOptions& options) {
    checkScale(options.unitScaleToMm, name);
    const PlyHeader h = parsePlyHeader(bytes, name);
    const std::uint64_t cols = objInfoCount(h, "num_cols", name);
    const std::uint64_t rows = objInfoCount(h, "num_rows", name);
    const int vi = h.find("vertex");
    const int gi = h.find("range_grid");
    if (vi < 0) throw FormatError(name, "header", "missing element \"vertex\" in range-grid PLY");
    if (gi < 0) throw FormatError(name, "header", "missing element \"range_grid\": not a Stanford range-grid PLY");
    const PlyElement& ve = h.elements[std::size_t(vi)];
    const PlyElement& ge = h.elements[std::size_t(gi)];
    int ix[3] = {ve.find("x"), ve.find("y"), ve.find("z")};
    for (int k = 0; k < 3; ++k)
        if (ix[k] < 0 || ve.properties[std::size_t(ix[k])].isList)
            throw FormatError(name, "header line " + std::to_string(ve.headerLine),
                              std::string("element vertex needs a scalar property \"") + "xyz"[k] + "\"");
    int li = -1;
    for (std::size_t k = 0; k < ge.properties.size(); ++k)
        if (ge.properties[k].isList) {
            li = int(k);
            break;
        }
    if (li < 0)
        throw FormatError(name, "header line " + std::to_string(ge.headerLine),
                          "element range_grid needs a list property (vertex_indices)");
    if (ge.count != rows * cols)
        throw FormatError(name, "header line " + std::to_string(ge.headerLine),
                          "element range_grid has " + std::to_string(ge.count) + " rows, expected num_rows * num_cols = " +
                              std::to_string(rows) + " * " + std::to_string(cols) + " = " + std::to_string(rows * cols));

    const float scale = float(options.unitScaleToMm);
    std::vector<Eigen::Vector3f> verts;
    // The cells' first vertex index (-1: no sample), resolved once both elements are read: the
    // PLY format allows the elements in any order (range_grid may come before vertex).
    if (rows * cols > bytes.size() - std::min<std::size_t>(bytes.size(), h.bodyOffset))
        throw FormatError(name, "header line " + std::to_string(ge.headerLine),
                          "element range_grid announces " + std::to_string(rows * cols) + " cells but the body has only " +
                              std::to_string(bytes.size() - std::min<std::size_t>(bytes.size(), h.bodyOffset)) +
                              " bytes (truncated file or wrong num_rows/num_cols)");
    std::vector<std::int64_t> cellVertex(std::size_t(rows * cols), -1);
    PlyBodyReader r(bytes, h, name);
    for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
        const PlyElement& e = h.elements[ei];
        if (int(ei) == vi) {
            r.beginElement(e);
            verts.resize(std::size_t(e.count));
            for (std::uint64_t row = 0; row < e.count; ++row) {
                r.beginRow(row);
                float v[3] = {0, 0, 0};
                for (std::size_t k = 0; k < e.properties.size(); ++k) {
                    const int which = int(k) == ix[0] ? 0 : int(k) == ix[1] ? 1 : int(k) == ix[2] ? 2 : -1;
                    if (which >= 0) v[which] = float(r.scalar(e.properties[k].type)) * scale;
                    else r.skip(e.properties[k]);
                }
                r.endRow();
                verts[std::size_t(row)] = Eigen::Vector3f(v[0], v[1], v[2]);
            }
        } else if (int(ei) == gi) {
            r.beginElement(e);
            for (std::uint64_t cell = 0; cell < rows * cols; ++cell) {
                r.beginRow(cell);
                for (std::size_t k = 0; k < e.properties.size(); ++k) {
                    const PlyProperty& p = e.properties[k];
                    if (int(k) != li) {
                        r.skip(p);
                        continue;
                    }
                    const std::uint64_t n = r.listCount(p.countType);
                    for (std::uint64_t j = 0; j < n; ++j) {
                        const double idx = r.scalar(p.type);
                        if (j > 0) continue;
                        if (!(idx >= 0.0 && idx < double(ve.count)) || idx != std::floor(idx))
                            r.fail("vertex index " + std::to_string(idx) + " is outside element vertex [0, " +
                                   std::to_string(ve.count) + ")");
                        cellVertex[std::size_t(cell)] = std::int64_t(idx);
                    }
                }
                r.endRow();
            }
        } else {
            r.skipElement(e);
        }
    }
    ScanPass pass;
    pass.gridCols = int(cols);
    pass.sensor.name = "Stanford range grid";
    pass.sensor.nominalPointsPerLine = int(cols);
    pass.lines.resize(std::size_t(rows));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::uint64_t row = 0; row < rows; ++row) {
        Scanline& l = pass.lines[std::size_t(row)];
        l.id = std::int64_t(row);
        l.points.assign(std::size_t(cols), Eigen::Vector3f(nan, nan, nan));
        for (std::uint64_t c = 0; c < cols; ++c) {
            const std::int64_t idx = cellVertex[std::size_t(row * cols + c)];
            if (idx < 0) continue;
            const Eigen::Vector3f& v = verts[std::size_t(idx)];
            if (!v.allFinite())
                throw FormatError(name, "element range_grid row " + std::to_string(row * cols + c),
                                  "cell references vertex " + std::to_string(idx) +
                                                   ", which has non-finite coordinates");
            l.points[std::size_t(c)] = v;
        }
    }
    r.finish();
    setRangeGridViewpoint(pass);
    return pass;
}

ScanPass readRangeGridPly(const std::string& path, const ReadOptions& options) {
    return parseRangeGridPly(readFileBytes(path), path, options);
}

std::string formatRangeGridPly(const ScanPass& pass, PlyEncoding encoding, const ReadOptions& options) {
    checkScale(options.unitScaleToMm, "formatRangeGridPly");
    if (!pass.isOrganized() || pass.lines.empty())
        throw InvalidArgument("formatRangeGridPly: the pass is not an organized grid (gridCols = 0 or no lines)");
    const std::size_t cols = std::size_t(pass.gridCols);
    std::vector<Eigen::Vector3f> verts;
    std::vector<std::int32_t> cell;
    cell.reserve(cols * pass.lines.size());
    for (std::size_t r = 0; r < pass.lines.size(); ++r) {
        const auto& pts = pass.lines[r].points;
        if (pts.size() != cols)
            throw InvalidArgument("formatRangeGridPly: line " + std::to_string(r) + " has " + std::to_string(pts.size()) +
                                  " points, gridCols is " + std::to_string(cols));
        for (const auto& p : pts) {
            if (p.allFinite()) {
                cell.push_back(std::int32_t(verts.size()));
                verts.push_back(p / float(options.unitScaleToMm));
            } else {
                cell.push_back(-1);
            }
        }
    }
    const bool ascii = encoding == PlyEncoding::Ascii;
    ByteSink s;
    s.text("ply\nformat ");
    s.text(ascii ? "ascii" : "binary_little_endian");
    s.text(" 1.0\nobj_info num_cols ");
    s.num(cols);
    s.text("\nobj_info num_rows ");
    s.num(pass.lines.size());
    s.text("\nelement vertex ");
    s.num(verts.size());
    s.text("\nproperty float x\nproperty float y\nproperty float z\nelement range_grid ");
    s.num(cell.size());
    s.text("\nproperty list uchar int vertex_indices\nend_header\n");
    for (const auto& v : verts) {
        if (ascii) {
            s.num(v.x());
            s.ch(' ');
            s.num(v.y());
            s.ch(' ');
            s.num(v.z());
            s.ch('\n');
        } else {
            s.raw(v.data(), 12);
        }
    }
    for (std::int32_t c : cell) {
        if (ascii) {
            if (c < 0) s.text("0\n");
            else {
                s.text("1 ");
                s.num(c);
                s.ch('\n');
            }
        } else if (c < 0) {
            s.le(std::uint8_t(0));
        } else {
            s.le(std::uint8_t(1));
            s.le(c);
        }
    }
    return std::move(s.bytes());
}

}  // namespace qs
