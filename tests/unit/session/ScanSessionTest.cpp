// Scan session tests against the real stage simulator (Modbus TCP over loopback) and the
// simulated line sensors, through app's SimulatedBackend.

#include "app/wiring/SimulatedBackend.h"
#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/QscanReader.h"
#include "core/scene/TriangleMesh.h"
#include "core/scene/TriangleMeshIo.h"
#include "core/session/JournalProcessing.h"
#include "core/session/ScanSession.h"

#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <set>

using namespace qs;
namespace fs = std::filesystem;

namespace {

std::string freshDir(const std::string& name) {
    const fs::path p = fs::path(testing::TempDir()) / ("qs_session_" + name);
    fs::remove_all(p);
    return p.string();
}

std::chrono::steady_clock::time_point in(double s) {
    return std::chrono::steady_clock::now() + std::chrono::milliseconds(int(s * 1000));
}

/// Records what observers see, for assertions after the run.
class Recorder : public SessionObserver {
public:
    void onStateChanged(const SessionTransition& t) override {
        std::lock_guard<std::mutex> l(m);
        states.push_back(t.to);
    }
    void onSnapshot(const SessionSnapshotPtr& s) override {
        std::lock_guard<std::mutex> l(m);
        ++snapshots;
        for (const auto& u : s->meshes) {
            maxGapsSeen = std::max(maxGapsSeen, u.gaps.size());
            if (!u.finished && !u.gaps.empty()) gapsBeforePassEnd = true;
        }
    }
    std::mutex m;
    std::vector<SessionState> states;
    int snapshots = 0;
    std::size_t maxGapsSeen = 0;
    bool gapsBeforePassEnd = false;
};

ScanPlan coarsePlan(const app::SimulatedBackend& b, double step) {
    ScanPlan plan = b.defaultPlan();
    for (auto& p : plan.passes) p.stepMm = step;
    return plan;
}

}  // namespace

TEST(ScanSession, SimulatedSphereScanLiesOnTheSphere) {
    app::SimulatedBackendParams bp;
    bp.object = "sphere";
    bp.sensors = 1;
    bp.noiseMm = 0.0;
    app::SimulatedBackend backend(bp);
    SessionParams sp;
    sp.outputDir = freshDir("sphere");
    ScanSession session(coarsePlan(backend, 2.0), backend.devices(), sp);
    Recorder rec;
    session.addObserver(&rec);
    session.start();
    ASSERT_TRUE(session.waitFinished(in(120))) << "scan did not finish";
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    const auto meshes = session.meshes();
    ASSERT_EQ(meshes.size(), 1u);
    const QuadGrid& g = meshes[0].grid;
    EXPECT_EQ(g.rows(), session.plan().passes[0].captureCount());
    std::size_t n = 0;
    double maxErr = 0.0;
    for (std::size_t i = 0; i < g.knotCount(); ++i) {
        if (!g.validity()[i]) continue;
        const double r = g.positions()[i].cast<double>().norm();
        maxErr = std::max(maxErr, std::fabs(r - 50.0));
        ++n;
    }
    EXPECT_GT(n, 1000u);
    // Noise-free: knots are interpolated between points on the sphere (chord error) and carry
    // the triangulation's float rounding; well under 0.05 mm for this sampling.
    EXPECT_LT(maxErr, 0.05);
    EXPECT_TRUE(fs::exists(fs::path(sp.outputDir) / "mesh_pass0_sensor0.ply"));
    EXPECT_TRUE(fs::exists(fs::path(sp.outputDir) / "gaps.json"));
    EXPECT_TRUE(fs::exists(fs::path(sp.outputDir) / "summary.json"));
    // summary.json is written before the final transition but states it (issue 6: it said
    // "Scanning"), with the same transitions as the session.
    const Json written = Json::parseFile((fs::path(sp.outputDir) / "summary.json").string());
    EXPECT_EQ(written.at("state").asString(), sessionStateName(SessionState::Completed));
    const auto transitions = session.transitions();
    ASSERT_EQ(written.at("transitions").size(), transitions.size());
    EXPECT_EQ(written.at("transitions")[transitions.size() - 1].at("to").asString(), sessionStateName(SessionState::Completed));
    EXPECT_EQ(written.at("transitions")[transitions.size() - 1].at("reason").asString(), "all passes scanned");
    EXPECT_EQ(session.summary().at("state").asString(), sessionStateName(SessionState::Completed));
    // The journal holds exactly the scanlines the mesh has, once each.
    const QscanReadResult j = readQscan(session.journalPath());
    EXPECT_EQ(j.scanlineCount(), std::size_t(g.rows()));
    EXPECT_GT(rec.snapshots, 0);
}

