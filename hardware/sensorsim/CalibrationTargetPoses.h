#pragma once
/// \file CalibrationTargetPoses.h
/// Board poses for the simulated calibration views (CalibrationTargetRenderer): varied, fully
/// visible chessboard poses for the camera-intrinsics step (Zhang's method needs tilted views
/// spread over the image and over the working range), and poses whose board centre lies on
/// the TRUE laser plane for the laser-plane step. Deterministic for a seed.

#include "hardware/sensorsim/CalibrationTargetRenderer.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace qs::hw {

struct BoardPoseParams {
    /// Poses wanted (>= 1). Default 15.
    int count = 15;
    /// Largest tilt of the board against the viewing ray to its centre, deg (0..60).
    /// Default 30; pose i is tilted by 40..100 % of it about an axis turned by the golden
    /// angle from pose i - 1, so the tilts spread over all directions.
    double maxTiltDeg = 30.0;
    /// Largest turn of the board about its normal, deg. Default 15.
    double maxSpinDeg = 15.0;
    /// Distance range of the board centre along the optical axis, mm; 0 = 0.8 / 1.2 times the
    /// working distance (where the optical axis meets the laser plane; if it does not, where
    /// the board spans 60 % of the image width).
    double minDistanceMm = 0.0;
    double maxDistanceMm = 0.0;
    /// Random trials per pose before giving up (>= 1). Default 500.
    int attemptsPerPose = 500;
    std::uint64_t seed = 1;
};

/// The working distance used for the default distance range, mm.
double workingDistanceMm(const CalibrationTargetRenderer& renderer);

/// `count` fully visible board poses (board -> camera) for the intrinsics step, centres spread
/// over the middle 60 % of the image, distances over the range. Throws qs::InvalidArgument
/// for bad params, or when no fully visible pose was found for one of them (naming which and
/// the distance range: the board does not fit the image).
std::vector<Eigen::Isometry3d> intrinsicsBoardPoses(const CalibrationTargetRenderer& renderer, const BoardPoseParams& params = {});

/// `count` poses for the laser-plane step: the board centre on the true laser plane (the
/// viewing ray of a pixel in the middle of the image, varied across the stripe so the depths
/// differ), tilted by up to maxTiltDeg (default for this step: 20 is plenty), fully visible,
/// lit by the laser from the front and not within 25 deg of the laser plane. Throws like
/// intrinsicsBoardPoses.
std::vector<Eigen::Isometry3d> laserPlaneBoardPoses(const CalibrationTargetRenderer& renderer, const BoardPoseParams& params);

}  // namespace qs::hw
