// quadscan-cli demo: the headless main job. A simulated scan of a sample object on the simulated
// devices (Modbus TCP stage simulator + ray-casting line sensors) through the real session
// engine, then the mesh, the gap report and curvature results written to --out.

#include "app/cli/Args.h"
#include "app/cli/Commands.h"
#include "app/cli/MeshOutput.h"
#include "app/cli/ProgressBar.h"
#include "app/wiring/SimulatedBackend.h"

#include "core/analysis/CurvatureField.h"
#include "core/analysis/MeshCurvature.h"
#include "core/nurbs/LeastSquaresFit.h"
#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/MeshPly.h"
#include "core/io/QscanReader.h"
#include "core/io/RawScanPly.h"
#include "core/report/GapReport.h"
#include "core/session/ScanSession.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <optional>

namespace qs::cli {
namespace {

namespace fs = std::filesystem;

class DemoObserver : public SessionObserver {
public:
    explicit DemoObserver(bool quiet) : m_bar(!quiet, 0.2), m_quiet(quiet) {}
    void onStateChanged(const SessionTransition& t) override {
        if (m_quiet) return;
        m_bar.breakLine();
        std::cerr << "demo: session " << sessionStateName(t.to) << " (" << t.reason << ")\n";
    }
    void onProgress(const SessionProgress& p) override {
        if (p.scanlinesTotal) m_bar.progress(double(p.scanlinesDone) / double(p.scanlinesTotal), "scanning");
    }
    void finish() { m_bar.finish(); }

private:
    ProgressBar m_bar;
    bool m_quiet;
};

/// min, max, mean, median of the valid values.
Json stats(const std::vector<float>& v, const std::vector<std::uint8_t>& valid) {
    std::vector<double> x;
    for (std::size_t i = 0; i < v.size(); ++i)
        if (valid[i]) x.push_back(double(v[i]));
    Json j = Json::object();
    j.set("count", x.size());
    if (x.empty()) return j;
    double sum = 0.0;
    for (double d : x) sum += d;
    std::nth_element(x.begin(), x.begin() + std::ptrdiff_t(x.size() / 2), x.end());
    const double median = x[x.size() / 2];
    j.set("min", *std::min_element(x.begin(), x.end()));
    j.set("max", *std::max_element(x.begin(), x.end()));
    j.set("mean", sum / double(x.size()));
    j.set("median", median);
    return j;
}

int run(const std::vector<std::string>& args) {
    const Args a(args, {"out", "object", "sensors", "noise", "step"}, {"json"});
    if (!a.positionals().empty()) throw UsageError("unexpected argument '" + a.positionals()[0] + "'");
    const std::string outDir = a.valueOr("out", "out/demo");
    const bool json = a.flag("json");
    app::SimulatedBackendParams bp;
    bp.object = a.valueOr("object", "sphere");
    bp.sensors = a.intOr("sensors", 2, 1, 2);
    bp.noiseMm = a.doubleOr("noise", 0.01, 0.0, 10.0);

    fs::create_directories(outDir);
    const fs::path out(outDir);
    const fs::path sessionDir = out / "session";
    fs::remove_all(sessionDir);  // the demo always starts a fresh session

    if (!json) std::cerr << "demo: starting the stage simulator and " << bp.sensors << " simulated sensor(s)\n";
    app::SimulatedBackend backend(bp);
    if (!json)
        std::cerr << "demo: object " << backend.objectDescription() << "; stage simulator on 127.0.0.1:" << backend.stagePort()
                  << "\n";
    ScanPlan plan = backend.defaultPlan();
    if (a.has("step"))
        for (auto& p : plan.passes) p.stepMm = a.doubleOr("step", 0.5, 0.01, 50.0);
    SessionParams sp;
    sp.outputDir = sessionDir.string();
    ScanSession session(plan, backend.devices(), sp);
    DemoObserver observer(json);
    session.addObserver(&observer);
    session.start();
    session.waitFinished(std::chrono::steady_clock::time_point::max());
    observer.finish();
    if (session.state() != SessionState::Completed)
        throw Error("demo: the simulated scan ended " + std::string(sessionStateName(session.state())) + ": " +
                    session.transitions().back().reason);

    // Results of the first sensor's mesh, with mesh-based curvature as per-vertex scalars.
    const auto meshes = session.meshes();
    if (meshes.empty()) throw Error("demo: the session produced no mesh");
    const SessionMesh& m = meshes.front();
    // Curvature from a least-squares NURBS fit (the inspection method), and from the raw mesh
    // (quadric fit over the automatic window) for comparison.
    if (!json) std::cerr << "demo: fitting a NURBS surface and computing curvature\n";
    // A part too small (or too thin, or outside the field of view) for the sampling leaves too
    // few valid knots for a bicubic fit: the scan and its mesh are still written, the curvature
    // is reported as skipped with the reason and what to try.
    std::optional<SurfaceFit> fit;
    std::optional<CurvatureField> curv, meshCurv;
    // The quadric on the mesh with the automatic window (from the scan's noise; docs/nurbs.md).
    MeshCurvatureParams meshWindow;
    std::string curvatureSkipped;
    try {
        fit = fitLeastSquares(m.grid);
        curv = surfaceCurvatureAtKnots(*fit);
        meshWindow = meshCurvatureAuto(m.grid);
        meshCurv = meshCurvature(m.grid, meshWindow);
    } catch (const InvalidArgument& e) {
        std::size_t validKnots = 0;
        for (std::uint8_t v : m.grid.validity()) validKnots += v ? 1 : 0;
        curvatureSkipped = std::string(e.what()) + " (" + std::to_string(validKnots) + " valid knots in " +
                           std::to_string(m.grid.rows()) + " x " + std::to_string(m.grid.cols()) +
                           "): the object is too small, too thin or outside the sensor's field of view for this "
                           "sampling; try a smaller --step or a larger object";
        fit.reset();
        curv.reset();
        meshCurv.reset();
    }
    std::vector<MeshScalar> scalars;
    if (curv) {
        scalars = {{"K", curv->gaussian}, {"H", curv->mean}, {"k1", curv->k1}, {"k2", curv->k2},
                   {"shape_index", curv->shapeIndexValues()}, {"curvedness", curv->curvednessValues()}};
        std::vector<float> validF(curv->valid.begin(), curv->valid.end());
        scalars.push_back({"curvature_valid", validF});
    }
    writeMeshPly(m.grid, (out / "mesh.ply").string(), scalars);
    writeMeshFile(m.grid, (out / "mesh.stl").string(), false);
    Json gaps = Json::object();
    Json list = Json::array();
    for (const SessionMesh& mm : meshes)
        list.push(Json::Object{{"pass", Json(mm.pass)}, {"sensor", Json(mm.sensor)}, {"gaps", gapsToJson(mm.gaps)}});
    gaps.set("meshes", list);
    writeJsonFile((out / "gaps.json").string(), gaps);
    Json cj = Json::object();
    cj.set("method", "least-squares NURBS fit (bicubic), curvature at the measured knots");
    if (curv) {
        cj.set("fit_rms_dev_mm", fit->rmsDevMm);
        cj.set("fit_max_dev_mm", fit->maxDevMm);
        cj.set("valid_vertices", curv->validCount());
        cj.set("K", stats(curv->gaussian, curv->valid));
        cj.set("H", stats(curv->mean, curv->valid));
        const GridSpacing spacing = gridSpacing(m.grid);
        cj.set("mesh_quadric",
               Json::Object{{"K", stats(meshCurv->gaussian, meshCurv->valid)},
                            {"H", stats(meshCurv->mean, meshCurv->valid)},
                            {"noise_mm", Json(gridNoiseMm(m.grid))},
                            {"window_half_width_mm",
                             Json(Json::Array{Json(meshWindow.radius * meshWindow.rowStride * spacing.acrossRowsMm),
                                              Json(meshWindow.radius * meshWindow.colStride * spacing.alongRowMm)})},
                            {"strides", Json(Json::Array{Json(meshWindow.rowStride), Json(meshWindow.colStride)})}});
    } else {
        cj.set("skipped", curvatureSkipped);
    }
    if (bp.object == "sphere") {
        cj.set("expected_K", 1.0 / (50.0 * 50.0));
        cj.set("expected_abs_H", 1.0 / 50.0);
    }
    writeJsonFile((out / "curvature.json").string(), cj);
    // The raw scan of the first mesh, re-meshable with `quadscan-cli mesh scan.ply`.
    const QscanReadResult journal = readQscan(session.journalPath());
    for (const ScanPass& p : journal.passes)
        if (p.passId == m.meshId) writeRawScanPly(p, (out / "scan.ply").string());

    Json summary = session.summary();
    summary.set("object", backend.objectDescription());
    summary.set("curvature", cj);
    summary.set("outputs", Json::Array{Json("mesh.ply"), Json("mesh.stl"), Json("gaps.json"), Json("curvature.json"),
                                       Json("scan.ply"), Json("session/")});
    writeJsonFile((out / "summary.json").string(), summary);
    if (json) {
        std::cout << summary.dump() << std::endl;
    } else {
        std::size_t gapCount = 0;
        for (const auto& mm : meshes) gapCount += mm.gaps.size();
        std::cerr << "demo: " << summary.at("scanlines").dump() << " scanlines, " << summary.at("points").dump()
                  << " points, " << meshes.size() << " mesh(es) of " << m.grid.rows() << " x " << m.grid.cols()
                  << " knots, " << gapCount << " gaps\n"
                  << (curv ? "demo: curvature (sensor 0 mesh): median K = " + cj.at("K").at("median").dump() +
                                 " 1/mm^2, median H = " + cj.at("H").at("median").dump() + " 1/mm\n"
                           : "demo: warning: no curvature: " + curvatureSkipped + "\n")
                  << "demo: wrote mesh.ply mesh.stl gaps.json curvature.json scan.ply summary.json session/ in "
                  << outDir << "\n";
    }
    return 0;
}

}  // namespace

QS_CLI_COMMAND("demo", "demo [--out DIR] [--object NAME|FILE.stl|FILE.ply] [--sensors 1|2] [--noise MM] [--step MM] [--json]",
               run);

}  // namespace qs::cli
