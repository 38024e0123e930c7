#pragma once
/// \file CalibrationTargetTruth.h
/// How far a calibration from simulated views (CalibrationTargetRenderer) is from the
/// simulator's truth: the figures the calibration wizard shows on simulated devices.

#include "hardware/laser/CameraIntrinsics.h"
#include "hardware/laser/LaserPlane.h"

#include <Eigen/Core>

namespace qs::hw {

struct IntrinsicsVsTruth {
    double fxErrorPercent = 0.0;  ///< (estimate - truth) / truth * 100
    double fyErrorPercent = 0.0;
    double cxErrorPx = 0.0;       ///< estimate - truth
    double cyErrorPx = 0.0;
    /// Largest pixel distance between where the estimate and the truth project the same ray,
    /// over a 17 x 13 grid of the central `coverage` part of the image (both axes): distortion
    /// and principal point together, the error an image point would get.
    double projectionMaxPx = 0.0;
};

/// Throws qs::InvalidArgument for invalid intrinsics, a size mismatch or coverage not in (0, 1].
IntrinsicsVsTruth compareIntrinsics(const CameraIntrinsics& estimate, const CameraIntrinsics& truth, double coverage = 0.8);

struct PlaneVsTruth {
    double normalAngleDeg = 0.0;  ///< angle between the normals (orientation ignored)
    double offsetMm = 0.0;        ///< |d_estimate - d_truth| with the normals oriented alike
    /// |distance of the estimated plane| at a point of the true plane (the working point).
    double atPointMm = 0.0;
};

/// `pointOnTruth`: a point of the true plane where the deviation matters (e.g. where the
/// optical axis meets it).
PlaneVsTruth comparePlane(const LaserPlane& estimate, const LaserPlane& truth, const Eigen::Vector3d& pointOnTruth);

}  // namespace qs::hw
