// The Devices panel on the simulated devices (a Modbus TCP stage simulator + a simulated line
// sensor looking at the r = 50 mm sphere): the tests press the real buttons with QTest and wait
// on the event loop with deadlines for the polled status to show the expected values.
#include "UiTestSupport.h"

#include "app/gui/DeviceWiring.h"
#include "app/wiring/DeviceSet.h"
#include "core/device/SensorGeometry.h"
#include "hardware/sensorsim/SimSensorConfig.h"
#include "ui/devices/CameraImageWidget.h"
#include "ui/devices/DeviceChooserDialog.h"
#include "ui/devices/DevicePanel.h"
#include "ui/devices/ProfilePlotWidget.h"
#include "ui/devices/StageControlsWidget.h"
#include "ui/widgets/ScanControls.h"
#include "ui/windows/MainWindow.h"

#include <QFile>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QTemporaryDir>
#include <QtTest/QTest>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <thread>

namespace qs {
namespace {

constexpr int kDeadlineMs = 20000;
constexpr double kSphereRadiusMm = 50.0;

// Pixels of the grey camera image brighter than `level` (the stripe peaks at ~220, the
// ambient light of the simulator stays below ~60).
int brightPixels(const QImage& image, int level) {
    int n = 0;
    for (int y = 0; y < image.height(); ++y) {
        const uchar* row = image.constScanLine(y);
        for (int x = 0; x < image.width(); ++x) n += row[x] > level;
    }
    return n;
}

class DevicePanelTest : public ::testing::Test {
protected:
    void SetUp() override {
        app::SimulatedBackendParams p;
        p.sensors = 1;
        p.noiseMm = 0.0;
        params = p;
        set = app::DeviceSet::simulated(p);
        panel = std::make_unique<ui::DevicePanel>();
        panel->setService(app::deviceService(p));
        panel->setDevices(app::deviceHandles(set));
        panel->resize(1000, 760);
        panel->show();
    }
    void TearDown() override {
        panel.reset();
        set.reset();
    }
    void connectAndWait() {
        QTest::mouseClick(panel->connectButton(), Qt::LeftButton);
        ASSERT_TRUE(test::waitUntil([&] { return panel->stageStatus().connected; }, kDeadlineMs)) << "stage status";
        ASSERT_TRUE(test::waitUntil([&] { return panel->sensorStatusLabel(0)->text().startsWith("running"); }, kDeadlineMs))
            << panel->sensorStatusLabel(0)->text().toStdString();
    }
    ui::StageControlsWidget& stage() { return *panel->stageControls(); }
    bool waitText(QLabel* label, const QString& text) {
        return test::waitUntil([&] { return label->text() == text; }, kDeadlineMs);
    }

