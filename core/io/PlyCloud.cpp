#include "core/io/PlyCloud.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/io/FileBytes.h"
#include "core/io/PlyBodyReader.h"
#include "core/io/PlyHeader.h"

#include <cmath>
#include <limits>

namespace qs {
namespace {

int scalarProperty(const PlyElement& e, std::string_view name) {
    const int i = e.find(name);
    return i >= 0 && !e.properties[std::size_t(i)].isList ? i : -1;
}

/// Triangles of the strips in list property `list` of element e: in each strip (runs separated
/// by -1) triangle k is (v[k], v[k+1], v[k+2]), every second one flipped to keep the winding;
/// degenerate triangles (a repeated index, used to join strips) are dropped.
void readTriStrips(PlyBodyReader& rd, const PlyElement& e, int list, double vertexCount,
                   std::vector<std::array<std::uint32_t, 3>>& triangles) {
    std::vector<std::uint32_t> strip;
    auto flush = [&] {
        for (std::size_t k = 0; k + 2 < strip.size(); ++k) {
            const std::uint32_t a = strip[k], b = strip[k + 1], c = strip[k + 2];
            if (a == b || b == c || a == c) continue;
            if (k % 2 == 0) triangles.push_back({a, b, c});
            else triangles.push_back({b, a, c});
        }
        strip.clear();
    };
    for (std::uint64_t r = 0; r < e.count; ++r) {
        rd.beginRow(r);
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
            const PlyProperty& p = e.properties[k];
            if (int(k) != list) {
                rd.skip(p);
                continue;
            }
            const std::uint64_t n = rd.listCount(p.countType);
            for (std::uint64_t j = 0; j < n; ++j) {
                const double id = rd.scalar(p.type);
                if (id == -1.0) {
                    flush();
                    continue;
                }
                if (!(id >= 0.0 && id < vertexCount))
                    rd.fail("tristrips vertex index " + formatNumber(id, 17) + " (position " + std::to_string(j) +
                            " in the list) is neither -1 (strip end) nor inside [0, " +
                            std::to_string(std::uint64_t(vertexCount)) + ")");
                strip.push_back(std::uint32_t(id));
            }
            flush();
        }
        rd.endRow();
    }
}

}  // namespace

