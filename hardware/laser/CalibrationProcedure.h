#pragma once
/// \file CalibrationProcedure.h
/// The guided sensor calibration the GUI shows: an ordered list of steps, each run with its
/// inputs, reporting progress (ProgressSink) and per-step quality figures, accumulating a
/// SensorCalibration. A failed step (board not found, degenerate plane...) returns a report
/// with ok = false and the reason, and leaves the calibration unchanged; the user can retry.
/// Order: camera intrinsics -> laser plane (needs intrinsics) -> stage rotary axis ->
/// stage linear axes. The machine frame is the camera frame unless cameraToMachine is set.

#include "core/common/ProgressSink.h"
#include "hardware/laser/CameraCalibration.h"
#include "hardware/laser/LaserPlaneFit.h"
#include "hardware/laser/SensorCalibration.h"

#include <string>
#include <vector>

namespace qs::hw {

enum class CalibrationStep { CameraIntrinsics = 0, LaserPlane = 1, StageRotaryAxis = 2, StageLinearAxes = 3 };

struct CalibrationStepInfo {
    CalibrationStep step;
    std::string title;
    std::string instructions;
};

struct CalibrationStepReport {
    CalibrationStep step = CalibrationStep::CameraIntrinsics;
    bool ok = false;
    /// What happened, or why it failed (naming frames / values).
    std::string message;
    std::vector<CalibrationFigure> figures;
};

class CalibrationProcedure {
public:
    explicit CalibrationProcedure(SensorCalibration initial = {});

    static std::vector<CalibrationStepInfo> steps();

    CalibrationStepReport runCameraIntrinsics(const std::vector<ChessboardView>& views, const CameraCalibrationParams& params,
                                              ProgressSink* progress = nullptr);
    /// Needs a successful camera step (or intrinsics given in the initial calibration).
    CalibrationStepReport runLaserPlane(const std::vector<LaserBoardView>& views, const ChessboardParams& board,
                                        const ExtractionParams& extraction, const PlaneFitParams& fit = {},
                                        ProgressSink* progress = nullptr);
    /// Target positions (machine frame, mm) at rotary angles (deg).
    CalibrationStepReport runStageRotaryAxis(const std::vector<Eigen::Vector3d>& positions, const std::vector<double>& anglesDeg);
    /// Target positions at commanded X positions and at commanded Y positions (mm).
    CalibrationStepReport runStageLinearAxes(const std::vector<Eigen::Vector3d>& xPositions, const std::vector<double>& xCommandMm,
                                             const std::vector<Eigen::Vector3d>& yPositions, const std::vector<double>& yCommandMm);

    /// The camera pose in the machine frame (e.g. the sensor's calibrated extrinsics): the frame
    /// the stage steps' target positions are given in, saved with the calibration.
    void setCameraToMachine(const Eigen::Isometry3d& cameraToMachine) { m_cal.cameraToMachine = cameraToMachine; }

    bool done(CalibrationStep s) const { return m_done[int(s)]; }
    const SensorCalibration& calibration() const noexcept { return m_cal; }

private:
    void record(CalibrationStepReport& r, const std::string& stepName);
    SensorCalibration m_cal;
    bool m_done[4] = {false, false, false, false};
};

}  // namespace qs::hw
