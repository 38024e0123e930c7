// quadscan-cli process: re-mesh a session from its journal with new mesher settings.

#include "app/cli/Args.h"
#include "app/cli/Commands.h"
#include "app/cli/MeshOutput.h"
#include "app/cli/ProgressBar.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/MeshPly.h"
#include "core/io/QscanReader.h"
#include "core/mesh/MeshPass.h"
#include "core/preprocess/PreprocessSpec.h"
#include "core/report/GapReport.h"
#include "core/session/JournalProcessing.h"

#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

namespace qs::cli {
namespace {

namespace fs = std::filesystem;

int run(const std::vector<std::string>& args) {
    const Args a(args, {"out", "cols", "max-gap-factor", "fill-gaps", "smooth", "preprocess"}, {"json"});
    if (a.positionals().size() != 1) throw UsageError("process needs exactly one SESSION_DIR");
    const fs::path dir = a.positionals()[0];
    const fs::path out = a.valueOr("out", dir.string());
    const fs::path journal = dir / "journal.qscan";
    if (!fs::exists(journal)) throw FormatError(journal.string(), "", "no session journal here (is this a session directory?)");
    // Settings: each pass's as recorded in the journal's plan, unless given here.
    JournalProcessParams jp;
    if (a.value("cols")) jp.cols = a.intOr("cols", 0, 0, 100000);
    if (a.value("max-gap-factor")) jp.maxGapFactor = a.doubleOr("max-gap-factor", 3.0, 1.0 + 1e-9, 1e6);
    if (a.value("fill-gaps")) jp.fillGapsKnots = a.intOr("fill-gaps", 0, 0, 1'000'000'000);
    if (auto s = a.value("smooth")) {
        const auto [lambda, iters] = parsePair("smooth", *s, ':');
        if (!(lambda > 0.0 && lambda < 1.0)) throw UsageError("option --smooth: lambda must be in (0, 1)");
        if (iters < 0 || iters != double(long(iters))) throw UsageError("option --smooth: iterations must be >= 0");
        jp.smoothing.lambda = lambda;
        jp.smoothing.iterations = int(iters);
    }
    if (auto s = a.value("preprocess")) {
        try {
            jp.preprocess = parsePreprocessSpec(*s);
        } catch (const InvalidArgument& e) {
            throw UsageError(std::string("option --preprocess: ") + e.what());
        }
    }
    const bool json = a.flag("json");
    QscanReadOptions ro;
    ro.recoverFromCorruption = true;  // re-meshing must work on what a crash left, too
    const QscanReadResult r = readQscan(journal.string(), ro);
    if (!json && r.droppedTailBytes)
        std::cerr << "process: " << r.droppedTailBytes << " bytes of a cut-off record at the end of " << journal << " ignored\n";
    if (!json && r.stoppedAtCorruption) std::cerr << "process: stopped at a corrupt record: " << r.corruption << "\n";
    const std::optional<ScanPlan> plan = readJournalPlan(r, journal.string());

    fs::create_directories(out);
    Json meshes = Json::array();
    Json gapsDoc = Json::object();
    Json gapList = Json::array();
    ProgressBar bar(!json);
    for (const JournalMesh& jm : processJournal(r, plan, jp, &bar)) {
        const MeshResult& m = jm.mesh;
        const int passIndex = jm.pass, sensor = jm.sensor;
        const std::string name = "mesh_pass" + std::to_string(passIndex) + "_sensor" + std::to_string(sensor) + ".ply";
        writeMeshPly(m.grid, (out / name).string());
        Json entry = Json::Object{{"pass", Json(passIndex)},
                                  {"sensor", Json(sensor)},
                                  {"mesh", Json(name)},
                                  {"rows", Json(m.grid.rows())},
                                  {"cols", Json(m.grid.cols())},
                                  {"valid_knots", Json(m.grid.validCount())},
                                  {"gaps", Json(m.gaps.size())},
                                  {"gaps_closed", Json(m.gapsClosed)}};
        if (jm.preprocessed)
            entry.set("preprocess", Json::Object{{"points_in", Json(jm.preprocess.inputPoints)},
                                                 {"points_out", Json(jm.preprocess.outputPoints)},
                                                 {"removed_isolated", Json(jm.preprocess.removedIsolated)},
                                                 {"removed_spikes", Json(jm.preprocess.removedSpikes)},
                                                 {"max_displacement_mm", Json(jm.preprocess.maxDisplacementMm)},
                                                 {"max_fit_deviation_mm", Json(jm.preprocess.maxFitDeviationMm)},
                                                 {"lines_not_converged", Json(jm.preprocess.linesNotConverged)}});
        meshes.push(entry);
        gapList.push(Json::Object{{"pass", Json(passIndex)}, {"sensor", Json(sensor)}, {"gaps", gapsToJson(m.gaps)}});
    }
    bar.finish();
    gapsDoc.set("meshes", gapList);
    writeJsonFile((out / "gaps.json").string(), gapsDoc);
    Json summary = Json::object();
    summary.set("journal", journal.string());
    summary.set("scanlines", r.scanlineCount());
    summary.set("dropped_tail_bytes", r.droppedTailBytes);
    summary.set("meshes", meshes);
    if (json) std::cout << summary.dump() << std::endl;
    else std::cerr << "process: " << meshes.size() << " mesh(es) from " << r.scanlineCount() << " scanlines -> " << out << "\n";
    return 0;
}

}  // namespace

QS_CLI_COMMAND("process",
               "process SESSION_DIR [--out DIR] [--cols N] [--max-gap-factor F] [--fill-gaps K] [--smooth LAMBDA:ITERS] "
               "[--preprocess weights,outliers,smooth=TOL_MM,resample=SPACING_MM,dev=MM|none] [--json]  (re-run pre-processing "
               "and meshing from the journal's raw scanlines; settings default to the recorded plan's)",
               run);

}  // namespace qs::cli
