// The stage-calibration board tracker (hw::observeBoardTarget / trackBoardTarget): chessboards
// rendered by CalibrationTargetRenderer with the simulated sensor's TRUE camera at known stage
// poses are found where they are (board centre in the machine frame), and the StageCalibration
// fits on the tracked positions recover a known (tilted, offset) rotary axis and known linear
// axes with a known scale error. Views without a board are named.
#include "hardware/laser/BoardTargetTracker.h"
#include "hardware/laser/StageCalibration.h"
#include "hardware/sensorsim/CalibrationTargetRenderer.h"
#include "hardware/sensorsim/SimSensorConfig.h"

#include "core/common/Error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace qs::hw {
namespace {

constexpr double kPi = 3.14159265358979323846;

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
}

// The board as the calibration wizard places it: flat on the table (board z down, away from
// the camera), long side along stage -Y, centre 40 mm from the rotary axis towards +X.
Eigen::Isometry3d boardOnStage(const BoardTargetParams& p) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear().col(0) = -Eigen::Vector3d::UnitY();
    t.linear().col(1) = -Eigen::Vector3d::UnitX();
    t.linear().col(2) = -Eigen::Vector3d::UnitZ();
    t.translation() = Eigen::Vector3d(40, 0, 0) - t.linear() * p.trackedPoint();
    return t;
}

// A stage that is not the nominal one: the rotary axis tilted by ~0.9 deg and off the origin,
// the linear axes slightly skewed.
StageKinematics trueStage() {
    StageKinematics k;
    k.axisPoint = Eigen::Vector3d(3.0, -2.0, 0.0);
    k.axisDirection = Eigen::Vector3d(0.012, -0.01, 1.0).normalized();
    k.xDirection = Eigen::Vector3d(1.0, 0.004, -0.002).normalized();
    k.yDirection = Eigen::Vector3d(-0.003, 1.0, 0.001).normalized();
    return k;
}

struct Rig {
    SensorCalibration truth = SimSensorConfig::standard(0).truth;
    CalibrationTargetRenderer renderer{truth};
    BoardTargetParams params;
    StageKinematics stage = trueStage();
    std::mt19937_64 rng{5};

    // The view of the board at `pose` and the true machine position of the tracked point.
    BoardTargetView view(const StagePose& pose, const std::string& name, Eigen::Vector3d& truePoint) {
        const Eigen::Isometry3d boardToMachine = stage.stageToMachine(pose) * boardOnStage(params);
        truePoint = boardToMachine * params.trackedPoint();
        const Eigen::Isometry3d boardToCamera = truth.cameraToMachine.inverse() * boardToMachine;
        EXPECT_TRUE(renderer.fullyVisible(boardToCamera)) << name;
        return {name, renderer.render(boardToCamera, false, rng)};
    }
};

TEST(BoardTargetTracker, FindsTheBoardCentreInTheMachineFrame) {
    Rig rig;
    double worst = 0.0;
    for (const StagePose& pose : {StagePose{0, 0, 0}, StagePose{-20, 15, 0}, StagePose{10, -20, 45}, StagePose{0, 0, 90}}) {
        Eigen::Vector3d truth;
        const BoardTargetView v = rig.view(pose, "pose", truth);
        const BoardTargetObservation o = observeBoardTarget(v, rig.truth.intrinsics, rig.truth.cameraToMachine, rig.params);
        ASSERT_TRUE(o.found) << o.message;
        EXPECT_EQ(o.corners, 66);
        EXPECT_LT(o.reprojectionRmsPx, 0.2);
        const double err = (o.pointMachineMm - truth).norm();
        EXPECT_LT(err, 0.04) << "pose x " << pose.xMm << " y " << pose.yMm << " a " << pose.aDeg;
        EXPECT_LT((rig.truth.cameraToMachine * o.pointCameraMm - o.pointMachineMm).norm(), 1e-9);
        worst = std::max(worst, err);
    }
    std::printf("[ info ] board centre: worst position error %.4f mm over 4 stage poses\n", worst);
}