    app::SimulatedBackendParams params;
    std::shared_ptr<app::DeviceSet> set;
    std::unique_ptr<ui::DevicePanel> panel;
};

TEST_F(DevicePanelTest, JogByStepsMovesTheStageAndTheLabelShowsIt) {
    connectAndWait();
    stage().setStepSize(2.5);
    QPushButton* plusX = stage().jogButton(0, +1);
    ASSERT_NE(plusX, nullptr);
    ASSERT_TRUE(test::waitUntil([&] { return plusX->isEnabled(); }, kDeadlineMs));
    QTest::mouseClick(plusX, Qt::LeftButton);
    EXPECT_TRUE(waitText(stage().positionLabel(0), "2.500 mm")) << stage().positionLabel(0)->text().toStdString();
    QTest::mouseClick(plusX, Qt::LeftButton);
    EXPECT_TRUE(waitText(stage().positionLabel(0), "5.000 mm")) << stage().positionLabel(0)->text().toStdString();
    // Y down by 1.25 mm, the rotary axis by 10 degrees.
    stage().setStepSize(1.25);
    QTest::mouseClick(stage().jogButton(1, -1), Qt::LeftButton);
    EXPECT_TRUE(waitText(stage().positionLabel(1), "-1.250 mm")) << stage().positionLabel(1)->text().toStdString();
    stage().setStepSize(10.0);
    QTest::mouseClick(stage().jogButton(2, +1), Qt::LeftButton);
    EXPECT_TRUE(waitText(stage().positionLabel(2), "10.000 deg")) << stage().positionLabel(2)->text().toStdString();
    EXPECT_NEAR(panel->stageStatus().axes[0].position, 5.0, 0.002);
    EXPECT_TRUE(panel->lastError().isEmpty()) << panel->lastError().toStdString();

    // A step beyond the soft limit (+-400 mm) is refused before anything is sent, and says so.
    stage().setStepSize(100.0);
    for (int i = 0; i < 4; ++i) {
        QTest::mouseClick(plusX, Qt::LeftButton);
        ASSERT_TRUE(test::waitUntil([&] { return !panel->stageStatus().axes[0].moving && panel->stageStatus().axes[0].position > 4.9 + 100 * i; },
                                    kDeadlineMs));
    }
    ASSERT_TRUE(waitText(stage().positionLabel(0), "305.000 mm"));
    QTest::mouseClick(plusX, Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return !panel->lastError().isEmpty(); }, kDeadlineMs));
    EXPECT_TRUE(panel->lastError().contains("X")) << panel->lastError().toStdString();
    EXPECT_TRUE(panel->lastError().contains("400")) << panel->lastError().toStdString();
    EXPECT_EQ(stage().positionLabel(0)->text(), "305.000 mm");
}

TEST_F(DevicePanelTest, HoldToJogMovesWhilePressedAndStopsOnRelease) {
    connectAndWait();
    auto* hold = stage().findChild<QPushButton*>("holdPlus_Y");
    ASSERT_NE(hold, nullptr);
    ASSERT_TRUE(test::waitUntil([&] { return hold->isEnabled(); }, kDeadlineMs));
    QTest::mousePress(hold, Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return panel->stageStatus().axes[1].position > 5.0; }, kDeadlineMs));
    QTest::mouseRelease(hold, Qt::LeftButton);
    // A decelerating stop well before the soft limit (+400 mm); then the axis stands still.
    ASSERT_TRUE(test::waitUntil([&] { return !panel->stageStatus().axes[1].moving; }, kDeadlineMs));
    const double stopped = panel->stageStatus().axes[1].position;
    EXPECT_GT(stopped, 5.0);
    EXPECT_LT(stopped, 400.0);
    const std::uint64_t generation = panel->stageStatus().generation;
    ASSERT_TRUE(test::waitUntil([&] { return panel->stageStatus().generation > generation + 2; }, kDeadlineMs));
    EXPECT_DOUBLE_EQ(panel->stageStatus().axes[1].position, stopped);
    EXPECT_TRUE(panel->lastError().isEmpty()) << panel->lastError().toStdString();
}

