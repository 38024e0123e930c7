#pragma once
/// \file CameraLineSensor.h
/// A LineSensor made of a frame source (USB camera, V4L2 camera or frame replay), the stripe
/// extractor and the triangulator of a sensor calibration. Its thread reads frames, keeps the
/// latest laser-off frame as the background, and turns every laser-on frame into a profile.
/// For calibration it hands out whole frames on request: nextFrame() (the next frame read
/// after the call) and captureLaserPair() (a laser-on and a laser-off frame of one pose, the
/// laser switched by the caller, e.g. through the stage output "laser").
/// At the end of a replay the sensor stops with status message "end of replay"; a device error
/// faults it with the error's message.

#include "core/device/LineSensor.h"
#include "hardware/camera/CameraFrame.h"
#include "hardware/laser/LineExtractor.h"
#include "hardware/laser/SensorCalibration.h"

#include <atomic>
#include <functional>
#include <memory>
#include <thread>

namespace qs::hw {

class CameraLineSensor : public LineSensor {
public:
    /// Throws qs::InvalidArgument for a null source or a bad calibration / extraction params.
    CameraLineSensor(std::unique_ptr<FrameSource> source, const SensorCalibration& calibration,
                     const ExtractionParams& extraction, std::uint32_t sensorId = 0);
    ~CameraLineSensor() override;

    std::string name() const override;
    SensorModel model() const override;
    SensorGeometry geometry() const override;
    /// Opens the source (its DeviceError / FormatError propagate: e.g. "no camera found")
    /// and starts the thread.
    void start() override;
    void stop() override;
    /// The most recent laser-on frame (its extraction channel: red of a BGR frame) with the
    /// extracted line and profile, kept at most 10 times per second while streaming; std::nullopt
    /// before the first frame. Thread safe.
    std::optional<CameraImage> cameraImage() override;

    /// The calibration the sensor triangulates with (as given to the constructor).
    const SensorCalibration& calibration() const noexcept;

    /// The frame the sensor thread reads after this call once `skipFrames` (>= 0) further
    /// frames went by (frames exposed or queued while something changed, e.g. the laser),
    /// BGR as the source delivers it, laser-on or not. Thread safe; the sensor must be
    /// streaming. Throws qs::DeviceError naming the camera when it is not streaming, stops, or
    /// no such frame arrives within `timeoutS`; qs::InvalidArgument for skipFrames < 0.
    CameraFrame nextFrame(double timeoutS, int skipFrames = 1);

    struct LaserFramePair {
        CameraFrame laserOn;   ///< laserOn = true
        CameraFrame laserOff;  ///< laserOn = false
    };
    /// One laser-on and one laser-off frame of the current scene: setLaser(true), nextFrame,
    /// setLaser(false), nextFrame, each after `settleFrames` frames (cover the camera's frame
    /// queue and exposure: frames read after a switch may have been exposed before it). The
    /// frames are labelled by the switch, whatever the source says; the laser is left off.
    /// `setLaser` must return once the laser has switched (ModbusStage::setOutput does).
    /// Throws like nextFrame; errors of setLaser propagate.
    LaserFramePair captureLaserPair(const std::function<void(bool)>& setLaser, double timeoutS = 2.0, int settleFrames = 2);

    struct Impl;

private:
    void run();
    std::unique_ptr<Impl> m_impl;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
};

}  // namespace qs::hw
