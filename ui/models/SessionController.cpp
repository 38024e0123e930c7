#include "ui/models/SessionController.h"

#include "ui/common/SessionObserverAdapter.h"

#include <QFutureWatcher>
#include <QPointer>
#include <QThreadPool>
#include <QtConcurrent/QtConcurrentRun>

#include <algorithm>
#include <exception>
#include <thread>

namespace qs::ui {

struct SessionController::Running {
    std::unique_ptr<SessionObserverAdapter> adapter;  // outlives the session (observer contract)
    std::unique_ptr<ScanSession> session;
    QThreadPool lane;                                 // one thread: commands run in order
    std::vector<std::thread> emergency;               // joined before the session is destroyed
    QFuture<void> teardown;
};

SessionController::SessionController(SessionFactory factory, QObject* parent)
    : SessionController(SessionRequestFactory([f = std::move(factory)](const SessionRequest&) { return f(); }), parent) {}

SessionController::SessionController(SessionRequestFactory factory, QObject* parent)
    : QObject(parent), m_factory(std::move(factory)) {}

SessionController::~SessionController() {
    if (m_running && m_running->session) m_running->session->stop();
    retire();
    for (auto& r : m_retiring) r->teardown.waitForFinished();
    m_retiring.clear();
}

bool SessionController::hasSession() const noexcept { return m_running && m_running->session; }
ScanSession* SessionController::session() const noexcept { return hasSession() ? m_running->session.get() : nullptr; }

bool SessionController::open(const SessionRequest& request, const QString& what) {
    if (hasSession()) {
        const SessionState s = m_state;
        if (s == SessionState::Connecting || s == SessionState::Homing || s == SessionState::Scanning ||
            s == SessionState::Paused) {
            emit errorOccurred(tr("A scan is already running; stop it first."));
            return false;
        }
        retire();
    }
    auto running = std::make_shared<Running>();
    running->lane.setMaxThreadCount(1);
    running->adapter = std::make_unique<SessionObserverAdapter>();
    try {
        running->session = m_factory(request);
        if (!running->session) throw std::runtime_error("the session factory returned no session");
        running->session->addObserver(running->adapter.get());
    } catch (const std::exception& e) {
        emit errorOccurred(tr("%1: %2").arg(what, QString::fromStdString(e.what())));
        return false;
    }
    SessionObserverAdapter* a = running->adapter.get();
    connect(a, &SessionObserverAdapter::stateChanged, this, [this](const SessionTransition& t) {
        m_state = t.to;
        m_transitions.push_back(t);
        const QString reason = QString::fromStdString(t.reason);
        emit stateChanged(t.to, reason);
        if (t.to == SessionState::Completed || t.to == SessionState::Aborted || t.to == SessionState::Faulted) {
            m_rescanPass = -1;
            emit sessionFinished(t.to, reason);
            releaseDevices();
        }
    });
    connect(a, &SessionObserverAdapter::progressChanged, this, &SessionController::progressChanged);
    connect(a, &SessionObserverAdapter::snapshotReady, this, &SessionController::snapshotReceived);
    m_running = running;
    m_state = SessionState::Idle;
    m_rescanPass = -1;
    m_transitions.clear();
    emit sessionStarted();
    return true;
}

void SessionController::start() {
    if (m_recoveredPending && hasSession() && m_state == SessionState::Idle) {
        m_recoveredPending = false;
        withDevices([this] { runOnLane([](ScanSession& s) { s.start(); }, "continue"); });
        return;
    }
    if (m_hold == DeviceHold::Acquiring) {
        emit devicesPending(tr("Start is already waiting for the devices"));
        return;
    }
    if (hasSession()) {
        const SessionState s = m_state;
        if (s == SessionState::Connecting || s == SessionState::Homing || s == SessionState::Scanning ||
            s == SessionState::Paused) {
            emit errorOccurred(tr("A scan is already running; stop it first."));
            return;
        }
    }
    m_recoveredPending = false;
    SessionRequest request;
    request.plan = m_plan;
    withDevices([this, request] {
        if (!open(request, tr("Cannot start the scan"))) {
            releaseDevices();
            return;
        }
        runOnLane([](ScanSession& s) { s.start(); }, "start");
    });
}

bool SessionController::recover(const QString& dir) {
    SessionRequest request;
    request.resumeDir = dir.toStdString();
    m_recoveredPending = false;
    if (!open(request, tr("Cannot recover the session in %1").arg(dir))) return false;
    m_recoveredPending = true;
    // The recovered session moves nothing until start(); the devices are handed over meanwhile.
    withDevices([] {});
    emit recovered(m_running->session->recoveredScanlines());
    return true;
}

void SessionController::withDevices(std::function<void()> then) {
    if (!m_handover.acquire || m_hold == DeviceHold::Held) {
        then();
        return;
    }
    m_afterGrant = std::move(then);
    if (m_hold == DeviceHold::Acquiring) return;  // the pending grant runs the newest request
    m_hold = DeviceHold::Acquiring;
    const std::uint64_t ticket = ++m_holdTicket;
    QPointer<SessionController> self(this);
    m_handover.acquire([self, ticket](const QString& refusal) {
        if (self) self->onDevicesGranted(ticket, refusal);
    });
    if (m_hold == DeviceHold::Acquiring && ticket == m_holdTicket)  // not granted at once
        emit devicesPending(tr("Waiting for the devices to finish connecting ..."));
}

void SessionController::onDevicesGranted(std::uint64_t ticket, const QString& refusal) {
    if (ticket != m_holdTicket || m_hold != DeviceHold::Acquiring) return;  // cancelled meanwhile
    std::function<void()> then = std::move(m_afterGrant);
    m_afterGrant = nullptr;
    if (!refusal.isEmpty()) {
        releaseDevices();
        emit errorOccurred(tr("Cannot start the scan: %1").arg(refusal));
        return;
    }
    m_hold = DeviceHold::Held;
    if (then) then();
}

void SessionController::releaseDevices() {
    if (m_hold == DeviceHold::Released) return;
    m_hold = DeviceHold::Released;
    ++m_holdTicket;
    m_afterGrant = nullptr;
    if (m_handover.release) m_handover.release();
}

void SessionController::runOnLane(std::function<void(ScanSession&)> command, const char* what) {
    if (!hasSession()) return;
    ScanSession* s = m_running->session.get();
    QPointer<SessionController> self(this);
    const QString name = QString::fromLatin1(what);
    m_running->lane.start([s, command = std::move(command), self, name] {
        try {
            command(*s);
        } catch (const std::exception& e) {
            const QString msg = QString::fromStdString(e.what());
            QMetaObject::invokeMethod(
                self.data(), [self, name, msg] { if (self) emit self->errorOccurred(tr("%1 failed: %2").arg(name, msg)); },
                Qt::QueuedConnection);
        }
    });
}

void SessionController::pause() { runOnLane([](ScanSession& s) { s.pause(); }, "pause"); }
void SessionController::resume() { runOnLane([](ScanSession& s) { s.resume(); }, "resume"); }
void SessionController::stop() {
    if (m_hold == DeviceHold::Acquiring) {
        releaseDevices();
        emit errorOccurred(tr("Start cancelled while waiting for the devices"));
    }
    runOnLane([](ScanSession& s) { s.stop(); }, "stop");
}
void SessionController::rescanPass(int pass) {
    if (!hasSession()) return;
    const int passes = int(m_running->session->plan().passes.size());
    if (pass < 0 || pass >= passes) {
        emit errorOccurred(tr("Rescan: pass %1 does not exist (the plan has %2)").arg(pass).arg(passes));
        return;
    }
    m_rescanPass = pass;
    emit rescanStarted(pass);
    runOnLane([pass](ScanSession& s) { s.rescanPass(pass); }, "rescan");
}

void SessionController::emergencyStop() {
    if (m_hold == DeviceHold::Acquiring) {
        releaseDevices();
        emit errorOccurred(tr("Start cancelled by the emergency stop"));
    }
    if (!hasSession()) return;
    ScanSession* s = m_running->session.get();
    // Not behind the lane: an emergency stop must not wait for a queued command.
    m_running->emergency.emplace_back([s] {
        try {
            s->emergencyStop();
        } catch (const std::exception&) {
            // The session reports the fault through its state; nothing else to do here.
        }
    });
}

// Teardown can wait for a capture timeout: it runs on a worker, the adapter is deleted after.
void SessionController::retire() {
    if (!m_running) return;
    std::shared_ptr<Running> r = std::move(m_running);
    r->adapter->disconnect(this);
    m_retiring.push_back(r);
    auto* watcher = new QFutureWatcher<void>(this);
    connect(watcher, &QFutureWatcher<void>::finished, this, [this, watcher, raw = r.get()] {
        watcher->deleteLater();
        m_retiring.erase(std::remove_if(m_retiring.begin(), m_retiring.end(),
                                        [raw](const auto& x) { return x.get() == raw; }),
                         m_retiring.end());
    });
    // The worker gets a raw pointer: m_retiring keeps `r` alive until the teardown finished, so
    // the adapter (a GUI-thread QObject) is always deleted on the GUI thread.
    Running* raw = r.get();
    r->teardown = QtConcurrent::run([raw] {
        raw->lane.waitForDone();
        for (auto& t : raw->emergency) t.join();
        raw->emergency.clear();
        raw->session.reset();
    });
    watcher->setFuture(r->teardown);
}

}  // namespace qs::ui