TEST(ScanSession, RejectsBadPlansBeforeStartingAnything) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    app::SimulatedBackend backend(bp);
    ScanPlan plan = backend.defaultPlan();
    plan.passes[0].sweepAxis = "Z";
    SessionParams sp;
    sp.outputDir = freshDir("badplan");
    try {
        ScanSession s(plan, backend.devices(), sp);
        FAIL() << "accepted a plan with an unknown axis";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("the stage has no axis 'Z' (axes: X, Y, A)"), std::string::npos) << e.what();
    }
    plan = backend.defaultPlan();
    plan.passes[0].sensors = {0, 3};
    EXPECT_THROW(ScanSession(plan, backend.devices(), sp), InvalidArgument);
    EXPECT_FALSE(fs::exists(fs::path(sp.outputDir) / "journal.qscan"));
}

TEST(ScanSession, PauseResumeAndStopChangeTheState) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    app::SimulatedBackend backend(bp);
    SessionParams sp;
    sp.outputDir = freshDir("pause");
    ScanSession session(coarsePlan(backend, 0.5), backend.devices(), sp);
    Recorder rec;
    session.addObserver(&rec);
    session.start();
    // Wait (with a deadline) until scanning, then pause.
    auto deadline = in(30);
    while (session.state() != SessionState::Scanning && std::chrono::steady_clock::now() < deadline)
        session.waitFinished(in(0.01));
    ASSERT_EQ(session.state(), SessionState::Scanning);
    session.pause();
    deadline = in(30);
    while (session.state() != SessionState::Paused && std::chrono::steady_clock::now() < deadline)
        session.waitFinished(in(0.01));
    ASSERT_EQ(session.state(), SessionState::Paused);
    const std::size_t atPause = session.progress().scanlinesDone;
    session.resume();
    deadline = in(30);
    while (session.progress().scanlinesDone <= atPause + 2 && std::chrono::steady_clock::now() < deadline)
        session.waitFinished(in(0.01));
    EXPECT_GT(session.progress().scanlinesDone, atPause);
    session.stop();
    ASSERT_TRUE(session.waitFinished(in(30)));
    EXPECT_EQ(session.state(), SessionState::Aborted);
    EXPECT_EQ(session.transitions().back().reason, "stopped by operator");
    const Json written = Json::parseFile((fs::path(sp.outputDir) / "summary.json").string());
    EXPECT_EQ(written.at("state").asString(), sessionStateName(SessionState::Aborted));
    EXPECT_EQ(written.at("transitions")[written.at("transitions").size() - 1].at("reason").asString(),
              "stopped by operator");
}

TEST(ScanSession, EmergencyStopEndsTheScanAtOnce) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    app::SimulatedBackend backend(bp);
    SessionParams sp;
    sp.outputDir = freshDir("estop");
    ScanSession session(coarsePlan(backend, 0.5), backend.devices(), sp);
    session.start();
    auto deadline = in(30);
    while (session.progress().scanlinesDone < 3 && std::chrono::steady_clock::now() < deadline)
        session.waitFinished(in(0.01));
    session.emergencyStop();
    ASSERT_TRUE(session.waitFinished(in(10)));
    EXPECT_EQ(session.state(), SessionState::Aborted);
    EXPECT_EQ(session.transitions().back().reason, "emergency stop");
    for (const auto& a : backend.devices().stage->status().axes) EXPECT_FALSE(a.moving);
}

