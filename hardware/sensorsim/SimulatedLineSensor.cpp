#include "hardware/sensorsim/SimulatedLineSensor.h"

#include "core/common/Error.h"
#include "hardware/laser/Triangulator.h"
#include "hardware/sensorsim/StripeRenderer.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <random>

namespace qs::hw {

struct SimulatedLineSensor::Impl {
    Impl(const std::shared_ptr<const Scene>& scene, const SimSensorConfig& c, const SensorCalibration& nominal)
        : caster(scene, c.truth), renderer(scene, c.truth, c.image), extractor(c.extraction), triangulator(nominal),
          rng(c.seed), lateral(triangulator.geometry().lateral()) {}

    bool capture(const SimSensorConfig& c, const StagePose& pose, LineProfile& out) {
        std::uniform_real_distribution<double> uni(0.0, 1.0);
        if (c.frameDropout > 0.0 && uni(rng) < c.frameDropout) return false;
        if (c.mode == SimOutputMode::Profiles) {
            caster.cast(pose, c.raysPerProfile, hits);
            std::normal_distribution<double> gauss(0.0, c.pixelNoisePx > 0.0 ? c.pixelNoisePx : 1.0);
            const bool perColumn = c.extraction.direction == ScanDirection::PerColumn;
            const SensorGeometry& g = triangulator.geometry();
            // One pass: stripe point (pixel + noise across the line, peak, quality), then the
            // triangulation in double from that pixel and SensorGeometry::toPlane() with its
            // lateral axis computed once (the same values, the same random draws in the same order).
            out.points.clear();
            out.points.reserve(hits.size());
            const bool pinhole = !triangulator.calibration().intrinsics.hasDistortion();  // once, not per point
            for (const FanHit& h : hits) {
                if (c.pointDropout > 0.0 && uni(rng) < c.pointDropout) continue;
                float u = float(h.pixel.x()), v = float(h.pixel.y());
                if (c.pixelNoisePx > 0.0) (perColumn ? v : u) += float(gauss(rng));
                const float peak = float(std::min(255.0, c.image.stripePeak * h.brightness));
                const float quality = std::min(1.0f, peak / float(c.extraction.qualityPeak));
                Eigen::Vector3d pm;
                if (!pixelToMachine(pinhole, u, v, pm)) continue;
                const Eigen::Vector3d w = pm - g.laserOrigin;
                out.points.push_back({float(w.dot(lateral)), float(w.dot(g.fanDirection)), peak, quality});
            }
        } else {
            if (background.empty()) renderer.renderBackground(background, rng);
            renderer.render(pose, image, rng);
            extractor.extract(image, background, stripe);
            if (c.pointDropout > 0.0) {
                auto& p = stripe.points;
                p.erase(std::remove_if(p.begin(), p.end(), [&](const StripePoint&) { return uni(rng) < c.pointDropout; }), p.end());
            }
            triangulator.triangulate(stripe, out);
        }
        return true;
    }