// The simulated stage (generic profile) has a velocity mode: holding >> jogs Y at its default
// speed (200 mm/s) for longer than the 300 ms keep-alive would allow without re-sends (60 mm),
// and releasing stops it decelerating (200^2 / (2 * 10000) = 2 mm) well before the limit.
TEST_F(DevicePanelTest, HoldToJogIsAVelocityJogKeptAliveWhileHeld) {
    connectAndWait();
    const JogCapability cap = panel->devices().stage->jogCapability();
    ASSERT_TRUE(cap.velocityMode);
    EXPECT_DOUBLE_EQ(cap.keepAliveTimeoutS, 0.3);
    auto* hold = stage().findChild<QPushButton*>("holdPlus_Y");
    ASSERT_NE(hold, nullptr);
    ASSERT_TRUE(test::waitUntil([&] { return hold->isEnabled(); }, kDeadlineMs));
    QTest::mousePress(hold, Qt::LeftButton);
    // Three keep-alive periods' travel while the button is held: the panel re-sends the jog.
    ASSERT_TRUE(test::waitUntil([&] { return panel->stageStatus().axes[1].position > 180.0; }, kDeadlineMs))
        << panel->stageStatus().axes[1].position;
    EXPECT_TRUE(panel->stageStatus().axes[1].moving);
    QTest::mouseRelease(hold, Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return !panel->stageStatus().axes[1].moving; }, kDeadlineMs));
    const double stopped = panel->stageStatus().axes[1].position;
    EXPECT_GT(stopped, 180.0);
    EXPECT_LT(stopped, 400.0);
    const std::uint64_t generation = panel->stageStatus().generation;
    ASSERT_TRUE(test::waitUntil([&] { return panel->stageStatus().generation > generation + 2; }, kDeadlineMs));
    EXPECT_DOUBLE_EQ(panel->stageStatus().axes[1].position, stopped);
    EXPECT_EQ(panel->stageStatus().axes[1].alarmCode, 0u);
    EXPECT_TRUE(panel->lastError().isEmpty()) << panel->lastError().toStdString();
}

// A GUI that freezes while a jog button is held sends no keep-alive: the drive stops the axis
// by itself within the keep-alive time (v * 0.3 s = 60 mm of travel + 2 mm of ramp), never at
// the soft limit. The "freeze" is this thread not processing events while it watches the stage.
TEST_F(DevicePanelTest, AFrozenGuiDoesNotLeaveAJogRunning) {
    connectAndWait();
    auto* hold = stage().findChild<QPushButton*>("holdMinus_X");
    ASSERT_NE(hold, nullptr);
    ASSERT_TRUE(test::waitUntil([&] { return hold->isEnabled(); }, kDeadlineMs));
    std::shared_ptr<MotionStage> s = panel->devices().stage;
    QTest::mousePress(hold, Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return s->status().axes[0].moving; }, kDeadlineMs));
    const double atFreeze = s->status().axes[0].position;
    // Frozen: no events, no timers. status() is the stage's own cached poll (no GUI involved).
    QElapsedTimer frozen;
    frozen.start();
    while (s->status().axes[0].moving && frozen.elapsed() < kDeadlineMs) std::this_thread::yield();
    ASSERT_FALSE(s->status().axes[0].moving) << "the jog went on without keep-alive";
    const double stopped = s->status().axes[0].position;
    std::printf("[ info ] frozen at %.3f mm, the drive stopped the jog at %.3f mm\n", atFreeze, stopped);
    EXPECT_LT(stopped, atFreeze);
    EXPECT_GT(stopped, atFreeze - 80.0);  // at most one keep-alive period of travel + ramp + poll lag
    EXPECT_GT(stopped, -400.0);
    EXPECT_EQ(s->status().axes[0].alarmCode, 0u);
    QTest::mouseRelease(hold, Qt::LeftButton);  // thawed: the release stops nothing more
    ASSERT_TRUE(test::waitUntil([&] { return panel->stageStatus().generation > 0 && !panel->stageStatus().axes[0].moving; },
                                kDeadlineMs));
    EXPECT_TRUE(panel->lastError().isEmpty()) << panel->lastError().toStdString();
}

TEST_F(DevicePanelTest, HomeSetsHomedAndZero) {
    connectAndWait();
    auto* homedX = stage().findChild<QLabel*>("homed_X");
    ASSERT_NE(homedX, nullptr);
    EXPECT_TRUE(waitText(homedX, "no"));
    stage().setStepSize(3.0);
    QTest::mouseClick(stage().jogButton(0, +1), Qt::LeftButton);
    ASSERT_TRUE(waitText(stage().positionLabel(0), "3.000 mm"));
    QTest::mouseClick(stage().homeButton(), Qt::LeftButton);
    for (const char* axis : {"X", "Y", "A"})
        EXPECT_TRUE(waitText(stage().findChild<QLabel*>(QStringLiteral("homed_%1").arg(axis)), "yes")) << axis;
    EXPECT_TRUE(waitText(stage().positionLabel(0), "0.000 mm")) << stage().positionLabel(0)->text().toStdString();
    EXPECT_TRUE(waitText(stage().findChild<QLabel*>("fault_X"), "none"));
}