namespace {

/// Runs a 1-sensor noise-free scan with a stage fault injected; returns the finished session state.
struct FaultRun {
    SessionState state;
    std::string reason;
    int recoveries;
    std::size_t lines;
    std::size_t planned;
    std::vector<SessionState> states;
    std::size_t journalLines;
    bool idsUnique;
};

FaultRun runWithFault(const std::string& fault, const std::string& name) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    bp.noiseMm = 0.0;
    bp.stageFault = fault;
    app::SimulatedBackend backend(bp);
    SessionParams sp;
    sp.outputDir = freshDir(name);
    ScanSession session(coarsePlan(backend, 2.0), backend.devices(), sp);
    Recorder rec;
    session.addObserver(&rec);
    session.start();
    EXPECT_TRUE(session.waitFinished(in(120))) << fault;
    FaultRun r;
    r.state = session.state();
    r.reason = session.transitions().back().reason;
    r.recoveries = session.progress().recoveries;
    r.lines = session.progress().scanlinesDone;
    r.planned = session.progress().scanlinesTotal;
    {
        std::lock_guard<std::mutex> l(rec.m);
        r.states = rec.states;
    }
    const QscanReadResult j = readQscan(session.journalPath());
    r.journalLines = j.scanlineCount();
    std::set<std::int64_t> ids;
    r.idsUnique = true;
    for (const auto& p : j.passes)
        for (const auto& l : p.lines) r.idsUnique = ids.insert(l.id).second && r.idsUnique;
    return r;
}

bool contains(const std::vector<SessionState>& v, SessionState s) {
    return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

TEST(ScanSessionFaults, DroppedConnectionPausesRecoversAndLosesNothing) {
    const FaultRun r = runWithFault("drop:after=40", "fault_drop");
    ASSERT_EQ(r.state, SessionState::Completed) << r.reason;
    EXPECT_EQ(r.lines, r.planned);
    EXPECT_EQ(r.journalLines, r.planned);
    EXPECT_TRUE(r.idsUnique);
}

TEST(ScanSessionFaults, SlowResponsesAreRetriedOrRecovered) {
    const FaultRun r = runWithFault("delay:ms=400,after=60", "fault_delay");
    ASSERT_EQ(r.state, SessionState::Completed) << r.reason;
    EXPECT_EQ(r.journalLines, r.planned);
    EXPECT_TRUE(r.idsUnique);
}

TEST(ScanSessionFaults, AlarmMidMoveIsResetAndTheCaptureRepeatedOnce) {
    const FaultRun r = runWithFault("alarm:axis=X,at=0.5", "fault_alarm");
    ASSERT_EQ(r.state, SessionState::Completed) << r.reason;
    EXPECT_GE(r.recoveries, 1);
    EXPECT_TRUE(contains(r.states, SessionState::Paused));
    EXPECT_EQ(r.journalLines, r.planned);
    EXPECT_TRUE(r.idsUnique);
}

TEST(ScanSessionFaults, StalledAxisIsRecovered) {
    const FaultRun r = runWithFault("stall:axis=X,at=0.3", "fault_stall");
    ASSERT_EQ(r.state, SessionState::Completed) << r.reason;
    EXPECT_GE(r.recoveries, 1);
    EXPECT_EQ(r.journalLines, r.planned);
    EXPECT_TRUE(r.idsUnique);
}

TEST(ScanSessionFaults, ExceptionAnswerEndsFaultedOrRecoversWithAClearReason) {
    const FaultRun r = runWithFault("exception:code=4,after=30,writes", "fault_exception");
    // One refused write is a device-side failure: recovered (re-sent after the state re-read).
    if (r.state == SessionState::Faulted) {
        EXPECT_NE(r.reason.find("exception"), std::string::npos) << r.reason;
    } else {
        ASSERT_EQ(r.state, SessionState::Completed) << r.reason;
        EXPECT_EQ(r.journalLines, r.planned);
    }
    EXPECT_TRUE(r.idsUnique);
}

TEST(ScanSession, ResumeAfterStopCompletesWithEveryLineOnce) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    bp.noiseMm = 0.0;
    const std::string dir = freshDir("resume");
    std::size_t before = 0;
    ScanPlan plan;
    {
        app::SimulatedBackend backend(bp);
        plan = coarsePlan(backend, 2.0);
        SessionParams sp;
        sp.outputDir = dir;
        ScanSession session(plan, backend.devices(), sp);
        session.start();
        auto deadline = in(60);
        while (session.progress().scanlinesDone < 10 && std::chrono::steady_clock::now() < deadline)
            session.waitFinished(in(0.01));
        session.stop();
        ASSERT_TRUE(session.waitFinished(in(30)));
        before = readQscan(session.journalPath()).scanlineCount();
        ASSERT_GE(before, 10u);
        ASSERT_LT(before, std::size_t(plan.passes[0].captureCount()));
    }
    // A session directory with a journal is not overwritten by a new scan.
    {
        app::SimulatedBackend backend(bp);
        SessionParams sp;
        sp.outputDir = dir;
        EXPECT_THROW(ScanSession(plan, backend.devices(), sp), InvalidArgument);
    }
    app::SimulatedBackend backend(bp);
    SessionParams sp;
    sp.outputDir = dir;
    sp.resume = true;
    ScanSession session(readSessionPlan(dir), backend.devices(), sp);
    EXPECT_EQ(session.recoveredScanlines(), before);
    session.start();
    ASSERT_TRUE(session.waitFinished(in(120)));
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    const QscanReadResult j = readQscan(session.journalPath());
    ASSERT_EQ(j.passes.size(), 1u);
    ASSERT_EQ(j.passes[0].lines.size(), std::size_t(plan.passes[0].captureCount()));
    for (std::size_t i = 0; i < j.passes[0].lines.size(); ++i) EXPECT_EQ(j.passes[0].lines[i].id, std::int64_t(i));
    EXPECT_EQ(session.meshes()[0].grid.rows(), plan.passes[0].captureCount());
}

