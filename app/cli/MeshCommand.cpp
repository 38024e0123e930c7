// quadscan-cli mesh: any scan input -> regular quad mesh (PLY/STL/OBJ) + gap report.

#include "app/cli/Args.h"
#include "app/cli/Commands.h"
#include "app/cli/MeshOutput.h"
#include "app/cli/ProgressBar.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/InputLoader.h"
#include "core/mesh/GapClosing.h"
#include "core/mesh/LaplacianSmoothing.h"
#include "core/mesh/MeshPass.h"
#include "core/preprocess/PreprocessSpec.h"
#include "core/preprocess/ScanlinePreprocess.h"
#include "core/report/GapReport.h"

#include <chrono>
#include <cmath>
#include <iostream>
#include <optional>

namespace qs::cli {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

/// --preprocess: the shared spec (core/preprocess/PreprocessSpec.h), errors as usage errors.
PreprocessParams parsePreprocess(const std::string& spec) {
    try {
        return parsePreprocessSpec(spec);
    } catch (const InvalidArgument& e) {
        throw UsageError(std::string("option --preprocess: ") + e.what());
    }
}

int run(const std::vector<std::string>& args) {
    const Args a(args, {"out", "cols", "max-gap-factor", "fill-gaps", "smooth", "gaps", "pass", "unit-scale", "preprocess"},
                 {"json", "ascii"});
    if (a.positionals().size() != 1) throw UsageError("mesh needs exactly one INPUT file");
    const std::string input = a.positionals()[0];
    const auto out = a.value("out");
    if (!out) throw UsageError("--out OUT.ply is required");

    MesherParams mp;
    mp.cols = a.intOr("cols", 0, 0, 1'000'000);
    mp.maxGapFactor = a.doubleOr("max-gap-factor", mp.maxGapFactor, 1e-6, 1e6);
    mp.fillGapsMaxKnots = a.intOr("fill-gaps", 0, 0, 1'000'000'000);
    if (auto s = a.value("smooth")) {
        const auto [lambda, iters] = parsePair("smooth", *s, ':');
        if (!(lambda > 0.0 && lambda < 1.0))
            throw UsageError("option --smooth: lambda must be in (0, 1), got " + std::to_string(lambda));
        if (iters < 0 || iters > 1e6 || iters != double(long(iters)))
            throw UsageError("option --smooth: iterations must be a whole number >= 0, got '" + *s + "'");
        mp.smoothing.lambda = lambda;
        mp.smoothing.iterations = int(iters);
    }
    ReadOptions ro;
    ro.unitScaleToMm = a.doubleOr("unit-scale", ro.unitScaleToMm, 1e-9, 1e9);
    const bool json = a.flag("json");
    const std::optional<PreprocessParams> pre =
        a.value("preprocess") ? std::optional<PreprocessParams>(parsePreprocess(*a.value("preprocess"))) : std::nullopt;

    const auto t0 = Clock::now();
    LoadedInput in = loadAnyInput(input, ro);
    const double readMs = msSince(t0);

    ProgressBar bar(!json);
    MeshResult result;
    double meshMs = 0.0;
    int passIndex = 0;
    if (in.hasMesh) {
        // A mesh QuadScan wrote: the grid is given, post-processing still applies.
        const auto t1 = Clock::now();
        result.grid = std::move(in.mesh.grid);
        if (mp.fillGapsMaxKnots > 0 || mp.smoothing.iterations > 0 || pre)
            throw UsageError(input + " is a mesh PLY: gap filling, smoothing and --preprocess need the scan it was meshed from");
        meshMs = msSince(t1);
    } else {
        if (in.hasCloud)
            throw FormatError(input, "", std::string("a ") + in.formatName() + " (" + std::to_string(in.cloud.pointCount()) +
                                             " points) is an unstructured cloud/mesh: it has no scanline or grid structure to "
                                             "mesh into a regular quad grid (mesh reads scans: raw-scan/range-grid PLY, PCD, .qscan)");
        if (in.passes.empty()) throw FormatError(input, "", "the file holds no pass to mesh");
        if (a.has("pass")) {
            const int id = a.intOr("pass", 0, -1'000'000'000, 1'000'000'000);
            passIndex = -1;
            for (std::size_t i = 0; i < in.passes.size(); ++i)
                if (in.passes[i].passId == id) passIndex = int(i);
            if (passIndex < 0) {
                std::string ids;
                for (const auto& p : in.passes) ids += (ids.empty() ? "" : ", ") + std::to_string(p.passId);
                throw UsageError("option --pass: " + input + " has no pass " + std::to_string(id) + " (passes: " + ids + ")");
            }
        }
        const ScanPass& pass = in.passes[std::size_t(passIndex)];
        if (pass.lines.empty()) throw FormatError(input, "pass " + std::to_string(pass.passId), "the pass has no scanline");
        const auto t1 = Clock::now();
        if (pre) {
            ScanPass copy = pass;
            preprocessPass(copy, *pre, &bar);
            result = meshPass(copy, mp, &bar);
        } else {
            result = meshPass(pass, mp, &bar);
        }
        meshMs = msSince(t1);
    }
    bar.finish();

    writeMeshFile(result.grid, *out, a.flag("ascii"));
    if (auto g = a.value("gaps")) writeJsonFile(*g, gapsToJson(result.gaps));

    const std::size_t valid = result.grid.validCount();
    if (json) {
        Json j = Json::object();
        j.set("input", input);
        j.set("format", in.formatName());
        if (!in.passes.empty()) {
            j.set("pass", in.passes[std::size_t(passIndex)].passId);
            j.set("passes_in_input", in.passes.size());
            j.set("points", in.passes[std::size_t(passIndex)].pointCount());
        }
        j.set("rows", result.grid.rows());
        j.set("cols", result.grid.cols());
        j.set("valid_knots", valid);
        j.set("invalid_knots", result.grid.knotCount() - valid);
        j.set("gaps", gapsToJson(result.gaps));
        j.set("gaps_closed", result.gapsClosed);
        j.set("knots_filled", result.knotsFilled);
        j.set("read_ms", readMs);
        j.set("time_ms", meshMs);
        j.set("output", *out);
        std::cout << j.dump() << std::endl;
    } else {
        std::cerr << input << " (" << in.formatName() << "): " << result.grid.rows() << " x " << result.grid.cols()
                  << " knots, " << valid << " valid, " << result.gaps.size() << " gaps; read " << readMs
                  << " ms, meshed " << meshMs << " ms -> " << *out << "\n";
    }
    return 0;
}

}  // namespace

QS_CLI_COMMAND("mesh",
               "mesh INPUT --out OUT.ply|OUT.stl|OUT.obj [--cols N] [--max-gap-factor F] [--fill-gaps K] "
               "[--smooth LAMBDA:ITERS] [--preprocess weights,outliers,smooth=TOL_MM,resample=SPACING_MM,dev=MM] [--gaps GAPS.json] [--pass ID] [--unit-scale S] [--ascii] [--json]",
               run);

}  // namespace qs::cli
