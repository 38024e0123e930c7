#include "core/io/InputLoader.h"

#include "core/common/Error.h"
#include "core/io/FileBytes.h"
#include "core/io/ObjReader.h"
#include "core/io/Pcd.h"
#include "core/io/PlyCloud.h"
#include "core/io/PlyHeader.h"
#include "core/io/QscanFormat.h"
#include "core/io/QscanReader.h"
#include "core/io/RangeGridPly.h"
#include "core/io/RawScanPly.h"
#include "core/io/StlReader.h"
#include "core/io/TextCursor.h"
#include "core/io/XyzReader.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace qs {
namespace {

bool isQscan(std::string_view b) noexcept {
    return b.size() >= 5 && std::memcmp(b.data(), qscan::kMagic, 5) == 0;
}

bool isPcd(std::string_view b) noexcept {
    if (b.substr(0, 6) == "# .PCD") return true;
    TextCursor cur(b);
    std::string_view line;
    for (int i = 0; i < 64 && cur.nextLine(line); ++i) {
        TokenSplitter t(line);
        std::string_view kw;
        if (!t.next(kw) || kw[0] == '#') continue;
        return kw == "VERSION" || kw == "FIELDS";
    }
    return false;
}

std::string printable(std::string_view b) {
    std::string s;
    for (std::size_t i = 0; i < b.size() && i < 16; ++i) {
        const unsigned char c = static_cast<unsigned char>(b[i]);
        if (c >= 32 && c < 127 && c != '"' && c != '\\') {
            s += char(c);
        } else {
            char h[8];
            std::snprintf(h, sizeof h, "\\x%02x", c);
            s += h;
        }
    }
    return s;
}

std::string describePly(const PlyHeader& h) {
    std::string s;
    for (const auto& e : h.elements) {
        if (!s.empty()) s += ", ";
        s += "element " + e.name + " (" + std::to_string(e.count) + " rows:";
        for (const auto& p : e.properties) s += " " + p.name;
        s += ")";
    }
    return s.empty() ? "no elements" : s;
}

LoadedInput cloudInput(InputFormat format, CloudMesh cloud) {
    LoadedInput in;
    in.format = format;
    in.hasCloud = true;
    in.cloud = std::move(cloud);
    return in;
}

}  // namespace

const char* inputFormatName(InputFormat f) noexcept {
    switch (f) {
        case InputFormat::RawScanPly: return "raw-scan PLY";
        case InputFormat::RangeGridPly: return "range-grid PLY";
        case InputFormat::Pcd: return "PCD";
        case InputFormat::Qscan: return "qscan";
        case InputFormat::MeshPly: return "mesh PLY";
        case InputFormat::PlyCloud: return "PLY point cloud/mesh";
        case InputFormat::Stl: return "STL";
        case InputFormat::Obj: return "OBJ";
        case InputFormat::Xyz: return "XYZ/CSV";
    }
    return "?";
}

LoadedInput parseAnyInput(std::string_view bytes, const std::string& name, const ReadOptions& options) {
    LoadedInput in;
    if (isQscan(bytes)) {
        QscanReadResult r = parseQscan(bytes, name);
        in.format = InputFormat::Qscan;
        in.passes = std::move(r.passes);
        in.droppedTailBytes = r.droppedTailBytes;
        return in;
    }
    // Text formats may start with a UTF-8 byte order mark (Windows tools); binary STL keeps its
    // 80-byte header whatever it holds.
    const std::string_view text = skipUtf8Bom(bytes);
    if (looksLikePly(text)) {
        const PlyHeader h = parsePlyHeader(text, name);
        for (const auto& c : h.comments)
            if (c.rfind("quadscan mesh", 0) == 0) {
                in.format = InputFormat::MeshPly;
                in.hasMesh = true;
                in.mesh = parseMeshPly(text, name);
                return in;
            }
        if (h.find("scanline") >= 0) {
            in.format = InputFormat::RawScanPly;
            in.passes.push_back(parseRawScanPly(text, name));
            return in;
        }
        if (h.find("range_grid") >= 0) {
            in.format = InputFormat::RangeGridPly;
            in.passes.push_back(parseRangeGridPly(text, name, options));
            return in;
        }
        if (h.find("vertex") < 0)
            throw FormatError(name, "header",
                              "PLY with " + describePly(h) +
                                  " is none of QuadScan's PLY inputs: a raw-scan PLY needs element scanline, a Stanford "
                                  "range grid element range_grid, a mesh PLY \"comment quadscan mesh rows R cols C\", a "
                                  "point cloud or triangle mesh element vertex with x y z");
        return cloudInput(InputFormat::PlyCloud, parsePlyCloud(text, name));
    }
    if (isPcd(text)) {
        in.format = InputFormat::Pcd;
        in.passes.push_back(parsePcd(text, name, options));
        return in;
    }
    if (looksLikeStl(bytes)) return cloudInput(InputFormat::Stl, parseStl(bytes, name));
    if (looksLikeObj(text)) return cloudInput(InputFormat::Obj, parseObj(text, name));
    if (looksLikeXyz(text)) return cloudInput(InputFormat::Xyz, parseXyz(text, name));
    throw FormatError(name, "byte offset 0",
                      bytes.empty() ? std::string("empty file: expected a PLY, PCD, .qscan, STL, OBJ or XYZ/CSV file")
                                    : "unknown content starting with \"" + printable(bytes) +
                                          "\": expected a PLY, a PCD, a .qscan journal, an STL, an OBJ or an XYZ/CSV "
                                          "point cloud");
}

LoadedInput loadAnyInput(const std::string& path, const ReadOptions& options) {
    char magic[8] = {};
    std::size_t got = 0;
    {
        std::FILE* f = openFileForReading(path);
        got = std::fread(magic, 1, sizeof magic, f);
        std::fclose(f);
    }
    if (isQscan(std::string_view(magic, got))) {
        // Streamed: a journal can be far larger than what readFileBytes should hold at once.
        QscanReadResult r = readQscan(path);
        LoadedInput in;
        in.format = InputFormat::Qscan;
        in.passes = std::move(r.passes);
        in.droppedTailBytes = r.droppedTailBytes;
        return in;
    }
    return parseAnyInput(readFileBytes(path), path, options);
}

}  // namespace qs
