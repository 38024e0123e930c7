#include "core/report/HtmlReport.h"

#include "core/analysis/MeshCurvature.h"
#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/io/FileBytes.h"
#include "core/io/MeshPly.h"
#include "core/io/TextCursor.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <regex>
#include <tuple>

namespace qs {
namespace fs = std::filesystem;
namespace {

std::string esc(const std::string& s) {
    std::string r;
    r.reserve(s.size());
    for (char c : s) {
        switch (c) {
            case '&': r += "&amp;"; break;
            case '<': r += "&lt;"; break;
            case '>': r += "&gt;"; break;
            case '"': r += "&quot;"; break;
            default: r += c;
        }
    }
    return r;
}

/// 6 significant digits; whole numbers (counts) in full.
std::string num(double v) {
    if (!std::isfinite(v)) return "&ndash;";
    if (v == std::round(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
    return formatNumber(v, 6);
}
std::string percent(double f) { return formatNumber(std::round(f * 1000.0) / 10.0, 6) + " %"; }

std::string jsonNumberText(const Json* j) {
    if (!j) return "&ndash;";
    if (j->isNumber()) return num(j->asNumber());
    if (j->isString()) return esc(j->asString());
    if (j->isBool()) return j->asBool() ? "yes" : "no";
    return "&ndash;";
}

struct Stats {
    std::size_t n = 0;
    double min = NAN, max = NAN, mean = NAN, median = NAN;
};

Stats stats(std::vector<double> v) {
    Stats s;
    s.n = v.size();
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    double sum = 0.0;
    for (double x : v) sum += x;
    s.min = v.front();
    s.max = v.back();
    s.mean = sum / double(v.size());
    s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    return s;
}

std::vector<double> validValues(const ReportPass& p, const std::vector<float>& values) {
    std::vector<double> v;
    for (std::size_t i = 0; i < values.size() && i < p.curvature.valid.size(); ++i)
        if (p.curvature.valid[i] && std::isfinite(values[i])) v.push_back(values[i]);
    return v;
}

/// Coverage / gap map: the grid binned to at most maxCells per side; a cell is "valid" if most of
/// its knots are valid, "gap" if it holds a gap knot and no majority of valid ones, else empty.
/// Runs of equal cells in a row are merged into one rect to keep the page small.
std::string coverageSvg(const QuadGrid& g, int maxCells) {
    const int rows = g.rows(), cols = g.cols();
    const int br = std::max(1, (rows + maxCells - 1) / maxCells), bc = std::max(1, (cols + maxCells - 1) / maxCells);
    const int cr = (rows + br - 1) / br, cc = (cols + bc - 1) / bc;
    const double cell = std::max(1.0, std::min(480.0 / std::max(cc, 1), 320.0 / std::max(cr, 1)));
    const double w = cell * cc, h = cell * cr;
    std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(w) + "\" height=\"" + num(h + 18) +
                    "\" viewBox=\"0 0 " + num(w) + " " + num(h + 18) + "\" role=\"img\">";
    s += "<rect x=\"0\" y=\"0\" width=\"" + num(w) + "\" height=\"" + num(h) + "\" fill=\"#f4f4f4\"/>";
    static const char* kFill[3] = {"", "#3a8f5c", "#d9453b"};
    for (int r = 0; r < cr; ++r) {
        int runStart = 0, runState = -1;
        auto flush = [&](int end) {
            if (runState > 0)
                s += "<rect x=\"" + num(runStart * cell) + "\" y=\"" + num(r * cell) + "\" width=\"" + num((end - runStart) * cell) +
                     "\" height=\"" + num(cell) + "\" fill=\"" + kFill[runState] + "\"/>";
        };
        for (int c = 0; c <= cc; ++c) {
            int state = -1;
            if (c < cc) {
                int valid = 0, gap = 0, total = 0;
                for (int rr = r * br; rr < std::min(rows, (r + 1) * br); ++rr)
                    for (int ccx = c * bc; ccx < std::min(cols, (c + 1) * bc); ++ccx) {
                        ++total;
                        if (g.valid(rr, ccx)) ++valid;
                        else if (g.gapId(rr, ccx) >= 0) ++gap;
                    }
                state = 2 * valid >= total && valid > 0 ? 1 : gap > 0 ? 2 : 0;
            }
            if (state != runState) {
                flush(c);
                runStart = c;
                runState = state;
            }
        }
    }
    s += "<text x=\"0\" y=\"" + num(h + 13) + "\" font-size=\"11\">rows " + std::to_string(rows) + " &#215; cols " +
         std::to_string(cols) + " (cell = " + std::to_string(br) + " &#215; " + std::to_string(bc) +
         " knots); green measured, red gap, grey outside</text></svg>";
    return s;
}

std::string histogramSvg(const std::vector<double>& values, int bins, const char* what) {
    if (values.empty()) return "<p>No valid curvature sample.</p>";
    std::vector<double> v = values;
    std::sort(v.begin(), v.end());
    double lo = v[std::size_t(0.01 * double(v.size() - 1))], hi = v[std::size_t(0.99 * double(v.size() - 1))];
    if (!(hi > lo)) {
        lo -= 1e-6 + std::abs(lo) * 1e-3;
        hi += 1e-6 + std::abs(hi) * 1e-3;
    }
    std::vector<std::size_t> count(std::size_t(bins), 0);
    std::size_t outside = 0;
    for (double x : v) {
        if (x < lo || x > hi) {
            ++outside;
            continue;
        }
        count[std::min<std::size_t>(std::size_t(bins - 1), std::size_t((x - lo) / (hi - lo) * bins))]++;
    }
    const std::size_t peak = *std::max_element(count.begin(), count.end());
    const double W = 480, H = 160, bw = W / bins;
    std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(W) + "\" height=\"" + num(H + 34) +
                    "\" viewBox=\"0 0 " + num(W) + " " + num(H + 34) + "\" role=\"img\">";
    for (int b = 0; b < bins; ++b) {
        const double bh = peak ? H * double(count[std::size_t(b)]) / double(peak) : 0.0;
        s += "<rect x=\"" + num(b * bw) + "\" y=\"" + num(H - bh) + "\" width=\"" + num(std::max(bw - 1, 0.5)) +
             "\" height=\"" + num(bh) + "\" fill=\"#4a6fa5\"><title>" + num(lo + (hi - lo) * b / bins) + " .. " +
             num(lo + (hi - lo) * (b + 1) / bins) + ": " + std::to_string(count[std::size_t(b)]) + "</title></rect>";
    }
    s += "<line x1=\"0\" y1=\"" + num(H) + "\" x2=\"" + num(W) + "\" y2=\"" + num(H) + "\" stroke=\"#333\"/>";
    s += "<text x=\"0\" y=\"" + num(H + 14) + "\" font-size=\"11\">" + num(lo) + "</text>";
    s += "<text x=\"" + num(W) + "\" y=\"" + num(H + 14) + "\" font-size=\"11\" text-anchor=\"end\">" + num(hi) + "</text>";
    s += "<text x=\"0\" y=\"" + num(H + 29) + "\" font-size=\"11\">" + std::string(what) + ", " + std::to_string(bins) +
         " bins, 1st..99th percentile; " + std::to_string(outside) + " samples outside; peak " + std::to_string(peak) +
         "</text></svg>";
    return s;
}

void registrationRows(const Json& r, std::string& html, int index) {
    html += "<tr><td>" + std::to_string(index) + "</td><td>" + (r.find("source") ? jsonNumberText(r.find("source")) : "&ndash;") +
            "</td><td>" + (r.find("target") ? jsonNumberText(r.find("target")) : "&ndash;") + "</td><td>" +
            jsonNumberText(r.find("method")) + "</td><td>" + jsonNumberText(r.find("rms")) + "</td><td>" +
            jsonNumberText(r.find("fitness")) + "</td><td>" + jsonNumberText(r.find("iterations")) + "</td><td>" +
            jsonNumberText(r.find("stop_reason")) + "</td></tr>";
}

}  // namespace

CoverageStats coverageStats(const QuadGrid& g) noexcept {
    CoverageStats s;
    s.knots = g.knotCount();
    for (std::size_t i = 0; i < s.knots; ++i) {
        if (g.validity()[i]) ++s.valid;
        else if (g.gapIds()[i] >= 0) ++s.gapKnots;
    }
    return s;
}

SessionReport loadSessionReport(const std::string& directory, ProgressSink* progress) {
    SessionReport rep;
    rep.directory = directory;
    std::error_code ec;
    if (!fs::is_directory(directory, ec)) throw FormatError(directory, "", "not a session directory (does not exist or is no directory)");
    const fs::path dir(directory);
    if (fs::exists(dir / "summary.json")) rep.summary = Json::parseFile((dir / "summary.json").string());
    // The mesh list: gaps.json names every mesh with its gaps; without it, the mesh_pass*.ply files.
    struct Entry {
        int pass, sensor;
        std::string file;
        Json gaps;
    };
    std::vector<Entry> entries;
    const std::string gapsPath = (dir / "gaps.json").string();
    if (fs::exists(gapsPath)) {
        const Json g = Json::parseFile(gapsPath);
        const Json& list = g.at("meshes", "");
        for (std::size_t i = 0; i < list.asArray("meshes").size(); ++i) {
            const Json& m = list[i];
            const std::string path = "meshes[" + std::to_string(i) + "]";
            try {
                entries.push_back({int(m.at("pass", path).asInt(path + ".pass")), int(m.at("sensor", path).asInt(path + ".sensor")),
                                   m.at("mesh", path).asString(path + ".mesh"), m.find("gaps") ? *m.find("gaps") : Json::array()});
            } catch (const FormatError& e) {
                throw FormatError(gapsPath, e.location(), e.what());
            }
        }
    } else {
        const std::regex re("mesh_pass(-?[0-9]+)_sensor(-?[0-9]+)\\.ply");
        for (const auto& f : fs::directory_iterator(dir)) {
            std::smatch m;
            const std::string name = f.path().filename().string();
            if (std::regex_match(name, m, re)) entries.push_back({std::stoi(m[1]), std::stoi(m[2]), name, Json::array()});
        }
        std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
            return std::tie(a.pass, a.sensor) < std::tie(b.pass, b.sensor);
        });
    }
    if (entries.empty()) throw FormatError(directory, "", "no mesh in the session directory (no gaps.json and no mesh_pass*_sensor*.ply)");
    for (std::size_t k = 0; k < entries.size(); ++k) {
        reportProgress(progress, double(k) / double(entries.size()), "loading meshes");
        if (isCancelled(progress)) break;
        Entry& e = entries[k];
        ReportPass p;
        p.pass = e.pass;
        p.sensor = e.sensor;
        p.meshFile = e.file;
        p.gaps = std::move(e.gaps);
        MeshPlyData d = readMeshPly((dir / e.file).string());
        p.grid = std::move(d.grid);
        const MeshScalar *K = d.scalar("K"), *H = d.scalar("H"), *k1 = d.scalar("k1"), *k2 = d.scalar("k2");
        if (K && H && k1 && k2) {
            p.curvature.resize(p.grid.rows(), p.grid.cols());
            for (std::size_t i = 0; i < p.grid.knotCount(); ++i) {
                p.curvature.valid[i] = p.grid.validity()[i] && std::isfinite(H->values[i]) ? 1 : 0;
                p.curvature.gaussian[i] = K->values[i];
                p.curvature.mean[i] = H->values[i];
                p.curvature.k1[i] = k1->values[i];
                p.curvature.k2[i] = k2->values[i];
            }
            p.curvatureSource = "mesh PLY scalars K H k1 k2";
        } else {
            p.curvature = meshCurvature(p.grid);
            p.curvatureSource = "quadric fit (radius 2)";
        }
        rep.passes.push_back(std::move(p));
    }
    return rep;
}

std::vector<ProbePoint> parseProbeCsv(const std::string& text, const std::string& name) {
    TextCursor cur(text);
    std::string_view line;
    std::vector<std::string> header;
    int col[7] = {-1, -1, -1, -1, -1, -1, -1};
    static const char* kNames[7] = {"x", "y", "z", "K", "H", "k1", "k2"};
    std::vector<ProbePoint> out;
    auto split = [](std::string_view l) {
        std::vector<std::string> f;
        std::size_t b = 0;
        for (;;) {
            const std::size_t e = l.find(',', b);
            std::string_view t = l.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b);
            while (!t.empty() && TokenSplitter::isSpace(t.front())) t.remove_prefix(1);
            while (!t.empty() && TokenSplitter::isSpace(t.back())) t.remove_suffix(1);
            f.emplace_back(t);
            if (e == std::string_view::npos) break;
            b = e + 1;
        }
        return f;
    };
    while (cur.nextLine(line)) {
        const std::string loc = "line " + std::to_string(cur.lineNumber());
        std::string_view probe = line;
        while (!probe.empty() && TokenSplitter::isSpace(probe.front())) probe.remove_prefix(1);
        if (probe.empty() || probe[0] == '#') continue;
        const std::vector<std::string> f = split(probe);
        if (header.empty()) {
            header = f;
            for (int k = 0; k < 7; ++k)
                for (std::size_t i = 0; i < f.size(); ++i)
                    if (f[i] == kNames[k]) col[k] = int(i);
            for (int k = 0; k < 7; ++k)
                if (col[k] < 0)
                    throw FormatError(name, loc, std::string("the header must name the columns x,y,z,K,H,k1,k2; \"") + kNames[k] +
                                                     "\" is missing");
            continue;
        }
        if (f.size() != header.size())
            throw FormatError(name, loc, "expected " + std::to_string(header.size()) + " values like the header, got " +
                                             std::to_string(f.size()));
        double v[7];
        for (int k = 0; k < 7; ++k)
            if (!parseDouble(f[std::size_t(col[k])], v[k]) || !std::isfinite(v[k]))
                throw FormatError(name, loc, std::string("column ") + kNames[k] + ": \"" +
                                                 std::string(shortToken(f[std::size_t(col[k])])) + "\" is not a finite number");
        ProbePoint p;
        p.position = Eigen::Vector3d(v[0], v[1], v[2]);
        p.gaussian = v[3];
        p.mean = v[4];
        p.k1 = v[5];
        p.k2 = v[6];
        out.push_back(p);
    }
    if (header.empty()) throw FormatError(name, "", "empty probe file: expected a header x,y,z,K,H,k1,k2");
    return out;
}

