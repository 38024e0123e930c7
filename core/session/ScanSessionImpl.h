#pragma once
/// \file ScanSessionImpl.h
/// Internal state of ScanSession, shared by ScanSession.cpp (API, lifecycle), SessionController.cpp
/// (controller thread), SessionPipeline.cpp (journal and mesher threads) and SessionResults.cpp.
/// Not a public header.

#include "core/common/BoundedQueue.h"
#include "core/io/QscanWriter.h"
#include "core/mesh/MesherParams.h"
#include "core/mesh/QuadMesher.h"
#include "core/preprocess/ScanlinePreprocess.h"
#include "core/session/GridPrefault.h"
#include "core/session/ScanSession.h"
#include "core/session/ScanlinePool.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

namespace qs {

/// The journal pass id of a mesh (see ScanSession.h).
inline int meshIdOf(int attempt, int pass, int sensor) { return attempt * 10000 + pass * 100 + sensor; }
inline int passOfMesh(int meshId) { return (meshId % 10000) / 100; }
inline int sensorOfMesh(int meshId) { return meshId % 100; }
inline int attemptOfMesh(int meshId) { return meshId / 10000; }

/// Thrown inside the controller to unwind when the operator stops the scan.
struct StopRequested {
    SessionState state;
    std::string reason;
};

/// A mesh being built by the mesher thread. While scanning the mesher holds the grid; when
/// the pass ends the grid and gaps move to `grid`/`gaps` (after gap closing).
struct LiveMesh {
    int meshId = 0;
    int sensor = 0;
    std::unique_ptr<QuadMesher> mesher;
    int fillGapsKnots = 0;
    bool finished = false;
    QuadGrid grid;
    std::vector<Gap> gaps;

    const QuadGrid& currentGrid() const { return mesher ? mesher->grid() : grid; }
    const std::vector<Gap>& currentGaps() const { return mesher ? mesher->gaps() : gaps; }
    /// The pass's pre-processing (null when no step is enabled). Line i is pre-processed when
    /// line i+1 arrives (its neighbours are the raw lines i-1 and i+1, as in preprocessPass), so
    /// the mesher lags one line behind the journal; finishMesh flushes the last line.
    std::unique_ptr<ScanlinePreprocessor> preprocessor;
    std::shared_ptr<const Scanline> rawPrev, rawCur;
    PassPreprocessResult preprocessStats;
    /// Rows changed since the last snapshot (inclusive), empty when rowMin > rowMax.
    int dirtyRowMin = 0;
    int dirtyRowMax = -1;
    bool dirtyFinished = false;
    /// Faults in the mesher's reserved grid off the mesher thread (ensureMesh); stopped in
    /// finishMesh. Last member: destroyed (stopped) before the grid it works on.
    std::unique_ptr<GridPrefault> prefault;
};

/// What flows through the pipeline: a mesh declaration, a scanline of a mesh, or the end of a
/// mesh's pass. The scanline is immutable once recorded and shared, not copied, by the journal
/// and mesher threads (its buffers return to the ScanlinePool after meshing).
struct PipelineItem {
    enum class Kind { Declare, Line, EndOfPass };
    Kind kind = Kind::Line;
    int meshId = 0;
    int sensor = 0;
    std::shared_ptr<const Scanline> line;
};

/// Recycles the buffers of published snapshots: a snapshot whose last reference is dropped
/// comes back here (its vectors keep their capacity), so that publishing at 30 Hz does not
/// allocate, and page-fault in, megabytes of fresh memory each time. Shared by the deleters, so
/// snapshots may outlive the session (they are then simply deleted).
class SnapshotPool {
public:
    static SessionSnapshotPtr make(const std::shared_ptr<SnapshotPool>& pool, std::unique_ptr<SessionSnapshot> s);
    std::unique_ptr<SessionSnapshot> take();
    /// Mesh updates a snapshot did not need this time keep their buffers here (a snapshot with
    /// fewer changed meshes than the last one would otherwise free megabytes that the next one
    /// allocates, and page-faults in, again).
    void stashUpdates(std::vector<MeshRowsUpdate>& updates, std::size_t keep);
    /// Appends one update to `updates`, recycled when one is stashed.
    MeshRowsUpdate& addUpdate(std::vector<MeshRowsUpdate>& updates);

private:
    void giveBack(SessionSnapshot* s);
    std::mutex m_mutex;
    std::vector<std::unique_ptr<SessionSnapshot>> m_free;
    std::vector<MeshRowsUpdate> m_spareUpdates;
};

struct ScanSession::Impl {
    Impl(ScanPlan p, SessionDevices d, SessionParams s);

    // ---- configuration (immutable after construction)
    ScanPlan plan;
    SessionDevices devices;
    SessionParams params;
    std::vector<SensorGeometry> geometry;  ///< per sensor index
    std::vector<SensorModel> models;       ///< per sensor index
    std::vector<SessionObserver*> observers;
    std::chrono::steady_clock::time_point startTime = std::chrono::steady_clock::now();

    // ---- state machine
    mutable std::mutex stateMutex;
    mutable std::condition_variable stateCv;
    SessionState state = SessionState::Idle;
    /// The controller thread still runs (it calls observers after setting the final state:
    /// onStateChanged, the last onProgress); waitFinished waits for it, so a caller may destroy
    /// its observers once waitFinished returned true.
    bool controllerRunning = false;
    std::vector<SessionTransition> history;
    bool pauseRequested = false;
    std::optional<StopRequested> stopRequest;
    std::atomic<bool> estop{false};

