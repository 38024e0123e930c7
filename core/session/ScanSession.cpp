#include "core/session/ScanSession.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/common/Json.h"
#include "core/io/QscanReader.h"
#include "core/session/ScanSessionImpl.h"

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace qs {

namespace fs = std::filesystem;

const char* sessionStateName(SessionState s) noexcept {
    switch (s) {
        case SessionState::Idle: return "idle";
        case SessionState::Connecting: return "connecting";
        case SessionState::Homing: return "homing";
        case SessionState::Scanning: return "scanning";
        case SessionState::Paused: return "paused";
        case SessionState::Completed: return "completed";
        case SessionState::Aborted: return "aborted";
        case SessionState::Faulted: return "faulted";
    }
    return "?";
}

namespace {

bool isFinal(SessionState s) {
    return s == SessionState::Completed || s == SessionState::Aborted || s == SessionState::Faulted;
}

void validateAgainstDevices(const ScanPlan& plan, const SessionDevices& d) {
    validateScanPlan(plan);
    if (!d.stage) throw InvalidArgument("scan session: no motion stage given");
    if (d.sensors.empty()) throw InvalidArgument("scan session: no line sensor given");
    for (std::size_t i = 0; i < d.sensors.size(); ++i)
        if (!d.sensors[i]) throw InvalidArgument("scan session: sensor " + std::to_string(i) + " is null");
    if (d.sensors.size() > 99) throw InvalidArgument("scan session: at most 99 sensors are supported");
    auto hasAxis = [&](const std::string& name) {
        for (const auto& a : d.stage->axes())
            if (a.name == name) return true;
        return false;
    };
    std::string axes;
    for (const auto& a : d.stage->axes()) axes += (axes.empty() ? "" : ", ") + a.name;
    // A position outside an axis' soft limits would fault the scan at that move, after homing
    // and possibly after a part of the scan: refuse it before anything moves.
    auto checkTravel = [&](const std::string& at, const std::string& key, const std::string& axis, double v) {
        for (const auto& a : d.stage->axes()) {
            if (a.name != axis || a.wrap || (v >= a.softMin && v <= a.softMax)) continue;
            const char* unit = a.kind == AxisKind::Linear ? " mm" : " deg";
            throw InvalidArgument(at + "." + key + ": " + formatNumber(v, 9) + unit + " is outside the travel of axis " +
                                  axis + " [" + formatNumber(a.softMin, 9) + ", " + formatNumber(a.softMax, 9) + "]" + unit +
                                  " (soft limits): the part is too large for the stage, or the plan sweeps past it");
        }
    };
    if (plan.passes.size() > 99) throw InvalidArgument("scan plan '" + plan.name + "': at most 99 passes are supported");
    for (std::size_t k = 0; k < plan.passes.size(); ++k) {
        const PassPlan& p = plan.passes[k];
        const std::string at = "scan plan '" + plan.name + "': passes[" + std::to_string(k) + "]";
        if (!hasAxis(p.sweepAxis))
            throw InvalidArgument(at + ".sweep_axis: the stage has no axis '" + p.sweepAxis + "' (axes: " + axes + ")");
        for (const auto& [axis, pos] : p.fixedAxesMm) {
            (void)pos;
            if (!hasAxis(axis))
                throw InvalidArgument(at + ".fixed_axes: the stage has no axis '" + axis + "' (axes: " + axes + ")");
        }
        if (p.rotationDeg != 0.0 && !hasAxis(d.rotaryAxis))
            throw InvalidArgument(at + ".rotation_deg: the stage has no rotary axis '" + d.rotaryAxis + "' (axes: " + axes + ")");
        checkTravel(at, "start_mm", p.sweepAxis, p.startMm);
        checkTravel(at, "end_mm", p.sweepAxis, p.endMm);
        for (const auto& [axis, pos] : p.fixedAxesMm) checkTravel(at, "fixed_axes." + axis, axis, pos);
        if (p.rotationDeg != 0.0) checkTravel(at, "rotation_deg", d.rotaryAxis, p.rotationDeg);
        for (int s : p.sensors)
            if (s >= int(d.sensors.size()))
                throw InvalidArgument(at + ".sensors: sensor " + std::to_string(s) + " does not exist (" +
                                      std::to_string(d.sensors.size()) + " sensor(s) configured)");
    }
}

}  // namespace

ScanSession::Impl::Impl(ScanPlan p, SessionDevices d, SessionParams s)
    : plan(std::move(p)), devices(std::move(d)), params(std::move(s)),
      journalQueue(params.queueCapacity ? params.queueCapacity : 1),
      mesherQueue(params.queueCapacity ? params.queueCapacity : 1) {}

ScanSession::ScanSession(ScanPlan plan, SessionDevices devices, SessionParams params) {
    validateAgainstDevices(plan, devices);
    if (params.outputDir.empty()) throw InvalidArgument("scan session: no output directory given");
    if (!(params.snapshotRateHz > 0.0)) throw InvalidArgument("scan session: snapshotRateHz must be > 0");
    m_impl = std::make_unique<Impl>(std::move(plan), std::move(devices), std::move(params));
    Impl& m = *m_impl;
    for (const auto& s : m.devices.sensors) {
        m.geometry.push_back(s->geometry());
        m.models.push_back(s->model());
    }
    for (const PassPlan& p : m.plan.passes) m.linesTotal += std::size_t(p.captureCount()) * p.sensors.size();

    std::error_code ec;
    fs::create_directories(m.params.outputDir, ec);
    if (ec) throw FormatError(m.params.outputDir, "", "cannot create the session directory: " + ec.message());
    const std::string jpath = journalPath();
    const bool exists = fs::exists(jpath);
    if (exists && !m.params.resume)
        throw InvalidArgument("scan session: " + jpath +
                              " already exists; resume that session (quadscan-cli resume) or choose a new directory");
    if (m.params.resume && exists) {
        m.recoverJournal();  // rebuilds the meshes from every complete scanline
        QscanWriteOptions o = m.params.journal;
        o.truncateTornTail = true;
        m.journal = std::make_unique<QscanWriter>(jpath, QscanWriter::Mode::Append, o);
    } else {
        QscanWriteOptions o = m.params.journal;
        o.metadata = m.metadataJson();
        m.journal = std::make_unique<QscanWriter>(jpath, QscanWriter::Mode::Create, o);
        saveScanPlan((fs::path(m.params.outputDir) / "plan.json").string(), m.plan);
    }
}

ScanSession::~ScanSession() {
    if (!m_impl) return;
    {
        std::lock_guard<std::mutex> lock(m_impl->stateMutex);
        if (!m_impl->stopRequest) m_impl->stopRequest = StopRequested{SessionState::Aborted, "session closed"};
        m_impl->pauseRequested = false;
    }
    m_impl->stateCv.notify_all();
    m_impl->joinController();
    m_impl->stopPipeline();
    if (m_impl->journal) {
        try {
            m_impl->journal->close();
        } catch (...) {
            // The destructor must not throw; every record is already with the kernel.
        }
    }
}

void ScanSession::addObserver(SessionObserver* observer) {
    if (observer) m_impl->observers.push_back(observer);
}

void ScanSession::start() {
    Impl& m = *m_impl;
    {
        std::lock_guard<std::mutex> lock(m.stateMutex);
        if (m.controllerThread.joinable() && !isFinal(m.state) && m.state != SessionState::Idle)
            throw InvalidArgument(std::string("scan session: cannot start while ") + sessionStateName(m.state));
    }
    m.joinController();
    std::vector<int> passes;
    for (int k = 0; k < int(m.plan.passes.size()); ++k)
        if (!m.passesComplete.count(k)) passes.push_back(k);
    {
        std::lock_guard<std::mutex> lock(m.stateMutex);
        m.stopRequest.reset();
        m.pauseRequested = false;
        m.estop = false;
        m.controllerRunning = true;
    }
    m.startPipeline();
    m.controllerThread = std::thread([&m, passes] { m.runController(passes); });
}

void ScanSession::rescanPass(int pass) {
    Impl& m = *m_impl;
    if (pass < 0 || pass >= int(m.plan.passes.size()))
        throw InvalidArgument("rescanPass: pass " + std::to_string(pass) + " does not exist (plan has " +
                              std::to_string(m.plan.passes.size()) + ")");
    const SessionState s = state();
    if (!(isFinal(s) || s == SessionState::Idle))
        throw InvalidArgument(std::string("rescanPass: the session is ") + sessionStateName(s) +
                              "; stop or finish the scan first");
    m.joinController();
    {
        std::lock_guard<std::mutex> lock(m.recMutex);
        m.attemptOfPass[pass] += 1;
        m.passesComplete.erase(pass);
    }
    {
        std::lock_guard<std::mutex> lock(m.stateMutex);
        m.stopRequest.reset();
        m.pauseRequested = false;
        m.estop = false;
        m.controllerRunning = true;
    }
    m.startPipeline();
    m.controllerThread = std::thread([&m, pass] { m.runController({pass}); });
}

void ScanSession::pause() {
    std::lock_guard<std::mutex> lock(m_impl->stateMutex);
    if (m_impl->state == SessionState::Scanning || m_impl->state == SessionState::Homing)
        m_impl->pauseRequested = true;
    m_impl->stateCv.notify_all();
}

void ScanSession::resume() {
    {
        std::lock_guard<std::mutex> lock(m_impl->stateMutex);
        m_impl->pauseRequested = false;
    }
    m_impl->stateCv.notify_all();
}

void ScanSession::stop() {
    {
        std::lock_guard<std::mutex> lock(m_impl->stateMutex);
        if (!m_impl->stopRequest) m_impl->stopRequest = StopRequested{SessionState::Aborted, "stopped by operator"};
        m_impl->pauseRequested = false;
    }
    m_impl->stateCv.notify_all();
}

void ScanSession::emergencyStop() {
    Impl& m = *m_impl;
    m.estop = true;
    try {
        m.devices.stage->emergencyStop();
    } catch (const std::exception& e) {
        // Still end the scan; the reason records that the stage did not acknowledge.
        std::lock_guard<std::mutex> lock(m.stateMutex);
        m.stopRequest = StopRequested{SessionState::Aborted, std::string("emergency stop (stage did not acknowledge: ") + e.what() + ")"};
    }
    {
        std::lock_guard<std::mutex> lock(m.stateMutex);
        if (!m.stopRequest || m.stopRequest->reason.rfind("emergency stop", 0) != 0)
            m.stopRequest = StopRequested{SessionState::Aborted, "emergency stop"};
        m.pauseRequested = false;
    }
    m.stateCv.notify_all();
}

bool ScanSession::waitFinished(std::chrono::steady_clock::time_point deadline) const {
    std::unique_lock<std::mutex> lock(m_impl->stateMutex);
    return m_impl->stateCv.wait_until(lock, deadline,
                                      [&] { return isFinal(m_impl->state) && !m_impl->controllerRunning; });
}

SessionState ScanSession::state() const { return m_impl->currentState(); }

std::vector<SessionTransition> ScanSession::transitions() const {
    std::lock_guard<std::mutex> lock(m_impl->stateMutex);
    return m_impl->history;
}

SessionProgress ScanSession::progress() const { return m_impl->makeProgress(); }
const ScanPlan& ScanSession::plan() const noexcept { return m_impl->plan; }
const std::string& ScanSession::outputDir() const noexcept { return m_impl->params.outputDir; }
std::string ScanSession::journalPath() const {
    return (fs::path(m_impl->params.outputDir) / "journal.qscan").string();
}
std::size_t ScanSession::recoveredScanlines() const { return m_impl->recoveredLines; }
std::vector<SessionMesh> ScanSession::meshes() const { return m_impl->meshCopies(); }
Json ScanSession::summary() const { return m_impl->summaryJson(); }

// ---------------------------------------------------------------- Impl: state and lifecycle

void ScanSession::Impl::setState(SessionState to, const std::string& reason) {
    SessionTransition t;
    {
        std::lock_guard<std::mutex> lock(stateMutex);
        if (state == to) return;
        t.from = state;
        t.to = to;
        t.reason = reason;
        t.elapsedS = std::chrono::duration<double>(std::chrono::steady_clock::now() - startTime).count();
        state = to;
        history.push_back(t);
    }
    stateCv.notify_all();
    for (SessionObserver* o : observers) o->onStateChanged(t);
}

SessionState ScanSession::Impl::currentState() const {
    std::lock_guard<std::mutex> lock(stateMutex);
    return state;
}

SessionProgress ScanSession::Impl::makeProgress() const {
    SessionProgress p;
    p.scanlinesDone = linesJournaled.load();
    p.scanlinesTotal = linesTotal;
    p.capturesDone = capturesInPass.load();
    p.passesTotal = int(plan.passes.size());
    {
        std::lock_guard<std::mutex> lock(recMutex);
        p.passesDone = int(passesComplete.size());
    }
    p.currentPass = currentPass.load();
    p.points = pointsJournaled.load();
    p.elapsedS = std::chrono::duration<double>(std::chrono::steady_clock::now() - startTime).count();
    {
        std::lock_guard<std::mutex> lock(rateMutex);
        rateWindow.emplace_back(p.elapsedS, p.scanlinesDone);
        while (rateWindow.size() > 2 && rateWindow.front().first < p.elapsedS - 3.0) rateWindow.pop_front();
        const auto& a = rateWindow.front();
        if (p.elapsedS - a.first > 0.2) p.rateLinesPerS = double(p.scanlinesDone - a.second) / (p.elapsedS - a.first);
    }
    if (p.rateLinesPerS > 0.0 && p.scanlinesTotal > p.scanlinesDone)
        p.remainingS = double(p.scanlinesTotal - p.scanlinesDone) / p.rateLinesPerS;
    p.backPressureEvents = journalQueue.blockedPushCount() + mesherQueue.blockedPushCount();
    for (const auto& s : devices.sensors) p.sensorFramesDropped += s->status().framesDropped;
    p.stageSamplesDropped = std::size_t(devices.stage->positionStream().dropped());
    p.recoveries = recoveries.load();
    return p;
}

void ScanSession::Impl::notifyProgress() {
    const SessionProgress p = makeProgress();
    for (SessionObserver* o : observers) o->onProgress(p);
}

void ScanSession::Impl::checkpoint() {
    std::unique_lock<std::mutex> lock(stateMutex);
    if (stopRequest) throw *stopRequest;
    if (!pauseRequested) return;
    const SessionState before = state;
    lock.unlock();
    setState(SessionState::Paused, "paused by operator");
    lock.lock();
    stateCv.wait(lock, [&] { return !pauseRequested || stopRequest.has_value(); });
    if (stopRequest) throw *stopRequest;
    lock.unlock();
    setState(before == SessionState::Paused ? SessionState::Scanning : before, "resumed by operator");
}

bool ScanSession::Impl::waitFor(double seconds) {
    std::unique_lock<std::mutex> lock(stateMutex);
    return !stateCv.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return stopRequest.has_value(); });
}