TEST(ScanSession, ContinuousSweepInterpolatesPosesFromThePositionStream) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    bp.noiseMm = 0.0;
    bp.framePeriodS = 0.002;  // 500 frames/s: several frames per capture spacing
    app::SimulatedBackend backend(bp);
    ScanPlan plan = backend.defaultPlan();
    PassPlan& p = plan.passes[0];
    p.mode = SweepMode::Continuous;
    p.velocityMmS = 40.0;
    p.captureSpacingMm = 1.0;  // 40 captures/s
    SessionParams sp;
    sp.outputDir = freshDir("continuous");
    ScanSession session(plan, backend.devices(), sp);
    session.start();
    ASSERT_TRUE(session.waitFinished(in(120)));
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    const auto meshes = session.meshes();
    ASSERT_EQ(meshes.size(), 1u);
    const QuadGrid& g = meshes[0].grid;
    EXPECT_EQ(g.rows(), p.captureCount());
    // Poses come from timestamped stage samples interpolated at the frame time: the knots still
    // lie on the sphere, to the distance the part moves during one poll round trip.
    double maxErr = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < g.knotCount(); ++i) {
        if (!g.validity()[i]) continue;
        maxErr = std::max(maxErr, std::fabs(double(g.positions()[i].cast<double>().norm()) - 50.0));
        ++n;
    }
    EXPECT_GT(n, 1000u);
    // The simulated sensor stamps each frame with the time of the stage poll it rendered (the
    // frame shows the stage where it was then), so a starved sensor or poll thread cannot shift
    // a frame's timestamp away from its pose; frames without bracketing samples get no pose.
    EXPECT_LT(maxErr, 0.2);
    const Json s = session.summary();
    std::cout << "continuous sweep: max |r - 50| = " << maxErr << " mm over " << n << " knots, missed captures "
              << s.at("overflow").at("missed_captures").asInt() << " of " << p.captureCount() << ", unposed frames "
              << s.at("overflow").at("unposed_frames").asInt() << ", uncertain stage samples "
              << s.at("overflow").at("stage_samples_uncertain").asInt() << '\n';
    // Frames come at 500/s for 40 captures/s; a capture passes without a frame only when the
    // machine starves the sensor thread for 25 ms. Such a capture is an empty row, counted (on an
    // idle machine none is missed; under 4 extra busy loops up to 15 % were). The bound catches a
    // pipeline that loses captures systematically, not a starved simulator thread.
    EXPECT_LE(s.at("overflow").at("missed_captures").asInt(), p.captureCount() / 4);
}

namespace {

/// Appends an axis-aligned closed box [lo, hi] (12 triangles, outward winding).
void addBox(TriangleMesh& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    const std::uint32_t b = std::uint32_t(m.vertices.size());
    for (int i = 0; i < 8; ++i)
        m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
    const std::uint32_t f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
    for (const auto& t : f) m.faces.push_back({b + t[0], b + t[1], b + t[2]});
}

/// A 100 x 100 x 3 mm plate with a 2 x 40 x 12 mm wall across its middle, as a binary STL in a
/// fresh test folder named `name`; returns its path.
std::string writeWallObject(const std::string& name) {
    TriangleMesh m;
    addBox(m, {-50.f, -50.f, 0.f}, {50.f, 50.f, 3.f});
    addBox(m, {-1.f, -20.f, 3.f}, {1.f, 20.f, 15.f});
    const std::string stl = freshDir(name) + ".stl";
    saveMeshStlBinary(m, stl);
    return stl;
}

}  // namespace

