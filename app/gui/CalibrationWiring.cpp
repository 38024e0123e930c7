#include "app/gui/CalibrationWiring.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "hardware/laser/CalibrationProcedure.h"
#include "hardware/laser/StageCalibration.h"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <mutex>
#include <random>

namespace qs::app {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct State {
    std::mutex mutex;
    hw::CalibrationProcedure procedure;
    std::shared_ptr<DeviceSet> devices;
    CalibrationThresholds limits;
    std::mt19937_64 rng{7};
};

ui::CalibrationFigureCheck check(const hw::CalibrationFigure& f, const std::string& rule, bool pass) {
    return {f.name, f.value, f.unit, rule, pass};
}
ui::CalibrationFigureCheck info(const hw::CalibrationFigure& f) { return {f.name, f.value, f.unit, "", true}; }
std::string below(double v, const char* unit) { return "< " + formatNumber(v, 3) + " " + unit; }

ui::CalibrationStepOutcome fromReport(const hw::CalibrationStepReport& r) {
    ui::CalibrationStepOutcome o;
    o.ok = r.ok;
    o.message = r.message;
    return o;
}

ui::CalibrationStepOutcome runCamera(State& s, const ui::CalibrationInputs& in, ProgressSink* progress) {
    if (in.boardImages.empty()) return {false, "add the chessboard images first", {}};
    const auto report = s.procedure.runCameraIntrinsics(hw::loadChessboardViews(in.boardImages), hw::CameraCalibrationParams{}, progress);
    ui::CalibrationStepOutcome o = fromReport(report);
    for (const auto& f : report.figures) {
        if (f.name == "reprojection rms") o.figures.push_back(check(f, below(s.limits.reprojectionRmsPx, "px"), f.value < s.limits.reprojectionRmsPx));
        else if (f.name == "worst view rms") o.figures.push_back(check(f, below(s.limits.worstViewRmsPx, "px"), f.value < s.limits.worstViewRmsPx));
        else o.figures.push_back(info(f));
    }
    return o;
}

cv::Mat readColour(const std::string& path) {
    cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
    if (m.empty()) throw FormatError(path, "", "cannot read the image");
    return m;
}

ui::CalibrationStepOutcome runLaser(State& s, const ui::CalibrationInputs& in, ProgressSink* progress) {
    if (in.laserOnImages.empty() || in.laserOnImages.size() != in.laserOffImages.size())
        return {false,
                "need one laser-off image per laser-on image (got " + std::to_string(in.laserOnImages.size()) + " on, " +
                    std::to_string(in.laserOffImages.size()) + " off)",
                {}};
    std::vector<hw::LaserBoardView> views;
    for (std::size_t i = 0; i < in.laserOnImages.size(); ++i) {
        hw::LaserBoardView v;
        v.name = in.laserOnImages[i];
        v.laserOn = readColour(in.laserOnImages[i]);
        v.laserOff = readColour(in.laserOffImages[i]);
        if (in.roiWidth > 0 && in.roiHeight > 0) v.roi = cv::Rect(in.roiX, in.roiY, in.roiWidth, in.roiHeight);
        views.push_back(std::move(v));
    }
    hw::ExtractionParams ep;
    ep.direction = in.stripePerRow ? hw::ScanDirection::PerRow : hw::ScanDirection::PerColumn;
    ep.threshold = 15;  // webcam stripes on a printed board are weak
    ep.minPeak = 30;
    const auto report = s.procedure.runLaserPlane(views, hw::ChessboardParams{}, ep, hw::PlaneFitParams{}, progress);
    ui::CalibrationStepOutcome o = fromReport(report);
    for (const auto& f : report.figures) {
        if (f.name == "plane rms") o.figures.push_back(check(f, below(s.limits.planeRmsMm, "mm"), f.value < s.limits.planeRmsMm));
        else o.figures.push_back(info(f));
    }
    return o;
}

// Moves the stage to `targets` and returns the pose read back after it settled.
StagePose moveTo(MotionStage& stage, const SessionDevices& d, const std::vector<AxisTarget>& targets) {
    stage.moveAbsolute(targets);
    if (!stage.waitInPosition(std::chrono::steady_clock::now() + std::chrono::seconds(20)))
        throw DeviceError("stage: move did not settle within 20 s");
    const StageStatus st = stage.status();
    StagePose pose;
    pose.xMm = st.axes[stage.axisIndex(d.xAxis)].position;
    pose.yMm = st.axes[stage.axisIndex(d.yAxis)].position;
    pose.aDeg = st.axes[stage.axisIndex(d.rotaryAxis)].position;
    return pose;
}

// The simulator's target: a point fixed on the stage, seen in the machine frame through the
// simulator's true kinematics, with 0.01 mm measurement noise.
Eigen::Vector3d measureTarget(State& s, const SessionDevices& d, const StagePose& pose) {
    const Eigen::Vector3d onStage(30.0, 10.0, 5.0);
    std::normal_distribution<double> noise(0.0, 0.01);
    return d.kinematics.stageToMachine(pose) * onStage + Eigen::Vector3d(noise(s.rng), noise(s.rng), noise(s.rng));
}

ui::CalibrationStepOutcome runStage(State& s, ui::CalibrationStepKind kind, ProgressSink* progress) {
    if (!s.devices || !s.devices->devices().stage)
        return {false, "no stage: connect the devices first (Devices > Connect)", {}};
    if (!s.devices->isSimulated())
        return {false, "the stage steps need a target tracker, which this build has only for the simulated devices", {}};
    const SessionDevices d = s.devices->devices();
    MotionStage& stage = *d.stage;
    ui::CalibrationStepOutcome o;
    if (kind == ui::CalibrationStepKind::StageRotaryAxis) {
        std::vector<Eigen::Vector3d> positions;
        std::vector<double> angles;
        for (int k = 0; k < 6; ++k) {
            if (isCancelled(progress)) return {false, "cancelled", {}};
            const StagePose pose = moveTo(stage, d, {{d.xAxis, 0.0}, {d.yAxis, 0.0}, {d.rotaryAxis, 30.0 * k}});
            positions.push_back(measureTarget(s, d, pose));
            angles.push_back(pose.aDeg);
            reportProgress(progress, (k + 1) / 7.0, "rotary axis");
        }
        moveTo(stage, d, {{d.rotaryAxis, 0.0}});
        const auto report = s.procedure.runStageRotaryAxis(positions, angles);
        o = fromReport(report);
        for (const auto& f : report.figures) {
            if (f.name == "circle rms") o.figures.push_back(check(f, below(s.limits.stageRmsMm, "mm"), f.value < s.limits.stageRmsMm));
            else o.figures.push_back(info(f));
        }
        if (report.ok) {
            const Eigen::Vector3d fitted = s.procedure.calibration().stage.axisDirection;
            const double err = std::acos(std::min(1.0, std::fabs(fitted.dot(d.kinematics.axisDirection.normalized())))) * 180.0 / kPi;
            o.figures.push_back({"axis direction vs simulator truth", err, "deg", below(s.limits.axisAngleDeg, "deg"), err < s.limits.axisAngleDeg});
        }
    } else {
        std::vector<Eigen::Vector3d> xp, yp;
        std::vector<double> xc, yc;
        for (int k = 0; k < 5; ++k) {
            if (isCancelled(progress)) return {false, "cancelled", {}};
            const double c = -20.0 + 10.0 * k;
            xp.push_back(measureTarget(s, d, moveTo(stage, d, {{d.xAxis, c}, {d.yAxis, 0.0}, {d.rotaryAxis, 0.0}})));
            xc.push_back(c);
            reportProgress(progress, (k + 1) / 11.0, "X axis");
        }
        for (int k = 0; k < 5; ++k) {
            if (isCancelled(progress)) return {false, "cancelled", {}};
            const double c = -20.0 + 10.0 * k;
            yp.push_back(measureTarget(s, d, moveTo(stage, d, {{d.xAxis, 0.0}, {d.yAxis, c}})));
            yc.push_back(c);
            reportProgress(progress, (k + 6) / 11.0, "Y axis");
        }
        moveTo(stage, d, {{d.xAxis, 0.0}, {d.yAxis, 0.0}});
        const auto report = s.procedure.runStageLinearAxes(xp, xc, yp, yc);
        o = fromReport(report);
        const std::string scaleRule = "1 +- " + formatNumber(s.limits.scaleTolerance, 3);
        const std::string angleRule = "90 +- " + formatNumber(s.limits.axisAngleDeg, 3) + " deg";
        for (const auto& f : report.figures) {
            if (f.unit == "mm") o.figures.push_back(check(f, below(s.limits.stageRmsMm, "mm"), f.value < s.limits.stageRmsMm));
            else if (f.unit == "mm/mm") o.figures.push_back(check(f, scaleRule, std::fabs(f.value - 1.0) < s.limits.scaleTolerance));
            else if (f.unit == "deg") o.figures.push_back(check(f, angleRule, std::fabs(f.value - 90.0) < s.limits.axisAngleDeg));
            else o.figures.push_back(info(f));
        }
    }
    reportProgress(progress, 1.0, "done");
    return o;
}

}  // namespace

