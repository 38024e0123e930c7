#pragma once
/// \file SessionDirectory.h
/// Session directories on disk (written by `quadscan-cli scan` or the GUI: journal.qscan,
/// plan.json, mesh_pass<P>_sensor<S>.ply, gaps.json, summary.json; see core/session/ScanSession.h)
/// as the GUI opens, copies and recovers them. No Qt: plain functions, safe on a worker thread.

#include "core/common/ProgressSink.h"
#include "core/session/ScanPlan.h"
#include "core/session/ScanSession.h"
#include "core/session/SessionTypes.h"

#include <optional>
#include <string>
#include <vector>

namespace qs::ui {

/// What openSessionDirectory read.
struct OpenedSession {
    std::string dir;
    std::optional<ScanPlan> plan;  ///< from the journal header (readSessionPlan), when readable
    /// "completed" (summary.json: every pass completed), "incomplete (1 of 2 passes)" (stopped),
    /// or "interrupted" (no readable summary: the program ended mid-scan).
    std::string state;
    bool completed = false;
    std::size_t scanlines = 0;        ///< scanlines in the journal
    std::uint64_t droppedTailBytes = 0;  ///< bytes of a cut-off last record (a crash mid-write)
    bool cancelled = false;           ///< the sink cancelled: meshes holds what was done
    /// The newest attempt of every pass x sensor, re-meshed from the journal with the plan's
    /// mesher settings (as `quadscan-cli process` does), in pass/sensor order.
    std::vector<SessionMesh> meshes;
};

/// <dir>/journal.qscan.
std::string sessionJournalPath(const std::string& dir);
/// true when `dir` holds a journal whose session did not complete (no summary.json, or it counts
/// fewer completed passes than planned): what "Recover" offers on start. False for a missing directory.
bool sessionNeedsRecovery(const std::string& dir);

/// Reads a session directory: journal (a cut-off record at the end is dropped, as after a crash),
/// plan and summary, and re-meshes every pass. Throws FormatError naming the file when there is
/// no journal or it is unreadable. Progress stages: "reading journal", "meshing".
OpenedSession openSessionDirectory(const std::string& dir, ProgressSink* progress = nullptr);

/// Copies the session directory `from` to `to` (created; must not exist or be empty), every
/// file. Throws InvalidArgument for a `to` that is not empty or inside `from`, FormatError for an
/// I/O failure (naming the file).
void copySessionDirectory(const std::string& from, const std::string& to, ProgressSink* progress = nullptr);

/// A snapshot that carries the whole of every mesh (rows 0..rows-1, finished), for showing
/// meshes read from disk or recovered in the preview (PreviewView::applySnapshot).
SessionSnapshotPtr snapshotOfMeshes(const std::vector<SessionMesh>& meshes);

}  // namespace qs::ui