void ScanSession::Impl::joinController() {
    if (controllerThread.joinable()) controllerThread.join();
}

void ScanSession::Impl::startPipeline() {
    if (pipelineRunning) return;
    pipelineRunning = true;
    journalQueue.reopen();
    mesherQueue.reopen();
    journalThread = std::thread([this] { runJournal(); });
    mesherThread = std::thread([this] { runMesher(); });
}

void ScanSession::Impl::stopPipeline() {
    if (!pipelineRunning) return;
    journalQueue.close();  // the journal thread drains it, then closes the mesher queue
    if (journalThread.joinable()) journalThread.join();
    if (mesherThread.joinable()) mesherThread.join();
    pipelineRunning = false;
}

std::string ScanSession::Impl::metadataJson() const {
    Json j = Json::object();
    j.set("format", "quadscan session");
    j.set("version", 1);
    j.set("plan", scanPlanToJson(plan));
    Json sensors = Json::array();
    for (std::size_t i = 0; i < models.size(); ++i) {
        const SensorGeometry& g = geometry[i];
        auto v = [](const Eigen::Vector3d& x) { return Json::Array{Json(x.x()), Json(x.y()), Json(x.z())}; };
        sensors.push(Json::Object{{"name", Json(models[i].name)},
                                  {"fan_min_deg", Json(models[i].fanMinDeg)},
                                  {"fan_max_deg", Json(models[i].fanMaxDeg)},
                                  {"points_per_line", Json(models[i].nominalPointsPerLine)},
                                  {"laser_origin", v(g.laserOrigin)},
                                  {"fan_direction", v(g.fanDirection)},
                                  {"plane_normal", v(g.planeNormal)}});
    }
    j.set("sensors", sensors);
    return j.dump();
}

ScanPlan readSessionPlan(const std::string& sessionDir) {
    const std::string path = (fs::path(sessionDir) / "journal.qscan").string();
    if (!fs::exists(path)) throw FormatError(path, "", "no session journal here (is this a session directory?)");
    QscanReadOptions o;
    o.keepLines = false;
    o.recoverFromCorruption = true;
    const QscanReadResult r = readQscan(path, o);
    Json meta;
    try {
        meta = Json::parse(r.metadata, path + " (header metadata)");
    } catch (const FormatError& e) {
        throw FormatError(path, "header", std::string("the journal holds no session metadata: ") + e.what());
    }
    const Json* plan = meta.find("plan");
    if (!plan) throw FormatError(path, "header", "the journal's metadata holds no scan plan");
    return scanPlanFromJson(*plan, path + " (plan)");
}

}  // namespace qs
