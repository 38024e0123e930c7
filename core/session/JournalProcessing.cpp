#include "core/session/JournalProcessing.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/common/Json.h"

#include <map>

namespace qs {

std::optional<ScanPlan> readJournalPlan(const QscanReadResult& journal, const std::string& source) {
    if (journal.metadata.empty()) return std::nullopt;
    Json meta;
    try {
        meta = Json::parse(journal.metadata, source + " (header metadata)");
    } catch (const FormatError&) {
        return std::nullopt;  // not a session journal: no recorded settings
    }
    const Json* plan = meta.isObject() ? meta.find("plan") : nullptr;
    if (!plan) return std::nullopt;
    return scanPlanFromJson(*plan, source + " (recorded plan)");
}

std::vector<JournalMesh> processJournal(const QscanReadResult& journal, const std::optional<ScanPlan>& plan,
                                        const JournalProcessParams& params, ProgressSink* progress) {
    if (params.cols && (*params.cols < 0 || *params.cols > 100000))
        throw InvalidArgument("processJournal: cols must be in [0, 100000], got " + std::to_string(*params.cols));
    if (params.maxGapFactor && !(*params.maxGapFactor > 1.0))
        throw InvalidArgument("processJournal: maxGapFactor must be > 1, got " + formatNumber(*params.maxGapFactor, 6));
    if (params.fillGapsKnots && *params.fillGapsKnots < 0)
        throw InvalidArgument("processJournal: fillGapsKnots must be >= 0, got " + std::to_string(*params.fillGapsKnots));
    if (params.preprocess) validatePreprocessParams(*params.preprocess);

    // The newest attempt of every pass x sensor (a rescan supersedes the earlier attempt).
    std::map<int, const ScanPass*> latest;
    for (const ScanPass& p : journal.passes) {
        const int key = p.passId % 10000;
        if (!latest.count(key) || latest[key]->passId < p.passId) latest[key] = &p;
    }
    std::vector<JournalMesh> out;
    for (const auto& [key, pass] : latest) {
        if (pass->lines.empty()) continue;
        JournalMesh jm;
        jm.meshId = pass->passId;
        jm.pass = key / 100;
        jm.sensor = key % 100;
        const PassPlan* pp = plan && jm.pass < int(plan->passes.size()) ? &plan->passes[std::size_t(jm.pass)] : nullptr;
        // The live session's mesher settings (ScanSession::Impl::mesherParamsFor), then overrides.
        MesherParams mp;
        mp.thetaRange = ThetaRange::FromSensor;  // as the streaming mesher: the sensor's fan layout
        if (pp) {
            mp.cols = pp->mesher.cols;
            mp.maxGapFactor = pp->mesher.maxGapFactor;
            mp.fillGapsMaxKnots = pp->mesher.fillGapsKnots;
        }
        if (params.cols) mp.cols = *params.cols;
        // 0 columns: the sensor's points per line, as the streaming mesher (the batch default,
        // the longest line, changes with resampling).
        if (mp.cols == 0 && pass->sensor.nominalPointsPerLine > 0 && !pass->isOrganized())
            mp.cols = pass->sensor.nominalPointsPerLine;
        if (params.maxGapFactor) mp.maxGapFactor = *params.maxGapFactor;
        if (params.fillGapsKnots) mp.fillGapsMaxKnots = *params.fillGapsKnots;
        mp.smoothing = params.smoothing;
        const PreprocessParams pre = params.preprocess ? *params.preprocess : (pp ? pp->preprocess : PreprocessParams{});
        if (anyPreprocessStep(pre)) {
            ScanPass copy = *pass;  // the journal's raw lines stay untouched
            jm.preprocess = preprocessPass(copy, pre, progress);
            jm.preprocessed = true;
            jm.mesh = meshPass(copy, mp, progress);
        } else {
            jm.mesh = meshPass(*pass, mp, progress);
        }
        out.push_back(std::move(jm));
    }
    return out;
}

}  // namespace qs
