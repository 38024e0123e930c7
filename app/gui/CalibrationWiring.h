#pragma once
/// \file CalibrationWiring.h
/// The calibration wizard's service over hardware/laser/CalibrationProcedure (the wizard sees
/// only core types). Steps and pass/fail thresholds (docs/gui.md, "Devices and calibration"):
///   camera intrinsics (Zhang via OpenCV, chessboard 11 x 6 inner corners, 13 mm squares):
///     reprojection rms < 0.5 px, worst view rms < 1 px;
///   laser plane (board poses laser on/off, RANSAC + least-squares plane): plane rms < 0.25 mm;
///   stage rotary axis (board target at A = -60 .. 90 deg in 30 deg steps, circle fit):
///     circle rms < 0.1 mm, board reprojection rms < 1 px in every view; on the simulator the
///     axis direction within 0.5 deg and the axis line within 0.2 mm of the simulator's truth;
///   stage linear axes (board target at 5 X and 5 Y positions, -20..20 mm): line rms < 0.1 mm,
///     scale 1 +- 0.002, x-y angle 90 +- 0.5 deg; on the simulator each direction within
///     0.5 deg of the truth.
/// Capture (the pages' "Capture from the ... camera" button, and Run with no images): on the
/// simulated devices the camera and laser steps render their views with the simulated
/// sensor's TRUE camera (hw::CalibrationTargetRenderer: 15 chessboard poses; 4 laser on/off
/// pairs with the board centre on the true laser plane) into PNG files of a temporary folder,
/// and then also judge the result against the simulator's truth:
///   camera: fx, fy within 0.1 %, cx, cy within 1 px, projection (distortion + principal
///     point) within 0.5 px over the central 80 % of the image;
///   laser plane: normal within 0.1 deg, offset within 0.1 mm.
/// On real devices the camera step captures the sensor's latest live frame (one pose per
/// click, LineSensor::cameraImage(); a stopped sensor is started for it), and fails naming the
/// camera and its state when there is none; the laser step captures a laser-on and a laser-off
/// frame of the pose (CameraLineSensor::captureLaserPair, the laser switched through the
/// stage output SessionDevices::laserOutput) and fails naming what is missing (no camera
/// frames, no laser output).
/// The stage steps move the stage of the device set and track a chessboard lying on the stage
/// (hw::observeBoardTarget: corners + solvePnP -> board centre in the machine frame through the
/// sensor's camera-to-machine pose) in one laser-off camera image per pose: on the simulator an
/// image rendered with the TRUE camera at the TRUE stage pose, on real devices the camera's
/// next frame after the laser was switched off. Intrinsics: the camera step's when they are for
/// the camera's image size, else the sensor's own calibration. Views without a board are
/// named in the message; the step fails when fewer than 4 rotary / 3 per linear axis remain.

#include "app/wiring/DeviceSet.h"
#include "ui/calibration/CalibrationService.h"

#include <memory>

namespace qs::app {

struct CalibrationThresholds {
    double reprojectionRmsPx = 0.5;
    double worstViewRmsPx = 1.0;
    double planeRmsMm = 0.25;
    double stageRmsMm = 0.1;
    double axisAngleDeg = 0.5;
    /// Simulated stage steps: the fitted rotary axis line within this distance of the truth.
    double axisPositionMm = 0.2;
    double scaleTolerance = 0.002;
    // Simulated views only: the calibration against the simulator's truth.
    double focalPercent = 0.1;
    double principalPointPx = 1.0;
    double projectionPx = 0.5;
    double planeNormalDeg = 0.1;
    double planeOffsetMm = 0.1;
};

/// `devices` may be null (the stage steps then fail with a reason).
ui::CalibrationService calibrationService(std::shared_ptr<DeviceSet> devices, const CalibrationThresholds& thresholds = {});

}  // namespace qs::app