TEST(BoardTargetTracker, RecoversATiltedRotaryAxisOverSixSteps) {
    Rig rig;
    std::vector<BoardTargetView> views;
    std::vector<double> angles;
    std::vector<Eigen::Vector3d> truths;
    for (int k = 0; k < 6; ++k) {
        const double a = -60.0 + 30.0 * k;
        Eigen::Vector3d t;
        views.push_back(rig.view({0, 0, a}, "rotary A = " + std::to_string(int(a)) + " deg", t));
        angles.push_back(a);
        truths.push_back(t);
    }
    const BoardTargetTrack track = trackBoardTarget(views, rig.truth.intrinsics, rig.truth.cameraToMachine, rig.params);
    ASSERT_TRUE(track.notFound.empty()) << track.notFound.front();
    std::vector<Eigen::Vector3d> positions;
    for (std::size_t i = 0; i < track.observations.size(); ++i) {
        positions.push_back(track.observations[i].pointMachineMm);
        EXPECT_LT((positions.back() - truths[i]).norm(), 0.02) << views[i].name;
    }
    EXPECT_LT(track.worstRmsPx, 0.2);
    const RotationAxisFit fit = fitRotationAxis(positions, angles);
    const double dirErr = angleDeg(fit.axisDirection, rig.stage.axisDirection);
    EXPECT_LT(dirErr, 0.05);
    EXPECT_GT(fit.axisDirection.dot(rig.stage.axisDirection), 0.0) << "right-handed with the angles";
    const Eigen::Vector3d r = rig.stage.axisDirection, off = fit.axisPoint - rig.stage.axisPoint;
    const double posErr = (off - off.dot(r) * r).norm();
    EXPECT_LT(posErr, 0.05);
    // The board centre's true distance from the axis.
    const Eigen::Vector3d c0 = truths.front() - rig.stage.axisPoint;
    const double trueRadius = (c0 - c0.dot(r) * r).norm();
    EXPECT_NEAR(fit.radiusMm, trueRadius, 0.02);
    EXPECT_LT(fit.rmsMm, 0.02);
    std::printf("[ info ] rotary axis from 6 tracked boards: direction %.4f deg, axis line %.4f mm, radius %.4f mm (truth %.4f), "
                "circle rms %.4f mm, worst view rms %.3f px\n",
                dirErr, posErr, fit.radiusMm, trueRadius, fit.rmsMm, track.worstRmsPx);
}

TEST(BoardTargetTracker, RecoversLinearAxesAndTheirScale) {
    Rig rig;
    // The X encoder is 0.05 % off: commanding c moves the table by 1.0005 c.
    const double xScale = 1.0005;
    std::vector<BoardTargetView> xv, yv;
    std::vector<double> cmd;
    for (int k = 0; k < 5; ++k) {
        const double c = -20.0 + 10.0 * k;
        Eigen::Vector3d t;
        xv.push_back(rig.view({c * xScale, 0, 0}, "X = " + std::to_string(int(c)), t));
        yv.push_back(rig.view({0, c, 0}, "Y = " + std::to_string(int(c)), t));
        cmd.push_back(c);
    }
    auto positions = [&](const std::vector<BoardTargetView>& v) {
        const BoardTargetTrack t = trackBoardTarget(v, rig.truth.intrinsics, rig.truth.cameraToMachine, rig.params);
        EXPECT_TRUE(t.notFound.empty());
        std::vector<Eigen::Vector3d> p;
        for (const auto& o : t.observations) p.push_back(o.pointMachineMm);
        return p;
    };
    const TranslationAxisFit fx = fitTranslationAxis(positions(xv), cmd);
    const TranslationAxisFit fy = fitTranslationAxis(positions(yv), cmd);
    EXPECT_NEAR(fx.scale, xScale, 0.001);
    EXPECT_NEAR(fy.scale, 1.0, 0.001);
    EXPECT_LT(angleDeg(fx.direction, rig.stage.xDirection), 0.05);
    EXPECT_LT(angleDeg(fy.direction, rig.stage.yDirection), 0.05);
    EXPECT_NEAR(angleDeg(fx.direction, fy.direction), angleDeg(rig.stage.xDirection, rig.stage.yDirection), 0.05);
    EXPECT_LT(fx.rmsMm, 0.02);
    EXPECT_LT(fy.rmsMm, 0.02);
    std::printf("[ info ] linear axes from tracked boards: x scale %.6f (truth %.6f), y scale %.6f, x dir %.4f deg, y dir %.4f deg, "
                "line rms %.4f / %.4f mm\n",
                fx.scale, xScale, fy.scale, angleDeg(fx.direction, rig.stage.xDirection), angleDeg(fy.direction, rig.stage.yDirection),
                fx.rmsMm, fy.rmsMm);
}

