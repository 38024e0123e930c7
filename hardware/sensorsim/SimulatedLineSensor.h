#pragma once
/// \file SimulatedLineSensor.h
/// A line-laser sensor simulated by ray casting a qs::Scene (the objects on the stage).
///
/// For each profile the laser fan is cast from the laser origin (machine frame, moved into the
/// stage frame by the current stage pose) onto the scene; a hit gives a point only when the
/// camera sees it: the surface faces the camera, the point projects into the image, and no
/// object lies between the point and the camera centre (occlusion / shadowing give real gaps).
/// Profiles mode projects each visible hit into the true camera, adds pixel noise across the
/// stripe and triangulates with the nominal calibration; Images mode renders the stripe image
/// (StripeRenderer) and runs the real LineExtractor + Triangulator on it.
/// The rendering state lives behind a pimpl, but SimSensorConfig holds ExtractionParams, whose
/// ROI is a cv::Rect: includers need the OpenCV core headers on their include path.

#include "core/device/LineSensor.h"
#include "core/scene/Scene.h"
#include "hardware/sensorsim/SimSensorConfig.h"

#include <functional>
#include <memory>
#include <thread>

namespace qs::hw {

class SimulatedLineSensor : public LineSensor {
public:
    using PoseSource = std::function<StagePose()>;
    /// A stage pose and the steady-clock time it is valid at (seconds since the steady clock's
    /// epoch, the LineProfile::timestampS base), e.g. a stage poll and its timestamp.
    struct TimedPose {
        StagePose pose;
        double validAtS = 0.0;
    };
    using TimedPoseSource = std::function<TimedPose()>;
    /// Whether the laser is on (e.g. the stage output "laser"); read by cameraImage().
    using LaserSource = std::function<bool()>;

    /// Throws qs::InvalidArgument for a null scene or a bad config.
    SimulatedLineSensor(std::shared_ptr<const Scene> scene, SimSensorConfig config);
    ~SimulatedLineSensor() override;

    std::string name() const override { return m_config.name; }
    SensorModel model() const override;
    /// The nominal (reported) geometry, machine frame.
    SensorGeometry geometry() const override;
    void start() override;
    void stop() override;

    /// Where the streaming thread reads the stage pose before each frame (e.g. the stage driver);
    /// unset: the pose given by setStagePose(). Call while stopped.
    /// The frame is timestamped right after the source returns, so the source must give the
    /// pose of that moment (a stale pose, such as the last poll of a busy stage thread, would be
    /// stamped with a later time: the pose error grows with the staleness; use a TimedPoseSource).
    void setPoseSource(PoseSource source);
    /// Like setPoseSource, but each frame is timestamped with the time its pose is valid at, so
    /// a frame's timestamp and the pose it was rendered at agree however late the thread runs
    /// (what a real sensor does: the stage is where it is at the exposure). Replaces a
    /// PoseSource. Call while stopped.
    void setTimedPoseSource(TimedPoseSource source);
    void setStagePose(const StagePose& pose);
    /// Where cameraImage() reads the laser state; unset: always on. Streaming profiles do not
    /// depend on it (the session switches the laser itself). Call while stopped.
    void setLaserSource(LaserSource source);

    /// Renders the camera image at the current pose (pose source or setStagePose) with
    /// StripeRenderer, laser on or off as the laser source says, and extracts the line with the
    /// configured LineExtractor (background: a rendered laser-off frame). Works streaming or
    /// not, in either output mode; uses its own renderer and random stream, so it does not
    /// change the streamed profiles. Thread safe (serialised); costs one render + extraction.
    std::optional<CameraImage> cameraImage() override;

    /// Captures one profile synchronously at `pose` (sequence numbers continue from earlier
    /// captures). Returns false when the frame was dropped (frameDropout). Not to be called
    /// while streaming.
    bool captureProfile(const StagePose& pose, LineProfile& out);
    const SimSensorConfig& config() const noexcept { return m_config; }
    const SensorCalibration& nominalCalibration() const noexcept { return m_nominal; }

    struct Impl;
    Impl& impl() { return *m_impl; }

private:
    void run();

    std::shared_ptr<const Scene> m_scene;
    SimSensorConfig m_config;
    SensorCalibration m_nominal;
    std::unique_ptr<Impl> m_impl;
    PoseSource m_poseSource;
    TimedPoseSource m_timedPoseSource;
    LaserSource m_laserSource;
    std::mutex m_poseMutex;
    struct Preview;
    std::mutex m_previewMutex;
    std::unique_ptr<Preview> m_preview;  // cameraImage() state, created on first use
    StagePose m_pose;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
    std::mutex m_wakeMutex;
    std::condition_variable m_wake;
    std::int64_t m_sequence = 0;
};

}  // namespace qs::hw
