#include "ui/devices/DevicePanel.h"

#include "core/device/StageError.h"
#include "ui/calibration/CalibrationWizard.h"
#include "ui/devices/CameraImageWidget.h"
#include "ui/devices/DeviceChooserDialog.h"
#include "ui/devices/DeviceLane.h"
#include "ui/devices/ProfilePlotWidget.h"
#include "ui/devices/StageControlsWidget.h"
#include "ui/models/SessionController.h"

#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPointer>
#include <QPushButton>
#include <QScrollArea>
#include <QTabWidget>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>
#include <atomic>
#include <exception>

namespace qs::ui {

struct DevicePanel::SensorUi {
    QWidget* page = nullptr;
    QLabel* status = nullptr;
    CameraImageWidget* camera = nullptr;
    ProfilePlotWidget* plot = nullptr;
    bool pollBusy = false;
    qint64 lastImageMs = -1000000;
    // Frame-rate estimate from the capture counter between polls.
    std::uint64_t lastFrames = 0;
    qint64 lastFramesMs = -1;
    double framesPerS = 0.0;
    std::size_t pointsPerLine = 0;
};

struct DevicePanel::SensorPoll {
    SensorStatus status;
    std::optional<LineProfile> profile;  // newest profile taken from the queue
    std::optional<CameraImage> image;
    QString imageError;
};

DevicePanel::DevicePanel(SessionController* session, QWidget* parent)
    : QWidget(parent), m_choice(simulatedChoice()), m_openLane(std::make_unique<DeviceLane>()),
      m_stageLane(std::make_unique<DeviceLane>()) {
    m_clock.start();
    // Everything sits in a scroll area: the panel's minimum size stays small, so its dock does
    // not widen the dock area it shares with the gap list.
    auto* outer = new QVBoxLayout(this);
    outer->setContentsMargins(0, 0, 0, 0);
    auto* scroll = new QScrollArea(this);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    auto* content = new QWidget(scroll);
    scroll->setWidget(content);
    outer->addWidget(scroll);
    auto* layout = new QVBoxLayout(content);

    auto* top = new QHBoxLayout();
    m_description = new QLabel(tr("no devices"), this);
    m_description->setObjectName(QStringLiteral("deviceDescription"));
    m_description->setWordWrap(true);
    top->addWidget(m_description, 1);
    m_choose = new QPushButton(tr("Choose..."), this);
    m_choose->setToolTip(tr("Simulated devices or a saved DEVICES.json"));
    m_connect = new QPushButton(tr("Connect"), this);
    m_connect->setObjectName(QStringLiteral("connect"));
    m_connect->setToolTip(tr("Open the chosen devices and start the sensors"));
    m_disconnect = new QPushButton(tr("Disconnect"), this);
    m_disconnect->setObjectName(QStringLiteral("disconnect"));
    m_disconnect->setToolTip(tr("Stop the sensors and close the devices"));
    top->addWidget(m_choose);
    top->addWidget(m_connect);
    top->addWidget(m_disconnect);
    layout->addLayout(top);

    m_error = new QLabel(this);
    m_error->setObjectName(QStringLiteral("deviceError"));
    m_error->setWordWrap(true);
    m_error->setStyleSheet(QStringLiteral("color: #c00000;"));
    m_error->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_error->hide();
    layout->addWidget(m_error);

    auto* stageBox = new QGroupBox(tr("Stage"), this);
    auto* stageLayout = new QVBoxLayout(stageBox);
    m_stageLabel = new QLabel(tr("no stage"), stageBox);
    m_stageLabel->setObjectName(QStringLiteral("stageStatus"));
    m_stageLabel->setWordWrap(true);
    stageLayout->addWidget(m_stageLabel);
    m_stage = new StageControlsWidget(stageBox);
    stageLayout->addWidget(m_stage);
    layout->addWidget(stageBox);

    m_sensorTabs = new QTabWidget(this);
    layout->addWidget(m_sensorTabs, 1);

    m_timer = new QTimer(this);
    m_timer->setInterval(100);
    connect(m_timer, &QTimer::timeout, this, &DevicePanel::poll);

    connect(m_connect, &QPushButton::clicked, this, &DevicePanel::connectDevices);
    connect(m_disconnect, &QPushButton::clicked, this, &DevicePanel::disconnectDevices);
    connect(m_choose, &QPushButton::clicked, this, &DevicePanel::chooseDevices);
    connect(m_stage, &StageControlsWidget::jogRequested, this, [this](int axis, double delta) {
        if (!m_handles.stage) return;
        const std::string name = m_handles.stage->axes()[std::size_t(axis)].name;
        stageCommand([name, delta](MotionStage& s) { s.moveRelative({{name, delta}}); },
                     tr("jog %1 by %2").arg(QString::fromStdString(name)).arg(delta));
    });
    m_jogTimer = new QTimer(this);
    connect(m_jogTimer, &QTimer::timeout, this, &DevicePanel::keepJogAlive);
    connect(m_stage, &StageControlsWidget::holdJogStarted, this, &DevicePanel::startHoldJog);
    connect(m_stage, &StageControlsWidget::holdJogEnded, this, [this](int) { endHoldJog(); });
    connect(m_stage, &StageControlsWidget::homeRequested, this,
            [this] { stageCommand([](MotionStage& s) { s.home(); }, tr("home")); });
    connect(m_stage, &StageControlsWidget::stopRequested, this,
            [this] { stageCommand([](MotionStage& s) { s.stop(); }, tr("stop")); });
    connect(m_stage, &StageControlsWidget::laserToggled, this, [this](bool on) {
        stageCommand([on](MotionStage& s) { s.setOutput("laser", on); }, on ? tr("laser on") : tr("laser off"));
    });

    if (session) {
        // The session asks for the devices before it creates a scan and gives them back at its
        // end; sessionStarted also covers a session opened without asking.
        QPointer<DevicePanel> self(this);
        DeviceHandover handover;
        handover.acquire = [self](std::function<void(const QString&)> granted) {
            if (self) self->acquireForSession(std::move(granted));
            else granted(QStringLiteral("the device panel is closed"));
        };
        handover.release = [self] {
            if (self) self->setSessionOwnsDevices(false);
        };
        session->setDeviceHandover(std::move(handover));
        connect(session, &SessionController::sessionStarted, this, [this] { setSessionOwnsDevices(true); });
    }
    rebuild();
}

DevicePanel::~DevicePanel() {
    m_timer->stop();
    // Lanes wait for their jobs (the open lane first: its jobs wait on the device lanes);
    // results queued to this panel are discarded with it.
    m_openLane.reset();
    m_sensorLanes.clear();
    m_stageLane.reset();
}

void DevicePanel::setService(DeviceService service) { m_service = std::move(service); }

void DevicePanel::setCalibrationServiceFactory(std::function<CalibrationService()> factory) {
    m_calibrationFactory = std::move(factory);
}

CalibrationWizard* DevicePanel::openCalibrationWizard() {
    if (m_sessionOwns) {
        showError(tr("A scan owns the devices; calibrate after it."));
        return nullptr;
    }
    if (!m_calibrationFactory) {
        showError(tr("Calibration is not available in this program."));
        return nullptr;
    }
    CalibrationService service;
    try {
        service = m_calibrationFactory();
    } catch (const std::exception& e) {
        showError(tr("Cannot start the calibration: %1").arg(QString::fromStdString(e.what())));
        return nullptr;
    }
    auto* wizard = new CalibrationWizard(std::move(service), this);
    wizard->setAttribute(Qt::WA_DeleteOnClose);
    wizard->setWindowFlag(Qt::Window);
    wizard->show();
    return wizard;
}

void DevicePanel::calibrate() { openCalibrationWizard(); }

void DevicePanel::setChoice(const QString& choice) { m_choice = choice.isEmpty() ? simulatedChoice() : choice; }

void DevicePanel::setPollIntervalMs(int ms) { m_timer->setInterval(std::max(20, ms)); }

QString DevicePanel::lastError() const { return m_error->isVisible() ? m_error->text() : QString(); }

CameraImageWidget* DevicePanel::cameraView(int sensor) const {
    return sensor >= 0 && sensor < sensorCount() ? m_sensors[std::size_t(sensor)]->camera : nullptr;
}
ProfilePlotWidget* DevicePanel::profilePlot(int sensor) const {
    return sensor >= 0 && sensor < sensorCount() ? m_sensors[std::size_t(sensor)]->plot : nullptr;
}
QLabel* DevicePanel::sensorStatusLabel(int sensor) const {
    return sensor >= 0 && sensor < sensorCount() ? m_sensors[std::size_t(sensor)]->status : nullptr;
}

void DevicePanel::showError(const QString& message) {
    m_error->setText(message);
    m_error->setVisible(!message.isEmpty());
    if (!message.isEmpty()) emit errorReported(message);
}

void DevicePanel::deliver(std::uint64_t generation, std::function<void()> fn) {
    // Called on a lane; the lanes are drained in the destructor, so `this` is alive here.
    QMetaObject::invokeMethod(
        this, [this, generation, fn = std::move(fn)] {
            if (generation == m_generation) fn();
        },
        Qt::QueuedConnection);
}

void DevicePanel::setDevices(DeviceHandles handles) {
    if (m_sessionOwns) {
        showError(tr("The devices cannot be changed while a scan runs."));
        return;
    }
    replaceDevices(std::move(handles));
}

void DevicePanel::replaceDevices(DeviceHandles handles) {
    endHoldJog();
    DeviceHandles old = std::move(m_handles);
    m_handles = std::move(handles);
    ++m_generation;
    m_stagePollBusy = false;
    m_jogResendBusy = false;
    m_stageStatus = StageStatus();
    m_jogCapability = m_handles.stage ? m_handles.stage->jogCapability() : JogCapability();
    rebuild();
    emit devicesChanged();
    // The old set (and its threads) goes away on a worker, after the device lanes finished the
    // jobs still using it (so no sensor is stopped by two threads at once).
    if (!old.empty() || old.owner) {
        std::vector<DeviceLane*> lanes{m_stageLane.get()};
        for (auto& lane : m_sensorLanes) lanes.push_back(lane.get());
        m_openLane->post([old = std::move(old), lanes]() mutable {
            for (DeviceLane* lane : lanes) lane->waitForDone();
            old = DeviceHandles();
        });
    }
}

void DevicePanel::rebuild() {
    const bool hasStage = bool(m_handles.stage);
    m_description->setText(m_handles.empty() ? tr("no devices open (%1)").arg(m_choice == simulatedChoice() ? tr("simulated") : m_choice)
                                             : m_handles.description);
    if (hasStage) {
        const auto names = m_handles.stage->outputNames();
        m_stage->setAxes(m_handles.stage->axes(), std::find(names.begin(), names.end(), "laser") != names.end());
    } else {
        m_stage->setAxes({}, false);
    }
    m_stage->setLaserChecked(false);
    m_stageLabel->setText(hasStage ? tr("waiting for status") : tr("no stage"));
    m_sensorTabs->clear();
    for (auto& s : m_sensors) delete s->page;
    m_sensors.clear();
    while (m_sensorLanes.size() < m_handles.sensors.size()) m_sensorLanes.push_back(std::make_unique<DeviceLane>());
    for (std::size_t i = 0; i < m_handles.sensors.size(); ++i) {
        auto ui = std::make_unique<SensorUi>();
        ui->page = new QWidget(m_sensorTabs);
        auto* v = new QVBoxLayout(ui->page);
        ui->status = new QLabel(tr("stopped"), ui->page);
        ui->status->setObjectName(QStringLiteral("sensorStatus%1").arg(i));
        ui->status->setWordWrap(true);
        v->addWidget(ui->status);
        auto* h = new QHBoxLayout();
        ui->camera = new CameraImageWidget(ui->page);
        ui->camera->setObjectName(QStringLiteral("camera%1").arg(i));
        ui->plot = new ProfilePlotWidget(ui->page);
        ui->plot->setObjectName(QStringLiteral("profile%1").arg(i));
        h->addWidget(ui->camera, 1);
        h->addWidget(ui->plot, 1);
        v->addLayout(h, 1);
        m_sensorTabs->addTab(ui->page, tr("Sensor %1: %2").arg(i).arg(QString::fromStdString(m_handles.sensors[i]->name())));
        m_sensors.push_back(std::move(ui));
    }
    updateEnabled();
}

void DevicePanel::updateEnabled() {
    const bool idle = !m_sessionOwns && !m_opening;
    m_stage->setInteractive(idle && m_handles.stage && m_stageStatus.connected);
    m_connect->setEnabled(idle && (!m_wantConnected || m_handles.empty()));
    m_disconnect->setEnabled(idle && (m_wantConnected || !m_handles.empty()));
    m_choose->setEnabled(idle);
}

void DevicePanel::setSessionOwnsDevices(bool owned) {
    if (owned == m_sessionOwns) return;
    m_sessionOwns = owned;
    if (!owned) {
        ++m_handoverTicket;  // a barrier still running belongs to the ended hand-over
        m_pendingGrant = nullptr;
        m_stage->setLaserChecked(false);  // the session switches the laser off at its end
        if (m_wantConnected) startSensors();
    }
    updateEnabled();
}

void DevicePanel::acquireForSession(std::function<void(const QString&)> granted) {
    endHoldJog();  // posted before the barrier: the jog is stopped before the scan gets the stage
    m_sessionOwns = true;
    ++m_handoverTicket;
    m_pendingGrant = std::move(granted);
    updateEnabled();
    if (m_opening) {
        // Connect is still opening the set: the scan gets it when it is open (openChoice).
        m_description->setText(m_description->text() + tr(" (the scan starts when the devices are open)"));
        return;
    }
    if (m_handles.empty()) {
        grant(m_handoverTicket, QString());  // nothing open, nothing to drain
        return;
    }
    handOver();
}

void DevicePanel::handOver() {
    // Each lane runs its jobs in order: when the barrier job of every lane has run, the sensor
    // starts of Connect, the polls and the stage commands posted before are done. The panel's
    // sensors are stopped so the session starts them itself (its queue size, cleared counters).
    const std::uint64_t ticket = m_handoverTicket;
    auto remaining = std::make_shared<std::atomic<int>>(1 + int(m_handles.sensors.size()));
    auto arrive = [this, remaining, ticket] {
        // On a lane; the lanes are drained in the destructor, so `this` is alive here.
        if (remaining->fetch_sub(1) == 1)
            QMetaObject::invokeMethod(this, [this, ticket] { grant(ticket, QString()); }, Qt::QueuedConnection);
    };
    m_stageLane->post(arrive);
    for (std::size_t i = 0; i < m_handles.sensors.size(); ++i) {
        std::shared_ptr<LineSensor> s = m_handles.sensors[i];
        m_sensorLanes[i]->post([s, arrive] {
            s->stop();
            arrive();
        });
    }
}

void DevicePanel::grant(std::uint64_t ticket, const QString& refusal) {
    if (ticket != m_handoverTicket || !m_pendingGrant) return;
    auto granted = std::move(m_pendingGrant);
    m_pendingGrant = nullptr;
    granted(refusal);
}

void DevicePanel::connectDevices() {
    if (m_sessionOwns) {
        showError(tr("A scan owns the devices; stop it first."));
        return;
    }
    m_wantConnected = true;
    showError(QString());
    if (m_handles.empty()) openChoice(m_choice);
    else startSensors();
    updateEnabled();
}

void DevicePanel::disconnectDevices() {
    if (m_sessionOwns) {
        showError(tr("A scan owns the devices; stop it first."));
        return;
    }
    m_wantConnected = false;
    stopSensors();
    setDevices(DeviceHandles());
}

void DevicePanel::openChoice(const QString& choice) {
    if (!m_service.open) {
        showError(tr("No way to open devices is configured in this program."));
        return;
    }
    m_opening = true;
    updateEnabled();
    m_description->setText(tr("opening %1 ...").arg(choice == simulatedChoice() ? tr("the simulated devices") : choice));
    const std::uint64_t generation = m_generation;
    auto open = m_service.open;
    m_openLane->post([this, open, choice, generation] {
        std::shared_ptr<DeviceHandles> opened;
        QString error;
        try {
            opened = std::make_shared<DeviceHandles>(open(choice));
        } catch (const std::exception& e) {
            error = QString::fromStdString(e.what());
        }
        deliver(generation, [this, opened, error, choice] {
            m_opening = false;
            if (!opened) {
                rebuild();
                const QString msg = tr("Cannot open %1: %2").arg(choice == simulatedChoice() ? tr("the simulated devices") : choice, error);
                showError(msg);
                if (m_pendingGrant) grant(m_handoverTicket, msg);
                updateEnabled();
                return;
            }
            replaceDevices(std::move(*opened));
            // A scan waiting for this set gets it now; its end restarts the sensors.
            if (m_pendingGrant) handOver();
            else if (m_wantConnected) startSensors();
            updateEnabled();
        });
    });
}

void DevicePanel::startSensors() {
    if (m_sessionOwns) return;
    for (std::size_t i = 0; i < m_handles.sensors.size(); ++i) {
        std::shared_ptr<LineSensor> s = m_handles.sensors[i];
        const std::uint64_t generation = m_generation;
        m_sensorLanes[i]->post([this, s, i, generation] {
            try {
                s->start();
            } catch (const std::exception& e) {
                const QString msg = tr("Sensor %1 (%2): %3").arg(i).arg(QString::fromStdString(s->name()), QString::fromStdString(e.what()));
                deliver(generation, [this, msg] { showError(msg); });
            }
        });
    }
}

void DevicePanel::stopSensors() {
    for (std::size_t i = 0; i < m_handles.sensors.size(); ++i) {
        std::shared_ptr<LineSensor> s = m_handles.sensors[i];
        m_sensorLanes[i]->post([s] { s->stop(); });
    }
}

void DevicePanel::stageCommand(std::function<void(MotionStage&)> command, const QString& what) {
    if (!m_handles.stage || m_sessionOwns) return;
    std::shared_ptr<MotionStage> stage = m_handles.stage;
    const std::uint64_t generation = m_generation;
    m_stageLane->post([this, stage, command = std::move(command), what, generation] {
        try {
            command(*stage);
            deliver(generation, [this] { showError(QString()); });
        } catch (const std::exception& e) {
            const QString msg = tr("Stage: %1 failed: %2").arg(what, QString::fromStdString(e.what()));
            deliver(generation, [this, msg] { showError(msg); });
        }
    });
}

void DevicePanel::startHoldJog(int axis, int direction) {
    if (!m_handles.stage || m_sessionOwns) return;
    endHoldJog();
    const StageAxisConfig& a = m_handles.stage->axes()[std::size_t(axis)];
    m_jogAxis = axis;
    m_jogVelocity = direction > 0 ? a.defaultSpeed : -a.defaultSpeed;
    const double v = m_jogVelocity;
    stageCommand([name = a.name, v](MotionStage& s) { s.jogVelocity(name, v); },
                 tr("jog %1 at %2/s").arg(QString::fromStdString(a.name)).arg(v));
    if (m_jogCapability.velocityMode) {
        m_jogTimer->setInterval(std::max(20, int(m_jogCapability.keepAliveTimeoutS * 1000.0 / 3.0)));
        m_jogTimer->start();
    }
}

void DevicePanel::keepJogAlive() {
    if (m_jogAxis < 0 || !m_handles.stage || m_sessionOwns || m_jogResendBusy) return;
    m_jogResendBusy = true;
    std::shared_ptr<MotionStage> stage = m_handles.stage;
    const std::string name = stage->axes()[std::size_t(m_jogAxis)].name;
    const double v = m_jogVelocity;
    const std::uint64_t generation = m_generation;
    m_stageLane->post([this, stage, name, v, generation] {
        QString error;
        try {
            stage->jogVelocity(name, v);
        } catch (const std::exception& e) {
            error = tr("Stage: jog %1 failed: %2").arg(QString::fromStdString(name), QString::fromStdString(e.what()));
        }
        deliver(generation, [this, error] {
            m_jogResendBusy = false;
            if (error.isEmpty()) return;
            m_jogTimer->stop();  // the drive stops the axis without the keep-alive
            m_jogAxis = -1;
            showError(error);
        });
    });
}

void DevicePanel::endHoldJog() {
    m_jogTimer->stop();
    if (m_jogAxis < 0) return;
    const int axis = m_jogAxis;
    m_jogAxis = -1;
    if (!m_handles.stage || axis >= int(m_handles.stage->axes().size())) return;
    const std::string name = m_handles.stage->axes()[std::size_t(axis)].name;
    stageCommand([name](MotionStage& s) { s.stopJog(name); }, tr("stop jog %1").arg(QString::fromStdString(name)));
}

void DevicePanel::showEvent(QShowEvent* event) {
    QWidget::showEvent(event);
    m_timer->start();
    poll();
}

void DevicePanel::hideEvent(QHideEvent* event) {
    QWidget::hideEvent(event);
    m_timer->stop();
}

void DevicePanel::poll() {
    const std::uint64_t generation = m_generation;
    if (m_handles.stage && !m_stagePollBusy) {
        m_stagePollBusy = true;
        std::shared_ptr<MotionStage> stage = m_handles.stage;
        m_stageLane->post([this, stage, generation] {
            auto st = std::make_shared<StageStatus>(stage->status());
            deliver(generation, [this, st] {
                m_stagePollBusy = false;
                const bool wasConnected = m_stageStatus.connected;
                m_stageStatus = *st;
                m_stage->setStatus(*st);
                QString text = st->connected ? tr("connected") : tr("not connected");
                if (!st->commError.empty()) text += tr(": %1").arg(QString::fromStdString(st->commError));
                m_stageLabel->setText(text);
                m_stageLabel->setStyleSheet(st->connected && st->commError.empty() ? QString() : QStringLiteral("color: #c00000;"));
                if (wasConnected != st->connected) updateEnabled();
                emit stageStatusUpdated();
            });
        });
    }
    const qint64 now = m_clock.elapsed();
    for (std::size_t i = 0; i < m_sensors.size(); ++i) {
        SensorUi& ui = *m_sensors[i];
        if (ui.pollBusy) continue;
        ui.pollBusy = true;
        const bool wantImage = now - ui.lastImageMs >= m_imageIntervalMs;
        if (wantImage) ui.lastImageMs = now;
        const bool takeProfiles = !m_sessionOwns;
        std::shared_ptr<LineSensor> s = m_handles.sensors[i];
        m_sensorLanes[i]->post([this, s, i, wantImage, takeProfiles, generation] {
            auto r = std::make_shared<SensorPoll>();
            r->status = s->status();
            if (takeProfiles)
                while (auto p = s->tryPopProfile()) r->profile = std::move(*p);
            if (wantImage) {
                try {
                    r->image = s->cameraImage();
                } catch (const std::exception& e) {
                    r->imageError = QString::fromStdString(e.what());
                }
            }
            deliver(generation, [this, r, i] { applySensorPoll(int(i), std::move(*r)); });
        });
    }
}

void DevicePanel::applySensorPoll(int index, SensorPoll&& r) {
    if (index >= sensorCount()) return;
    SensorUi& ui = *m_sensors[std::size_t(index)];
    ui.pollBusy = false;
    const qint64 now = m_clock.elapsed();
    const bool running = r.status.state == SensorState::Running;
    if (running && ui.lastFramesMs >= 0 && r.status.framesCaptured >= ui.lastFrames && now > ui.lastFramesMs) {
        const double rate = double(r.status.framesCaptured - ui.lastFrames) * 1000.0 / double(now - ui.lastFramesMs);
        ui.framesPerS = ui.framesPerS > 0.0 ? 0.7 * ui.framesPerS + 0.3 * rate : rate;  // smoothed
    } else if (!running) {
        ui.framesPerS = 0.0;
    }
    ui.lastFrames = r.status.framesCaptured;
    ui.lastFramesMs = now;
    if (r.image) ui.camera->setImage(*r.image);
    // The plot shows the newest streamed profile; without streaming (or while the session takes
    // the profiles) the profile of the camera image.
    if (r.profile) {
        ui.plot->setProfile(*r.profile);
        ui.pointsPerLine = r.profile->size();
    } else if (r.image && (!running || m_sessionOwns)) {
        ui.plot->setProfile(r.image->profile);
        ui.pointsPerLine = r.image->profile.size();
    }
    QString text = QString::fromLatin1(sensorStateName(r.status.state));
    if (running) text += tr(", %1 frames/s").arg(ui.framesPerS, 0, 'f', 1);
    text += tr(", %1 points/line, %2 frames, %3 dropped").arg(ui.pointsPerLine).arg(r.status.framesCaptured).arg(r.status.framesDropped);
    if (!running && !r.status.message.empty()) text += QStringLiteral(" (%1)").arg(QString::fromStdString(r.status.message));
    if (!r.imageError.isEmpty()) text += tr("; camera image: %1").arg(r.imageError);
    if (m_sessionOwns) text += tr(" [scan owns the device]");
    ui.status->setText(text);
    ui.status->setStyleSheet(r.status.state == SensorState::Faulted || !r.imageError.isEmpty() ? QStringLiteral("color: #c00000;")
                                                                                               : QString());
    emit sensorUpdated(index);
}

void DevicePanel::chooseDevices() {
    if (m_sessionOwns) {
        showError(tr("A scan owns the devices; stop it first."));
        return;
    }
    DeviceChooserDialog dialog(m_service.validate, this);
    dialog.setCurrentChoice(m_choice);
    if (dialog.exec() != QDialog::Accepted) return;
    const QString choice = dialog.selectedChoice();
    if (choice == m_choice && !m_handles.empty()) return;
    m_choice = choice;
    stopSensors();
    setDevices(DeviceHandles());
    showError(QString());
    openChoice(m_choice);
}

}  // namespace qs::ui