    // ---- recording bookkeeping (controller thread, guarded by recMutex for readers)
    mutable std::mutex recMutex;
    /// Recorded capture indices per journal mesh id.
    std::map<int, std::set<std::int64_t>> recorded;
    std::map<int, int> attemptOfPass;  ///< current attempt per plan pass
    std::set<int> passesComplete;      ///< plan passes whose current attempt is complete
    std::size_t recoveredLines = 0;

    // ---- progress counters
    std::atomic<std::size_t> linesJournaled{0};
    std::atomic<std::size_t> pointsJournaled{0};
    std::atomic<std::size_t> capturesInPass{0};
    std::atomic<int> currentPass{-1};
    std::atomic<int> recoveries{0};
    std::atomic<std::size_t> missedCaptures{0};
    /// Continuous sweeps: frames left without a pose (no bracketing stage samples), and stage
    /// samples not used because their poll round trip was too long.
    std::atomic<std::size_t> unposedFrames{0};
    std::atomic<std::size_t> uncertainStageSamples{0};
    std::size_t linesTotal = 0;
    mutable std::mutex rateMutex;
    mutable std::deque<std::pair<double, std::size_t>> rateWindow;  ///< (elapsed s, lines)

    // ---- pipeline
    BoundedQueue<PipelineItem> journalQueue;
    BoundedQueue<PipelineItem> mesherQueue;
    std::unique_ptr<QscanWriter> journal;
    std::string journalError;  ///< set by the journal thread when a write fails (read after join)
    mutable std::mutex meshMutex;
    std::map<int, LiveMesh> meshes;  ///< by journal mesh id
    std::uint64_t snapshotSeq = 0;
    std::shared_ptr<SnapshotPool> snapshotPool = std::make_shared<SnapshotPool>();
    /// Scanline buffers, recycled after meshing (about 2 x queueCapacity lines in flight at most).
    std::shared_ptr<ScanlinePool> scanlinePool = std::make_shared<ScanlinePool>(64);
    double newestCaptureS = 0.0;

    std::thread controllerThread;
    std::thread journalThread;
    std::thread mesherThread;
    bool pipelineRunning = false;

    // ---- ScanSession.cpp
    void setState(SessionState to, const std::string& reason);
    SessionState currentState() const;
    SessionProgress makeProgress() const;
    void notifyProgress();
    /// Throws StopRequested when a stop is pending; blocks while paused.
    void checkpoint();
    /// Interruptible wait (returns early on stop/estop); true when it waited the full time.
    bool waitFor(double seconds);
    void startPipeline();
    void stopPipeline();
    void joinController();
    void declareMesh(int meshId, int sensor);
    std::string metadataJson() const;

    // ---- SessionController.cpp (controller thread)
    void runController(std::vector<int> passes);
    /// Stops devices and pipeline, writes what results there are, and sets the final state.
    void endEarly(SessionState state, const std::string& reason);
    void homeAll();
    void scanPass(int pass);
    void scanStepAndShoot(int pass, int attempt);
    void scanContinuous(int pass, int attempt);
    /// Runs op; on a DeviceError pauses with the reason, recovers (reconnect check, re-home when
    /// the position was lost) and retries, up to maxRecoveryAttempts; then rethrows.
    template <typename Op>
    void withRecovery(const std::string& what, Op&& op);
    void recoverStage(const std::string& reason);
    void moveAndSettle(const std::vector<AxisTarget>& targets, const MoveParams& move);
    StagePose poseFromPositions(const std::vector<double>& positions) const;
    StagePose currentPose() const;
    /// Waits for a profile of `sensor` exposed at or after `notBeforeS`.
    LineProfile captureAfter(int sensor, double notBeforeS);
    void record(int meshId, std::int64_t captureIndex, std::shared_ptr<const Scanline> line);
    bool isRecorded(int meshId, std::int64_t captureIndex) const;
    void setLaser(bool on);

    // ---- SessionPipeline.cpp
    void runJournal();
    void runMesher();
    void publishSnapshot(bool force);
    /// Creates the mesher of a mesh (mesher thread, or recovery before the threads start).
    LiveMesh& ensureMesh(int meshId, int sensor);
    /// Meshes one raw (journaled) scanline, through the pass's pre-processing when enabled;
    /// updates the dirty rows and the newest capture time. Caller holds meshMutex.
    void meshLine(LiveMesh& mesh, std::shared_ptr<const Scanline> raw);
    /// Pre-processes and meshes the held-back last line of a pre-processed mesh.
    void flushPreprocess(LiveMesh& mesh);
    /// Pushes a (pre-processed) line into the mesher.
    void pushToMesher(LiveMesh& mesh, const Scanline& line);
    MesherParams mesherParamsFor(int pass) const;
    void finishMesh(LiveMesh& mesh);

    // ---- SessionResults.cpp
    void recoverJournal();
    /// Meshes, gaps.json and summary.json; the summary already states `finalState` (the
    /// transition to it is made after the files are written).
    void writeResults(SessionState finalState, const std::string& reason);
    /// `pendingFinal`: a transition not yet made, reported as the current state.
    Json summaryJson(const SessionTransition* pendingFinal = nullptr) const;
    std::vector<SessionMesh> meshCopies() const;
};

/// Seconds on the steady clock since its epoch (the LineProfile timestamp convention).
inline double steadyNowS() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace qs
