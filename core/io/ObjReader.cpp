#include "core/io/ObjReader.h"

#include "core/common/Error.h"
#include "core/io/FileBytes.h"
#include "core/io/TextCursor.h"

#include <limits>

namespace qs {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

/// Resolves a 1-based (or negative, relative) OBJ index against `count` defined elements.
bool resolveIndex(std::string_view tok, std::size_t count, std::uint32_t& out) noexcept {
    std::int64_t i = 0;
    if (!parseInt64(tok, i) || i == 0) return false;
    const std::int64_t r = i > 0 ? i - 1 : std::int64_t(count) + i;
    if (r < 0 || r >= std::int64_t(count)) return false;
    out = std::uint32_t(r);
    return true;
}

}  // namespace

bool looksLikeObj(std::string_view bytes) noexcept {
    TextCursor cur(skipUtf8Bom(bytes));
    std::string_view line;
    for (int i = 0; i < 64 && cur.nextLine(line); ++i) {
        TokenSplitter t(line);
        std::string_view kw;
        if (!t.next(kw) || kw[0] == '#') continue;
        return kw == "v" || kw == "vn" || kw == "vt" || kw == "f" || kw == "o" || kw == "g" || kw == "mtllib" ||
               kw == "usemtl" || kw == "s";
    }
    return false;
}

CloudMesh parseObj(std::string_view bytes, const std::string& name) {
    CloudMesh m;
    std::vector<Eigen::Vector3f> vn;
    std::vector<std::uint32_t> vertexNormal;  // per vertex: index into vn or kNone
    bool facesNameNormals = false;
    std::vector<std::uint32_t> poly;
    TextCursor cur(skipUtf8Bom(bytes));
    std::string_view raw;
    std::string joined;  // a statement continued over several lines with '\'
    std::size_t lineNo = 0;
    while (cur.nextLine(raw)) {
        // A comment runs from '#' to the end of the line, also right after a value ("f 1 2 3# x").
        std::string_view line = raw.substr(0, raw.find('#'));
        if (!joined.empty() || (!line.empty() && line.back() == '\\')) {
            if (joined.empty()) lineNo = cur.lineNumber();
            if (!line.empty() && line.back() == '\\') {
                joined.append(line.substr(0, line.size() - 1)).push_back(' ');
                continue;
            }
            joined.append(line);
            line = joined;
        } else {
            lineNo = cur.lineNumber();
        }
        const std::string loc = "line " + std::to_string(lineNo);
        TokenSplitter t(line);
        std::string_view kw;
        if (!t.next(kw) || kw[0] == '#') {
            joined.clear();
            continue;
        }
        if (kw == "v" || kw == "vn") {
            double c[3];
            std::string_view tok;
            for (int k = 0; k < 3; ++k) {
                if (!t.next(tok) || tok[0] == '#')
                    throw FormatError(name, loc, "\"" + std::string(kw) + "\" needs 3 numbers, got " + std::to_string(k));
                if (!parseDouble(tok, c[k]))
                    throw FormatError(name, loc, "\"" + std::string(shortToken(tok)) + "\" is not a number (" +
                                                     std::string(kw) + " coordinate " + std::to_string(k) + ")");
            }
            const Eigen::Vector3f p(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
            if (!p.allFinite())
                throw FormatError(name, loc, std::string(kw) + " coordinate is not finite (or outside float range)");
            if (kw == "v") {
                if (m.points.size() >= kNone) throw FormatError(name, loc, "more than 2^32 - 1 vertices");
                m.points.push_back(p);
                vertexNormal.push_back(kNone);
            } else {
                vn.push_back(p);
            }
        } else if (kw == "f") {
            poly.clear();
            std::string_view corner;
            while (t.next(corner) && corner[0] != '#') {
                // i, i/t, i//n or i/t/n
                const std::size_t s1 = corner.find('/');
                const std::string_view vi = corner.substr(0, s1);
                std::string_view ni;
                if (s1 != std::string_view::npos) {
                    const std::size_t s2 = corner.find('/', s1 + 1);
                    if (s2 != std::string_view::npos) {
                        ni = corner.substr(s2 + 1);
                        if (ni.find('/') != std::string_view::npos)
                            throw FormatError(name, loc, "face corner \"" + std::string(shortToken(corner)) +
                                                             "\" has more than three parts (expected v, v/t, v//n or v/t/n)");
                    }
                }
                std::uint32_t v = 0;
                if (!resolveIndex(vi, m.points.size(), v))
                    throw FormatError(name, loc, "face corner \"" + std::string(shortToken(corner)) +
                                                     "\": vertex index must be a non-zero integer naming one of the " +
                                                     std::to_string(m.points.size()) + " vertices defined so far");
                if (!ni.empty()) {
                    std::uint32_t n = 0;
                    if (!resolveIndex(ni, vn.size(), n))
                        throw FormatError(name, loc, "face corner \"" + std::string(shortToken(corner)) +
                                                         "\": normal index must name one of the " +
                                                         std::to_string(vn.size()) + " normals defined so far");
                    facesNameNormals = true;
                    if (vertexNormal[v] == kNone) vertexNormal[v] = n;
                }
                poly.push_back(v);
            }
            if (poly.size() < 3)
                throw FormatError(name, loc, "a face needs at least 3 corners, got " + std::to_string(poly.size()));
            for (std::size_t k = 1; k + 1 < poly.size(); ++k) m.triangles.push_back({poly[0], poly[k], poly[k + 1]});
        }
        // Everything else (vt, vp, o, g, s, l, p, usemtl, mtllib, free-form statements) is skipped.
        joined.clear();
    }
    if (m.points.empty()) throw FormatError(name, "", "OBJ without any \"v\" vertex: nothing to read");
    if (facesNameNormals) {
        bool all = true;
        for (std::uint32_t n : vertexNormal) all = all && n != kNone;
        if (all) {
            m.normals.reserve(m.points.size());
            for (std::uint32_t n : vertexNormal) m.normals.push_back(vn[n]);
        }
    } else if (!vn.empty() && vn.size() == m.points.size()) {
        m.normals = std::move(vn);
    }
    return m;
}

CloudMesh readObj(const std::string& path) { return parseObj(readFileBytes(path), path); }

}  // namespace qs
