// The calibration wizard on the simulated devices: camera intrinsics and laser plane from the
// real Ciclop images in tests/data, the stage steps on the simulated stage (the wizard's
// service moves it and tracks a chessboard on it in camera images the simulator renders with
// its true camera at the true stage pose: hw::observeBoardTarget). Every step is run by pressing its Run button and must pass its thresholds; the
// calibration file is saved and read back. With no files, the camera and laser steps capture
// their images from the simulated camera (rendered chessboards, hw::CalibrationTargetRenderer)
// and are judged against the simulator's truth too.
#include "UiTestSupport.h"

#include "app/gui/CalibrationWiring.h"
#include "app/wiring/DeviceSet.h"
#include "hardware/laser/SensorCalibration.h"
#include "hardware/sensorsim/SimSensorConfig.h"
#include "ui/calibration/CalibrationStepPage.h"
#include "ui/calibration/CalibrationWizard.h"

#include <QAbstractButton>
#include <QFile>
#include <QListWidget>
#include <QPushButton>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest/QTest>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

namespace qs {
namespace {

constexpr int kStepDeadlineMs = 180000;
const std::string kBoardDir = std::string(QS_TEST_DATA_DIR) + "/calibration/ciclop_chessboard/";
const std::string kPatternDir = std::string(QS_TEST_DATA_DIR) + "/laser_images/ciclop_pattern/";

ui::CalibrationInputs ciclopInputs() {
    ui::CalibrationInputs in;
    for (int i = 0; i < 16; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "frame%02d.jpg", i);
        in.boardImages.push_back(kBoardDir + name);
    }
    for (const char* s : {"", "-x"}) {
        in.laserOnImages.push_back(kPatternDir + "laser-0-255-255-8" + s + ".png");
        in.laserOffImages.push_back(kPatternDir + "laser-background-0-255-255-8" + s + ".png");
    }
    // The right laser of the portrait 960 x 1280 Ciclop images; its stripe runs vertically.
    in.roiX = 480;
    in.roiWidth = 480;
    in.roiHeight = 1280;
    in.stripePerRow = true;
    return in;
}

// Runs the current page's step with its Run button and waits for it.
const ui::CalibrationStepOutcome& runPage(ui::CalibrationWizard& wizard, ui::CalibrationStepKind kind) {
    ui::CalibrationStepPage* page = wizard.stepPage(kind);
    EXPECT_EQ(wizard.currentPage(), page);
    EXPECT_FALSE(page->isComplete()) << "Next is disabled before the step passed";
    QTest::mouseClick(page->runButton(), Qt::LeftButton);
    EXPECT_TRUE(test::waitUntil([&] { return page->running(); }, 1000) || page->outcome().ok);
    EXPECT_TRUE(test::waitUntil([&] { return !page->running(); }, kStepDeadlineMs));
    return page->outcome();
}

double figure(const ui::CalibrationStepOutcome& o, const std::string& name) {
    for (const auto& f : o.figures)
        if (f.name == name) return f.value;
    ADD_FAILURE() << "no figure " << name;
    return NAN;
}

TEST(CalibrationWizard, AllStepsPassOnTheSimulatorAndTheFileIsSaved) {
    app::SimulatedBackendParams p;
    p.sensors = 1;
    p.noiseMm = 0.0;
    auto devices = app::DeviceSet::simulated(p);
    ui::CalibrationService service = app::calibrationService(devices);
    service.defaults = ciclopInputs();
    ui::CalibrationWizard wizard(service);
    QTemporaryDir dir;
    const QString path = dir.filePath("sensor0.json");
    wizard.setSavePath(path);
    wizard.show();

    const auto& cam = runPage(wizard, ui::CalibrationStepKind::CameraIntrinsics);
    ASSERT_TRUE(cam.passed()) << cam.message;
    EXPECT_LT(figure(cam, "reprojection rms"), 0.5);
    EXPECT_LT(figure(cam, "worst view rms"), 1.0);
    EXPECT_GE(figure(cam, "views used"), 14.0);
    EXPECT_EQ(wizard.stepPage(ui::CalibrationStepKind::CameraIntrinsics)->figureTable()->item(0, 3)->text(), "PASS");
    wizard.next();

    const auto& laser = runPage(wizard, ui::CalibrationStepKind::LaserPlane);
    ASSERT_TRUE(laser.passed()) << laser.message;
    EXPECT_LT(figure(laser, "plane rms"), 0.25);
    EXPECT_GT(figure(laser, "inliers"), 500.0);
    EXPECT_TRUE(wizard.grab().toImage().save(test::artefactDir() + "/calibration_wizard_laser.png"));
    wizard.next();

    const auto& rotary = runPage(wizard, ui::CalibrationStepKind::StageRotaryAxis);
    ASSERT_TRUE(rotary.passed()) << rotary.message;
    EXPECT_LT(figure(rotary, "circle rms"), 0.1);
    EXPECT_LT(figure(rotary, "axis direction vs simulator truth"), 0.5);
    EXPECT_LT(figure(rotary, "axis position vs simulator truth"), 0.2);
    EXPECT_LT(figure(rotary, "board reprojection rms (worst view)"), 1.0);
    EXPECT_EQ(figure(rotary, "views without board"), 0.0);
    EXPECT_NEAR(figure(rotary, "target radius"), 40.0, 0.1);  // the board centre lies 40 mm from the axis
    // The camera step ran on the Ciclop's 960 x 1280 images: the tracker uses the sensor's own intrinsics.
    EXPECT_NE(rotary.message.find("intrinsics from the sensor's calibration (the camera step's are for 960 x 1280"), std::string::npos)
        << rotary.message;
    EXPECT_EQ(wizard.stepPage(ui::CalibrationStepKind::StageRotaryAxis)->figureTable()->rowCount(), int(rotary.figures.size()));
    wizard.next();

    const auto& linear = runPage(wizard, ui::CalibrationStepKind::StageLinearAxes);
    ASSERT_TRUE(linear.passed()) << linear.message;
    EXPECT_LT(figure(linear, "x line rms"), 0.1);
    EXPECT_LT(figure(linear, "y line rms"), 0.1);
    EXPECT_NEAR(figure(linear, "x scale"), 1.0, 0.002);
    EXPECT_NEAR(figure(linear, "x-y angle"), 90.0, 0.5);
    EXPECT_LT(figure(linear, "x direction vs simulator truth"), 0.5);
    EXPECT_LT(figure(linear, "y direction vs simulator truth"), 0.5);
    EXPECT_EQ(figure(linear, "views without board"), 0.0);
    EXPECT_TRUE(wizard.grab().toImage().save(test::artefactDir() + "/calibration_wizard.png"));
    std::printf("[ info ] camera rms %.4f px, plane rms %.4f mm, circle rms %.4f mm, x/y line rms %.4f / %.4f mm, x-y angle %.4f deg; "
                "vs truth: axis %.4f deg, %.4f mm, x %.4f deg, y %.4f deg, scale x %.6f y %.6f, board rms %.3f / %.3f px\n",
                figure(cam, "reprojection rms"), figure(laser, "plane rms"), figure(rotary, "circle rms"), figure(linear, "x line rms"),
                figure(linear, "y line rms"), figure(linear, "x-y angle"), figure(rotary, "axis direction vs simulator truth"),
                figure(rotary, "axis position vs simulator truth"), figure(linear, "x direction vs simulator truth"),
                figure(linear, "y direction vs simulator truth"), figure(linear, "x scale"), figure(linear, "y scale"),
                figure(rotary, "board reprojection rms (worst view)"), figure(linear, "board reprojection rms (worst view)"));
    wizard.next();

    // Finish saves the file; it reads back with the quality figures of the four steps.
    QTest::mouseClick(wizard.button(QWizard::FinishButton), Qt::LeftButton);
    EXPECT_EQ(wizard.savedPath(), path);
    ASSERT_TRUE(std::filesystem::exists(path.toStdString()));
    const hw::SensorCalibration c = hw::SensorCalibration::load(path.toStdString());
    EXPECT_EQ(c.intrinsics.widthPx, 960);
    EXPECT_EQ(c.quality.size(), 4u + 4u + 2u + 5u);
}

// The figure table row of a figure: its verdict column.
QString verdict(ui::CalibrationStepPage* page, const std::string& name) {
    QTableWidget* t = page->figureTable();
    for (int r = 0; r < t->rowCount(); ++r)
        if (t->item(r, 0)->text().toStdString() == name) return t->item(r, 3)->text();
    ADD_FAILURE() << "no row " << name;
    return {};
}

TEST(CalibrationWizard, CameraAndLaserStepsRunOnTheSimulatedCameraWithNoFiles) {
    app::SimulatedBackendParams p;
    p.sensors = 1;
    p.noiseMm = 0.0;
    auto devices = app::DeviceSet::simulated(p);
    ui::CalibrationWizard wizard(app::calibrationService(devices));
    wizard.show();

    // Camera step: the capture button renders the views into the list, Run calibrates.
    ui::CalibrationStepPage* camPage = wizard.stepPage(ui::CalibrationStepKind::CameraIntrinsics);
    ASSERT_NE(camPage->captureButton(), nullptr);
    EXPECT_EQ(camPage->captureButton()->text(), "Capture from the simulated camera");
    EXPECT_EQ(camPage->imageCount(), 0);
    QTest::mouseClick(camPage->captureButton(), Qt::LeftButton);
    ASSERT_TRUE(test::waitUntil([&] { return !camPage->capturing(); }, kStepDeadlineMs));
    ASSERT_TRUE(camPage->captureOutcome().ok) << camPage->captureOutcome().message;
    ASSERT_EQ(camPage->imageCount(), 15);
    const std::string firstImage = camPage->inputs().boardImages.front();
    EXPECT_TRUE(std::filesystem::exists(firstImage)) << firstImage;
    const auto& cam = runPage(wizard, ui::CalibrationStepKind::CameraIntrinsics);
    ASSERT_TRUE(cam.passed()) << cam.message;
    EXPECT_LT(figure(cam, "reprojection rms"), 0.5);
    EXPECT_EQ(figure(cam, "views used"), 15.0);
    EXPECT_LT(std::fabs(figure(cam, "fx vs simulator truth")), 0.1);
    EXPECT_LT(std::fabs(figure(cam, "fy vs simulator truth")), 0.1);
    EXPECT_LT(std::fabs(figure(cam, "cx vs simulator truth")), 1.0);
    EXPECT_LT(std::fabs(figure(cam, "cy vs simulator truth")), 1.0);
    EXPECT_LT(figure(cam, "distortion: projection vs truth (max)"), 0.5);
    for (const char* row : {"reprojection rms", "fx vs simulator truth", "fy vs simulator truth", "cx vs simulator truth",
                            "cy vs simulator truth", "distortion: projection vs truth (max)"})
        EXPECT_EQ(verdict(camPage, row), "PASS") << row;
    EXPECT_TRUE(camPage->isComplete());
    wizard.next();

    // Laser step: Run with empty lists captures from the simulated camera by itself.
    ui::CalibrationStepPage* laserPage = wizard.stepPage(ui::CalibrationStepKind::LaserPlane);
    ASSERT_NE(laserPage->captureButton(), nullptr);
    EXPECT_EQ(laserPage->imageCount(), 0);
    const auto& laser = runPage(wizard, ui::CalibrationStepKind::LaserPlane);
    ASSERT_TRUE(laser.passed()) << laser.message;
    EXPECT_LT(figure(laser, "plane rms"), 0.25);
    EXPECT_GT(figure(laser, "inliers"), 1000.0);
    EXPECT_LT(figure(laser, "plane normal vs simulator truth"), 0.1);
    EXPECT_LT(figure(laser, "plane offset vs simulator truth"), 0.1);
    EXPECT_EQ(verdict(laserPage, "plane normal vs simulator truth"), "PASS");
    EXPECT_EQ(verdict(laserPage, "plane offset vs simulator truth"), "PASS");
    EXPECT_TRUE(laserPage->isComplete());
    EXPECT_NE(laser.message.find("rendered 4 laser-on / laser-off pairs"), std::string::npos) << laser.message;
    EXPECT_TRUE(wizard.grab().toImage().save(test::artefactDir() + "/calibration_wizard_sim_laser.png"));
    std::printf("[ info ] simulated camera: rms %.4f px, fx %+.4f %%, fy %+.4f %%, cx %+.3f px, cy %+.3f px, projection %.4f px; "
                "laser plane: rms %.4f mm, normal %.4f deg, offset %.4f mm, at the working point %.4f mm, %g inliers\n",
                figure(cam, "reprojection rms"), figure(cam, "fx vs simulator truth"), figure(cam, "fy vs simulator truth"),
                figure(cam, "cx vs simulator truth"), figure(cam, "cy vs simulator truth"),
                figure(cam, "distortion: projection vs truth (max)"), figure(laser, "plane rms"),
                figure(laser, "plane normal vs simulator truth"), figure(laser, "plane offset vs simulator truth"),
                figure(laser, "plane error at the working point"), figure(laser, "inliers"));
    wizard.next();

    // Stage steps: the board tracker uses the intrinsics the camera step just estimated.
    for (const auto kind : {ui::CalibrationStepKind::StageRotaryAxis, ui::CalibrationStepKind::StageLinearAxes}) {
        const auto& stage = runPage(wizard, kind);
        ASSERT_TRUE(stage.passed()) << stage.message;
        EXPECT_NE(stage.message.find("intrinsics from the camera step"), std::string::npos) << stage.message;
        for (const auto& f : stage.figures) {
            if (!f.rule.empty()) {
                EXPECT_TRUE(f.pass) << f.name << " " << f.value;
            }
        }
        if (kind == ui::CalibrationStepKind::StageRotaryAxis) {
            EXPECT_LT(figure(stage, "axis direction vs simulator truth"), 0.5);
            std::printf("[ info ] simulated camera, estimated intrinsics: axis %.4f deg, %.4f mm, circle rms %.4f mm\n",
                        figure(stage, "axis direction vs simulator truth"), figure(stage, "axis position vs simulator truth"),
                        figure(stage, "circle rms"));
        } else {
            EXPECT_NEAR(figure(stage, "x scale"), 1.0, 0.002);
            std::printf("[ info ] simulated camera, estimated intrinsics: scale x %.6f y %.6f, x-y angle %.4f deg\n",
                        figure(stage, "x scale"), figure(stage, "y scale"), figure(stage, "x-y angle"));
        }
        wizard.next();
    }

    // The file-based path on the same set is not judged against the simulator's truth.
    ui::CalibrationService files = app::calibrationService(devices);
    const auto fromFiles = files.run(ui::CalibrationStepKind::CameraIntrinsics, ciclopInputs(), nullptr);
    ASSERT_TRUE(fromFiles.ok) << fromFiles.message;
    for (const auto& f : fromFiles.figures) EXPECT_EQ(f.name.find("simulator truth"), std::string::npos) << f.name;
}

// A real camera that is not there: the capture fails naming the camera and why.
TEST(CalibrationWizard, CaptureFromAMissingRealCameraSaysWhy) {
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
    auto devices = app::DeviceSet::fromConfig(dir.filePath("DEVICES.json").toStdString());
    ui::CalibrationService service = app::calibrationService(devices);
    EXPECT_EQ(service.captureLabel(ui::CalibrationStepKind::CameraIntrinsics), "Capture from the camera");
    // No USB bus here: the capture opens the stopped camera, which fails, and says so.
    const auto cam = service.capture(ui::CalibrationStepKind::CameraIntrinsics, nullptr);
    EXPECT_FALSE(cam.ok);
    EXPECT_NE(cam.message.find("uvc:046d:0825"), std::string::npos) << cam.message;
    EXPECT_NE(cam.message.find("no camera found"), std::string::npos) << cam.message;
    EXPECT_FALSE(devices->devices().sensors.front()->isRunning());
    // The laser step captures a laser-on / laser-off pair from the live camera: it is not there either.
    const auto laser = service.capture(ui::CalibrationStepKind::LaserPlane, nullptr);
    EXPECT_FALSE(laser.ok);
    EXPECT_NE(laser.message.find("uvc:046d:0825"), std::string::npos) << laser.message;
    EXPECT_NE(laser.message.find("no camera found"), std::string::npos) << laser.message;
    // The stage steps track the board in the live camera's frames: no camera, no run.
    const auto rotary = service.run(ui::CalibrationStepKind::StageRotaryAxis, {}, nullptr);
    EXPECT_FALSE(rotary.ok);
    EXPECT_NE(rotary.message.find("no camera found"), std::string::npos) << rotary.message;
    EXPECT_FALSE(devices->devices().sensors.front()->isRunning());
    std::printf("[ info ] capture: %s\n", cam.message.c_str());
    // Without devices: no capture button, a reason from the service.
    ui::CalibrationService none = app::calibrationService(nullptr);
    EXPECT_EQ(none.captureLabel(ui::CalibrationStepKind::CameraIntrinsics), "");
    EXPECT_NE(none.capture(ui::CalibrationStepKind::CameraIntrinsics, nullptr).message.find("connect"), std::string::npos);
}

TEST(CalibrationWizard, AFailingStepSaysWhyAndKeepsNextDisabled) {
    ui::CalibrationService service = app::calibrationService(nullptr);
    ui::CalibrationInputs in;
    in.boardImages = {kBoardDir + "missing.jpg"};
    service.defaults = in;
    ui::CalibrationWizard wizard(service);
    wizard.show();
    const auto& cam = runPage(wizard, ui::CalibrationStepKind::CameraIntrinsics);
    EXPECT_FALSE(cam.ok);
    EXPECT_NE(cam.message.find("missing.jpg"), std::string::npos) << cam.message;
    EXPECT_FALSE(wizard.stepPage(ui::CalibrationStepKind::CameraIntrinsics)->isComplete());
    // Stage steps without devices: a reason, no crash.
    const ui::CalibrationStepOutcome stage = service.run(ui::CalibrationStepKind::StageRotaryAxis, in, nullptr);
    EXPECT_FALSE(stage.ok);
    EXPECT_NE(stage.message.find("connect"), std::string::npos) << stage.message;
}

}  // namespace
}  // namespace qs