TEST_F(DevicePanelTest, LaserToggleShowsAndHidesTheStripeInTheCameraImage) {
    connectAndWait();
    ui::CameraImageWidget* cam = panel->cameraView(0);
    ASSERT_NE(cam, nullptr);
    // Laser off (the simulator starts with the output off): no stripe, no line.
    ASSERT_TRUE(test::waitUntil([&] { return !cam->image().isNull(); }, kDeadlineMs));
    EXPECT_EQ(brightPixels(cam->image(), 150), 0);
    EXPECT_EQ(cam->linePointCount(), 0);
    QTest::mouseClick(stage().laserButton(), Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return brightPixels(cam->image(), 150) > 200; }, kDeadlineMs))
        << brightPixels(cam->image(), 150);
    // The stripe crosses the sphere: one line point per image column where it is seen.
    std::printf("[ info ] laser on: %d pixels > 150, %d line points\n", brightPixels(cam->image(), 150), cam->linePointCount());
    EXPECT_GT(cam->linePointCount(), 200);
    const QImage shot = panel->grab().toImage();
    EXPECT_TRUE(shot.save(test::artefactDir() + "/device_panel.png"));
    QTest::mouseClick(stage().laserButton(), Qt::LeftButton);
    EXPECT_TRUE(test::waitUntil([&] { return brightPixels(cam->image(), 150) == 0 && cam->linePointCount() == 0; }, kDeadlineMs));
}

TEST_F(DevicePanelTest, ProfilePlotShowsTheStreamedProfileOnTheSphere) {
    connectAndWait();
    ui::ProfilePlotWidget* plot = panel->profilePlot(0);
    ASSERT_TRUE(test::waitUntil([&] { return plot->pointCount() > 0; }, kDeadlineMs));
    const LineProfile profile = plot->profile();
    EXPECT_EQ(plot->pointCount(), int(profile.size()));
    // 2048 rays over the +-25 deg fan; at the stage origin the laser plane cuts the sphere in a
    // circle of radius 50 mm seen from 250 mm: about 2048 * 2 atan(50 / 250) / 50 deg = 919 rays
    // hit it (fewer where the surface turns away from the camera).
    EXPECT_GT(plot->pointCount(), 600);
    EXPECT_LE(plot->pointCount(), 2048);
    EXPECT_TRUE(panel->sensorStatusLabel(0)->text().contains(QStringLiteral("%1 points/line").arg(plot->pointCount())))
        << panel->sensorStatusLabel(0)->text().toStdString();
    // Every plotted point lies on the sphere (noise off): map it into the stage frame.
    const SessionDevices d = set->devices();
    const SensorGeometry g = d.sensors[0]->geometry();
    StagePose pose;  // the stage has not moved
    const Scanline line = toScanline(profile, g, d.kinematics, pose);
    double worst = 0.0;
    for (const auto& p : line.points) worst = std::max(worst, std::fabs(p.cast<double>().norm() - kSphereRadiusMm));
    EXPECT_LT(worst, 0.05) << "mm off the sphere";
}

TEST_F(DevicePanelTest, StoppedStageSimulatorShowsTheCommunicationError) {
    connectAndWait();
    ASSERT_TRUE(stage().jogButton(0, +1)->isEnabled());
    set->simulatedBackend()->stopStageSimulator();
    ASSERT_TRUE(test::waitUntil([&] { return !panel->stageStatus().commError.empty(); }, kDeadlineMs));
    const QString text = panel->stageStatusLabel()->text();
    EXPECT_TRUE(text.contains(QString::fromStdString(panel->stageStatus().commError))) << text.toStdString();
    EXPECT_FALSE(panel->stageStatus().commError.empty());
    std::printf("[ info ] stage error shown: %s\n", text.toStdString().c_str());
    // Once the link is reported down, the jog controls are disabled.
    EXPECT_TRUE(test::waitUntil([&] { return panel->stageStatus().connected || !stage().jogButton(0, +1)->isEnabled(); }, kDeadlineMs));
}

