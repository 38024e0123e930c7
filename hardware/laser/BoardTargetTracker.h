#pragma once
/// \file BoardTargetTracker.h
/// The stage-calibration target: a chessboard fixed on the stage, measured in one laser-off
/// camera image per stage pose (as Horus does for the Ciclop turntable). Per image:
/// findChessboardCorners + cornerSubPix (hw::findChessboard), solvePnP with the calibrated
/// intrinsics -> board pose in the camera frame -> machine frame through the camera-to-machine
/// extrinsics. The tracked point (default: the board centre) then feeds the stage fits of
/// StageCalibration.h (circle for the rotary axis, lines for X / Y).
///
/// Why the board centre: findChessboardCorners may return the corners in reverse order
/// (a 180-degree turn of the board frame) once the board has turned far enough on the rotary
/// table; the centre of the inner-corner grid is the same point either way, the origin corner
/// is not. The pose (`boardToCamera`) is reported as found, with that ambiguity.

#include "hardware/laser/CameraCalibration.h"
#include "hardware/laser/CameraIntrinsics.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace qs::hw {

struct BoardTargetParams {
    /// The board on the stage: default 11 x 6 inner corners, 13 mm (the Ciclop pattern), with
    /// the fast check on (a stage pose that lost the board must not stall the step).
    ChessboardParams board = withFastCheck();
    /// The tracked point in the board frame (inner corner (i, j) at (i, j) * squareMm, z = 0),
    /// mm. Unset (default): the centre of the inner-corner grid.
    std::optional<Eigen::Vector3d> pointOnBoardMm;
    /// A view whose reprojection rms after solvePnP exceeds this is rejected (a wrong corner
    /// match, motion blur), px (> 0). Default 1.
    double maxReprojectionRmsPx = 1.0;

    /// Throws qs::InvalidArgument naming the bad field.
    void validate() const;
    /// The tracked point (pointOnBoardMm or the grid centre), board frame, mm.
    Eigen::Vector3d trackedPoint() const;

private:
    static ChessboardParams withFastCheck() {
        ChessboardParams b;
        b.fastCheck = true;
        return b;
    }
};

/// One image of the target: a name for messages (e.g. "rotary A = 30 deg") and the image
/// (8-bit grey or BGR, the size of the intrinsics).
struct BoardTargetView {
    std::string name;
    cv::Mat image;
};

struct BoardTargetObservation {
    std::string name;
    /// false: no board (or a rejected one) in this view; `message` says why, naming the view.
    bool found = false;
    std::string message;
    Eigen::Isometry3d boardToCamera = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d boardToMachine = Eigen::Isometry3d::Identity();
    /// The tracked point in the camera and machine frames, mm.
    Eigen::Vector3d pointCameraMm = Eigen::Vector3d::Zero();
    Eigen::Vector3d pointMachineMm = Eigen::Vector3d::Zero();
    /// RMS distance between the detected corners and the corners projected with the pose, px.
    double reprojectionRmsPx = 0.0;
    /// Inner corners used (innerCornersX * innerCornersY when found).
    int corners = 0;
};

/// Measures the target in one view. A missing or rejected board is an outcome (found = false,
/// message naming the view and the pattern); throws qs::InvalidArgument for an empty image or
/// one whose size differs from the intrinsics (naming the view and both sizes), bad params or
/// bad intrinsics.
BoardTargetObservation observeBoardTarget(const BoardTargetView& view, const CameraIntrinsics& intrinsics,
                                          const Eigen::Isometry3d& cameraToMachine, const BoardTargetParams& params = {});

struct BoardTargetTrack {
    /// Parallel to the views.
    std::vector<BoardTargetObservation> observations;
    /// Names of the views without a (usable) board, in order.
    std::vector<std::string> notFound;
    /// Largest reprojection rms over the views with a board, px (0 when none).
    double worstRmsPx = 0.0;
};

/// observeBoardTarget over all views (progress: one step per view; a cancel throws
/// qs::Error "cancelled"). Throws like observeBoardTarget.
BoardTargetTrack trackBoardTarget(const std::vector<BoardTargetView>& views, const CameraIntrinsics& intrinsics,
                                  const Eigen::Isometry3d& cameraToMachine, const BoardTargetParams& params = {},
                                  ProgressSink* progress = nullptr);

}  // namespace qs::hw