TEST(ScanSession, PlantedOcclusionShowsUpAsAGapInTheLiveReportBeforeThePassEnds) {
    // A plate with a wall across its middle: the camera (on the -x side of the laser plane, see
    // SimSensorConfig::standard) cannot see the plate just behind the wall, where the laser still
    // lights it. Geometry: wall at x in [-1, 1], y in [-20, 20], 12 mm above the plate top (z = 3);
    // the camera at (-120, 0, 250) looks over it, so the hidden strip is x in (1, 1 + 12 * 120 / 247).
    const std::string stl = writeWallObject("wall_object");
    app::SimulatedBackendParams bp;
    bp.object = stl;
    bp.sensors = 1;
    bp.noiseMm = 0.0;
    app::SimulatedBackend backend(bp);
    SessionParams sp;
    sp.outputDir = freshDir("occlusion");
    ScanSession session(backend.defaultPlan(), backend.devices(), sp);
    Recorder rec;
    session.addObserver(&rec);
    session.start();
    ASSERT_TRUE(session.waitFinished(in(120)));
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    {
        std::lock_guard<std::mutex> l(rec.m);
        EXPECT_TRUE(rec.gapsBeforePassEnd) << "the gap was not reported while the pass was still running";
    }
    const auto meshes = session.meshes();
    ASSERT_EQ(meshes.size(), 1u);
    // The object was centred by its bounding box: x is unchanged (symmetric), z = 0 at the bottom.
    const Gap* shadow = nullptr;
    for (const Gap& g : meshes[0].gaps)
        if (!shadow || g.areaMm2 > shadow->areaMm2) shadow = &g;
    ASSERT_NE(shadow, nullptr) << "no gap found";
    const double strip = 12.0 * 120.0 / 247.0;  // 5.83 mm
    EXPECT_NEAR(shadow->centroidMm.x(), 1.0 + strip / 2, 1.5);
    EXPECT_NEAR(shadow->centroidMm.y(), 0.0, 2.0);
    // Its rim (what was measured around it) runs from the plate (z = 3) up the wall (z <= 15).
    EXPECT_NEAR(shadow->bboxMinMm.z(), 3.0, 0.1);
    EXPECT_LE(shadow->bboxMaxMm.z(), 15.01);
    // About strip x 40 mm, narrower at the ends by perspective.
    EXPECT_GT(shadow->areaMm2, 0.6 * strip * 40.0);
    EXPECT_LT(shadow->areaMm2, 1.3 * strip * 40.0);
}

TEST(ScanSession, PauseDuringAContinuousSweepLosesNoCapture) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    bp.noiseMm = 0.0;
    bp.framePeriodS = 0.002;
    app::SimulatedBackend backend(bp);
    ScanPlan plan = backend.defaultPlan();
    PassPlan& p = plan.passes[0];
    p.mode = SweepMode::Continuous;
    p.velocityMmS = 40.0;
    p.captureSpacingMm = 1.0;
    SessionParams sp;
    sp.outputDir = freshDir("continuous_pause");
    ScanSession session(plan, backend.devices(), sp);
    session.start();
    auto deadline = in(60);
    while (session.progress().scanlinesDone < 20 && std::chrono::steady_clock::now() < deadline)
        session.waitFinished(in(0.01));
    session.pause();
    deadline = in(30);
    while (session.state() != SessionState::Paused && std::chrono::steady_clock::now() < deadline)
        session.waitFinished(in(0.01));
    ASSERT_EQ(session.state(), SessionState::Paused);
    session.resume();
    ASSERT_TRUE(session.waitFinished(in(120)));
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    // Every capture has its row once (empty only if the loaded machine starved the sensor).
    EXPECT_LE(session.summary().at("overflow").at("missed_captures").asInt(), p.captureCount() / 20);
    const QscanReadResult j = readQscan(session.journalPath());
    ASSERT_EQ(j.passes.size(), 1u);
    ASSERT_EQ(j.passes[0].lines.size(), std::size_t(p.captureCount()));
    for (std::size_t i = 0; i < j.passes[0].lines.size(); ++i) EXPECT_EQ(j.passes[0].lines[i].id, std::int64_t(i));
}

