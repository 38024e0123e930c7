#include "core/io/XyzReader.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/io/FileBytes.h"
#include "core/io/TextCursor.h"

#include <cmath>
#include <string>
#include <vector>

namespace qs {
namespace {

std::string_view trim(std::string_view s) noexcept {
    while (!s.empty() && (TokenSplitter::isSpace(s.front()))) s.remove_prefix(1);
    while (!s.empty() && (TokenSplitter::isSpace(s.back()))) s.remove_suffix(1);
    return s;
}

/// The line without a '#' comment and surrounding blanks.
std::string_view content(std::string_view line) noexcept {
    const std::size_t h = line.find('#');
    return trim(h == std::string_view::npos ? line : line.substr(0, h));
}

char separatorOf(std::string_view line) noexcept {
    if (line.find(';') != std::string_view::npos) return ';';
    if (line.find(',') != std::string_view::npos) return ',';
    return ' ';
}

void split(std::string_view line, char sep, std::vector<std::string_view>& out) {
    out.clear();
    if (sep == ' ') {
        TokenSplitter t(line);
        std::string_view tok;
        while (t.next(tok)) out.push_back(tok);
        return;
    }
    std::size_t b = 0;
    for (;;) {
        const std::size_t e = line.find(sep, b);
        out.push_back(trim(line.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b)));
        if (e == std::string_view::npos) break;
        b = e + 1;
    }
    // A trailing separator ("1,2,3,") leaves an empty last field: not a column.
    if (out.size() > 1 && out.back().empty()) out.pop_back();
}

bool allNumeric(const std::vector<std::string_view>& f) noexcept {
    double d;
    for (auto t : f)
        if (!parseDouble(t, d)) return false;
    return !f.empty();
}

/// A header name without the quotes spreadsheet exports put around it ("x" or 'x').
std::string_view unquote(std::string_view s) noexcept {
    if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) s = trim(s.substr(1, s.size() - 2));
    return s;
}

std::string lower(std::string_view s) {
    std::string r(s);
    for (char& c : r)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    return r;
}

/// A "//" line that names no x, y and z column is a comment ("// exported by ..."), not the
/// CloudCompare-style header "//X Y Z".
bool isSlashComment(std::string_view c) {
    if (c.substr(0, 2) != "//") return false;
    const std::string_view h = trim(c.substr(2));
    std::vector<std::string_view> f;
    split(h, separatorOf(h), f);
    bool x = false, y = false, z = false;
    for (auto t : f) {
        const std::string n = lower(unquote(t));
        x = x || n == "x";
        y = y || n == "y";
        z = z || n == "z";
    }
    return !(x && y && z);
}

}  // namespace

bool looksLikeXyz(std::string_view bytes) noexcept {
    TextCursor cur(skipUtf8Bom(bytes));
    std::string_view line;
    std::vector<std::string_view> f;
    bool header = false;
    try {
        for (int i = 0; i < 64 && cur.nextLine(line); ++i) {
            const std::string_view c = content(line);
            if (c.empty() || isSlashComment(c)) continue;
            split(c, separatorOf(c), f);
            if (f.size() >= 3 && allNumeric(f)) return true;
            if (header) return false;
            header = true;
        }
    } catch (...) {  // allocation failure while sniffing: not recognised
    }
    return false;
}

