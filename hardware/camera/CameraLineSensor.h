#pragma once
/// \file CameraLineSensor.h
/// A LineSensor made of a frame source (USB camera, V4L2 camera or frame replay), the stripe
/// extractor and the triangulator of a sensor calibration. Its thread reads frames, keeps the
/// latest laser-off frame as the background, and turns every laser-on frame into a profile.
/// At the end of a replay the sensor stops with status message "end of replay"; a device error
/// faults it with the error's message.

#include "core/device/LineSensor.h"
#include "hardware/laser/LineExtractor.h"
#include "hardware/laser/SensorCalibration.h"

#include <atomic>
#include <memory>
#include <thread>

namespace qs::hw {

class FrameSource;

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

    struct Impl;

private:
    void run();
    std::unique_ptr<Impl> m_impl;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
};

}  // namespace qs::hw