TEST(ScanSession, PreprocessInThePlanWeightsKnotsAndEqualsProcessOfTheJournal) {
    app::SimulatedBackendParams bp;
    bp.object = "sphere";
    bp.sensors = 1;
    bp.noiseMm = 0.01;
    app::SimulatedBackend backend(bp);
    ScanPlan plan = coarsePlan(backend, 2.0);
    PreprocessParams& pp = plan.passes[0].preprocess;
    pp.weights.enabled = pp.outliers.enabled = pp.smoothing.enabled = pp.resample.enabled = true;
    pp.smoothing.toleranceMm = 0.05;
    pp.resample.maxDeviationMm = 0.05;
    SessionParams sp;
    sp.outputDir = freshDir("preprocess");
    ScanSession session(plan, backend.devices(), sp);
    session.start();
    ASSERT_TRUE(session.waitFinished(in(120))) << "scan did not finish";
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    const auto meshes = session.meshes();
    ASSERT_EQ(meshes.size(), 1u);
    const QuadGrid& g = meshes[0].grid;
    EXPECT_EQ(g.rows(), plan.passes[0].captureCount());
    // Weights: the sphere (r = 50 mm, centre at the origin) seen from above. Where the normal
    // is along the viewing direction the weight is ~1; towards the limb (grazing incidence) it
    // falls. The weights reach the knots through Scanline::quality.
    double wTop = 0, wGrazing = 1;
    std::size_t nTop = 0, nGrazing = 0, valid = 0;
    for (std::size_t i = 0; i < g.knotCount(); ++i) {
        if (!g.validity()[i]) continue;
        ++valid;
        const Eigen::Vector3d p = g.positions()[i].cast<double>();
        const double w = g.weights()[i];
        EXPECT_GE(w, 0.0);
        EXPECT_LE(w, 1.0);
        const double cosNormalUp = p.z() / p.norm();  // normal . z on the sphere
        if (cosNormalUp > 0.97) { wTop += w; ++nTop; }
        if (cosNormalUp < 0.5) { wGrazing = std::min(wGrazing, w); ++nGrazing; }
    }
    ASSERT_GT(nTop, 10u);
    ASSERT_GT(nGrazing, 10u);
    wTop /= double(nTop);
    std::printf("[ info ] %zu knots: mean weight on top %.3f, min weight at grazing incidence %.3f\n", valid, wTop, wGrazing);
    // The sensor's extraction quality folds in, so the top is not 1 everywhere.
    EXPECT_GT(wTop, 0.7);
    EXPECT_LT(wGrazing, 0.5 * wTop);
    const QscanReadResult j = readQscan(session.journalPath());
    ASSERT_EQ(j.scanlineCount(), std::size_t(g.rows()));
    // quadscan-cli process re-runs the recorded pre-processing from them: the same mesh.
    const std::optional<ScanPlan> recorded = readJournalPlan(j, session.journalPath());
    ASSERT_TRUE(recorded.has_value());
    EXPECT_TRUE(recorded->passes[0].preprocess.weights.enabled);
    const std::vector<JournalMesh> again = processJournal(j, recorded, JournalProcessParams{});
    ASSERT_EQ(again.size(), 1u);
    EXPECT_TRUE(again[0].preprocessed);
    const QuadGrid& h = again[0].mesh.grid;
    ASSERT_EQ(h.rows(), g.rows());
    ASSERT_EQ(h.cols(), g.cols());
    EXPECT_EQ(h.validity(), g.validity());
    EXPECT_EQ(h.positions(), g.positions());
    EXPECT_EQ(h.weights(), g.weights());
    // The journal keeps the raw scanlines: meshed without pre-processing they give the sensor's
    // quality only, which is higher than the geometric weight at grazing incidence.
    JournalProcessParams none;
    none.preprocess = PreprocessParams{};
    const QuadGrid raw = processJournal(j, recorded, none).at(0).mesh.grid;
    ASSERT_EQ(raw.rows(), g.rows());
    double rawGrazing = 0, preGrazing = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < raw.knotCount(); ++i) {
        if (!raw.validity()[i] || !g.validity()[i]) continue;
        const Eigen::Vector3d p = raw.positions()[i].cast<double>();
        if (p.z() / p.norm() >= 0.5) continue;
        rawGrazing += raw.weights()[i];
        preGrazing += g.weights()[i];
        ++n;
    }
    ASSERT_GT(n, 10u);
    std::printf("[ info ] grazing knots: mean weight raw %.3f, pre-processed %.3f\n", rawGrazing / double(n), preGrazing / double(n));
    EXPECT_LT(preGrazing, 0.8 * rawGrazing);
}

