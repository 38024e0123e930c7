// quadscan-cli scan / resume / process: headless scanning on the session engine.

#include "app/cli/Args.h"
#include "app/cli/Commands.h"
#include "app/cli/ProgressBar.h"
#include "app/wiring/DeviceConfig.h"
#include "app/wiring/SimulatedBackend.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/preprocess/PreprocessSpec.h"
#include "core/session/ScanSession.h"

#include <csignal>
#include <memory>
#include <optional>
#include <iostream>

namespace qs::cli {
namespace {

/// Progress bar + state lines on stderr for a running session.
class CliSessionObserver : public SessionObserver {
public:
    explicit CliSessionObserver(bool quiet) : m_bar(!quiet, 0.3), m_quiet(quiet) {}
    void onStateChanged(const SessionTransition& t) override {
        if (m_quiet) return;
        m_bar.breakLine();
        std::cerr << "session: " << sessionStateName(t.to) << " (" << t.reason << ")\n";
    }
    void onProgress(const SessionProgress& p) override {
        if (p.scanlinesTotal == 0) return;
        m_bar.progress(double(p.scanlinesDone) / double(p.scanlinesTotal),
                       "pass " + std::to_string(std::max(0, p.currentPass) + 1) + "/" + std::to_string(p.passesTotal));
    }

private:
    ProgressBar m_bar;
    bool m_quiet;
};

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void onSigint(int) { g_interrupted = 1; }

int runSession(ScanSession& session, bool json) {
    CliSessionObserver observer(json);
    session.addObserver(&observer);
    std::signal(SIGINT, onSigint);
    session.start();
    // Wait in slices so that Ctrl+C becomes an orderly stop (the journal keeps every line).
    bool stopping = false;
    while (!session.waitFinished(std::chrono::steady_clock::now() + std::chrono::milliseconds(100))) {
        if (g_interrupted && !stopping) {
            session.stop();
            stopping = true;
        }
    }
    std::signal(SIGINT, SIG_DFL);
    const Json summary = session.summary();
    if (json) std::cout << summary.dump() << std::endl;
    else
        std::cerr << "session: " << summary.at("scanlines").dump() << " scanlines, " << summary.at("points").dump()
                  << " points, " << summary.at("gaps").dump() << " gaps; results in " << session.outputDir() << "\n";
    if (!json && summary.at("scanlines").asNumber() > 0 && summary.at("points").asNumber() == 0)
        std::cerr << "session: warning: no point was recorded: the part is outside the sensors' field of view for this "
                     "plan (check the sweep range start_mm/end_mm against the object's position, the object's size, "
                     "and that the laser and sensors see the stage)\n";
    const SessionState st = session.state();
    if (st == SessionState::Completed) return 0;
    const auto tr = session.transitions();
    std::cerr << "quadscan-cli: scan ended " << sessionStateName(st) << ": " << (tr.empty() ? "" : tr.back().reason)
              << "\n";
    return st == SessionState::Aborted ? 3 : 1;
}

/// The devices named by --devices: "sim" (the simulated backend) or a DEVICES.json file.
class DeviceSet {
public:
    DeviceSet(const Args& a, const app::SimulatedBackendParams& sim) {
        const std::string spec = a.valueOr("devices", "sim");
        if (spec == "sim") m_sim = std::make_unique<app::SimulatedBackend>(sim);
        else m_real = std::make_unique<app::RealDevices>(spec);
    }
    SessionDevices devices() const { return m_sim ? m_sim->devices() : m_real->devices(); }
    /// The default plan needs an object to cover: only the simulator knows it.
    ScanPlan defaultPlan() const {
        if (!m_sim) throw UsageError("--plan PLAN.json is required with real devices");
        return m_sim->defaultPlan();
    }

private:
    std::unique_ptr<app::SimulatedBackend> m_sim;
    std::unique_ptr<app::RealDevices> m_real;
};

app::SimulatedBackendParams simParams(const Args& a) {
    app::SimulatedBackendParams p;
    p.object = a.valueOr("object", p.object);
    p.sensors = a.intOr("sensors", p.sensors, 1, 2);
    p.noiseMm = a.doubleOr("noise", p.noiseMm, 0.0, 10.0);
    p.renderImages = a.flag("images");
    p.stageFault = a.valueOr("fault", "");
    return p;
}

int runScan(const std::vector<std::string>& args) {
    const Args a(args, {"plan", "devices", "out", "object", "sensors", "noise", "fault", "step", "preprocess"},
                 {"json", "images"});
    if (!a.positionals().empty()) throw UsageError("unexpected argument '" + a.positionals()[0] + "'");
    const auto out = a.value("out");
    if (!out) throw UsageError("--out SESSION_DIR is required");
    std::optional<PreprocessParams> pre;
    if (auto s = a.value("preprocess")) {
        try {
            pre = parsePreprocessSpec(*s);
        } catch (const InvalidArgument& e) {
            throw UsageError(std::string("option --preprocess: ") + e.what());
        }
    }
    // Plan first: a bad plan is reported before any device is touched.
    std::optional<ScanPlan> given;
    if (auto p = a.value("plan")) given = loadScanPlan(*p);
    DeviceSet backend(a, simParams(a));
    ScanPlan plan = given ? *given : backend.defaultPlan();
    if (a.has("step")) {
        const double step = a.doubleOr("step", 0.5, 1e-3, 100.0);
        for (auto& p : plan.passes) p.stepMm = p.captureSpacingMm = step;
    }
    if (pre)  // every pass; recorded in the journal's plan, so resume and process repeat it
        for (auto& p : plan.passes) p.preprocess = *pre;
    SessionParams sp;
    sp.outputDir = *out;
    ScanSession session(plan, backend.devices(), sp);
    return runSession(session, a.flag("json"));
}

int runResume(const std::vector<std::string>& args) {
    const Args a(args, {"devices", "object", "sensors", "noise", "fault"}, {"json", "images"});
    if (a.positionals().size() != 1) throw UsageError("resume needs exactly one SESSION_DIR");
    const std::string dir = a.positionals()[0];
    const ScanPlan plan = readSessionPlan(dir);
    DeviceSet backend(a, simParams(a));
    SessionParams sp;
    sp.outputDir = dir;
    sp.resume = true;
    ScanSession session(plan, backend.devices(), sp);
    if (!a.flag("json"))
        std::cerr << "resume: recovered " << session.recoveredScanlines() << " scanlines from " << session.journalPath()
                  << "\n";
    return runSession(session, a.flag("json"));
}

}  // namespace

QS_CLI_COMMAND("scan",
               "scan [--plan PLAN.json] [--devices sim|DEVICES.json] --out SESSION_DIR [--object NAME|FILE.stl|FILE.ply] "
               "[--sensors 1|2] [--noise MM] [--step MM] [--preprocess SPEC (every pass, see mesh)] [--fault SPEC] [--images] [--json]",
               runScan);
QS_CLI_COMMAND("resume",
               "resume SESSION_DIR [--devices sim|DEVICES.json] [--object NAME|FILE] [--sensors 1|2] [--json]  "
               "(continue an interrupted scan from its journal)",
               runResume);

}  // namespace qs::cli
