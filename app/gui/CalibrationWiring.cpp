#include "app/gui/CalibrationWiring.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "hardware/camera/CameraLineSensor.h"
#include "hardware/laser/BoardTargetTracker.h"
#include "hardware/laser/CalibrationProcedure.h"
#include "hardware/laser/StageCalibration.h"
#include "hardware/sensorsim/CalibrationTargetPoses.h"
#include "hardware/sensorsim/CalibrationTargetRenderer.h"
#include "hardware/sensorsim/CalibrationTargetTruth.h"
#include "hardware/sensorsim/SimulatedLineSensor.h"

#include <opencv2/imgcodecs.hpp>

#include <unistd.h>

#include <algorithm>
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

    // The stage steps' target camera.
    /// The calibration the sensor works with: its camera-to-machine pose, and the intrinsics
    /// the tracker uses when the camera step has none for this camera.
    virtual hw::SensorCalibration sensorCalibration() const = 0;
    /// Before / after a series of targetImage() calls (a live camera streams meanwhile).
    virtual void beginTarget() {}
    virtual void endTarget() {}
    /// A laser-off camera image (BGR or grey) of the board `boardOnStage` with the stage
    /// settled at `pose`.
    virtual cv::Mat targetImage(const SessionDevices& d, const StagePose& pose, const Eigen::Isometry3d& boardOnStage) = 0;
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
    hw::SensorCalibration sensorCalibration() const override { return m_sensor->nominalCalibration(); }
    // The board rendered with the TRUE camera at the TRUE stage pose (the simulator's
    // kinematics), so the tracker sees what a real camera would.
    cv::Mat targetImage(const SessionDevices& d, const StagePose& pose, const Eigen::Isometry3d& boardOnStage) override {
        const Eigen::Isometry3d boardToCamera =
            m_renderer.truth().cameraToMachine.inverse() * d.kinematics.stageToMachine(pose) * boardOnStage;
        return m_renderer.render(boardToCamera, false, m_targetRng);
    }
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
    std::mt19937_64 m_targetRng{11};
};