TEST_F(DevicePanelTest, WhileASessionOwnsTheDevicesThePanelIsReadOnly) {
    connectAndWait();
    ASSERT_TRUE(test::waitUntil([&] { return stage().jogButton(0, +1)->isEnabled(); }, kDeadlineMs));
    panel->setSessionOwnsDevices(true);
    EXPECT_FALSE(stage().jogButton(0, +1)->isEnabled());
    EXPECT_FALSE(stage().homeButton()->isEnabled());
    EXPECT_FALSE(stage().laserButton()->isEnabled());
    EXPECT_FALSE(panel->disconnectButton()->isEnabled());
    // Status keeps updating read-only.
    const int before = panel->sensorStatusLabel(0)->text().size();
    EXPECT_TRUE(test::waitUntil([&] { return panel->sensorStatusLabel(0)->text().contains("scan owns"); }, kDeadlineMs)) << before;
    panel->setSessionOwnsDevices(false);
    EXPECT_TRUE(stage().jogButton(0, +1)->isEnabled());
}

TEST_F(DevicePanelTest, DisconnectReleasesAndConnectReopensTheSimulatedDevices) {
    connectAndWait();
    QTest::mouseClick(panel->disconnectButton(), Qt::LeftButton);
    EXPECT_TRUE(panel->devices().empty());
    EXPECT_EQ(panel->sensorCount(), 0);
    set.reset();  // the panel released its reference on a worker
    QTest::mouseClick(panel->connectButton(), Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return !panel->devices().empty(); }, kDeadlineMs)) << panel->lastError().toStdString();
    EXPECT_TRUE(panel->devices().simulated);
    ASSERT_TRUE(test::waitUntil([&] { return panel->sensorCount() == 1 && panel->sensorStatusLabel(0)->text().startsWith("running"); },
                                kDeadlineMs));
}

TEST_F(DevicePanelTest, InvalidDeviceConfigurationShowsFileKeyAndReason) {
    QTemporaryDir dir;
    const QString path = dir.filePath("DEVICES.json");
    {
        QFile f(path);
        ASSERT_TRUE(f.open(QIODevice::WriteOnly));
        f.write(R"({"format": "quadscan devices", "version": 1, "stage": {"config": "stage.json"}, "sensors": []})");
    }
    // The chooser validates on a worker and shows DeviceConfig's message.
    QSettings().remove("devices/configs");
    {
        ui::DeviceChooserDialog dialog(app::deviceService(params).validate);
        dialog.show();
        dialog.addConfig(path);
        ASSERT_TRUE(test::waitUntil([&] { return !dialog.validating(); }, kDeadlineMs));
        const QString text = dialog.validationText();
        EXPECT_TRUE(text.contains(path)) << text.toStdString();
        EXPECT_TRUE(text.contains("sensors")) << text.toStdString();
        EXPECT_EQ(dialog.selectedChoice(), path);
        EXPECT_EQ(ui::DeviceChooserDialog::savedConfigs(), QStringList{path});
        EXPECT_TRUE(dialog.grab().toImage().save(test::artefactDir() + "/device_chooser.png"));
    }
    QSettings().remove("devices/configs");
    // Opening it from the panel fails with the same message, and nothing crashes.
    QTest::mouseClick(panel->disconnectButton(), Qt::LeftButton);
    panel->setChoice(path);
    QTest::mouseClick(panel->connectButton(), Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return !panel->lastError().isEmpty(); }, kDeadlineMs));
    EXPECT_TRUE(panel->lastError().contains(path)) << panel->lastError().toStdString();
    EXPECT_TRUE(panel->lastError().contains("sensors")) << panel->lastError().toStdString();
    EXPECT_TRUE(panel->devices().empty());
    EXPECT_TRUE(panel->connectButton()->isEnabled());
}

