#include "app/gui/CalibrationWiring.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "hardware/laser/CalibrationProcedure.h"
#include "hardware/laser/StageCalibration.h"
#include "hardware/sensorsim/CalibrationTargetPoses.h"
#include "hardware/sensorsim/CalibrationTargetRenderer.h"
#include "hardware/sensorsim/CalibrationTargetTruth.h"
#include "hardware/sensorsim/SimulatedLineSensor.h"

#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>
#include <random>
#include <set>

namespace qs::app {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Where a step's images come from when the operator captures them: the simulator's renderer
// or a live camera. Both write PNG files (lossless) that the step then reads like images the
// operator added, so captured and loaded images take the same path through the procedure.
class CalibrationCapture {
public:
    virtual ~CalibrationCapture() = default;
    /// Button text; "" = this step cannot capture.
    virtual std::string label(ui::CalibrationStepKind kind) const = 0;
    virtual ui::CalibrationCaptureOutcome capture(ui::CalibrationStepKind kind, const std::filesystem::path& dir,
                                                  ProgressSink* progress) = 0;
    /// The truth the captured images were rendered with; nullptr for a real camera.
    virtual const hw::SensorCalibration* truth() const { return nullptr; }
};

void writePng(const std::filesystem::path& file, const cv::Mat& image) {
    if (!cv::imwrite(file.string(), image)) throw FormatError(file.string(), "", "cannot write the captured image");
}

// The simulated sensor's camera: chessboard views rendered with its TRUE camera model.
class SimulatedCapture : public CalibrationCapture {
public:
    explicit SimulatedCapture(std::shared_ptr<hw::SimulatedLineSensor> sensor)
        : m_sensor(std::move(sensor)), m_renderer(m_sensor->config().truth) {}
    std::string label(ui::CalibrationStepKind kind) const override {
        return kind == ui::CalibrationStepKind::CameraIntrinsics || kind == ui::CalibrationStepKind::LaserPlane
                   ? "Capture from the simulated camera"
                   : "";
    }
    const hw::SensorCalibration* truth() const override { return &m_renderer.truth(); }
    ui::CalibrationCaptureOutcome capture(ui::CalibrationStepKind kind, const std::filesystem::path& dir, ProgressSink* progress) override {
        ui::CalibrationCaptureOutcome o;
        o.replace = true;
        const std::uint64_t seed = ++m_captures;
        hw::BoardPoseParams pp;
        pp.seed = seed;
        std::mt19937_64 rng(seed * 7919);
        if (kind == ui::CalibrationStepKind::CameraIntrinsics) {
            pp.count = kBoardViews;
            const auto poses = hw::intrinsicsBoardPoses(m_renderer, pp);
            for (std::size_t i = 0; i < poses.size(); ++i) {
                if (isCancelled(progress)) return {false, "cancelled", {}, false};
                char name[32];
                std::snprintf(name, sizeof name, "sim-board-%02zu.png", i);
                writePng(dir / name, m_renderer.render(poses[i], false, rng));
                o.inputs.boardImages.push_back((dir / name).string());
                reportProgress(progress, double(i + 1) / double(poses.size()), "rendering chessboard views");
            }
            o.message = "rendered " + std::to_string(poses.size()) + " chessboard views (" + m_sensor->name() +
                        ", true camera model, tilts up to 30 deg, " + formatNumber(hw::workingDistanceMm(m_renderer) * 0.8, 3) + " .. " +
                        formatNumber(hw::workingDistanceMm(m_renderer) * 1.2, 3) + " mm)";
        } else if (kind == ui::CalibrationStepKind::LaserPlane) {
            pp.count = kLaserViews;
            pp.maxTiltDeg = 20.0;
            const auto poses = hw::laserPlaneBoardPoses(m_renderer, pp);
            for (std::size_t i = 0; i < poses.size(); ++i) {
                if (isCancelled(progress)) return {false, "cancelled", {}, false};
                char on[40], off[40];
                std::snprintf(on, sizeof on, "sim-laser-on-%02zu.png", i);
                std::snprintf(off, sizeof off, "sim-laser-off-%02zu.png", i);
                writePng(dir / on, m_renderer.render(poses[i], true, rng));
                writePng(dir / off, m_renderer.render(poses[i], false, rng));
                o.inputs.laserOnImages.push_back((dir / on).string());
                o.inputs.laserOffImages.push_back((dir / off).string());
                reportProgress(progress, double(i + 1) / double(poses.size()), "rendering laser views");
            }
            o.inputs.stripePerRow = m_sensor->config().extraction.direction == hw::ScanDirection::PerRow;
            o.message = "rendered " + std::to_string(poses.size()) + " laser-on / laser-off pairs (" + m_sensor->name() +
                        ", board centre on the true laser plane)";
        } else {
            return {false, "this step needs no images", {}, false};
        }
        o.ok = true;
        return o;
    }

private:
    static constexpr int kBoardViews = 15;
    static constexpr int kLaserViews = 4;
    std::shared_ptr<hw::SimulatedLineSensor> m_sensor;
    hw::CalibrationTargetRenderer m_renderer;
    std::uint64_t m_captures = 0;
};

// A real camera: its latest live frame (LineSensor::cameraImage(); the extraction channel,
// grey), one board pose per capture.
class LiveCameraCapture : public CalibrationCapture {
public:
    explicit LiveCameraCapture(std::shared_ptr<LineSensor> sensor) : m_sensor(std::move(sensor)) {}
    std::string label(ui::CalibrationStepKind kind) const override {
        return kind == ui::CalibrationStepKind::CameraIntrinsics || kind == ui::CalibrationStepKind::LaserPlane ? "Capture from the camera"
                                                                                                                : "";
    }
    ui::CalibrationCaptureOutcome capture(ui::CalibrationStepKind kind, const std::filesystem::path& dir, ProgressSink*) override {
        if (kind == ui::CalibrationStepKind::LaserPlane)
            return {false,
                    "camera '" + m_sensor->name() +
                        "': the laser step needs a laser-off frame of each pose, which the live camera does not keep in this build; "
                        "add laser-on / laser-off image files instead",
                    {},
                    false};
        if (kind != ui::CalibrationStepKind::CameraIntrinsics) return {false, "this step needs no images", {}, false};
        // A stopped camera (the panel is disconnected) is opened for this one frame, so a
        // missing camera is named at once ("no camera found ...").
        bool started = false;
        if (m_sensor->status().state != SensorState::Running) {
            try {
                m_sensor->start();
                started = true;
            } catch (const std::exception& e) {
                return {false, "camera '" + m_sensor->name() + "': " + e.what(), {}, false};
            }
        }
        std::optional<CameraImage> img = m_sensor->cameraImage();
        for (int k = 0; k < 20 && (!img || img->empty()) && m_sensor->isRunning(); ++k) {
            m_sensor->waitProfile(0.1);  // blocks on the sensor's queue until a frame arrived
            img = m_sensor->cameraImage();
        }
        const SensorStatus st = m_sensor->status();
        if (started) m_sensor->stop();
        if (!img || img->empty())
            return {false,
                    "no live frame from camera '" + m_sensor->name() + "' (" + sensorStateName(st.state) +
                        (st.message.empty() ? std::string() : ": " + st.message) +
                        "); it keeps laser-on frames only: switch the laser on, check the camera under Devices, then capture again",
                    {},
                    false};
        const cv::Mat grey(img->height, img->width, CV_8UC1, const_cast<std::uint8_t*>(img->pixels.data()));
        char name[32];
        std::snprintf(name, sizeof name, "live-board-%02d.png", m_count++);
        writePng(dir / name, grey);
        ui::CalibrationCaptureOutcome o;
        o.ok = true;
        o.inputs.boardImages.push_back((dir / name).string());
        o.message = "captured " + std::string(name) + " from camera '" + m_sensor->name() + "' (" + std::to_string(img->width) + " x " +
                    std::to_string(img->height) + "); move the board to the next pose and capture again";
        return o;
    }

private:
    std::shared_ptr<LineSensor> m_sensor;
    int m_count = 0;
};

std::atomic<int> g_captureDirs{0};

struct State {
    ~State() {
        std::error_code ec;
        if (!captureDir.empty()) std::filesystem::remove_all(captureDir, ec);
    }
    std::mutex mutex;
    hw::CalibrationProcedure procedure;
    std::shared_ptr<DeviceSet> devices;
    CalibrationThresholds limits;
    std::mt19937_64 rng{7};
    std::unique_ptr<CalibrationCapture> capture;  // created on first use
    std::filesystem::path captureDir;             // temporary folder of the captured images
    std::set<std::string> simulatedFiles;         // images rendered from the simulator's truth
};

// The capture of the device set's first sensor; nullptr (and `why`) when there is none.
CalibrationCapture* captureFor(State& s, std::string& why) {
    if (s.capture) return s.capture.get();
    if (!s.devices) {
        why = "no devices: connect the devices first (Devices > Connect), or add image files";
        return nullptr;
    }
    const SessionDevices d = s.devices->devices();
    if (d.sensors.empty() || !d.sensors.front()) {
        why = "the device set has no camera sensor; add image files";
        return nullptr;
    }
    if (auto sim = std::dynamic_pointer_cast<hw::SimulatedLineSensor>(d.sensors.front()))
        s.capture = std::make_unique<SimulatedCapture>(std::move(sim));
    else
        s.capture = std::make_unique<LiveCameraCapture>(d.sensors.front());
    return s.capture.get();
}

ui::CalibrationCaptureOutcome captureStep(State& s, ui::CalibrationStepKind kind, ProgressSink* progress) {
    std::string why;
    CalibrationCapture* c = captureFor(s, why);
    if (!c) return {false, why, {}, false};
    if (s.captureDir.empty()) {
        const auto dir = std::filesystem::temp_directory_path() /
                         ("quadscan-calibration-" + std::to_string(::getpid()) + "-" + std::to_string(g_captureDirs++));
        std::filesystem::create_directories(dir);
        s.captureDir = dir;
    }
    ui::CalibrationCaptureOutcome o = c->capture(kind, s.captureDir, progress);
    if (o.ok && c->truth())
        for (const auto* list : {&o.inputs.boardImages, &o.inputs.laserOnImages, &o.inputs.laserOffImages})
            s.simulatedFiles.insert(list->begin(), list->end());
    return o;
}

// The simulator's truth when every image of the step was rendered from it, else nullptr.
const hw::SensorCalibration* truthOf(State& s, const std::vector<std::string>& files) {
    if (!s.capture || !s.capture->truth() || files.empty()) return nullptr;
    for (const auto& f : files)
        if (!s.simulatedFiles.count(f)) return nullptr;
    return s.capture->truth();
}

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

// Run with no images on the simulated devices: capture them first.
bool autoCapture(State& s, ui::CalibrationStepKind kind, ui::CalibrationInputs& in, ProgressSink* progress, std::string& why) {
    if (!s.devices || !s.devices->isSimulated()) return false;
    const ui::CalibrationCaptureOutcome c = captureStep(s, kind, progress);
    if (!c.ok) {
        why = c.message;
        return false;
    }
    why = "no images given: " + c.message;
    if (kind == ui::CalibrationStepKind::CameraIntrinsics) in.boardImages = c.inputs.boardImages;
    else {
        in.laserOnImages = c.inputs.laserOnImages;
        in.laserOffImages = c.inputs.laserOffImages;
        in.roiX = in.roiY = in.roiWidth = in.roiHeight = 0;
        in.stripePerRow = c.inputs.stripePerRow;
    }
    return true;
}

ui::CalibrationStepOutcome runCamera(State& s, const ui::CalibrationInputs& given, ProgressSink* progress) {
    ui::CalibrationInputs in = given;
    std::string why = "add the chessboard images first";
    const bool captured = in.boardImages.empty();
    if (captured && !autoCapture(s, ui::CalibrationStepKind::CameraIntrinsics, in, progress, why)) return {false, why, {}};
    const auto report = s.procedure.runCameraIntrinsics(hw::loadChessboardViews(in.boardImages), hw::CameraCalibrationParams{}, progress);
    ui::CalibrationStepOutcome o = fromReport(report);
    if (captured) o.message = why + "; " + o.message;
    for (const auto& f : report.figures) {
        if (f.name == "reprojection rms") o.figures.push_back(check(f, below(s.limits.reprojectionRmsPx, "px"), f.value < s.limits.reprojectionRmsPx));
        else if (f.name == "worst view rms") o.figures.push_back(check(f, below(s.limits.worstViewRmsPx, "px"), f.value < s.limits.worstViewRmsPx));
        else o.figures.push_back(info(f));
    }
    if (const hw::SensorCalibration* truth = report.ok ? truthOf(s, in.boardImages) : nullptr) {
        const hw::CameraIntrinsics& k = s.procedure.calibration().intrinsics;
        const hw::IntrinsicsVsTruth v = hw::compareIntrinsics(k, truth->intrinsics);
        const CalibrationThresholds& t = s.limits;
        auto within = [](double limit, const char* unit) { return "|error| < " + formatNumber(limit, 3) + " " + unit; };
        o.figures.push_back({"fx vs simulator truth", v.fxErrorPercent, "%", within(t.focalPercent, "%"), std::fabs(v.fxErrorPercent) < t.focalPercent});
        o.figures.push_back({"fy vs simulator truth", v.fyErrorPercent, "%", within(t.focalPercent, "%"), std::fabs(v.fyErrorPercent) < t.focalPercent});
        o.figures.push_back({"cx vs simulator truth", v.cxErrorPx, "px", within(t.principalPointPx, "px"), std::fabs(v.cxErrorPx) < t.principalPointPx});
        o.figures.push_back({"cy vs simulator truth", v.cyErrorPx, "px", within(t.principalPointPx, "px"), std::fabs(v.cyErrorPx) < t.principalPointPx});
        o.figures.push_back({"distortion: projection vs truth (max)", v.projectionMaxPx, "px", below(t.projectionPx, "px"), v.projectionMaxPx < t.projectionPx});
        o.figures.push_back({"k1 (truth " + formatNumber(truth->intrinsics.k1, 4) + ")", k.k1, "", "", true});
        o.message += "; vs simulator truth: fx " + formatNumber(k.fx, 6) + " (" + formatNumber(truth->intrinsics.fx, 6) + "), fy " +
                     formatNumber(k.fy, 6) + " (" + formatNumber(truth->intrinsics.fy, 6) + "), cx " + formatNumber(k.cx, 5) + " (" +
                     formatNumber(truth->intrinsics.cx, 5) + "), cy " + formatNumber(k.cy, 5) + " (" + formatNumber(truth->intrinsics.cy, 5) + ")";
    }
    return o;
}

cv::Mat readColour(const std::string& path) {
    cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
    if (m.empty()) throw FormatError(path, "", "cannot read the image");
    return m;
}

ui::CalibrationStepOutcome runLaser(State& s, const ui::CalibrationInputs& given, ProgressSink* progress) {
    ui::CalibrationInputs in = given;
    std::string why;
    const bool captured = in.laserOnImages.empty() && in.laserOffImages.empty() &&
                          autoCapture(s, ui::CalibrationStepKind::LaserPlane, in, progress, why);
    if (!captured && !why.empty()) return {false, why, {}};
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
    if (captured) o.message = why + "; " + o.message;
    for (const auto& f : report.figures) {
        if (f.name == "plane rms") o.figures.push_back(check(f, below(s.limits.planeRmsMm, "mm"), f.value < s.limits.planeRmsMm));
        else o.figures.push_back(info(f));
    }
    std::vector<std::string> files = in.laserOnImages;
    files.insert(files.end(), in.laserOffImages.begin(), in.laserOffImages.end());
    if (const hw::SensorCalibration* truth = report.ok ? truthOf(s, files) : nullptr) {
        const hw::LaserPlane& t = truth->laserPlaneCamera;
        // The working point: where the camera's optical axis meets the true plane.
        const double zWork = std::fabs(t.normal.z()) > 1e-9 ? t.distanceMm / t.normal.z() : 0.0;
        const hw::PlaneVsTruth v = hw::comparePlane(s.procedure.calibration().laserPlaneCamera, t, Eigen::Vector3d(0, 0, zWork));
        o.figures.push_back({"plane normal vs simulator truth", v.normalAngleDeg, "deg", below(s.limits.planeNormalDeg, "deg"),
                             v.normalAngleDeg < s.limits.planeNormalDeg});
        o.figures.push_back({"plane offset vs simulator truth", v.offsetMm, "mm", below(s.limits.planeOffsetMm, "mm"), v.offsetMm < s.limits.planeOffsetMm});
        o.figures.push_back({"plane error at the working point", v.atPointMm, "mm", "", true});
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
    s.capture = [state](ui::CalibrationStepKind kind, ProgressSink* progress) {
        std::lock_guard<std::mutex> lock(state->mutex);
        try {
            return captureStep(*state, kind, progress);
        } catch (const std::exception& e) {
            return ui::CalibrationCaptureOutcome{false, e.what(), {}, false};
        }
    };
    s.captureLabel = [state](ui::CalibrationStepKind kind) {
        std::lock_guard<std::mutex> lock(state->mutex);
        std::string why;
        CalibrationCapture* c = captureFor(*state, why);
        return c ? c->label(kind) : std::string();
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
