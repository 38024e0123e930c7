#pragma once
/// \file DevicePanel.h
/// The Devices panel: choose, connect and disconnect the devices; each device's status and
/// last error (stage: per-axis position, homed, moving, fault; sensors: state, frame rate,
/// points per line, drops, errors); jog, home, stop and the laser output; per sensor the live
/// camera image with the extracted line and the current profile as a 2D plot.
///
/// Threading: the GUI thread never waits on a device. Every device call (status reads, moves,
/// sensor start/stop, camera images, opening a device set) runs on a DeviceLane of that device
/// and the result comes back as a queued call. Status is polled while the panel is visible at
/// a bounded rate (default 10 Hz, at most one poll in flight per device; camera images 5 Hz).
///
/// Hold-to-jog: pressing << / >> starts MotionStage::jogVelocity at the axis' defaultSpeed;
/// with a velocity mode (JogCapability) the panel re-sends it every keepAliveTimeoutS / 3 from
/// a GUI-thread timer while the button is held, so a frozen GUI stops keeping the jog alive and
/// the drive stops the axis; release sends stopJog. Without a velocity mode the jog is a move to
/// the soft limit and release stops it.
///
/// Ownership: outside a scan the panel uses the devices ("idle-connected": sensors streaming
/// after Connect, the panel takes their profiles). The panel implements the session's
/// DeviceHandover: when a scan asks for the devices the panel at once stops using them (no jog,
/// home, laser, connect; polls take no profiles), waits for a Connect still opening the set, lets
/// the device lanes finish their queued jobs (a sensor start of Connect, a poll, a jog), stops its
/// sensors (the session starts them itself) and only then grants them, so Start right after
/// Connect scans on the opened set and no sensor has two owners. Until the release the panel
/// only shows status and camera images; afterwards it restarts the sensors if it was connected.

#include "core/device/StageStatus.h"
#include "core/device/SensorStatus.h"
#include "ui/calibration/CalibrationService.h"
#include "ui/devices/DeviceService.h"

#include <QElapsedTimer>
#include <QWidget>

#include <memory>
#include <optional>
#include <vector>

class QLabel;
class QPushButton;
class QTabWidget;
class QTimer;

namespace qs::ui {

class CalibrationWizard;
class CameraImageWidget;
class DeviceLane;
class ProfilePlotWidget;
class SessionController;
class StageControlsWidget;

class DevicePanel : public QWidget {
    Q_OBJECT
public:
    /// `session` (optional): the panel follows its sessionStarted / sessionFinished signals.
    explicit DevicePanel(SessionController* session = nullptr, QWidget* parent = nullptr);
    /// Waits for the device lanes (at exit).
    ~DevicePanel() override;

    /// How devices are opened (the app wires DeviceSet). Without it only setDevices() works.
    void setService(DeviceService service);
    /// Makes the calibration service for "Calibrate..." (the app wires it to the current devices).
    void setCalibrationServiceFactory(std::function<CalibrationService()> factory);
    /// Opens the calibration wizard (non-modal, deleted on close); nullptr when calibration is not
    /// available (no factory, or a scan owns the devices: the reason is shown).
    CalibrationWizard* openCalibrationWizard();
    /// "sim" (simulatedChoice()) or a DEVICES.json path: what Connect opens.
    void setChoice(const QString& choice);
    QString choice() const { return m_choice; }
    /// Takes an opened device set (e.g. the app's start-up set); the previous one is released
    /// on a worker. Emits devicesChanged. Refused (errorReported) while a session owns them.
    void setDevices(DeviceHandles handles);
    const DeviceHandles& devices() const noexcept { return m_handles; }
    /// Whether the operator asked to be connected (sensors streaming outside scans).
    bool isConnected() const noexcept { return m_wantConnected; }
    bool sessionOwnsDevices() const noexcept { return m_sessionOwns; }
    /// true (read-only) / false (released: sensors restart if connected). Also ends a pending
    /// hand-over. Tests and the session's DeviceHandover use it.
    void setSessionOwnsDevices(bool owned);
    /// The session's DeviceHandover::acquire: read-only at once, `granted` when the devices are
    /// free for the session (or with the reason they are not, e.g. the open failed).
    void acquireForSession(std::function<void(const QString& refusal)> granted);
    /// true while an acquire waits (open in progress or device lanes finishing).
    bool handOverPending() const noexcept { return bool(m_pendingGrant); }
    void setPollIntervalMs(int ms);