CloudMesh parseXyz(std::string_view bytes, const std::string& name) {
    CloudMesh m;
    TextCursor cur(skipUtf8Bom(bytes));
    std::string_view line;
    std::vector<std::string_view> f;
    std::vector<std::string> header;
    std::size_t headerLine = 0;
    char sep = 0;
    std::size_t columns = 0;
    int ix = 0, iy = 1, iz = 2, inx = -1, iny = -1, inz = -1;
    bool guessNormals = false;  // no header: columns 3..5 are normals if all rows say unit length
    std::vector<Eigen::Vector3f> candidate;
    auto loc = [&] { return "line " + std::to_string(cur.lineNumber()); };
    while (cur.nextLine(line)) {
        const std::string_view c = content(line);
        if (c.empty()) continue;
        if (sep == 0) {
            const char s = separatorOf(c);
            split(c, s, f);
            if (!allNumeric(f)) {
                if (isSlashComment(c)) continue;
                if (!header.empty())
                    throw FormatError(name, loc(), "expected numbers after the header line " + std::to_string(headerLine) +
                                                       ", got \"" + std::string(shortToken(c)) + "\"");
                std::string_view h = c;
                if (h.substr(0, 2) == "//") h = trim(h.substr(2));
                split(h, separatorOf(h), f);
                for (auto t : f) header.push_back(lower(unquote(t)));
                headerLine = cur.lineNumber();
                continue;
            }
            sep = s;
            columns = f.size();
            if (columns < 3)
                throw FormatError(name, loc(), "a point needs at least 3 columns (x y z), got " + std::to_string(columns));
            if (!header.empty()) {
                auto col = [&](std::initializer_list<const char*> names) {
                    for (std::size_t k = 0; k < header.size(); ++k)
                        for (const char* n : names)
                            if (header[k] == n) return int(k);
                    return -1;
                };
                ix = col({"x"});
                iy = col({"y"});
                iz = col({"z"});
                inx = col({"nx", "normal_x", "normalx"});
                iny = col({"ny", "normal_y", "normaly"});
                inz = col({"nz", "normal_z", "normalz"});
                if (ix < 0 || iy < 0 || iz < 0)
                    throw FormatError(name, "line " + std::to_string(headerLine),
                                      "the header line names no x, y and z columns (found " + std::to_string(header.size()) +
                                          " names; expected e.g. \"x y z\" or \"X,Y,Z,Nx,Ny,Nz\")");
                if (header.size() != columns)
                    throw FormatError(name, loc(), "the header line " + std::to_string(headerLine) + " names " +
                                                       std::to_string(header.size()) + " columns but the first row has " +
                                                       std::to_string(columns));
                if (inx < 0 || iny < 0 || inz < 0) inx = iny = inz = -1;
            } else if (columns >= 6) {
                guessNormals = true;
            }
        } else {
            split(c, sep, f);
            if (f.size() != columns)
                throw FormatError(name, loc(), "expected " + std::to_string(columns) + " columns like the first row, got " +
                                                   std::to_string(f.size()));
        }
        double v[6] = {0, 0, 0, 0, 0, 0};
        const int idx[6] = {ix, iy, iz, guessNormals ? 3 : inx, guessNormals ? 4 : iny, guessNormals ? 5 : inz};
        for (int k = 0; k < 6; ++k) {
            if (idx[k] < 0) continue;
            const std::string_view tok = f[std::size_t(idx[k])];
            if (!parseDouble(tok, v[k]))
                throw FormatError(name, loc(), "column " + std::to_string(idx[k] + 1) +
                                                   (header.empty() ? std::string() : " (" + header[std::size_t(idx[k])] + ")") +
                                                   ": \"" + std::string(shortToken(tok)) + "\" is not a number");
        }
        // Only the columns used are checked; others may hold anything (e.g. a label).
        const Eigen::Vector3f p{float(v[0]), float(v[1]), float(v[2])};
        if (!p.allFinite())
            throw FormatError(name, loc(), "point (" + formatNumber(v[0], 9) + ", " + formatNumber(v[1], 9) + ", " +
                                               formatNumber(v[2], 9) + ") is not finite");
        const Eigen::Vector3f n{float(v[3]), float(v[4]), float(v[5])};
        if (idx[3] >= 0 && !n.allFinite()) {
            if (!guessNormals)
                throw FormatError(name, loc(), "normal (" + formatNumber(v[3], 9) + ", " + formatNumber(v[4], 9) + ", " +
                                                   formatNumber(v[5], 9) + ") is not finite");
            guessNormals = false;
            candidate.clear();
        }
        if (guessNormals && std::abs(n.norm() - 1.0f) > 1e-3f) {
            guessNormals = false;
            candidate.clear();
        }
        m.points.push_back(p);
        if (guessNormals || (!header.empty() && inx >= 0)) candidate.push_back(n);
    }
    if (m.points.empty())
        throw FormatError(name, "", bytes.empty() ? "empty file: no point" : "no data line: no point to read");
    if (candidate.size() == m.points.size()) m.normals = std::move(candidate);
    return m;
}

CloudMesh readXyz(const std::string& path) { return parseXyz(readFileBytes(path), path); }

}  // namespace qs