std::vector<ProbePoint> readProbeCsv(const std::string& path) { return parseProbeCsv(readFileBytes(path), path); }

std::string formatHtmlReport(const SessionReport& rep, const HtmlReportParams& params) {
    if (params.mapMaxCells < 8) throw InvalidArgument("formatHtmlReport: mapMaxCells must be >= 8, got " + std::to_string(params.mapMaxCells));
    if (params.histogramBins < 4)
        throw InvalidArgument("formatHtmlReport: histogramBins must be >= 4, got " + std::to_string(params.histogramBins));
    std::string h;
    h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + esc(params.title) + "</title>\n";
    h += "<style>\nbody{font-family:sans-serif;margin:2em;color:#222;max-width:1100px}\n"
         "table{border-collapse:collapse;margin:0.5em 0 1.5em}\nth,td{border:1px solid #bbb;padding:3px 8px;text-align:right}\n"
         "th{background:#eee}\ntd.l,th.l{text-align:left}\nh2{border-bottom:2px solid #4a6fa5;padding-bottom:2px}\n"
         ".maps{display:flex;flex-wrap:wrap;gap:1.5em}\nfigure{margin:0}\nfigcaption{font-size:90%}\n</style>\n</head>\n<body>\n";
    h += "<h1>" + esc(params.title) + "</h1>\n<p>Session directory: <code>" + esc(rep.directory) + "</code>";
    if (!params.generatedAt.empty()) h += "; generated " + esc(params.generatedAt);
    h += "</p>\n";

    // Summary.
    h += "<h2>Session</h2>\n<table>\n";
    std::size_t points = 0;
    if (!rep.summary.isNull()) {
        for (const char* k : {"plan", "state", "passes", "passes_completed", "scanlines", "scanlines_planned", "points",
                              "recovered_scanlines", "gaps", "open_gap_area_mm2", "time_s"})
            if (const Json* v = rep.summary.find(k)) h += "<tr><th class=\"l\">" + std::string(k) + "</th><td id=\"summary-" + k + "\">" + jsonNumberText(v) + "</td></tr>\n";
        if (const Json* p = rep.summary.find("points"); p && p->isNumber()) points = std::size_t(p->asNumber());
    } else {
        h += "<tr><td class=\"l\">no summary.json in the directory</td></tr>\n";
    }
    h += "<tr><th class=\"l\">meshes</th><td id=\"summary-meshes\">" + std::to_string(rep.passes.size()) + "</td></tr>\n</table>\n";
    (void)points;

    // Coverage and gaps.
    h += "<h2>Coverage and gaps</h2>\n<table>\n<tr><th>pass</th><th>sensor</th><th class=\"l\">mesh</th><th>rows</th><th>cols</th>"
         "<th>valid knots</th><th>gap knots</th><th>coverage</th><th>gaps</th><th>open gap area (mm&#178;)</th></tr>\n";
    for (const ReportPass& p : rep.passes) {
        const CoverageStats c = coverageStats(p.grid);
        double openArea = 0.0;
        std::size_t nGaps = 0;
        if (p.gaps.isArray())
            for (const Json& g : p.gaps.asArray()) {
                ++nGaps;
                const Json* closed = g.find("closed");
                const Json* area = g.find("area_mm2");
                if (area && area->isNumber() && !(closed && closed->isBool() && closed->asBool())) openArea += area->asNumber();
            }
        h += "<tr id=\"pass-" + std::to_string(p.pass) + "-" + std::to_string(p.sensor) + "\"><td>" + std::to_string(p.pass) +
             "</td><td>" + std::to_string(p.sensor) + "</td><td class=\"l\">" + esc(p.meshFile) + "</td><td>" +
             std::to_string(p.grid.rows()) + "</td><td>" + std::to_string(p.grid.cols()) + "</td><td>" + std::to_string(c.valid) +
             "</td><td>" + std::to_string(c.gapKnots) + "</td><td>" + percent(c.coverage()) + "</td><td>" + std::to_string(nGaps) +
             "</td><td>" + num(openArea) + "</td></tr>\n";
    }
    h += "</table>\n<div class=\"maps\">\n";
    for (const ReportPass& p : rep.passes)
        h += "<figure>" + coverageSvg(p.grid, params.mapMaxCells) + "<figcaption>pass " + std::to_string(p.pass) + ", sensor " +
             std::to_string(p.sensor) + "</figcaption></figure>\n";
    h += "</div>\n";
    // The largest gaps, for inspection.
    h += "<h3>Gaps</h3>\n";
    std::string gapRows;
    for (const ReportPass& p : rep.passes)
        if (p.gaps.isArray())
            for (const Json& g : p.gaps.asArray()) {
                gapRows += "<tr><td>" + std::to_string(p.pass) + "</td><td>" + std::to_string(p.sensor) + "</td><td>" +
                           jsonNumberText(g.find("id")) + "</td><td>" + jsonNumberText(g.find("knots")) + "</td><td>" +
                           jsonNumberText(g.find("area_mm2")) + "</td><td>" + jsonNumberText(g.find("closable")) + "</td><td>" +
                           jsonNumberText(g.find("closed")) + "</td></tr>\n";
            }
    h += gapRows.empty() ? std::string("<p>No gap.</p>\n")
                         : "<table>\n<tr><th>pass</th><th>sensor</th><th>gap</th><th>knots</th><th>area (mm&#178;)</th><th>closable</th>"
                           "<th>closed</th></tr>\n" + gapRows + "</table>\n";

    // Registration.
    h += "<h2>Registration</h2>\n";
    if (rep.registration.isNull()) {
        h += "<p>No registration result given.</p>\n";
    } else {
        h += "<table>\n<tr><th>#</th><th class=\"l\">source</th><th class=\"l\">target</th><th>method</th><th>rms (mm)</th>"
             "<th>fitness</th><th>iterations</th><th>stop</th></tr>\n";
        if (rep.registration.isArray())
            for (std::size_t i = 0; i < rep.registration.size(); ++i) registrationRows(rep.registration[i], h, int(i));
        else
            registrationRows(rep.registration, h, 0);
        h += "</table>\n";
    }

    // Curvature.
    h += "<h2>Curvature</h2>\n<table>\n<tr><th>pass</th><th>sensor</th><th class=\"l\">source</th><th>quantity</th><th>samples</th>"
         "<th>min</th><th>max</th><th>mean</th><th>median</th></tr>\n";
    std::vector<double> allH;
    for (const ReportPass& p : rep.passes) {
        const std::pair<const char*, const std::vector<float>*> qs[4] = {
            {"K (1/mm&#178;)", &p.curvature.gaussian}, {"H (1/mm)", &p.curvature.mean}, {"k1 (1/mm)", &p.curvature.k1}, {"k2 (1/mm)", &p.curvature.k2}};
        for (const auto& [label, values] : qs) {
            const std::vector<double> v = validValues(p, *values);
            if (values == &p.curvature.mean) allH.insert(allH.end(), v.begin(), v.end());
            const Stats s = stats(v);
            h += "<tr><td>" + std::to_string(p.pass) + "</td><td>" + std::to_string(p.sensor) + "</td><td class=\"l\">" +
                 esc(p.curvatureSource) + "</td><td>" + label + "</td><td>" + std::to_string(s.n) + "</td><td>" + num(s.min) +
                 "</td><td>" + num(s.max) + "</td><td>" + num(s.mean) + "</td><td>" + num(s.median) + "</td></tr>\n";
        }
    }
    h += "</table>\n<figure>" + histogramSvg(allH, params.histogramBins, "mean curvature H (1/mm), all meshes") +
         "<figcaption>Histogram of H</figcaption></figure>\n";

    // Probes.
    h += "<h2>Probed points</h2>\n";
    if (rep.probes.empty()) {
        h += "<p>No probed points given.</p>\n";
    } else {
        h += "<table>\n<tr><th>#</th><th>x (mm)</th><th>y (mm)</th><th>z (mm)</th><th>K (1/mm&#178;)</th><th>H (1/mm)</th>"
             "<th>k1 (1/mm)</th><th>k2 (1/mm)</th></tr>\n";
        for (std::size_t i = 0; i < rep.probes.size(); ++i) {
            const ProbePoint& p = rep.probes[i];
            h += "<tr><td>" + std::to_string(i) + "</td><td>" + num(p.position.x()) + "</td><td>" + num(p.position.y()) + "</td><td>" +
                 num(p.position.z()) + "</td><td>" + num(p.gaussian) + "</td><td>" + num(p.mean) + "</td><td>" + num(p.k1) +
                 "</td><td>" + num(p.k2) + "</td></tr>\n";
        }
        h += "</table>\n";
    }
    h += "</body>\n</html>\n";
    return h;
}

void writeHtmlReport(const SessionReport& report, const std::string& path, const HtmlReportParams& params) {
    writeFileBytes(path, formatHtmlReport(report, params));
}

}  // namespace qs
