#pragma once
/// \file SessionController.h
/// Owns the GUI's ScanSession and turns operator commands into session calls without ever
/// blocking the GUI thread: commands run on a per-session worker lane (one thread, in order),
/// the session is created by an injected factory (the app wires real or simulated devices) and
/// torn down on a worker. Session callbacks arrive through a SessionObserverAdapter as signals
/// on the GUI thread.

#include "core/session/ScanSession.h"
#include "core/session/SessionTypes.h"

#include <QObject>
#include <QString>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace qs::ui {

/// Creates a new session (plan, devices, output directory). May throw qs::Error with the reason;
/// the controller reports it through errorOccurred.
using SessionFactory = std::function<std::unique_ptr<ScanSession>()>;

/// What the operator asked for: a new scan with `plan` (nullopt: the devices' default plan), or
/// the recovery of the interrupted session in `resumeDir` (then the factory opens it with
/// SessionParams::resume and the plan recorded in its journal, readSessionPlan).
struct SessionRequest {
    std::optional<ScanPlan> plan;
    std::string resumeDir;
};
/// A factory that honours the request (the app's). Same error contract as SessionFactory.
using SessionRequestFactory = std::function<std::unique_ptr<ScanSession>(const SessionRequest&)>;

/// The hand-over of the devices between their idle user (the device panel) and a session, so
/// that a Connect still opening the set or starting sensors never races a scan. Both functions
/// are called on the GUI thread. acquire(granted) comes before a session is created (start) or
/// after it was opened (recover): the owner stops using the devices at once, lets its queued
/// device work finish, and then calls granted on the GUI thread, with "" when the session may
/// take the devices or with the reason it may not. release() follows every acquire (also a
/// refused one) when the session finished, could not be created or the start was cancelled.
struct DeviceHandover {
    std::function<void(std::function<void(const QString& refusal)> granted)> acquire;
    std::function<void()> release;
};

class SessionController : public QObject {
    Q_OBJECT
public:
    /// A factory without a request always gets the default plan (tests, simple set-ups).
    explicit SessionController(SessionFactory factory, QObject* parent = nullptr);
    explicit SessionController(SessionRequestFactory factory, QObject* parent = nullptr);
    /// Stops a running session and waits for the workers (at exit).
    ~SessionController() override;

    /// The last state reported by the session (Idle before the first start).
    SessionState state() const noexcept { return m_state; }
    bool hasSession() const noexcept;
    /// The current session (nullptr before the first start). Only for non-blocking queries.
    ScanSession* session() const noexcept;
    /// Transitions of the current session received so far, oldest first.
    const std::vector<SessionTransition>& transitions() const noexcept { return m_transitions; }

    /// The plan the next start() uses (nullopt: the factory's default).
    void setPlan(std::optional<ScanPlan> plan) { m_plan = std::move(plan); }
    const std::optional<ScanPlan>& plan() const noexcept { return m_plan; }
    /// The pass being rescanned (-1 when none) since the last rescanPass, until the session ends.
    int rescanningPass() const noexcept { return m_rescanPass; }
    /// true after recover() until start() continues the recovered session.
    bool recoveredPending() const noexcept { return m_recoveredPending; }
    /// Installs the device hand-over (the device panel does). Without one, start() creates the
    /// session at once (tests, set-ups without a panel).
    void setDeviceHandover(DeviceHandover handover) { m_handover = std::move(handover); }
    /// true while a start() waits for the hand-over of the devices (e.g. a Connect in progress).
    bool waitingForDevices() const noexcept { return m_hold == DeviceHold::Acquiring; }

public slots:
    /// Starts a new session (the previous one, if finished, is torn down on a worker); after
    /// recover(), continues the recovered session instead. With a device hand-over the session
    /// is created once the devices are handed over (devicesPending is emitted meanwhile).
    void start();
    /// Opens the interrupted session in `dir` (journal replayed, recovered scanlines meshed)
    /// without moving anything; sessionStarted + recovered follow; start() continues the scan.
    /// Returns false (and emits errorOccurred) when the factory refuses it.
    bool recover(const QString& dir);
    void pause();
    void resume();
    /// Also cancels a start that still waits for the devices.
    void stop();
    /// Emergency stop: MotionStage::emergencyStop runs on its own thread at once, not queued
    /// behind other commands.
    void emergencyStop();
    void rescanPass(int pass);

signals:
    /// A new session was created (the views clear themselves).
    void sessionStarted();
    /// recover() opened a session: the views show its meshes (ScanSession::meshes()).
    void recovered(std::size_t scanlines);
    /// rescanPass(pass) was queued: the views drop the pass's old meshes.
    void rescanStarted(int pass);
    void stateChanged(qs::SessionState state, const QString& reason);
    void progressChanged(const qs::SessionProgress& progress);
    void snapshotReceived(const qs::SessionSnapshotPtr& snapshot);
    /// The session finished (Completed, Aborted or Faulted).
    void sessionFinished(qs::SessionState state, const QString& reason);
    void errorOccurred(const QString& message);
    /// start() waits for the devices (a Connect still opening them or starting the sensors).
    void devicesPending(const QString& message);

private:
    enum class DeviceHold { Released, Acquiring, Held };
    /// Runs `then` once the devices are handed over (at once without a hand-over).
    void withDevices(std::function<void()> then);
    void onDevicesGranted(std::uint64_t ticket, const QString& refusal);
    void releaseDevices();
    struct Running;
    void runOnLane(std::function<void(ScanSession&)> command, const char* what);
    void retire();
    bool open(const SessionRequest& request, const QString& what);

    SessionRequestFactory m_factory;
    DeviceHandover m_handover;
    DeviceHold m_hold = DeviceHold::Released;
    std::uint64_t m_holdTicket = 0;
    std::function<void()> m_afterGrant;
    std::optional<ScanPlan> m_plan;
    int m_rescanPass = -1;
    bool m_recoveredPending = false;
    std::shared_ptr<Running> m_running;
    std::vector<std::shared_ptr<Running>> m_retiring;
    SessionState m_state = SessionState::Idle;
    std::vector<SessionTransition> m_transitions;
};

}  // namespace qs::ui