// A valid real configuration on this machine (no stage at the address, no USB bus): it opens,
// then the stage reports its connection error and the camera "no camera found"; nothing crashes.
TEST_F(DevicePanelTest, RealDevicesThatCannotConnectShowTheirErrors) {
    QTemporaryDir dir;
    hw::SimSensorConfig::standard(0).nominal().save(dir.filePath("sensor0.json").toStdString());
    auto write = [&](const char* name, const char* text) {
        QFile f(dir.filePath(name));
        ASSERT_TRUE(f.open(QIODevice::WriteOnly));
        f.write(text);
    };
    write("stage.json", R"({"transport": {"kind": "tcp", "host": "127.0.0.1", "port": 1}, "profile": "generic.json",
                            "axes": [{"name": "X", "softMin": -100, "softMax": 100, "slave": 1}]})");
    write("DEVICES.json", R"({"format": "quadscan devices", "version": 1, "stage": {"config": "stage.json"},
                              "sensors": [{"kind": "uvc", "vendor_id": 1133, "product_id": 2085, "calibration": "sensor0.json"}]})");
    QTest::mouseClick(panel->disconnectButton(), Qt::LeftButton);
    panel->setChoice(dir.filePath("DEVICES.json"));
    QTest::mouseClick(panel->connectButton(), Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return !panel->devices().empty(); }, kDeadlineMs)) << panel->lastError().toStdString();
    EXPECT_FALSE(panel->devices().simulated);
    ASSERT_TRUE(test::waitUntil([&] { return panel->lastError().contains("Sensor 0"); }, kDeadlineMs)) << panel->lastError().toStdString();
    std::printf("[ info ] camera error shown: %s\n", panel->lastError().toStdString().c_str());
    ASSERT_TRUE(test::waitUntil([&] { return !panel->stageStatus().commError.empty(); }, kDeadlineMs));
    std::printf("[ info ] stage error shown: %s\n", panel->stageStatusLabel()->text().toStdString().c_str());
    EXPECT_FALSE(panel->stageStatus().connected);
    EXPECT_FALSE(stage().jogButton(0, +1)->isEnabled());
    QTest::mouseClick(panel->disconnectButton(), Qt::LeftButton);
    EXPECT_TRUE(panel->devices().empty());
}