TEST(BoardTargetTracker, ViewsWithoutABoardAreNamed) {
    Rig rig;
    Eigen::Vector3d t;
    std::vector<BoardTargetView> views{rig.view({0, 0, 0}, "rotary A = 0 deg", t)};
    // The board moved out of the image (X = 150 mm), and a blank frame (lens cap on).
    const Eigen::Isometry3d away =
        rig.truth.cameraToMachine.inverse() * rig.stage.stageToMachine({150, 0, 0}) * boardOnStage(rig.params);
    views.push_back({"X = 150 mm", rig.renderer.render(away, false, rig.rng)});
    views.push_back({"lens cap", cv::Mat(960, 1280, CV_8UC3, cv::Scalar::all(12))});
    const BoardTargetTrack track = trackBoardTarget(views, rig.truth.intrinsics, rig.truth.cameraToMachine, rig.params);
    ASSERT_EQ(track.observations.size(), 3u);
    EXPECT_TRUE(track.observations[0].found);
    ASSERT_EQ(track.notFound, (std::vector<std::string>{"X = 150 mm", "lens cap"}));
    EXPECT_FALSE(track.observations[1].found);
    EXPECT_NE(track.observations[1].message.find("'X = 150 mm'"), std::string::npos) << track.observations[1].message;
    EXPECT_NE(track.observations[1].message.find("11 x 6 inner corners"), std::string::npos) << track.observations[1].message;
    // Wrong intrinsics for the image (another camera's) are refused, naming the view and sizes.
    CameraIntrinsics portrait = rig.truth.intrinsics;
    std::swap(portrait.widthPx, portrait.heightPx);
    try {
        observeBoardTarget(views[0], portrait, rig.truth.cameraToMachine, rig.params);
        FAIL() << "expected InvalidArgument";
    } catch (const InvalidArgument& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'rotary A = 0 deg'"), std::string::npos) << m;
        EXPECT_NE(m.find("1280 x 960"), std::string::npos) << m;
        EXPECT_NE(m.find("960 x 1280"), std::string::npos) << m;
    }
    EXPECT_THROW(observeBoardTarget({"empty", cv::Mat()}, rig.truth.intrinsics, rig.truth.cameraToMachine, rig.params), InvalidArgument);
    BoardTargetParams bad;
    bad.maxReprojectionRmsPx = 0.0;
    EXPECT_THROW(observeBoardTarget(views[0], rig.truth.intrinsics, rig.truth.cameraToMachine, bad), InvalidArgument);
    // A tracked point given explicitly: the origin corner.
    BoardTargetParams corner;
    corner.pointOnBoardMm = Eigen::Vector3d::Zero();
    const BoardTargetObservation o = observeBoardTarget(views[0], rig.truth.intrinsics, rig.truth.cameraToMachine, corner);
    ASSERT_TRUE(o.found);
    EXPECT_LT((o.pointCameraMm - o.boardToCamera.translation()).norm(), 1e-9);
}

}  // namespace
}  // namespace qs::hw
