#pragma once
/// \file ScanSession.h
/// The scan session: turns a ScanPlan into stage moves and sensor captures, journals every
/// scanline (write-ahead), streams it into one QuadMesher per pass and sensor, publishes
/// immutable snapshots to observers, and survives device faults without losing data.
///
/// Threads (see docs/session.md):
///   controller thread -- drives the stage, takes profiles from the sensors, builds scanlines
///       | BoundedQueue<Scanline> (blocking push = back-pressure, counted)
///   journal thread    -- appends each scanline to <dir>/journal.qscan before anything else
///       | BoundedQueue<Scanline>
///   mesher thread     -- QuadMesher::push per line; snapshots at <= snapshotRateHz
/// Devices are used only through core's MotionStage and LineSensor interfaces (each driver owns
/// its device thread). Public member functions may be called from any thread.
///
/// Scanline identity: the journal pass id of a mesh is attempt * 10000 + pass * 100 + sensor
/// (attempt > 0 after rescanPass), and a scanline's id is its capture index within the pass.
/// A capture is recorded once it is handed to the journal; recovery after a fault or a crash
/// resumes at the first capture not recorded for every sensor of the pass, so the result has no
/// missing and no duplicated lines.

#include "core/device/MotionStage.h"
#include "core/device/LineSensor.h"
#include "core/device/SensorGeometry.h"
#include "core/io/QscanWriter.h"
#include "core/mesh/Gap.h"
#include "core/mesh/QuadGrid.h"
#include "core/session/ScanPlan.h"
#include "core/session/SessionTypes.h"

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace qs {

/// The devices a session drives, through core's interfaces only.
struct SessionDevices {
    std::shared_ptr<MotionStage> stage;
    /// Sensors by index (ScanPlan passes name these indices).
    std::vector<std::shared_ptr<LineSensor>> sensors;
    /// Stage kinematics (calibration) that maps machine-frame profiles into the stage frame.
    StageKinematics kinematics;
    /// Stage axis names of the pose fields (an absent axis reads as 0).
    std::string xAxis = "X";
    std::string yAxis = "Y";
    std::string rotaryAxis = "A";
    /// Stage output switched on during passes with the laser enabled ("" or absent: none).
    std::string laserOutput = "laser";
};

struct SessionParams {
    /// Session directory: journal.qscan, plan.json, mesh_pass<P>_sensor<S>.ply, gaps.json,
    /// summary.json. Created when missing.
    std::string outputDir;
    /// false: the directory must not hold a journal yet. true: recover it and continue.
    bool resume = false;
    bool homeOnStart = true;
    double homingTimeoutS = 120.0;
    /// Per move: how long the stage may take to report in position.
    double settleTimeoutS = 30.0;
    /// Per capture: how long to wait for a profile exposed after the stage settled.
    double captureTimeoutS = 3.0;
    /// Fault recovery: attempts per fault, first back-off (doubles, max 2 s).
    int maxRecoveryAttempts = 5;
    double recoveryBackoffS = 0.05;
    /// Snapshot/progress rate limit.
    double snapshotRateHz = 30.0;
    /// Capacity of each pipeline queue, scanlines.
    std::size_t queueCapacity = 256;
    /// Frame queue of each sensor, profiles, raised to this before the sensors start (0 = leave
    /// the sensor's own, 64 by default). 1024 frames are 0.5 s at 2000 frames/s, about 16 MB per
    /// 2048-point sensor when full; at 64 a starved controller thread dropped frames (missed
    /// captures) within 32 ms.
    std::size_t sensorQueueCapacity = 1024;
    /// Continuous sweeps: a frame gets a pose only when two stage samples at most this far apart
    /// bracket its timestamp (never extrapolated, never across a hole in the position stream);
    /// other frames are not used and are counted as `unposed_frames`. Seconds.
    double maxPoseSampleGapS = 0.025;
    /// Continuous sweeps: stage samples whose poll round trip took longer than this are not used
    /// (their sampling instant is known only to +- roundTrip / 2: a starved poll thread), counted
    /// as `stage_samples_uncertain`. Seconds; 0.005 is +- 0.1 mm at 40 mm/s.
    double maxPoseSampleRoundTripS = 0.005;
    /// Journal options (fsync policy).
    QscanWriteOptions journal;
    /// Write meshes, gaps.json and summary.json when the session completes.
    bool writeResults = true;
};

/// One mesh of the session (a pass x sensor).
struct SessionMesh {
    int meshId = 0;
    int pass = 0;
    int sensor = 0;
    QuadGrid grid;
    std::vector<Gap> gaps;
    bool finished = false;
};

class ScanSession {
public:
    /// Validates the plan against the devices (sensor indices, axis names) and prepares the
    /// session directory; with params.resume, reads the journal there (every complete scanline
    /// is recovered and re-meshed). Throws InvalidArgument / FormatError with the reason;
    /// nothing is moved or started then.
    ScanSession(ScanPlan plan, SessionDevices devices, SessionParams params);
    /// Stops the scan (decelerating stop, like stop()) and joins all threads.
    ~ScanSession();
    ScanSession(const ScanSession&) = delete;
    ScanSession& operator=(const ScanSession&) = delete;

    /// Observers must outlive the session; add them before start().
    void addObserver(SessionObserver* observer);

    /// Starts (or, after recovery, continues) the scan on the controller thread. Returns at once.
    void start();
    /// Pauses after the current capture; resume() continues. No-op unless scanning.
    void pause();
    void resume();
    /// Ends the scan after the current capture (Aborted, reason "stopped by operator").
    void stop();
    /// Immediately stops all axes (MotionStage::emergencyStop from the calling thread) and ends
    /// the scan (Aborted, "emergency stop"). Always wins over any other request.
    void emergencyStop();
    /// Scans pass `pass` again as a new attempt (its new meshes replace the old ones in the
    /// results). Allowed when the session is Completed, Aborted or Idle; starts the controller.
    void rescanPass(int pass);

    /// Waits until the session is Completed, Aborted or Faulted and has made its last observer
    /// call (the final onStateChanged and onProgress), or `deadline` passes. After true the
    /// caller may destroy its observers.
    bool waitFinished(std::chrono::steady_clock::time_point deadline) const;

    SessionState state() const;
    std::vector<SessionTransition> transitions() const;
    SessionProgress progress() const;
    const ScanPlan& plan() const noexcept;
    const std::string& outputDir() const noexcept;
    std::string journalPath() const;
    /// Scanlines recovered from the journal when the session was opened with resume.
    std::size_t recoveredScanlines() const;

    /// Copies of the current meshes (latest attempt per pass x sensor), in pass/sensor order.
    std::vector<SessionMesh> meshes() const;
    /// The summary written to summary.json.
    Json summary() const;

    struct Impl;

private:
    std::unique_ptr<Impl> m_impl;
};

/// Reads the plan stored in a session directory's journal header (for `quadscan-cli resume`).
/// Throws FormatError naming the file when there is no readable journal or plan.
ScanPlan readSessionPlan(const std::string& sessionDir);

}  // namespace qs