// The panel and a scan share one device set: while the session scans, the panel is read-only
// and takes no profiles; afterwards it is interactive again and restarts the sensor.
TEST(DevicePanelSession, AScanOwnsTheDevicesAndHandsThemBack) {
    app::SimulatedBackendParams p;
    p.sensors = 1;
    p.noiseMm = 0.0;
    const app::CurrentDevices devices(app::DeviceSet::simulated(p));
    QTemporaryDir root;
    const QString dir = root.path();
    ui::MainWindow window(
        [devices, dir]() {
            SessionParams sp;
            sp.outputDir = (dir + "/session").toStdString();
            ScanPlan plan = devices->defaultPlan();
            plan.passes[0].endMm = plan.passes[0].startMm + 4.0;  // 9 lines: a short scan
            return std::make_unique<ScanSession>(plan, devices->devices(), sp);
        },
        QStringLiteral("test devices"));
    app::wireDevices(window, devices);
    window.resize(1260, 960);
    window.show();
    ui::DevicePanel* panel = window.devicePanel();
    auto* dock = qobject_cast<QDockWidget*>(panel->parentWidget());
    ASSERT_NE(dock, nullptr);
    dock->show();
    dock->raise();
    ASSERT_EQ(panel->devices().owner, devices.get());
    panel->connectDevices();
    ASSERT_TRUE(test::waitUntil([&] { return panel->sensorCount() == 1 && panel->sensorStatusLabel(0)->text().startsWith("running"); },
                                kDeadlineMs));
    ASSERT_TRUE(test::waitUntil([&] { return panel->stageControls()->jogButton(0, 1)->isEnabled(); }, kDeadlineMs));

    window.controller()->start();
    EXPECT_TRUE(panel->sessionOwnsDevices());
    EXPECT_FALSE(panel->stageControls()->jogButton(0, 1)->isEnabled());
    EXPECT_FALSE(panel->stageControls()->homeButton()->isEnabled());
    EXPECT_FALSE(panel->connectButton()->isEnabled());
    ASSERT_TRUE(test::waitUntil(
        [&] {
            const SessionState s = window.controller()->state();
            return s == SessionState::Completed || s == SessionState::Faulted || s == SessionState::Aborted;
        },
        180000));
    ASSERT_EQ(window.controller()->state(), SessionState::Completed)
        << (window.controller()->transitions().empty() ? std::string() : window.controller()->transitions().back().reason);
    EXPECT_FALSE(panel->sessionOwnsDevices());
    EXPECT_TRUE(test::waitUntil([&] { return panel->stageControls()->jogButton(0, 1)->isEnabled(); }, kDeadlineMs));
    EXPECT_TRUE(test::waitUntil([&] { return panel->sensorStatusLabel(0)->text().startsWith("running"); }, kDeadlineMs))
        << panel->sensorStatusLabel(0)->text().toStdString();
    ASSERT_FALSE(window.controller()->session()->meshes().empty());
}

// Connect pressed right before Start (issue 7, devices): the session must neither scan a
// half-open set nor share a sensor with the panel's Connect. Start waits for the hand-over
// (open finished, the panel's lanes drained, its sensors stopped) and then scans to completion;
// afterwards the panel is connected, interactive and streaming again on the same set.
class DevicePanelConnectThenStart : public ::testing::Test {
protected:
    void SetUp() override {
        app::SimulatedBackendParams p;
        p.sensors = 1;
        p.noiseMm = 0.0;
        devices.emplace(app::DeviceSet::simulated(p));
        const app::CurrentDevices d = *devices;
        const QString dir = root.path();
        window = std::make_unique<ui::MainWindow>(
            [d, dir]() {
                SessionParams sp;
                sp.outputDir = (dir + "/session").toStdString();
                ScanPlan plan = d->defaultPlan();
                plan.passes[0].endMm = plan.passes[0].startMm + 4.0;  // 9 lines: a short scan
                return std::make_unique<ScanSession>(plan, d->devices(), sp);
            },
            QStringLiteral("test devices"));
        app::wireDevices(*window, d);
        window->resize(1260, 960);
        window->show();
        panel = window->devicePanel();
        auto* dock = qobject_cast<QDockWidget*>(panel->parentWidget());
        ASSERT_NE(dock, nullptr);
        dock->show();
        dock->raise();
    }
    void TearDown() override {
        window.reset();
        devices.reset();
    }
    bool finished() const {
        const SessionState s = window->controller()->state();
        return s == SessionState::Completed || s == SessionState::Faulted || s == SessionState::Aborted;
    }
    // Clicks Connect and Start back to back (no event processing in between), then checks the
    // scan and the panel.
    void clickConnectThenStartAndCheck() {
        QPushButton* start = window->controls()->startButton();
        ASSERT_TRUE(start->isEnabled());
        ASSERT_TRUE(panel->connectButton()->isEnabled());
        QTest::mouseClick(panel->connectButton(), Qt::LeftButton);
        QTest::mouseClick(start, Qt::LeftButton);
        // The panel is read-only from the click on, whether or not the hand-over is done.
        EXPECT_TRUE(panel->sessionOwnsDevices());
        EXPECT_FALSE(panel->connectButton()->isEnabled());
        EXPECT_FALSE(panel->stageControls()->homeButton()->isEnabled());
        std::printf("[ info ] after the clicks: start %s\n", window->controller()->waitingForDevices() ? "waits for the devices" : "ran at once");
        ASSERT_TRUE(test::waitUntil([&] { return finished(); }, 180000))
            << "state " << int(window->controller()->state()) << ", waiting " << window->controller()->waitingForDevices()
            << ", panel: " << panel->lastError().toStdString();
        ASSERT_EQ(window->controller()->state(), SessionState::Completed)
            << (window->controller()->transitions().empty() ? std::string() : window->controller()->transitions().back().reason);
        EXPECT_FALSE(window->controller()->waitingForDevices());
        ASSERT_NE(window->controller()->session(), nullptr);
        EXPECT_FALSE(window->controller()->session()->meshes().empty());
        // The scan ran on the set the panel opened, and the panel has it back.
        EXPECT_FALSE(panel->sessionOwnsDevices());
        EXPECT_FALSE(panel->handOverPending());
        EXPECT_TRUE(panel->isConnected());
        ASSERT_FALSE(panel->devices().empty());
        EXPECT_EQ(panel->devices().owner, devices->get());
        EXPECT_TRUE(test::waitUntil([&] { return panel->stageControls()->jogButton(0, 1)->isEnabled(); }, kDeadlineMs));
        EXPECT_TRUE(test::waitUntil([&] { return panel->sensorStatusLabel(0)->text().startsWith("running"); }, kDeadlineMs))
            << panel->sensorStatusLabel(0)->text().toStdString();
        EXPECT_TRUE(panel->lastError().isEmpty()) << panel->lastError().toStdString();
        EXPECT_FALSE(panel->connectButton()->isEnabled());  // connected: Disconnect is the way out
        EXPECT_TRUE(panel->disconnectButton()->isEnabled());
    }