    /// Triangulator::pixelToMachine(): for a lens without distortion (`pinhole`, i.e. the nominal
    /// intrinsics' !hasDistortion()) inline here, with the same operations
    /// (CameraIntrinsics::normalize() is then one division per axis), else the call.
    bool pixelToMachine(bool pinhole, double u, double v, Eigen::Vector3d& pm) const {
        const SensorCalibration& cal = triangulator.calibration();
        const CameraIntrinsics& K = cal.intrinsics;
        if (!pinhole) return triangulator.pixelToMachine(u, v, pm);
        const Eigen::Vector3d dir((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        double t;
        if (!cal.laserPlaneCamera.intersectRayFromOrigin(dir, t)) return false;
        pm = cal.cameraToMachine * Eigen::Vector3d(t * dir);
        return true;
    }

    LaserFanCaster caster;
    StripeRenderer renderer;
    LineExtractor extractor;
    Triangulator triangulator;
    std::mt19937_64 rng;
    Eigen::Vector3d lateral;  // triangulator.geometry().lateral(), once
    std::vector<FanHit> hits;
    ExtractionResult stripe;
    cv::Mat image, background;
};

// The camera view of cameraImage(): its own renderer, extractor and random stream.
struct SimulatedLineSensor::Preview {
    Preview(const std::shared_ptr<const Scene>& scene, const SimSensorConfig& c, const SensorCalibration& nominal)
        : renderer(scene, c.truth, c.image), extractor(c.extraction), triangulator(nominal), rng(c.seed + 0x9e3779b9ULL) {}
    StripeRenderer renderer;
    LineExtractor extractor;
    Triangulator triangulator;
    std::mt19937_64 rng;
    ExtractionResult stripe;
    cv::Mat image, background, red;
};

SimulatedLineSensor::SimulatedLineSensor(std::shared_ptr<const Scene> scene, SimSensorConfig config)
    : m_scene(std::move(scene)), m_config(std::move(config)) {
    if (!m_scene) throw InvalidArgument("SimulatedLineSensor: scene is null");
    m_config.validate();
    m_nominal = m_config.nominal();
    m_impl = std::make_unique<Impl>(m_scene, m_config, m_nominal);
}

SimulatedLineSensor::~SimulatedLineSensor() { stop(); }

SensorModel SimulatedLineSensor::model() const {
    SensorModel m;
    m.name = m_config.name;
    m.fanMinDeg = m_config.truth.fanMinDeg;
    m.fanMaxDeg = m_config.truth.fanMaxDeg;
    m.nominalPointsPerLine = m_config.mode == SimOutputMode::Profiles
                                 ? m_config.raysPerProfile
                                 : (m_config.extraction.direction == ScanDirection::PerColumn ? m_config.truth.intrinsics.widthPx
                                                                                              : m_config.truth.intrinsics.heightPx);
    return m;
}

SensorGeometry SimulatedLineSensor::geometry() const { return m_nominal.geometry(); }

void SimulatedLineSensor::setPoseSource(PoseSource source) {
    if (isRunning()) throw InvalidArgument("SimulatedLineSensor::setPoseSource: sensor is running; call stop() first");
    std::lock_guard<std::mutex> lock(m_poseMutex);
    m_poseSource = std::move(source);
    m_timedPoseSource = nullptr;
}

void SimulatedLineSensor::setTimedPoseSource(TimedPoseSource source) {
    if (isRunning()) throw InvalidArgument("SimulatedLineSensor::setTimedPoseSource: sensor is running; call stop() first");
    std::lock_guard<std::mutex> lock(m_poseMutex);
    m_timedPoseSource = std::move(source);
    m_poseSource = nullptr;
}

void SimulatedLineSensor::setStagePose(const StagePose& pose) {
    std::lock_guard<std::mutex> lock(m_poseMutex);
    m_pose = pose;
}

void SimulatedLineSensor::setLaserSource(LaserSource source) {
    if (isRunning()) throw InvalidArgument("SimulatedLineSensor::setLaserSource: sensor is running; call stop() first");
    std::lock_guard<std::mutex> lock(m_poseMutex);
    m_laserSource = std::move(source);
}

std::optional<CameraImage> SimulatedLineSensor::cameraImage() {
    StagePose pose;
    bool laserOn = true;
    {
        std::lock_guard<std::mutex> lock(m_poseMutex);
        pose = m_timedPoseSource ? m_timedPoseSource().pose : m_poseSource ? m_poseSource() : m_pose;
        if (m_laserSource) laserOn = m_laserSource();
    }
    std::lock_guard<std::mutex> lock(m_previewMutex);
    if (!m_preview) m_preview = std::make_unique<Preview>(m_scene, m_config, m_nominal);
    Preview& p = *m_preview;
    if (p.background.empty()) p.renderer.renderBackground(p.background, p.rng);
    CameraImage out;
    out.timestampS = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    out.laserOn = laserOn;
    out.profile.sensorId = m_config.sensorId;
    out.profile.timestampS = out.timestampS;
    if (laserOn) {
        p.renderer.render(pose, p.image, p.rng);
        p.extractor.extract(p.image, p.background, p.stripe);
        for (const StripePoint& sp : p.stripe.points) out.line.push_back({sp.u, sp.v});
        p.triangulator.triangulate(p.stripe, out.profile);
    } else {
        p.renderer.renderBackground(p.image, p.rng);
    }
    cv::extractChannel(p.image, p.red, 2);  // BGR: the laser is red
    out.width = p.red.cols;
    out.height = p.red.rows;
    out.pixels.resize(std::size_t(out.width) * std::size_t(out.height));
    for (int v = 0; v < out.height; ++v)
        std::copy_n(p.red.ptr<std::uint8_t>(v), out.width, out.pixels.data() + std::size_t(v) * std::size_t(out.width));
    return out;
}

bool SimulatedLineSensor::captureProfile(const StagePose& pose, LineProfile& out) {
    if (m_thread.joinable()) throw InvalidArgument("SimulatedLineSensor::captureProfile: sensor is streaming; call stop() first");
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    countFrame();
    const std::int64_t seq = m_sequence++;
    if (!m_impl->capture(m_config, pose, out)) {
        countDrop();
        return false;
    }
    out.sequence = seq;
    out.timestampS = t;
    out.sensorId = m_config.sensorId;
    out.droppedFrames = status().framesDropped;
    return true;
}

void SimulatedLineSensor::start() {
    if (m_thread.joinable()) return;
    beginRun();
    m_stop = false;
    m_thread = std::thread([this] { run(); });
}

void SimulatedLineSensor::stop() {
    if (!m_thread.joinable()) return;
    {
        std::lock_guard<std::mutex> lock(m_wakeMutex);
        m_stop = true;
    }
    m_wake.notify_all();
    m_thread.join();
    if (status().state == SensorState::Running) setState(SensorState::Stopped, "stopped by user");
}

void SimulatedLineSensor::run() {
    using Clock = std::chrono::steady_clock;
    auto next = Clock::now();
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(m_config.framePeriodS));
    try {
        while (!m_stop) {
            StagePose pose;
            double t = 0.0;
            {
                std::lock_guard<std::mutex> lock(m_poseMutex);
                if (m_timedPoseSource) {
                    // The frame shows the stage where the pose source saw it: stamp it with that
                    // time, not with when this thread got round to rendering it.
                    const TimedPose tp = m_timedPoseSource();
                    pose = tp.pose;
                    t = tp.validAtS;
                } else {
                    pose = m_poseSource ? m_poseSource() : m_pose;
                    t = std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
                }
            }
            countFrame();
            LineProfile p;
            const std::int64_t seq = m_sequence++;
            if (m_impl->capture(m_config, pose, p)) {
                p.sequence = seq;
                p.timestampS = t;
                p.sensorId = m_config.sensorId;
                publish(std::move(p));
            } else {
                countDrop();
            }
            // Frame pacing (not synchronisation): wait for the next frame time or stop().
            next += period;
            std::unique_lock<std::mutex> lock(m_wakeMutex);
            m_wake.wait_until(lock, next, [this] { return m_stop.load(); });
        }
    } catch (const std::exception& e) {
        setState(SensorState::Faulted, std::string("simulated sensor failed: ") + e.what());
    }
}

}  // namespace qs::hw