// A real camera, one board pose per capture. Camera step: its latest live frame
// (LineSensor::cameraImage(); the extraction channel, grey). Laser step and stage target: whole
// frames of a CameraLineSensor (nextFrame / captureLaserPair), the laser switched through the
// stage output of the device set.
class LiveCameraCapture : public CalibrationCapture {
public:
    LiveCameraCapture(std::shared_ptr<LineSensor> sensor, std::shared_ptr<MotionStage> stage, std::string laserOutput)
        : m_sensor(std::move(sensor)), m_camera(std::dynamic_pointer_cast<hw::CameraLineSensor>(m_sensor)),
          m_stage(std::move(stage)), m_laserOutput(std::move(laserOutput)) {}
    hw::SensorCalibration sensorCalibration() const override {
        if (!m_camera) throw DeviceError("sensor '" + m_sensor->name() + "' is not a camera sensor with a calibration");
        return m_camera->calibration();
    }
    void beginTarget() override { m_targetStarted = startIfStopped(); }
    void endTarget() override {
        if (m_targetStarted) m_sensor->stop();
        m_targetStarted = false;
    }
    cv::Mat targetImage(const SessionDevices&, const StagePose&, const Eigen::Isometry3d&) override {
        if (hasLaserOutput()) m_stage->setOutput(m_laserOutput, false);
        if (m_camera) return m_camera->nextFrame(kFrameTimeoutS, kSettleFrames).image;
        std::optional<CameraImage> img = m_sensor->cameraImage();
        if (!img || img->empty()) throw DeviceError("no live frame from camera '" + m_sensor->name() + "'");
        return cv::Mat(img->height, img->width, CV_8UC1, img->pixels.data()).clone();
    }
    std::string label(ui::CalibrationStepKind kind) const override {
        return kind == ui::CalibrationStepKind::CameraIntrinsics || kind == ui::CalibrationStepKind::LaserPlane ? "Capture from the camera"
                                                                                                                : "";
    }
    ui::CalibrationCaptureOutcome capture(ui::CalibrationStepKind kind, const std::filesystem::path& dir, ProgressSink*) override {
        if (kind == ui::CalibrationStepKind::LaserPlane) return captureLaserPair(dir);
        if (kind != ui::CalibrationStepKind::CameraIntrinsics) return {false, "this step needs no images", {}, false};
        // A stopped camera (the panel is disconnected) is opened for this one frame, so a
        // missing camera is named at once ("no camera found ...").
        bool started = false;
        try {
            started = startIfStopped();
        } catch (const std::exception& e) {
            return {false, e.what(), {}, false};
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
    static constexpr double kFrameTimeoutS = 3.0;
    static constexpr int kSettleFrames = 2;

    bool hasLaserOutput() const {
        if (!m_stage || m_laserOutput.empty()) return false;
        const auto names = m_stage->outputNames();
        return std::find(names.begin(), names.end(), m_laserOutput) != names.end();
    }
    // Starts a stopped camera; returns whether it did. Throws qs::DeviceError naming the camera.
    bool startIfStopped() {
        if (m_sensor->status().state == SensorState::Running) return false;
        try {
            m_sensor->start();
        } catch (const std::exception& e) {
            throw DeviceError("camera '" + m_sensor->name() + "': " + e.what());
        }
        return true;
    }
    // Laser step: a laser-on and a laser-off frame of the pose the board is in now.
    ui::CalibrationCaptureOutcome captureLaserPair(const std::filesystem::path& dir) {
        if (!m_camera)
            return {false, "sensor '" + m_sensor->name() + "' gives no whole camera frames; add laser-on / laser-off image files", {}, false};
        if (!hasLaserOutput())
            return {false,
                    "camera '" + m_sensor->name() + "': the laser step switches the laser through the stage output '" + m_laserOutput +
                        "', which the stage " + (m_stage ? "does not have" : "is not connected for") +
                        "; add laser-on / laser-off image files instead",
                    {},
                    false};
        bool started = false;
        hw::CameraLineSensor::LaserFramePair pair;
        try {
            started = startIfStopped();
            pair = m_camera->captureLaserPair([this](bool on) { m_stage->setOutput(m_laserOutput, on); }, kFrameTimeoutS, kSettleFrames);
        } catch (const std::exception& e) {
            if (started) m_sensor->stop();
            return {false, e.what(), {}, false};
        }
        if (started) m_sensor->stop();
        char on[40], off[40];
        std::snprintf(on, sizeof on, "live-laser-on-%02d.png", m_laserCount);
        std::snprintf(off, sizeof off, "live-laser-off-%02d.png", m_laserCount++);
        writePng(dir / on, pair.laserOn.image);
        writePng(dir / off, pair.laserOff.image);
        ui::CalibrationCaptureOutcome o;
        o.ok = true;
        o.inputs.laserOnImages.push_back((dir / on).string());
        o.inputs.laserOffImages.push_back((dir / off).string());
        o.message = "captured " + std::string(on) + " / " + off + " from camera '" + m_sensor->name() + "' (" +
                    std::to_string(pair.laserOn.image.cols) + " x " + std::to_string(pair.laserOn.image.rows) +
                    ", laser switched by the stage output '" + m_laserOutput +
                    "', left off); move the board to the next pose and capture again";
        return o;
    }

    std::shared_ptr<LineSensor> m_sensor;
    std::shared_ptr<hw::CameraLineSensor> m_camera;  // null when the sensor is no CameraLineSensor
    std::shared_ptr<MotionStage> m_stage;
    std::string m_laserOutput;
    int m_count = 0;
    int m_laserCount = 0;
    bool m_targetStarted = false;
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
    std::unique_ptr<CalibrationCapture> capture;  // created on first use
    std::filesystem::path captureDir;             // temporary folder of the captured images
    std::set<std::string> simulatedFiles;         // images rendered from the simulator's truth
    hw::BoardTargetParams target;                 // the stage steps' chessboard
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
        s.capture = std::make_unique<LiveCameraCapture>(d.sensors.front(), d.stage, d.laserOutput);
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

// Where the stage steps' chessboard lies: flat on the table (board z down, away from the
// camera above), its long side along stage -Y (image x), its centre kBoardCentreOnStage.
// With the standard simulated camera this keeps the whole board (margin included) in the
// image at A = -60 .. 90 deg and at X, Y = -20 .. 20 mm, seen about 27 deg off its normal.
const Eigen::Vector3d kBoardCentreOnStage(40.0, 0.0, 0.0);
constexpr double kRotaryStartDeg = -60.0, kRotaryStepDeg = 30.0;
constexpr int kRotarySteps = 6;

Eigen::Isometry3d boardOnStage(const hw::BoardTargetParams& target) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear().col(0) = -Eigen::Vector3d::UnitY();
    t.linear().col(1) = -Eigen::Vector3d::UnitX();
    t.linear().col(2) = -Eigen::Vector3d::UnitZ();
    const hw::ChessboardParams& b = target.board;
    const Eigen::Vector3d gridCentre(0.5 * (b.innerCornersX - 1) * b.squareMm, 0.5 * (b.innerCornersY - 1) * b.squareMm, 0.0);
    t.translation() = kBoardCentreOnStage - t.linear() * gridCentre;
    return t;
}

// A stage pose's rotary reading near the commanded angle (a wrapping axis reads -60 as 300).
double unwrapNear(double readDeg, double commandDeg) { return commandDeg + std::remainder(readDeg - commandDeg, 360.0); }

// endTarget() on every way out of a stage step.
struct TargetSeries {
    explicit TargetSeries(CalibrationCapture& c) : capture(c) { capture.beginTarget(); }
    ~TargetSeries() { capture.endTarget(); }
    CalibrationCapture& capture;
};

// The stage steps' target measurements: one tracked board per stage pose, machine frame.
struct TargetRun {
    State& s;
    const SessionDevices& d;
    CalibrationCapture& capture;
    hw::CameraIntrinsics intrinsics;
    Eigen::Isometry3d cameraToMachine;
    std::vector<std::string> notFound;  // messages of the views without a board
    double worstRmsPx = 0.0;
    int found = 0;

    std::optional<Eigen::Vector3d> observe(const StagePose& pose, const std::string& view) {
        const hw::BoardTargetView v{view, capture.targetImage(d, pose, boardOnStage(s.target))};
        const hw::BoardTargetObservation o = hw::observeBoardTarget(v, intrinsics, cameraToMachine, s.target);
        if (!o.found) {
            notFound.push_back(o.message);
            return std::nullopt;
        }
        ++found;
        worstRmsPx = std::max(worstRmsPx, o.reprojectionRmsPx);
        return o.pointMachineMm;
    }
    std::string missing() const {
        std::string m;
        for (const auto& n : notFound) m += "; " + n;
        return m;
    }
};

ui::CalibrationStepOutcome runStage(State& s, ui::CalibrationStepKind kind, ProgressSink* progress) {
    if (!s.devices || !s.devices->devices().stage)
        return {false, "no stage: connect the devices first (Devices > Connect)", {}};
    std::string why;
    CalibrationCapture* cap = captureFor(s, why);
    if (!cap) return {false, why, {}};
    const SessionDevices d = s.devices->devices();
    MotionStage& stage = *d.stage;
    const hw::SensorCalibration sensorCal = cap->sensorCalibration();
    // The intrinsics: the camera step's when they are for this camera's image size, else the
    // sensor's own calibration (e.g. the camera step ran on images of another camera).
    TargetRun run{s, d, *cap, sensorCal.intrinsics, sensorCal.cameraToMachine, {}, 0.0, 0};
    std::string intrinsicsFrom = "the sensor's calibration";
    if (s.procedure.done(hw::CalibrationStep::CameraIntrinsics)) {
        const hw::CameraIntrinsics& k = s.procedure.calibration().intrinsics;
        if (k.widthPx == run.intrinsics.widthPx && k.heightPx == run.intrinsics.heightPx) {
            run.intrinsics = k;
            intrinsicsFrom = "the camera step";
        } else {
            intrinsicsFrom = "the sensor's calibration (the camera step's are for " + std::to_string(k.widthPx) + " x " +
                             std::to_string(k.heightPx) + " px images, this camera's for " + std::to_string(run.intrinsics.widthPx) +
                             " x " + std::to_string(run.intrinsics.heightPx) + ")";
        }
    }
    s.procedure.setCameraToMachine(sensorCal.cameraToMachine);
    const TargetSeries series(*cap);
    const std::string tracked = "chessboard target " + std::to_string(s.target.board.innerCornersX) + " x " +
                                std::to_string(s.target.board.innerCornersY) + ", " + formatNumber(s.target.board.squareMm, 3) + " mm";
    const std::string usedIntrinsics = "intrinsics from " + intrinsicsFrom;
    const hw::SensorCalibration* truth = cap->truth();
    ui::CalibrationStepOutcome o;
    auto targetFigures = [&](int views) {
        o.figures.push_back({"board reprojection rms (worst view)", run.worstRmsPx, "px", below(s.limits.worstViewRmsPx, "px"),
                             run.worstRmsPx < s.limits.worstViewRmsPx});
        o.figures.push_back({"views without board", double(views - run.found), "views", "", true});
    };
    if (kind == ui::CalibrationStepKind::StageRotaryAxis) {
        std::vector<Eigen::Vector3d> positions;
        std::vector<double> angles;
        for (int k = 0; k < kRotarySteps; ++k) {
            if (isCancelled(progress)) return {false, "cancelled", {}};
            const double cmd = kRotaryStartDeg + kRotaryStepDeg * k;
            const StagePose pose = moveTo(stage, d, {{d.xAxis, 0.0}, {d.yAxis, 0.0}, {d.rotaryAxis, cmd}});
            if (const auto p = run.observe(pose, "rotary A = " + formatNumber(cmd, 4) + " deg")) {
                positions.push_back(*p);
                angles.push_back(unwrapNear(pose.aDeg, cmd));
            }
            reportProgress(progress, (k + 1) / double(kRotarySteps + 1), "rotary axis: tracking the board");
        }
        moveTo(stage, d, {{d.rotaryAxis, 0.0}});
        if (run.found < 4)
            return {false, "the " + tracked + " was found in " + std::to_string(run.found) + " of " + std::to_string(kRotarySteps) +
                               " rotary poses (need >= 4); " + usedIntrinsics + run.missing(),
                    {}};
        const auto report = s.procedure.runStageRotaryAxis(positions, angles);
        o = fromReport(report);
        o.message += "; " + tracked + ", " + usedIntrinsics + run.missing();
        for (const auto& f : report.figures) {
            if (f.name == "circle rms") o.figures.push_back(check(f, below(s.limits.stageRmsMm, "mm"), f.value < s.limits.stageRmsMm));
            else o.figures.push_back(info(f));
        }
        targetFigures(kRotarySteps);
        if (report.ok && truth) {
            const StageKinematics& fit = s.procedure.calibration().stage;
            const Eigen::Vector3d r = d.kinematics.axisDirection.normalized();
            const double err = std::acos(std::min(1.0, std::fabs(fit.axisDirection.dot(r)))) * 180.0 / kPi;
            o.figures.push_back({"axis direction vs simulator truth", err, "deg", below(s.limits.axisAngleDeg, "deg"), err < s.limits.axisAngleDeg});
            const Eigen::Vector3d off = fit.axisPoint - d.kinematics.axisPoint;
            const double dist = (off - off.dot(r) * r).norm();
            o.figures.push_back({"axis position vs simulator truth", dist, "mm", below(s.limits.axisPositionMm, "mm"), dist < s.limits.axisPositionMm});
        }
    } else {
        std::vector<Eigen::Vector3d> xp, yp;
        std::vector<double> xc, yc;
        for (int k = 0; k < 5; ++k) {
            if (isCancelled(progress)) return {false, "cancelled", {}};
            const double c = -20.0 + 10.0 * k;
            const StagePose pose = moveTo(stage, d, {{d.xAxis, c}, {d.yAxis, 0.0}, {d.rotaryAxis, 0.0}});
            if (const auto p = run.observe(pose, "X = " + formatNumber(c, 4) + " mm")) {
                xp.push_back(*p);
                xc.push_back(pose.xMm);
            }
            reportProgress(progress, (k + 1) / 11.0, "X axis: tracking the board");
        }
        for (int k = 0; k < 5; ++k) {
            if (isCancelled(progress)) return {false, "cancelled", {}};
            const double c = -20.0 + 10.0 * k;
            const StagePose pose = moveTo(stage, d, {{d.xAxis, 0.0}, {d.yAxis, c}});
            if (const auto p = run.observe(pose, "Y = " + formatNumber(c, 4) + " mm")) {
                yp.push_back(*p);
                yc.push_back(pose.yMm);
            }
            reportProgress(progress, (k + 6) / 11.0, "Y axis: tracking the board");
        }
        moveTo(stage, d, {{d.xAxis, 0.0}, {d.yAxis, 0.0}});
        if (xp.size() < 3 || yp.size() < 3)
            return {false, "the " + tracked + " was found in " + std::to_string(xp.size()) + " of 5 X and " + std::to_string(yp.size()) +
                               " of 5 Y poses (need >= 3 each); " + usedIntrinsics + run.missing(),
                    {}};
        const auto report = s.procedure.runStageLinearAxes(xp, xc, yp, yc);
        o = fromReport(report);
        o.message += "; " + tracked + ", " + usedIntrinsics + run.missing();
        const std::string scaleRule = "1 +- " + formatNumber(s.limits.scaleTolerance, 3);
        const std::string angleRule = "90 +- " + formatNumber(s.limits.axisAngleDeg, 3) + " deg";
        for (const auto& f : report.figures) {
            if (f.unit == "mm") o.figures.push_back(check(f, below(s.limits.stageRmsMm, "mm"), f.value < s.limits.stageRmsMm));
            else if (f.unit == "mm/mm") o.figures.push_back(check(f, scaleRule, std::fabs(f.value - 1.0) < s.limits.scaleTolerance));
            else if (f.unit == "deg") o.figures.push_back(check(f, angleRule, std::fabs(f.value - 90.0) < s.limits.axisAngleDeg));
            else o.figures.push_back(info(f));
        }
        targetFigures(10);
        if (report.ok && truth) {
            const StageKinematics& fit = s.procedure.calibration().stage;
            auto angle = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / kPi;
            };
            const double ex = angle(fit.xDirection, d.kinematics.xDirection), ey = angle(fit.yDirection, d.kinematics.yDirection);
            o.figures.push_back({"x direction vs simulator truth", ex, "deg", below(s.limits.axisAngleDeg, "deg"), ex < s.limits.axisAngleDeg});
            o.figures.push_back({"y direction vs simulator truth", ey, "deg", below(s.limits.axisAngleDeg, "deg"), ey < s.limits.axisAngleDeg});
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
            text += " Target: the chessboard (11 x 6 inner corners, 13 mm) flat on the table with the part removed, its centre about"
                    " 40 mm from the rotary axis towards +X, its long side along Y. Run switches the laser off and moves the stage by"
                    " itself (keep clear of it): A = -60 .. 90 deg in 30 deg steps, or X and Y = -20 .. 20 mm in 10 mm steps; at each"
                    " pose the camera image is searched for the board, whose pose (solvePnP) gives the target position. On the"
                    " simulator the camera image is rendered with the true camera at the true stage pose.";
        return text;
    };
    s.save = [state](const std::string& path) {
        std::lock_guard<std::mutex> lock(state->mutex);
        state->procedure.calibration().save(path);
    };
    return s;
}

}  // namespace qs::app