    /// The last stage status received (empty before the first poll).
    const StageStatus& stageStatus() const noexcept { return m_stageStatus; }
    /// The last error shown ("" when none).
    QString lastError() const;

    StageControlsWidget* stageControls() const { return m_stage; }
    QLabel* stageStatusLabel() const { return m_stageLabel; }
    QLabel* errorLabel() const { return m_error; }
    QPushButton* connectButton() const { return m_connect; }
    QPushButton* disconnectButton() const { return m_disconnect; }
    int sensorCount() const { return int(m_sensors.size()); }
    CameraImageWidget* cameraView(int sensor) const;
    ProfilePlotWidget* profilePlot(int sensor) const;
    QLabel* sensorStatusLabel(int sensor) const;
    /// Modest: the dock it sits in must not widen the area it shares (content scrolls).
    QSize sizeHint() const override { return {300, 600}; }

public slots:
    /// Opens the chosen devices if none are open, then starts the sensors.
    void connectDevices();
    /// Stops the sensors and releases the device set (on a worker).
    void disconnectDevices();
    /// The "Devices > Choose..." dialog (saved DEVICES.json list, QSettings).
    void chooseDevices();
    /// "Devices > Calibrate...": openCalibrationWizard().
    void calibrate();

signals:
    /// The device set changed (opened, replaced or released): devices().owner is the new one.
    void devicesChanged();
    void errorReported(const QString& message);
    /// A stage / sensor poll result was applied (tests wait on these).
    void stageStatusUpdated();
    void sensorUpdated(int sensor);

protected:
    void showEvent(QShowEvent* event) override;
    void hideEvent(QHideEvent* event) override;

private:
    struct SensorUi;
    struct SensorPoll;
    void rebuild();
    void openChoice(const QString& choice);
    /// setDevices without the session check (the set a hand-over waited for).
    void replaceDevices(DeviceHandles handles);
    /// Barrier jobs on every device lane (sensors stopped), then grants the pending acquire.
    void handOver();
    void grant(std::uint64_t ticket, const QString& refusal);
    void startHoldJog(int axis, int direction);
    /// Timer: re-sends the running jog (at most one re-send in flight).
    void keepJogAlive();
    /// Stops the timer and, if a jog runs, sends stopJog for it (also while a session takes over).
    void endHoldJog();
    void startSensors();
    void stopSensors();
    void poll();
    void applySensorPoll(int index, SensorPoll&& poll);
    void updateEnabled();
    void showError(const QString& message);
    /// Runs `command` on the stage lane; errors come back to the error label.
    void stageCommand(std::function<void(MotionStage&)> command, const QString& what);
    /// Queues `fn` to the GUI thread if the result is still for the current device generation.
    void deliver(std::uint64_t generation, std::function<void()> fn);

    DeviceService m_service;
    std::function<CalibrationService()> m_calibrationFactory;
    QString m_choice;
    DeviceHandles m_handles;
    std::uint64_t m_generation = 0;
    bool m_wantConnected = false;
    bool m_sessionOwns = false;
    bool m_opening = false;
    std::function<void(const QString&)> m_pendingGrant;
    std::uint64_t m_handoverTicket = 0;
    bool m_stagePollBusy = false;
    StageStatus m_stageStatus;
    JogCapability m_jogCapability;
    QTimer* m_jogTimer = nullptr;
    int m_jogAxis = -1;          ///< axis of the held jog, -1 when none
    double m_jogVelocity = 0.0;  ///< axis units / s, signed
    bool m_jogResendBusy = false;

    std::unique_ptr<DeviceLane> m_openLane;
    std::unique_ptr<DeviceLane> m_stageLane;
    std::vector<std::unique_ptr<DeviceLane>> m_sensorLanes;
    std::vector<std::unique_ptr<SensorUi>> m_sensors;

    QTimer* m_timer = nullptr;
    QElapsedTimer m_clock;
    int m_imageIntervalMs = 200;
    QLabel* m_description = nullptr;
    QLabel* m_error = nullptr;
    QLabel* m_stageLabel = nullptr;
    QPushButton* m_connect = nullptr;
    QPushButton* m_disconnect = nullptr;
    QPushButton* m_choose = nullptr;
    StageControlsWidget* m_stage = nullptr;
    QTabWidget* m_sensorTabs = nullptr;
};

}  // namespace qs::ui
