// The simulated chessboard target (CalibrationTargetRenderer + CalibrationTargetPoses): the
// rendered corners are found where the TRUE camera projects them, the real calibration
// procedure (findChessboardCorners + cornerSubPix + calibrateCamera; laser-plane fit) recovers
// the simulator's true intrinsics, distortion and laser plane.
#include "hardware/laser/CalibrationProcedure.h"
#include "hardware/sensorsim/CalibrationTargetPoses.h"
#include "hardware/sensorsim/CalibrationTargetRenderer.h"
#include "hardware/sensorsim/CalibrationTargetTruth.h"
#include "hardware/sensorsim/SimSensorConfig.h"

#include "core/common/Error.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace qs::hw {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The standard simulated sensor with a lens that distorts (barrel, slight decentring).
SensorCalibration distortedTruth() {
    SensorCalibration t = SimSensorConfig::standard(0).truth;
    t.intrinsics.k1 = -0.12;
    t.intrinsics.k2 = 0.09;
    t.intrinsics.p1 = 0.0008;
    t.intrinsics.p2 = -0.0005;
    t.intrinsics.cx = 646.0;
    t.intrinsics.cy = 472.0;
    t.intrinsics.fy = 1203.0;
    return t;
}

TEST(CalibrationTarget, PosesAreFullyVisibleTiltedAndSpreadOverTheWorkingRange) {
    const CalibrationTargetRenderer r(distortedTruth());
    const double work = workingDistanceMm(r);
    EXPECT_NEAR(work, std::hypot(120.0, 230.0), 1.0);  // camera (-120, 0, 250) looks at (0, 0, 20)
    const auto poses = intrinsicsBoardPoses(r, BoardPoseParams{});
    ASSERT_EQ(poses.size(), 15u);
    double zMin = 1e9, zMax = 0, tiltMax = 0, tiltMin = 90;
    for (const auto& p : poses) {
        EXPECT_TRUE(r.fullyVisible(p));
        const Eigen::Vector3d c = p * r.boardCentre();
        zMin = std::min(zMin, c.z());
        zMax = std::max(zMax, c.z());
        const double tilt = std::acos(std::fabs(p.linear().col(2).dot(c.normalized()))) * 180.0 / kPi;
        tiltMax = std::max(tiltMax, tilt);
        tiltMin = std::min(tiltMin, tilt);
    }
    EXPECT_LE(tiltMax, 30.0 + 1e-9);
    EXPECT_GE(tiltMin, 30.0 * 0.4 - 1e-9);
    EXPECT_GT(zMax - zMin, 0.25 * work) << "distances spread over the working range";
    EXPECT_GE(zMin, 0.8 * work - 1e-9);
    EXPECT_LE(zMax, 1.2 * work + 1e-9);
    // Deterministic for a seed.
    EXPECT_TRUE(intrinsicsBoardPoses(r, BoardPoseParams{}).front().isApprox(poses.front(), 0.0));
    // The laser poses have their centre on the true laser plane.
    BoardPoseParams lp;
    lp.count = 4;
    lp.maxTiltDeg = 20.0;
    for (const auto& p : laserPlaneBoardPoses(r, lp)) {
        EXPECT_NEAR(r.truth().laserPlaneCamera.signedDistance(p * r.boardCentre()), 0.0, 1e-9);
        EXPECT_TRUE(r.laserLightsBoard(p));
    }
}

TEST(CalibrationTarget, BadParametersAreRejectedWithTheirName) {
    CalibrationTargetParams p;
    p.supersampling = 0;
    EXPECT_THROW(CalibrationTargetRenderer(distortedTruth(), p), InvalidArgument);
    const CalibrationTargetRenderer r(distortedTruth());
    BoardPoseParams bp;
    bp.count = 0;
    EXPECT_THROW(intrinsicsBoardPoses(r, bp), InvalidArgument);
    // A board that cannot fit: far too close.
    bp.count = 1;
    bp.minDistanceMm = bp.maxDistanceMm = 40.0;
    bp.attemptsPerPose = 20;
    try {
        intrinsicsBoardPoses(r, bp);
        ADD_FAILURE() << "expected InvalidArgument";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("fully visible"), std::string::npos) << e.what();
    }
}

TEST(CalibrationTarget, RenderedCornersAreFoundWhereTheTrueCameraProjectsThem) {
    const CalibrationTargetRenderer r(distortedTruth());
    const auto poses = intrinsicsBoardPoses(r, BoardPoseParams{});
    const auto views = r.chessboardViews(poses, 3);
    double worst = 0.0, sum2 = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < views.size(); ++i) {
        std::vector<cv::Point2f> found;
        ASSERT_TRUE(findChessboard(views[i].image, r.params().board, found)) << views[i].name;
        const auto truth = r.projectCorners(poses[i]);
        ASSERT_EQ(found.size(), truth.size());
        // OpenCV may number the corners from either end of the board.
        auto err = [&](bool reversed) {
            double e = 0.0;
            for (std::size_t k = 0; k < truth.size(); ++k) {
                const cv::Point2f f = found[reversed ? found.size() - 1 - k : k];
                e = std::max(e, (Eigen::Vector2d(f.x, f.y) - truth[k]).norm());
            }
            return e;
        };
        const bool reversed = err(true) < err(false);
        for (std::size_t k = 0; k < truth.size(); ++k) {
            const cv::Point2f f = found[reversed ? found.size() - 1 - k : k];
            const double e = (Eigen::Vector2d(f.x, f.y) - truth[k]).norm();
            worst = std::max(worst, e);
            sum2 += e * e;
            ++n;
        }
    }
    const double rms = std::sqrt(sum2 / double(n));
    std::printf("[ info ] corner error vs truth over %zu corners: rms %.4f px, max %.4f px\n", n, rms, worst);
    EXPECT_LT(rms, 0.1);
    EXPECT_LT(worst, 0.3);
}

