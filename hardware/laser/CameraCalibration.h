#pragma once
/// \file CameraCalibration.h
/// Camera intrinsics and distortion from chessboard views (Zhang 2000 through OpenCV:
/// findChessboardCorners + cornerSubPix + calibrateCamera), and the pose of a chessboard.

#include "core/common/ProgressSink.h"
#include "hardware/laser/CameraIntrinsics.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace qs::hw {

struct ChessboardParams {
    int innerCornersX = 11;   ///< inner corners per row (the Ciclop pattern: 11)
    int innerCornersY = 6;    ///< inner corners per column (the Ciclop pattern: 6)
    double squareMm = 13.0;   ///< square size (the Ciclop pattern: 13 mm)
    /// Detection runs on an image downscaled to at most this many pixels along the long side
    /// (faster, and more robust on blurry webcam frames); corners are then refined at full
    /// resolution with cornerSubPix (11 x 11 window). Default 640.
    int detectionMaxSidePx = 640;
    /// CALIB_CB_FAST_CHECK: a quick test for a chessboard before the full search, so an image
    /// without one (board out of view, lens cap) is rejected in milliseconds instead of the
    /// full search's seconds to minutes. Default false (calibration images all show a board).
    bool fastCheck = false;

    /// Throws qs::InvalidArgument "<owner>: board ..." naming the bad field and its value
    /// (>= 2 x 2 inner corners, squareMm > 0).
    void validate(const std::string& owner) const;
};

/// One chessboard image: a name for messages (the file name) and the image (any 8-bit type).
struct ChessboardView {
    std::string name;
    cv::Mat image;
};

struct CameraCalibrationParams {
    ChessboardParams board;
    /// Fewest views with a detected board (>= 3). Default 5.
    int minViews = 5;
    /// Solve k3 too (default true; with few views set false to avoid over-fitting).
    bool useK3 = true;
};

struct CameraCalibrationResult {
    CameraIntrinsics intrinsics;
    /// OpenCV's overall RMS reprojection error, px.
    double rmsPx = 0.0;
    /// Per-view RMS reprojection error, px, parallel to `usedViews`.
    std::vector<double> perViewRmsPx;
    std::vector<std::string> usedViews;
    /// Views in which the board was not found (by name).
    std::vector<std::string> rejectedViews;
    /// Board pose (board -> camera) of each used view.
    std::vector<Eigen::Isometry3d> boardPoses;
};

/// Finds the inner corners (refined). Returns false when the board is not in the image.
bool findChessboard(const cv::Mat& image, const ChessboardParams& params, std::vector<cv::Point2f>& corners);

/// Board-frame 3D corners (z = 0), row-major, mm.
std::vector<cv::Point3f> chessboardObjectPoints(const ChessboardParams& params);

/// Calibrates from the views. Throws qs::InvalidArgument when an image is empty (naming it) or
/// when fewer than minViews boards were found (naming the views without a board).
/// Progress: one step per view, then "calibrating".
CameraCalibrationResult calibrateCamera(const std::vector<ChessboardView>& views, const CameraCalibrationParams& params,
                                        ProgressSink* progress = nullptr);

/// Loads images for calibration; throws qs::FormatError naming a file that cannot be read.
std::vector<ChessboardView> loadChessboardViews(const std::vector<std::string>& paths);

/// Pose of the board (board -> camera) by solvePnP. Returns false when no board is found.
bool chessboardPose(const cv::Mat& image, const CameraIntrinsics& intrinsics, const ChessboardParams& params,
                    Eigen::Isometry3d& boardToCamera, std::vector<cv::Point2f>* corners = nullptr);

}  // namespace qs::hw
