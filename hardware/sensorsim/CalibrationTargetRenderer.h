#pragma once
/// \file CalibrationTargetRenderer.h
/// Camera images of a planar chessboard calibration target seen by a simulated sensor's TRUE
/// camera (intrinsics and Brown-Conrady distortion of SensorCalibration::intrinsics, the model
/// LaserFanCaster / StripeRenderer project with), so the calibration procedure
/// (hw::CalibrationProcedure: findChessboardCorners + cornerSubPix + calibrateCamera, laser
/// plane fit) can run on the simulator and be compared with the truth.
///
/// Image formation, per pixel: s x s supersamples (anti-aliasing); each sample's viewing ray
/// (undistorted exactly at the pixel corners, bilinear in between) meets the board plane; the
/// board point's square parity gives black or white, a white margin surrounds the outer
/// squares, beyond it a grey background. Laser-on images add the stripe where the TRUE laser
/// plane cuts the board plane: a Gaussian across the line whose width is given in pixels (the
/// plane distance of the sample divided by the local mm-per-pixel gradient of that distance),
/// dimmer on black squares, only inside the fan and when laser and camera are on the same side
/// of the board. Then optional Gaussian blur, vignetting, additive noise, 8-bit quantisation.
/// Output is BGR like StripeRenderer: the stripe in red (10 % leaks into green).
///
/// Board frame (as chessboardObjectPoints): inner corner (i, j) at (i, j) * squareMm, z = 0;
/// the squares span [-1, innerCornersX] x [-1, innerCornersY] squares.

#include "hardware/laser/CameraCalibration.h"
#include "hardware/laser/LaserPlaneFit.h"
#include "hardware/laser/SensorCalibration.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <random>
#include <vector>

namespace qs::hw {

struct CalibrationTargetParams {
    /// The board: default 11 x 6 inner corners, 13 mm squares (the Ciclop pattern).
    ChessboardParams board;
    /// White margin around the outer squares, mm (>= 0). Default 10.
    double marginMm = 10.0;
    /// Supersamples per pixel along each axis (>= 1). Default 4 (16 samples per pixel).
    int supersampling = 4;
    /// Grey levels (8-bit units) of black squares, white squares and margin, and the background
    /// beyond the board, at the image centre before vignetting. Defaults 30, 200, 90.
    double blackLevel = 30.0;
    double whiteLevel = 200.0;
    double backgroundLevel = 90.0;
    /// Gaussian optics blur, px (0 = none). Default 0.7.
    double blurSigmaPx = 0.7;
    /// Additive Gaussian pixel noise, std (0 = none). Default 1.5.
    double noiseSigma = 1.5;
    /// Relative brightness loss at the image corners (quadratic in the distance to the
    /// principal point; 0 = none, must be < 1). Default 0.25.
    double vignetting = 0.25;
    /// Laser-on images: stripe peak on a white square (8-bit units), its Gaussian cross-section
    /// sigma (px), and its brightness on black squares relative to white ones.
    /// Defaults 90, 1.2, 0.5.
    double stripePeak = 90.0;
    double stripeSigmaPx = 1.2;
    double stripeOnBlack = 0.5;

    /// Throws qs::InvalidArgument naming the bad field.
    void validate() const;
};

class CalibrationTargetRenderer {
public:
    /// `truth`: the simulated sensor's true calibration (intrinsics, laser plane, origin and fan
    /// in the camera frame). Throws qs::InvalidArgument for bad params or intrinsics.
    explicit CalibrationTargetRenderer(const SensorCalibration& truth, const CalibrationTargetParams& params = {});

    /// BGR CV_8UC3 image (intrinsics size) of the board at `boardToCamera` (board frame ->
    /// camera frame, mm); with the laser stripe when `laserOn`. Noise is drawn from `rng`.
    cv::Mat render(const Eigen::Isometry3d& boardToCamera, bool laserOn, std::mt19937_64& rng) const;

    /// True pixel positions of the inner corners, row-major as chessboardObjectPoints.
    std::vector<Eigen::Vector2d> projectCorners(const Eigen::Isometry3d& boardToCamera) const;
    /// Whether the whole board (margin included) is in front of the camera, faces it, and
    /// projects inside the image with `borderPx` to spare.
    bool fullyVisible(const Eigen::Isometry3d& boardToCamera, double borderPx = 8.0) const;
    /// Whether the laser lights the board's front (laser origin and camera on the same side).
    bool laserLightsBoard(const Eigen::Isometry3d& boardToCamera) const;
    /// Board centre in the board frame, mm.
    Eigen::Vector3d boardCentre() const;

    /// Renders one ChessboardView per pose ("sim-board-00", ...), laser off.
    std::vector<ChessboardView> chessboardViews(const std::vector<Eigen::Isometry3d>& poses, std::uint64_t seed = 1) const;
    /// Renders a laser-on / laser-off pair per pose ("sim-laser-00", ...), whole-image ROI.
    std::vector<LaserBoardView> laserViews(const std::vector<Eigen::Isometry3d>& poses, std::uint64_t seed = 1) const;

    const SensorCalibration& truth() const noexcept { return m_truth; }
    const CalibrationTargetParams& params() const noexcept { return m_params; }

private:
    SensorCalibration m_truth;
    CalibrationTargetParams m_params;
    /// Undistorted normalized ray (x, y) of every pixel corner, (height + 1) x (width + 1),
    /// CV_64FC2; corner (i, j) is at pixel (j - 0.5, i - 0.5).
    cv::Mat m_cornerRays;
};

}  // namespace qs::hw