namespace {

/// Rebuilds every mesh from the snapshots alone, as a GUI observer does (rows changed since the
/// previous snapshot, applied in sequence).
class GridRebuilder : public SessionObserver {
public:
    void onSnapshot(const SessionSnapshotPtr& s) override {
        std::lock_guard<std::mutex> l(m);
        for (const MeshRowsUpdate& u : s->meshes) {
            Mesh& g = meshes[u.meshId];
            g.cols = u.cols;
            g.rows = u.rows;
            const std::size_t n = std::size_t(u.rows) * std::size_t(u.cols);
            if (g.positions.size() < n) {
                g.positions.resize(n, Eigen::Vector3f::Constant(-1.0f));
                g.valid.resize(n, 2);  // 2: never received
                g.gapIds.resize(n, -2);
            }
            const std::size_t base = std::size_t(u.rowStart) * std::size_t(u.cols);
            std::copy(u.positions.begin(), u.positions.end(), g.positions.begin() + std::ptrdiff_t(base));
            std::copy(u.valid.begin(), u.valid.end(), g.valid.begin() + std::ptrdiff_t(base));
            std::copy(u.gapIds.begin(), u.gapIds.end(), g.gapIds.begin() + std::ptrdiff_t(base));
            g.gaps = u.gaps;
            g.finished = u.finished;
            rowsReceived += std::size_t(u.rowCount);
        }
    }
    struct Mesh {
        int rows = 0, cols = 0;
        std::vector<Eigen::Vector3f> positions;
        std::vector<std::uint8_t> valid;
        std::vector<std::int32_t> gapIds;
        std::vector<Gap> gaps;
        bool finished = false;
    };
    std::mutex m;
    std::map<int, Mesh> meshes;
    std::size_t rowsReceived = 0;
};

}  // namespace

TEST(ScanSession, SnapshotsCarryOnlyChangedRowsAndAddUpToTheFinalMeshes) {
    // The wall object's shadow is a gap; fill_gaps closes it when the pass ends, which changes
    // knots in rows published long before: the final snapshot must carry them (it no longer
    // carries the whole grid). Observers that apply the updates in order hold exactly the
    // session's final meshes, knot for knot.
    const std::string stl = writeWallObject("wall_object_fill");
    app::SimulatedBackendParams bp;
    bp.object = stl;
    bp.sensors = 1;
    bp.noiseMm = 0.0;
    app::SimulatedBackend backend(bp);
    ScanPlan plan = backend.defaultPlan();
    plan.passes[0].mesher.fillGapsKnots = 1000000;
    SessionParams sp;
    sp.outputDir = freshDir("snapshot_rows");
    ScanSession session(plan, backend.devices(), sp);
    GridRebuilder rebuilt;
    session.addObserver(&rebuilt);
    session.start();
    ASSERT_TRUE(session.waitFinished(in(120)));
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    const auto meshes = session.meshes();
    ASSERT_EQ(meshes.size(), 1u);
    const QuadGrid& g = meshes[0].grid;
    std::lock_guard<std::mutex> l(rebuilt.m);
    ASSERT_EQ(rebuilt.meshes.count(meshes[0].meshId), 1u);
    const GridRebuilder::Mesh& r = rebuilt.meshes[meshes[0].meshId];
    EXPECT_TRUE(r.finished);
    ASSERT_EQ(r.rows, g.rows());
    ASSERT_EQ(r.cols, g.cols());
    int closed = 0;
    for (const Gap& gap : meshes[0].gaps) closed += gap.closed ? 1 : 0;
    ASSERT_GT(closed, 0) << "the shadow was not closed: the test does not exercise the end-of-pass rows";
    ASSERT_EQ(r.gaps.size(), meshes[0].gaps.size());
    for (std::size_t k = 0; k < r.gaps.size(); ++k) EXPECT_EQ(r.gaps[k].closed, meshes[0].gaps[k].closed);
    std::size_t diff = 0;
    for (std::size_t i = 0; i < g.knotCount(); ++i) {
        const bool same = r.valid[i] == g.validity()[i] && r.gapIds[i] == g.gapIds()[i] &&
                          (!g.validity()[i] || r.positions[i] == g.positions()[i]);
        diff += same ? 0 : 1;
    }
    EXPECT_EQ(diff, 0u) << "knots of the rebuilt mesh differ from the session's";
    // Before, the final snapshot carried the whole grid, so every row came at least twice; now
    // rows come again only when a completed or closed gap changed them (here 347 rows for 212).
    EXPECT_LT(rebuilt.rowsReceived, std::size_t(2 * g.rows()));
}