ui::CalibrationService calibrationService(std::shared_ptr<DeviceSet> devices, const CalibrationThresholds& thresholds) {
    auto state = std::make_shared<State>();
    state->devices = std::move(devices);
    state->limits = thresholds;
    ui::CalibrationService s;
    s.run = [state](ui::CalibrationStepKind kind, const ui::CalibrationInputs& in, ProgressSink* progress) {
        std::lock_guard<std::mutex> lock(state->mutex);
        try {
            switch (kind) {
            case ui::CalibrationStepKind::CameraIntrinsics: return runCamera(*state, in, progress);
            case ui::CalibrationStepKind::LaserPlane: return runLaser(*state, in, progress);
            default: return runStage(*state, kind, progress);
            }
        } catch (const std::exception& e) {
            return ui::CalibrationStepOutcome{false, e.what(), {}};
        }
    };
    const auto steps = hw::CalibrationProcedure::steps();
    s.title = [steps](ui::CalibrationStepKind k) { return steps[std::size_t(int(k))].title; };
    s.instructions = [steps](ui::CalibrationStepKind k) {
        std::string text = steps[std::size_t(int(k))].instructions;
        if (k == ui::CalibrationStepKind::StageRotaryAxis || k == ui::CalibrationStepKind::StageLinearAxes)
            text += " Run moves the stage by itself (keep clear of it); on the simulator the target is measured by the simulator.";
        return text;
    };
    s.save = [state](const std::string& path) {
        std::lock_guard<std::mutex> lock(state->mutex);
        state->procedure.calibration().save(path);
    };
    return s;
}

}  // namespace qs::app