CloudMesh parsePlyCloud(std::string_view bytes, const std::string& name) {
    const PlyHeader h = parsePlyHeader(bytes, name);
    const int vi = h.find("vertex");
    if (vi < 0) throw FormatError(name, "header", "PLY has no element vertex: nothing to read as points");
    const PlyElement& ve = h.elements[std::size_t(vi)];
    const int ix = scalarProperty(ve, "x"), iy = scalarProperty(ve, "y"), iz = scalarProperty(ve, "z");
    if (ix < 0 || iy < 0 || iz < 0)
        throw FormatError(name, "header line " + std::to_string(ve.headerLine),
                          "element vertex needs scalar properties x, y and z");
    const int inx = scalarProperty(ve, "nx"), iny = scalarProperty(ve, "ny"), inz = scalarProperty(ve, "nz");
    const bool withNormals = inx >= 0 && iny >= 0 && inz >= 0;
    const int fi = h.find("face");
    int il = -1;
    if (fi >= 0) {
        const PlyElement& fe = h.elements[std::size_t(fi)];
        il = fe.find("vertex_indices");
        if (il < 0) il = fe.find("vertex_index");
        if (il < 0 || !fe.properties[std::size_t(il)].isList || plyTypeIsFloat(fe.properties[std::size_t(il)].type))
            throw FormatError(name, "header line " + std::to_string(fe.headerLine),
                              "element face needs an integer list property vertex_indices (or vertex_index)");
    }
    // Stanford "tristrips" (one list of triangle strips, -1 restarts a strip), as some scanners and
    // older tools write instead of faces.
    const int si = h.find("tristrips");
    int sl = -1;
    if (si >= 0) {
        const PlyElement& se = h.elements[std::size_t(si)];
        sl = se.find("vertex_indices");
        if (sl < 0) sl = se.find("vertex_index");
        if (sl < 0 || !se.properties[std::size_t(sl)].isList || plyTypeIsFloat(se.properties[std::size_t(sl)].type))
            throw FormatError(name, "header line " + std::to_string(se.headerLine),
                              "element tristrips needs an integer list property vertex_indices");
    }
    const bool withFaces = (fi >= 0 && h.elements[std::size_t(fi)].count > 0) || (si >= 0 && h.elements[std::size_t(si)].count > 0);
    // Indices are checked against the header's vertex count, so the elements may come in any
    // order (the PLY format allows face before vertex).
    const double vertexCount = double(ve.count);

    CloudMesh out;
    PlyBodyReader rd(bytes, h, name);
    std::vector<std::uint32_t> poly;
    for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
        const PlyElement& e = h.elements[ei];
        if (int(ei) != vi && int(ei) != fi && int(ei) != si) {
            rd.skipElement(e);
            continue;
        }
        rd.beginElement(e);
        if (int(ei) == vi) {
            if (e.count > std::numeric_limits<std::uint32_t>::max())
                rd.fail("more than 2^32 - 1 vertices (" + std::to_string(e.count) + ")");
            out.points.reserve(std::size_t(e.count));
            if (withNormals) out.normals.reserve(std::size_t(e.count));
            for (std::uint64_t r = 0; r < e.count; ++r) {
                rd.beginRow(r);
                double v[3] = {0, 0, 0}, n[3] = {0, 0, 0};
                for (std::size_t k = 0; k < e.properties.size(); ++k) {
                    const PlyProperty& p = e.properties[k];
                    if (p.isList) {
                        rd.skip(p);
                        continue;
                    }
                    const double x = rd.scalar(p.type);
                    const int ik = int(k);
                    if (ik == ix) v[0] = x;
                    else if (ik == iy) v[1] = x;
                    else if (ik == iz) v[2] = x;
                    else if (ik == inx) n[0] = x;
                    else if (ik == iny) n[1] = x;
                    else if (ik == inz) n[2] = x;
                }
                rd.endRow();
                const Eigen::Vector3f pf{float(v[0]), float(v[1]), float(v[2])};
                if (!pf.allFinite()) {
                    if (withFaces)
                        rd.fail("vertex (" + formatNumber(v[0], 9) + ", " + formatNumber(v[1], 9) + ", " +
                                formatNumber(v[2], 9) + ") is not finite (not allowed in a PLY with faces)");
                    ++out.droppedNonFinite;
                    continue;
                }
                const Eigen::Vector3f nf{float(n[0]), float(n[1]), float(n[2])};
                if (withNormals && !nf.allFinite())
                    rd.fail("normal (" + formatNumber(n[0], 9) + ", " + formatNumber(n[1], 9) + ", " +
                            formatNumber(n[2], 9) + ") is not finite");
                out.points.push_back(pf);
                if (withNormals) out.normals.push_back(nf);
            }
            continue;
        }
        if (int(ei) == si) {
            readTriStrips(rd, e, sl, vertexCount, out.triangles);
            continue;
        }
        // The face element.
        out.triangles.reserve(out.triangles.size() + std::size_t(e.count));
        for (std::uint64_t r = 0; r < e.count; ++r) {
            rd.beginRow(r);
            for (std::size_t k = 0; k < e.properties.size(); ++k) {
                const PlyProperty& p = e.properties[k];
                if (int(k) != il) {
                    rd.skip(p);
                    continue;
                }
                const std::uint64_t n = rd.listCount(p.countType);
                if (n < 3) rd.fail("a face needs at least 3 vertex indices, got " + std::to_string(n));
                if (n > 1'000'000) rd.fail("a face with " + std::to_string(n) + " vertex indices (corrupt list length?)");
                poly.clear();
                for (std::uint64_t j = 0; j < n; ++j) {
                    const double id = rd.scalar(p.type);
                    if (!(id >= 0.0 && id < vertexCount))
                        rd.fail("vertex index " + formatNumber(id, 17) + " (position " + std::to_string(j) +
                                " in the list) is outside [0, " + std::to_string(ve.count) + ")");
                    poly.push_back(std::uint32_t(id));
                }
                for (std::size_t j = 1; j + 1 < poly.size(); ++j) out.triangles.push_back({poly[0], poly[j], poly[j + 1]});
            }
            rd.endRow();
        }
    }
    rd.finish();
    return out;
}

CloudMesh readPlyCloud(const std::string& path) { return parsePlyCloud(readFileBytes(path), path); }

}  // namespace qs
