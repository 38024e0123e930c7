#include "core/io/StlReader.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/io/FileBytes.h"
#include "core/io/TextCursor.h"

#include <algorithm>
#include <cstring>
#include <unordered_map>

namespace qs {
namespace {

std::uint32_t loadU32le(const char* p) noexcept {
    return std::uint32_t(std::uint8_t(p[0])) | std::uint32_t(std::uint8_t(p[1])) << 8 |
           std::uint32_t(std::uint8_t(p[2])) << 16 | std::uint32_t(std::uint8_t(p[3])) << 24;
}

float loadF32le(const char* p) noexcept {
    const std::uint32_t u = loadU32le(p);
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

bool equalsNoCase(std::string_view a, std::string_view b) noexcept {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        char x = a[i], y = b[i];
        if (x >= 'A' && x <= 'Z') x = char(x - 'A' + 'a');
        if (y >= 'A' && y <= 'Z') y = char(y - 'A' + 'a');
        if (x != y) return false;
    }
    return true;
}

/// Welds corners by their exact bit pattern (+0 and -0 are different keys; harmless).
class Welder {
public:
    explicit Welder(CloudMesh& m) : m_mesh(m) {}
    std::uint32_t get(const Eigen::Vector3f& v) {
        Key k;
        std::memcpy(k.bits, v.data(), 12);
        const auto [it, inserted] = m_index.emplace(k, std::uint32_t(m_mesh.points.size()));
        if (inserted) m_mesh.points.push_back(v);
        return it->second;
    }

private:
    struct Key {
        std::uint32_t bits[3];
        bool operator==(const Key& o) const noexcept { return std::memcmp(bits, o.bits, 12) == 0; }
    };
    struct Hash {
        std::size_t operator()(const Key& k) const noexcept {
            std::uint64_t h = 1469598103934665603ull;
            for (std::uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
            return std::size_t(h ^ (h >> 29));
        }
    };
    CloudMesh& m_mesh;
    std::unordered_map<Key, std::uint32_t, Hash> m_index;
};

bool sizeRule(std::string_view b) noexcept {
    return b.size() >= 84 && std::uint64_t(84) + std::uint64_t(loadU32le(b.data() + 80)) * 50 == b.size();
}

bool startsWithSolid(std::string_view b) noexcept {
    std::size_t i = 0;
    while (i < b.size() && TokenSplitter::isSpace(b[i])) ++i;
    return b.size() - i >= 5 && equalsNoCase(b.substr(i, 5), "solid");
}

CloudMesh parseBinary(std::string_view b, const std::string& name) {
    const std::uint32_t count = loadU32le(b.data() + 80);
    if (count == 0) throw FormatError(name, "byte offset 80", "binary STL with 0 triangles: nothing to read");
    CloudMesh m;
    Welder w(m);
    m.triangles.reserve(count);
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::size_t at = 84 + std::size_t(i) * 50;
        const char* p = b.data() + at + 12;
        std::array<std::uint32_t, 3> f{};
        for (int k = 0; k < 3; ++k) {
            const Eigen::Vector3f v(loadF32le(p + 12 * k), loadF32le(p + 12 * k + 4), loadF32le(p + 12 * k + 8));
            if (!v.allFinite())
                throw FormatError(name, "triangle " + std::to_string(i) + " (byte offset " + std::to_string(at) + ")",
                                  "corner " + std::to_string(k) + " (" + formatNumber(v.x(), 9) + ", " +
                                      formatNumber(v.y(), 9) + ", " + formatNumber(v.z(), 9) + ") is not finite");
            f[std::size_t(k)] = w.get(v);
        }
        m.triangles.push_back(f);
    }
    return m;
}

CloudMesh parseAscii(std::string_view b, const std::string& name) {
    CloudMesh m;
    Welder w(m);
    TextCursor cur(b);
    std::string_view line;
    std::vector<std::uint32_t> facet;
    bool inSolid = false, sawSolid = false, inLoop = false;
    auto loc = [&] { return "line " + std::to_string(cur.lineNumber()); };
    while (cur.nextLine(line)) {
        TokenSplitter t(line);
        std::string_view kw;
        if (!t.next(kw)) continue;
        if (equalsNoCase(kw, "solid")) {
            if (inSolid) throw FormatError(name, loc(), "\"solid\" inside a solid (missing endsolid?)");
            inSolid = sawSolid = true;
        } else if (!inSolid) {
            throw FormatError(name, loc(), "expected \"solid\", got \"" + std::string(shortToken(kw)) + "\"");
        } else if (equalsNoCase(kw, "vertex")) {
            if (!inLoop) throw FormatError(name, loc(), "\"vertex\" outside \"outer loop\" ... \"endloop\"");
            double v[3];
            std::string_view tok;
            for (double& x : v) {
                if (!t.next(tok)) throw FormatError(name, loc(), "expected three numbers after \"vertex\"");
                if (!parseDouble(tok, x))
                    throw FormatError(name, loc(), "\"" + std::string(shortToken(tok)) + "\" is not a number");
            }
            const Eigen::Vector3f vf{float(v[0]), float(v[1]), float(v[2])};
            if (!vf.allFinite()) throw FormatError(name, loc(), "vertex coordinate is not finite (or outside float range)");
            facet.push_back(w.get(vf));
        } else if (equalsNoCase(kw, "outer")) {
            if (inLoop) throw FormatError(name, loc(), "\"outer loop\" inside a loop (missing endloop?)");
            inLoop = true;
            facet.clear();
        } else if (equalsNoCase(kw, "endloop")) {
            if (!inLoop) throw FormatError(name, loc(), "\"endloop\" without \"outer loop\"");
            if (facet.size() < 3)
                throw FormatError(name, loc(), "a facet needs at least 3 vertices, got " + std::to_string(facet.size()));
            for (std::size_t k = 1; k + 1 < facet.size(); ++k) m.triangles.push_back({facet[0], facet[k], facet[k + 1]});
            inLoop = false;
        } else if (equalsNoCase(kw, "endsolid")) {
            if (inLoop) throw FormatError(name, loc(), "\"endsolid\" inside a loop (missing endloop?)");
            inSolid = false;
        } else if (!equalsNoCase(kw, "facet") && !equalsNoCase(kw, "endfacet")) {
            throw FormatError(name, loc(), "unexpected keyword \"" + std::string(shortToken(kw)) + "\" in ascii STL");
        }
    }
    if (!sawSolid) throw FormatError(name, "line 1", "not an STL file (no \"solid\" keyword)");
    if (inSolid) throw FormatError(name, loc(), "ascii STL ends without \"endsolid\" (truncated file?)");
    if (m.triangles.empty()) throw FormatError(name, "", "ascii STL without any facet: nothing to read");
    return m;
}

/// Binary content (a NUL byte in the first 4 KB) after a header that starts with "solid".
bool binaryWithSolidHeader(std::string_view b) noexcept {
    return b.size() >= 84 && startsWithSolid(b) &&
           std::memchr(b.data(), '\0', std::min<std::size_t>(b.size(), 4096)) != nullptr;
}

}  // namespace

bool looksLikeBinaryStl(std::string_view b) noexcept {
    if (!sizeRule(b)) return false;
    // An ascii file whose size happens to fit the rule: text "solid ... facet" and no NUL byte.
    if (!looksLikeAsciiStl(b)) return true;
    return std::memchr(b.data(), '\0', std::min<std::size_t>(b.size(), 4096)) != nullptr;
}

bool looksLikeAsciiStl(std::string_view b) noexcept {
    if (!startsWithSolid(b)) return false;
    const std::string_view head = b.substr(0, 4096);
    TextCursor cur(head);
    std::string_view line;
    while (cur.nextLine(line)) {
        TokenSplitter t(line);
        std::string_view kw;
        if (t.next(kw) && (equalsNoCase(kw, "facet") || equalsNoCase(kw, "endsolid"))) return true;
    }
    return false;
}

bool looksLikeStl(std::string_view b) noexcept {
    return looksLikeBinaryStl(b) || looksLikeAsciiStl(skipUtf8Bom(b)) || binaryWithSolidHeader(b);
}

CloudMesh parseStl(std::string_view bytes, const std::string& name) {
    if (looksLikeBinaryStl(bytes)) return parseBinary(bytes, name);
    // A binary file whose 80-byte header starts with "solid" but whose size does not fit its
    // triangle count: report the size, not an ascii keyword error on binary bytes.
    if (startsWithSolid(skipUtf8Bom(bytes)) && !binaryWithSolidHeader(bytes)) return parseAscii(skipUtf8Bom(bytes), name);
    if (bytes.size() < 84)
        throw FormatError(name, "byte offset 0", "too short for a binary STL (" + std::to_string(bytes.size()) +
                                                     " bytes, at least 84) and does not start with \"solid\"");
    throw FormatError(name, "byte offset 80",
                      "binary STL announces " + std::to_string(loadU32le(bytes.data() + 80)) + " triangles, i.e. " +
                          std::to_string(std::uint64_t(84) + std::uint64_t(loadU32le(bytes.data() + 80)) * 50) +
                          " bytes, but the file has " + std::to_string(bytes.size()) + " (truncated or not an STL)");
}

CloudMesh readStl(const std::string& path) { return parseStl(readFileBytes(path), path); }

}  // namespace qs
