// The calibration wizard on the simulated devices: camera intrinsics and laser plane from the
// real Ciclop images in tests/data (the simulated camera renders no chessboards), the stage
// steps on the simulated stage (the wizard's service moves it; the simulator measures the
// target). Every step is run by pressing its Run button and must pass its thresholds; the
// calibration file is saved and read back.
#include "UiTestSupport.h"

#include "app/gui/CalibrationWiring.h"
#include "app/wiring/DeviceSet.h"
#include "hardware/laser/SensorCalibration.h"
#include "ui/calibration/CalibrationStepPage.h"
#include "ui/calibration/CalibrationWizard.h"

#include <QAbstractButton>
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
    EXPECT_EQ(wizard.stepPage(ui::CalibrationStepKind::StageRotaryAxis)->figureTable()->rowCount(), int(rotary.figures.size()));
    wizard.next();

    const auto& linear = runPage(wizard, ui::CalibrationStepKind::StageLinearAxes);
    ASSERT_TRUE(linear.passed()) << linear.message;
    EXPECT_LT(figure(linear, "x line rms"), 0.1);
    EXPECT_LT(figure(linear, "y line rms"), 0.1);
    EXPECT_NEAR(figure(linear, "x scale"), 1.0, 0.002);
    EXPECT_NEAR(figure(linear, "x-y angle"), 90.0, 0.5);
    EXPECT_TRUE(wizard.grab().toImage().save(test::artefactDir() + "/calibration_wizard.png"));
    std::printf("[ info ] camera rms %.4f px, plane rms %.4f mm, circle rms %.4f mm, x/y line rms %.4f / %.4f mm, x-y angle %.4f deg\n",
                figure(cam, "reprojection rms"), figure(laser, "plane rms"), figure(rotary, "circle rms"), figure(linear, "x line rms"),
                figure(linear, "y line rms"), figure(linear, "x-y angle"));
    wizard.next();

    // Finish saves the file; it reads back with the quality figures of the four steps.
    QTest::mouseClick(wizard.button(QWizard::FinishButton), Qt::LeftButton);
    EXPECT_EQ(wizard.savedPath(), path);
    ASSERT_TRUE(std::filesystem::exists(path.toStdString()));
    const hw::SensorCalibration c = hw::SensorCalibration::load(path.toStdString());
    EXPECT_EQ(c.intrinsics.widthPx, 960);
    EXPECT_EQ(c.quality.size(), 4u + 4u + 2u + 5u);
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
