// quadscan-cli export: a fitted NURBS surface (SURFACE.json from `fit`) to CAD: IGES entity 128
// (QuadScan's own writer, core/io/IgesWriter.h) or STEP AP214 (OpenCASCADE, app/exchange).

#include "app/cli/Args.h"
#include "app/cli/Commands.h"

#include "app/exchange/OcctExport.h"
#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/IgesWriter.h"
#include "core/nurbs/SurfaceJson.h"

#include <algorithm>
#include <chrono>
#include <cctype>
#include <filesystem>
#include <iostream>

namespace qs::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::string extensionOf(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

/// Largest |S(u,v) - R(u,v)| over an n x n parameter grid where S is defined (mm), R read back.
double maxDeviation(const NurbsSurface& s, const NurbsSurface& r, int n) {
    double worst = 0.0;
    SurfaceDerivatives a, b;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double u = s.knotsU().first() + (s.knotsU().last() - s.knotsU().first()) * i / (n - 1);
            const double v = s.knotsV().first() + (s.knotsV().last() - s.knotsV().first()) * j / (n - 1);
            if (!s.evaluate(u, v, a, 0)) continue;
            if (!r.inDomain(u, v) || !r.evaluate(u, v, b, 0)) return -1.0;
            worst = std::max(worst, (a.p - b.p).norm());
        }
    return worst;
}

int run(const std::vector<std::string>& args) {
    const Args a(args, {"out", "zero-weight"}, {"json", "verify"});
    if (a.positionals().size() != 1) throw UsageError("export needs exactly one SURFACE.json (as written by `fit`)");
    const std::string input = a.positionals()[0];
    const auto out = a.value("out");
    if (!out) throw UsageError("--out PART.step|PART.stp|PART.igs|PART.iges is required");
    const std::string ext = extensionOf(*out);
    const bool step = ext == ".step" || ext == ".stp";
    const bool iges = ext == ".igs" || ext == ".iges";
    if (!step && !iges)
        throw UsageError("option --out: unknown CAD format '" + (ext.empty() ? std::string("(no extension)") : ext) + "' of " +
                         *out + " (expected .step, .stp, .igs or .iges)");
    const double zeroWeight = a.doubleOr("zero-weight", 0.0, 0.0, 1.0);
    const bool json = a.flag("json");

    const SurfaceFit fit = readSurfaceFile(input);
    const NurbsSurface& s = fit.surface;
    const std::size_t zeros = zeroWeightCount(s);
    const auto support = s.spanSupport();
    const auto undefinedSpans = std::size_t(std::count(support.begin(), support.end(), std::uint8_t(0)));
    if (zeros > 0 && zeroWeight == 0.0)
        throw Error(input + ": the surface has " + std::to_string(zeros) + " zero-weight (dummy) poles and is undefined in " +
                    std::to_string(undefinedSpans) + " of " + std::to_string(support.size()) +
                    " knot spans; IGES and STEP need weights > 0. Export with --zero-weight W (e.g. 1e-6): the dummy poles "
                    "get weight W, which makes the CAD surface defined everywhere (following the dummy poles where the "
                    "scan had no data) and changes it elsewhere by about W times the dummy pole offsets");

    const auto t0 = Clock::now();
    if (iges) {
        IgesWriteParams p;
        p.zeroWeightReplacement = zeroWeight;
        p.fileName = std::filesystem::path(*out).filename().string().substr(0, 60);
        writeIges({s}, *out, p);
    } else {
        exchange::StepWriteParams p;
        p.zeroWeightReplacement = zeroWeight;
        exchange::writeStep({s}, *out, p);
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

    double deviation = 0.0;
    if (a.flag("verify")) {
        const auto back = exchange::readCadSurfaces(*out);
        if (back.size() != 1) throw Error(*out + ": read back " + std::to_string(back.size()) + " surfaces, expected 1");
        deviation = maxDeviation(s, back[0], 21);
        if (deviation < 0.0) throw Error(*out + ": the surface read back through OpenCASCADE has a different domain");
    }

    if (json) {
        Json j = Json::object();
        j.set("input", input);
        j.set("output", *out);
        j.set("format", step ? "STEP AP214" : "IGES 5.3 entity 128");
        Json deg = Json::array();
        deg.push(s.degreeU());
        deg.push(s.degreeV());
        j.set("degrees", deg);
        Json net = Json::array();
        net.push(s.poleCountU());
        net.push(s.poleCountV());
        j.set("control_net", net);
        j.set("zero_weight_poles", zeros);
        j.set("undefined_spans", undefinedSpans);
        j.set("zero_weight_written_as", zeroWeight);
        j.set("opencascade", exchange::occtVersion());
        j.set("time_ms", ms);
        if (a.flag("verify")) j.set("verify_max_deviation_mm", deviation);
        std::cout << j.dump() << std::endl;
    } else {
        std::cerr << input << " -> " << *out << " (" << (step ? "STEP" : "IGES") << "): degree " << s.degreeU() << " x "
                  << s.degreeV() << ", " << s.poleCountU() << " x " << s.poleCountV() << " poles"
                  << (zeros ? ", " + std::to_string(zeros) + " zero weights written as " + std::to_string(zeroWeight) : "")
                  << ", " << ms << " ms";
        if (a.flag("verify")) std::cerr << "; read back through " << exchange::occtVersion() << ": max deviation " << deviation << " mm";
        std::cerr << "\n";
    }
    return 0;
}

}  // namespace

QS_CLI_COMMAND("export", "export SURFACE.json --out PART.step|PART.stp|PART.igs|PART.iges [--zero-weight W] [--verify] [--json]",
               run);

}  // namespace qs::cli