    QTemporaryDir root;
    std::optional<app::CurrentDevices> devices;
    std::unique_ptr<ui::MainWindow> window;
    ui::DevicePanel* panel = nullptr;
};

// The set is still being opened (after a Disconnect) when Start arrives.
TEST_F(DevicePanelConnectThenStart, WhileTheSetIsOpeningStartWaitsAndScans) {
    QTest::mouseClick(panel->disconnectButton(), Qt::LeftButton);
    ASSERT_TRUE(panel->devices().empty());
    ASSERT_EQ(devices->get(), nullptr);
    clickConnectThenStartAndCheck();
}

// The set is open but idle: Connect's sensor start is still queued when Start arrives.
TEST_F(DevicePanelConnectThenStart, WhileTheSensorsAreStartingStartWaitsAndScans) {
    ASSERT_FALSE(panel->devices().empty());
    ASSERT_FALSE(panel->isConnected());
    clickConnectThenStartAndCheck();
}

// Stop while the start waits for the devices cancels it: no session, the panel is released.
TEST_F(DevicePanelConnectThenStart, StopCancelsAStartWaitingForTheDevices) {
    QTest::mouseClick(panel->disconnectButton(), Qt::LeftButton);
    QTest::mouseClick(panel->connectButton(), Qt::LeftButton);
    window->controller()->start();
    ASSERT_TRUE(window->controller()->waitingForDevices());  // the open runs on a worker
    window->controller()->stop();
    EXPECT_FALSE(window->controller()->waitingForDevices());
    EXPECT_FALSE(window->controller()->hasSession());
    EXPECT_FALSE(panel->sessionOwnsDevices());
    ASSERT_TRUE(test::waitUntil([&] { return !panel->devices().empty() && panel->sensorCount() == 1 &&
                                             panel->sensorStatusLabel(0)->text().startsWith("running"); },
                                kDeadlineMs));
    EXPECT_FALSE(window->controller()->hasSession());
    EXPECT_TRUE(panel->isConnected());
}

}  // namespace
}  // namespace qs