namespace {

/// Blocks inside the final onStateChanged until released, and counts callbacks that arrive
/// after the test saw waitFinished return true (the CLI destroys its observer then).
class SlowFinalObserver : public SessionObserver {
public:
    void onStateChanged(const SessionTransition& t) override {
        late();
        if (!isFinalState(t.to)) return;
        std::unique_lock<std::mutex> l(m);
        inFinal = true;
        cv.notify_all();
        cv.wait(l, [&] { return released; });
    }
    void onProgress(const SessionProgress&) override { late(); }
    void onSnapshot(const SessionSnapshotPtr&) override { late(); }
    void late() {
        if (finishedSeen.load()) ++callsAfterFinished;
    }
    static bool isFinalState(SessionState s) {
        return s == SessionState::Completed || s == SessionState::Aborted || s == SessionState::Faulted;
    }
    std::mutex m;
    std::condition_variable cv;
    bool inFinal = false;
    bool released = false;
    std::atomic<bool> finishedSeen{false};
    std::atomic<int> callsAfterFinished{0};
};

}  // namespace

// quadscan-cli scan crashed at the end of a scan (std::system_error from a destroyed mutex,
// 3 runs in 4 with a part outside the field of view): waitFinished returned as soon as the
// state was final, the CLI destroyed its observer, and the controller thread then called it
// (the final onStateChanged, the last onProgress).
TEST(ScanSession, WaitFinishedReturnsOnlyAfterTheLastObserverCall) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    app::SimulatedBackend backend(bp);
    SessionParams sp;
    sp.outputDir = freshDir("last_observer_call");
    SlowFinalObserver obs;  // outlives the session
    ScanSession session(coarsePlan(backend, 5.0), backend.devices(), sp);
    session.addObserver(&obs);
    session.start();
    {
        std::unique_lock<std::mutex> l(obs.m);
        ASSERT_TRUE(obs.cv.wait_for(l, std::chrono::seconds(120), [&] { return obs.inFinal; }));
    }
    EXPECT_TRUE(SlowFinalObserver::isFinalState(session.state()));
    // The observer is still inside its final callback: the session is not finished for it.
    EXPECT_FALSE(session.waitFinished(in(0.05)));
    {
        std::lock_guard<std::mutex> l(obs.m);
        obs.released = true;
    }
    obs.cv.notify_all();
    ASSERT_TRUE(session.waitFinished(in(30)));
    obs.finishedSeen = true;
    EXPECT_EQ(session.state(), SessionState::Completed);
    // Nothing calls the observer any more (it could be destroyed now).
    session.stop();
    EXPECT_EQ(obs.callsAfterFinished.load(), 0);
}

TEST(ScanSession, PlanOutsideTheStageTravelIsRefusedBeforeAnythingMoves) {
    app::SimulatedBackendParams bp;
    bp.sensors = 1;
    app::SimulatedBackend backend(bp);
    ScanPlan plan = backend.defaultPlan();
    plan.passes[0].startMm = -50020.0;  // a 1e5 mm part centred on the stage
    SessionParams sp;
    sp.outputDir = freshDir("travel");
    try {
        ScanSession s(plan, backend.devices(), sp);
        FAIL() << "accepted a sweep start outside the soft limits";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("passes[0].start_mm: -50020 mm is outside the travel of axis X [-400, 400] mm"),
                  std::string::npos)
            << e.what();
    }
    plan = backend.defaultPlan();
    plan.passes[0].fixedAxesMm["Y"] = 401.0;
    EXPECT_THROW(ScanSession(plan, backend.devices(), sp), InvalidArgument);
    EXPECT_FALSE(fs::exists(fs::path(sp.outputDir) / "journal.qscan"));
}
