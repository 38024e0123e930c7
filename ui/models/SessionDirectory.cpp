#include "ui/models/SessionDirectory.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/QscanReader.h"
#include "core/mesh/MeshPass.h"

#include <filesystem>
#include <map>

namespace qs::ui {

namespace fs = std::filesystem;

namespace {

// summary.json is written just before the final state is set, so its "state" still reads
// "Scanning": completion is "passes_completed" == "passes". "" without a readable summary.
std::string summaryState(const fs::path& dir) {
    const fs::path path = dir / "summary.json";
    if (!fs::exists(path)) return {};
    try {
        const Json j = Json::parseFile(path.string());
        const Json* done = j.find("passes_completed");
        const Json* total = j.find("passes");
        if (!done || !total || !done->isNumber() || !total->isNumber()) return {};
        if (total->asInt() > 0 && done->asInt() >= total->asInt()) return "completed";
        return "incomplete (" + std::to_string(done->asInt()) + " of " + std::to_string(total->asInt()) + " passes)";
    } catch (const std::exception&) {
        return {};  // a half-written summary: the session did not finish cleanly
    }
}

// Scales the progress of one step into [lo, hi] of the whole and forwards cancel.
class SubProgress : public ProgressSink {
public:
    SubProgress(ProgressSink* parent, double lo, double hi) : m_parent(parent), m_lo(lo), m_hi(hi) {}
    void progress(double f, const std::string& stage) override { reportProgress(m_parent, m_lo + f * (m_hi - m_lo), stage); }
    bool cancelled() const override { return isCancelled(m_parent); }

private:
    ProgressSink* m_parent;
    double m_lo, m_hi;
};

}  // namespace

std::string sessionJournalPath(const std::string& dir) { return (fs::path(dir) / "journal.qscan").string(); }

bool sessionNeedsRecovery(const std::string& dir) {
    std::error_code ec;
    if (dir.empty() || !fs::is_regular_file(sessionJournalPath(dir), ec)) return false;
    return summaryState(dir) != "completed";
}

OpenedSession openSessionDirectory(const std::string& dir, ProgressSink* progress) {
    OpenedSession out;
    out.dir = dir;
    const std::string journal = sessionJournalPath(dir);
    if (!fs::is_regular_file(journal))
        throw FormatError(journal, "", "no session journal here (is this a session directory?)");
    reportProgress(progress, 0.0, "reading journal");
    QscanReadOptions ro;
    ro.recoverFromCorruption = true;  // what a crash left must open too
    const QscanReadResult r = readQscan(journal, ro);
    out.scanlines = r.scanlineCount();
    out.droppedTailBytes = r.droppedTailBytes;
    try {
        out.plan = readSessionPlan(dir);
    } catch (const Error&) {
        out.plan.reset();  // meshes still open with default mesher settings
    }
    const std::string state = summaryState(dir);
    out.state = state.empty() ? std::string("interrupted") : state;
    out.completed = state == "completed";

    // The newest attempt of every pass x sensor (journal pass id = attempt * 10000 + pass * 100 + sensor).
    std::map<int, const ScanPass*> latest;
    for (const ScanPass& p : r.passes) {
        const int key = p.passId % 10000;
        if (!latest.count(key) || latest[key]->passId < p.passId) latest[key] = &p;
    }
    std::size_t total = 0, done = 0;
    for (const auto& kv : latest) total += kv.second->lines.size();
    for (const auto& [key, pass] : latest) {
        if (pass->lines.empty()) continue;
        const int passIndex = key / 100, sensor = key % 100;
        MesherParams mp;
        mp.thetaRange = ThetaRange::FromSensor;  // as the live mesher and `quadscan-cli process`
        if (out.plan && passIndex < int(out.plan->passes.size())) {
            const PassMesherSettings& s = out.plan->passes[std::size_t(passIndex)].mesher;
            mp.cols = s.cols;
            mp.maxGapFactor = s.maxGapFactor;
            mp.fillGapsMaxKnots = s.fillGapsKnots;
        }
        const double lo = 0.05 + 0.95 * double(done) / double(std::max<std::size_t>(total, 1));
        done += pass->lines.size();
        const double hi = 0.05 + 0.95 * double(done) / double(std::max<std::size_t>(total, 1));
        SubProgress sub(progress, lo, hi);
        MeshResult m = meshPass(*pass, mp, &sub);
        SessionMesh sm;
        sm.meshId = pass->passId;
        sm.pass = passIndex;
        sm.sensor = sensor;
        sm.grid = std::move(m.grid);
        sm.gaps = std::move(m.gaps);
        sm.finished = out.plan && passIndex < int(out.plan->passes.size()) &&
                      int(pass->lines.size()) >= out.plan->passes[std::size_t(passIndex)].captureCount();
        out.meshes.push_back(std::move(sm));
        if (m.stop == MeshResult::Stop::Cancelled) {
            out.cancelled = true;
            break;
        }
    }
    reportProgress(progress, 1.0, "meshing");
    return out;
}

void copySessionDirectory(const std::string& from, const std::string& to, ProgressSink* progress) {
    std::error_code ec;
    if (!fs::is_directory(from, ec)) throw FormatError(from, "", "not a session directory");
    const fs::path src = fs::weakly_canonical(from), dst = fs::weakly_canonical(to);
    if (fs::exists(dst) && !fs::is_empty(dst, ec))
        throw InvalidArgument("save session: the target " + to + " exists and is not empty; choose a new or empty directory");
    const std::string s = src.string(), d = dst.string();
    if (d == s || (d.size() > s.size() && d.compare(0, s.size(), s) == 0 && d[s.size()] == '/'))
        throw InvalidArgument("save session: the target " + to + " is inside the session directory " + from);
    fs::create_directories(dst, ec);
    if (ec) throw FormatError(to, "", "cannot create the directory: " + ec.message());
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(src)) files.push_back(e.path());
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (isCancelled(progress)) return;
        reportProgress(progress, double(i) / double(files.size()), "copying");
        const fs::path target = dst / fs::relative(files[i], src);
        if (fs::is_directory(files[i])) fs::create_directories(target, ec);
        else fs::copy_file(files[i], target, fs::copy_options::overwrite_existing, ec);
        if (ec) throw FormatError(target.string(), "", "cannot copy " + files[i].string() + ": " + ec.message());
    }
    reportProgress(progress, 1.0, "copying");
}

SessionSnapshotPtr snapshotOfMeshes(const std::vector<SessionMesh>& meshes) {
    auto snap = std::make_shared<SessionSnapshot>();
    snap->state = SessionState::Completed;
    for (const SessionMesh& m : meshes) {
        MeshRowsUpdate u;
        u.meshId = m.meshId;
        u.pass = m.pass;
        u.sensor = m.sensor;
        u.rows = m.grid.rows();
        u.cols = m.grid.cols();
        u.rowStart = 0;
        u.rowCount = m.grid.rows();
        u.positions = m.grid.positions();
        u.valid = m.grid.validity();
        u.gapIds = m.grid.gapIds();
        u.gaps = m.gaps;
        u.finished = true;
        snap->meshes.push_back(std::move(u));
    }
    return snap;
}

}  // namespace qs::ui
