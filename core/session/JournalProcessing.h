#pragma once
/// \file JournalProcessing.h
/// Re-meshing a session from its journal (`quadscan-cli process`): the journal holds the raw
/// scanlines (the source of truth), so the pass's pre-processing and meshing are re-run from
/// them, with the settings recorded in the journal's plan or new ones. With the recorded
/// settings the result equals the meshes the live session built.

#include "core/common/ProgressSink.h"
#include "core/io/QscanReader.h"
#include "core/mesh/MeshPass.h"
#include "core/mesh/MesherParams.h"
#include "core/preprocess/ScanlinePreprocess.h"
#include "core/session/ScanPlan.h"

#include <optional>
#include <vector>

namespace qs {

/// Overrides of the recorded per-pass settings (nullopt = as recorded in the plan; a journal
/// without a plan uses the MesherParams defaults and no pre-processing).
struct JournalProcessParams {
    std::optional<int> cols;             ///< grid columns (0 = sensor points per line)
    std::optional<double> maxGapFactor;  ///< > 1
    std::optional<int> fillGapsKnots;    ///< >= 0
    SmoothingParams smoothing;           ///< grid smoothing after meshing (default: none, as live)
    std::optional<PreprocessParams> preprocess;  ///< for every pass
};

struct JournalMesh {
    int meshId = 0;  ///< journal pass id: attempt * 10000 + pass * 100 + sensor
    int pass = 0;    ///< plan pass index
    int sensor = 0;
    MeshResult mesh;
    bool preprocessed = false;
    PassPreprocessResult preprocess;  ///< counters when preprocessed
};

/// The newest attempt of every pass x sensor of `journal`, pre-processed (preprocessPass on the
/// raw lines) and meshed (meshPass with the streaming mesher's column layout). `plan` is the
/// journal's recorded plan (readJournalPlan) or nullopt. Throws InvalidArgument for bad
/// overrides, naming the value.
std::vector<JournalMesh> processJournal(const QscanReadResult& journal, const std::optional<ScanPlan>& plan,
                                        const JournalProcessParams& params, ProgressSink* progress = nullptr);

/// The scan plan recorded in a journal's header metadata, or nullopt when it holds none.
/// Throws FormatError(source, "header", ...) when the recorded plan is invalid.
std::optional<ScanPlan> readJournalPlan(const QscanReadResult& journal, const std::string& source);

}  // namespace qs