TEST(CalibrationTarget, CalibrateCameraRecoversTheTrueIntrinsicsAndTheLaserPlane) {
    const SensorCalibration truth = distortedTruth();
    const CalibrationTargetRenderer r(truth);
    BoardPoseParams bp;
    bp.count = 20;
    const auto views = r.chessboardViews(intrinsicsBoardPoses(r, bp), 5);
    CalibrationProcedure proc;
    const CalibrationStepReport cam = proc.runCameraIntrinsics(views, CameraCalibrationParams{});
    ASSERT_TRUE(cam.ok) << cam.message;
    const CameraIntrinsics& k = proc.calibration().intrinsics;
    const CameraIntrinsics& t = truth.intrinsics;
    const double rms = cam.figures[0].value;
    const IntrinsicsVsTruth vs = compareIntrinsics(k, t);
    const IntrinsicsVsTruth vsWhole = compareIntrinsics(k, t, 1.0);
    std::printf("[ info ] camera: rms %.4f px; fx %.3f (truth %.3f, %+.4f %%), fy %.3f (%.3f, %+.4f %%), cx %.3f (%.3f), cy %.3f (%.3f); "
                "k1 %.4f (%.4f) k2 %.4f (%.4f) p1 %.5f (%.5f) p2 %.5f (%.5f) k3 %.4f (0); projection vs truth max %.4f px "
                "(central 80 %%), %.4f px (whole image)\n",
                rms, k.fx, t.fx, vs.fxErrorPercent, k.fy, t.fy, vs.fyErrorPercent, k.cx, t.cx, k.cy, t.cy, k.k1, t.k1, k.k2, t.k2, k.p1,
                t.p1, k.p2, t.p2, k.k3, vs.projectionMaxPx, vsWhole.projectionMaxPx);
    EXPECT_LT(rms, 0.5);
    EXPECT_LT(std::fabs(vs.fxErrorPercent), 0.1);
    EXPECT_LT(std::fabs(vs.fyErrorPercent), 0.1);
    EXPECT_LT(std::fabs(vs.cxErrorPx), 1.0);
    EXPECT_LT(std::fabs(vs.cyErrorPx), 1.0);
    EXPECT_LT(vs.projectionMaxPx, 0.5);
    EXPECT_NEAR(k.k1, t.k1, 0.01);

    BoardPoseParams lp;
    lp.count = 4;
    lp.maxTiltDeg = 20.0;
    lp.seed = 2;
    const auto laserViews = r.laserViews(laserPlaneBoardPoses(r, lp), 6);
    ExtractionParams ep;
    ep.direction = ScanDirection::PerColumn;
    ep.threshold = 15;
    ep.minPeak = 30;
    const CalibrationStepReport plane = proc.runLaserPlane(laserViews, r.params().board, ep);
    ASSERT_TRUE(plane.ok) << plane.message;
    const Eigen::Vector3d work(0, 0, workingDistanceMm(r));
    const PlaneVsTruth pv = comparePlane(proc.calibration().laserPlaneCamera, truth.laserPlaneCamera, work);
    std::printf("[ info ] laser plane: rms %.4f mm, %zu views, normal %.4f deg from truth, offset %.4f mm, %.4f mm at the working "
                "point, %g inliers\n",
                plane.figures[0].value, laserViews.size(), pv.normalAngleDeg, pv.offsetMm, pv.atPointMm, plane.figures[2].value);
    const double angleDeg = pv.normalAngleDeg, offsetMm = pv.offsetMm, atWorkMm = pv.atPointMm;
    EXPECT_LT(angleDeg, 0.2);
    EXPECT_LT(offsetMm, 0.2);
    EXPECT_LT(atWorkMm, 0.2);
    EXPECT_GT(plane.figures[2].value, 1000.0);
}

TEST(CalibrationTarget, LaserOffImagesHaveNoStripeAndLaserOnImagesOnlyOnTheBoard) {
    const CalibrationTargetRenderer r(distortedTruth());
    BoardPoseParams lp;
    lp.count = 1;
    lp.maxTiltDeg = 20.0;
    const auto views = r.laserViews(laserPlaneBoardPoses(r, lp), 9);
    ExtractionParams ep;
    ep.threshold = 15;
    ep.minPeak = 30;
    EXPECT_EQ(extractLaserLine(views[0].laserOff, views[0].laserOff, ep).points.size(), 0u);
    const ExtractionResult on = extractLaserLine(views[0].laserOn, views[0].laserOff, ep);
    EXPECT_GT(on.points.size(), 500u);
    // Every stripe point lies on the true plane-board intersection: its ray meets the board on
    // the laser plane (within a fraction of a pixel: 0.05 mm).
    const Eigen::Isometry3d pose = laserPlaneBoardPoses(r, lp)[0];
    const Eigen::Vector3d n = pose.linear().col(2);
    const double d = n.dot(pose.translation());
    double worst = 0.0;
    for (const StripePoint& s : on.points) {
        const Eigen::Vector2d xy = r.truth().intrinsics.normalize(s.u, s.v);
        const Eigen::Vector3d dir(xy.x(), xy.y(), 1.0);
        worst = std::max(worst, std::fabs(r.truth().laserPlaneCamera.signedDistance(dir * (d / n.dot(dir)))));
    }
    EXPECT_LT(worst, 0.15);
}

}  // namespace
}  // namespace qs::hw
