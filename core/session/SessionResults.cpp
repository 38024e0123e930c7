// ScanSession: recovery from the journal, and the result files of a session directory.

#include "core/common/Error.h"
#include "core/io/MeshPly.h"
#include "core/io/QscanReader.h"
#include "core/report/GapReport.h"
#include "core/session/ScanSessionImpl.h"

#include <filesystem>
#include <fstream>

namespace qs {

namespace fs = std::filesystem;

void ScanSession::Impl::recoverJournal() {
    const std::string path = (fs::path(params.outputDir) / "journal.qscan").string();
    QscanReadOptions o;
    o.recoverFromCorruption = false;  // a corrupt record in the middle must be seen, not skipped
    const QscanReadResult r = readQscan(path, o);
    // The journal must belong to this plan: resuming another plan would mix scans.
    Json meta;
    try {
        meta = Json::parse(r.metadata, path + " (header metadata)");
    } catch (const FormatError& e) {
        throw FormatError(path, "header", std::string("no session metadata: ") + e.what());
    }
    const Json* storedPlan = meta.find("plan");
    if (!storedPlan) throw FormatError(path, "header", "the journal's metadata holds no scan plan");
    if (scanPlanFromJson(*storedPlan, path).passes.size() != plan.passes.size() ||
        scanPlanToJson(scanPlanFromJson(*storedPlan, path)) != scanPlanToJson(plan))
        throw InvalidArgument("resume: the plan given differs from the plan recorded in " + path +
                              "; resume with the recorded plan (quadscan-cli resume reads it from the journal)");

    std::lock_guard<std::mutex> lock(meshMutex);
    for (const ScanPass& jp : r.passes) {
        const int meshId = jp.passId;
        const int pass = passOfMesh(meshId), sensor = sensorOfMesh(meshId);
        if (pass < 0 || pass >= int(plan.passes.size()) || sensor < 0 || sensor >= int(models.size()))
            throw FormatError(path, "pass " + std::to_string(meshId),
                              "names plan pass " + std::to_string(pass) + " / sensor " + std::to_string(sensor) +
                                  ", which this session does not have");
        attemptOfPass[pass] = std::max(attemptOfPass[pass], attemptOfMesh(meshId));
        LiveMesh& m = ensureMesh(meshId, sensor);
        for (const Scanline& line : jp.lines) {
            if (!recorded[meshId].insert(line.id).second) continue;  // defensive: never mesh a line twice
            ++recoveredLines;
            pointsJournaled += line.points.size();
            meshLine(m, std::make_shared<const Scanline>(line));  // through the pass's pre-processing, as when it was scanned
        }
    }
    linesJournaled = recoveredLines;
    for (int k = 0; k < int(plan.passes.size()); ++k) {
        const PassPlan& p = plan.passes[std::size_t(k)];
        const int attempt = attemptOfPass[k];
        bool complete = true;
        for (int s : p.sensors) {
            auto it = recorded.find(meshIdOf(attempt, k, s));
            complete = complete && it != recorded.end() && int(it->second.size()) >= p.captureCount();
        }
        if (complete) {
            passesComplete.insert(k);
            for (int s : p.sensors) finishMesh(meshes.at(meshIdOf(attempt, k, s)));
        }
    }
}

std::vector<SessionMesh> ScanSession::Impl::meshCopies() const {
    std::vector<SessionMesh> out;
    std::map<int, int> attempts;
    {
        std::lock_guard<std::mutex> lock(recMutex);
        attempts = attemptOfPass;
    }
    std::lock_guard<std::mutex> lock(meshMutex);
    for (const auto& [id, m] : meshes) {
        auto it = attempts.find(passOfMesh(id));
        if (attemptOfMesh(id) != (it == attempts.end() ? 0 : it->second)) continue;  // superseded by a rescan
        SessionMesh s;
        s.meshId = id;
        s.pass = passOfMesh(id);
        s.sensor = m.sensor;
        s.grid = m.currentGrid();
        s.gaps = m.currentGaps();
        s.finished = m.finished;
        out.push_back(std::move(s));
    }
    return out;
}

Json ScanSession::Impl::summaryJson(const SessionTransition* pendingFinal) const {
    const SessionProgress p = makeProgress();
    Json j = Json::object();
    j.set("state", sessionStateName(pendingFinal ? pendingFinal->to : currentState()));
    j.set("plan", plan.name);
    j.set("passes", int(plan.passes.size()));
    j.set("passes_completed", p.passesDone);
    j.set("scanlines", p.scanlinesDone);
    j.set("scanlines_planned", p.scanlinesTotal);
    j.set("points", p.points);
    j.set("recovered_scanlines", recoveredLines);
    std::size_t gaps = 0;
    double gapArea = 0.0;
    Json meshesJson = Json::array();
    {
        // Statistics under the lock, without copying the grids (they can be hundreds of MB).
        std::map<int, int> attempts;
        {
            std::lock_guard<std::mutex> lock(recMutex);
            attempts = attemptOfPass;
        }
        std::lock_guard<std::mutex> lock(meshMutex);
        for (const auto& [id, m] : meshes) {
            auto it = attempts.find(passOfMesh(id));
            if (attemptOfMesh(id) != (it == attempts.end() ? 0 : it->second)) continue;
            const QuadGrid& g = m.currentGrid();
            const std::vector<Gap>& gs = m.currentGaps();
            gaps += gs.size();
            gapArea += openGapAreaMm2(gs);
            Json mj = Json::Object{{"pass", Json(passOfMesh(id))},
                                   {"sensor", Json(m.sensor)},
                                   {"rows", Json(g.rows())},
                                   {"cols", Json(g.cols())},
                                   {"valid_knots", Json(g.validCount())},
                                   {"gaps", Json(gs.size())},
                                   {"finished", Json(m.finished)}};
            if (m.preprocessor) {
                const PassPreprocessResult& q = m.preprocessStats;
                mj.set("preprocess", Json::Object{{"removed_isolated", Json(q.removedIsolated)},
                                                  {"removed_spikes", Json(q.removedSpikes)},
                                                  {"max_displacement_mm", Json(q.maxDisplacementMm)},
                                                  {"max_fit_deviation_mm", Json(q.maxFitDeviationMm)},
                                                  {"lines_not_converged", Json(q.linesNotConverged)}});
            }
            meshesJson.push(mj);
        }
    }
    j.set("gaps", gaps);
    j.set("open_gap_area_mm2", gapArea);
    j.set("overflow", Json::Object{{"pipeline_back_pressure", Json(p.backPressureEvents)},
                                   {"journal_queue_back_pressure", Json(journalQueue.blockedPushCount())},
                                   {"mesher_queue_back_pressure", Json(mesherQueue.blockedPushCount())},
                                   {"sensor_frames_dropped", Json(p.sensorFramesDropped)},
                                   {"stage_samples_dropped", Json(p.stageSamplesDropped)},
                                   {"missed_captures", Json(missedCaptures.load())},
                                   {"unposed_frames", Json(unposedFrames.load())},
                                   {"stage_samples_uncertain", Json(uncertainStageSamples.load())}});
    j.set("recoveries", p.recoveries);
    j.set("time_s", p.elapsedS);
    j.set("meshes", meshesJson);
    Json trans = Json::array();
    {
        std::lock_guard<std::mutex> lock(stateMutex);
        std::vector<SessionTransition> all = history;
        if (pendingFinal) all.push_back(*pendingFinal);
        for (const auto& t : all)
            trans.push(Json::Object{{"from", Json(sessionStateName(t.from))},
                                    {"to", Json(sessionStateName(t.to))},
                                    {"reason", Json(t.reason)},
                                    {"t_s", Json(t.elapsedS)}});
    }
    j.set("transitions", trans);
    return j;
}

void ScanSession::Impl::writeResults(SessionState finalState, const std::string& reason) {
    const fs::path dir(params.outputDir);
    Json gapsDoc = Json::object();
    Json list = Json::array();
    for (const SessionMesh& m : meshCopies()) {
        const std::string name = "mesh_pass" + std::to_string(m.pass) + "_sensor" + std::to_string(m.sensor) + ".ply";
        writeMeshPly(m.grid, (dir / name).string());
        list.push(Json::Object{{"pass", Json(m.pass)},
                               {"sensor", Json(m.sensor)},
                               {"mesh", Json(name)},
                               {"gaps", gapsToJson(m.gaps)}});
    }
    gapsDoc.set("meshes", list);
    auto writeText = [&](const std::string& name, const std::string& text) {
        const std::string path = (dir / name).string();
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        if (!f) throw FormatError(path, "", "cannot open for writing");
        f << text << '\n';
        if (!f) throw FormatError(path, "", "write failed (disk full?)");
    };
    writeText("gaps.json", gapsDoc.dump(2));
    // The summary states the state the session is about to end in (with that transition), so a
    // completed session's summary says so: the final transition comes after the files exist.
    SessionTransition last;
    last.from = currentState();
    last.to = finalState;
    last.reason = reason;
    last.elapsedS = std::chrono::duration<double>(std::chrono::steady_clock::now() - startTime).count();
    writeText("summary.json", summaryJson(last.from == last.to ? nullptr : &last).dump(2));
}

}  // namespace qs
