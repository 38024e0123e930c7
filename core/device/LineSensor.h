#pragma once
/// \file LineSensor.h
/// The line-laser sensor interface: a camera + line laser that delivers profiles (points in its
/// laser plane) from its own thread. Implementations live in hardware/ (USB camera, frame replay,
/// simulator); the session and the UI see sensors only through this class.
///
/// Threading: start() launches the sensor's own thread; profiles reach the consumer either
/// through a bounded queue (waitProfile / tryPopProfile) or, when a callback is set before
/// start(), through the callback, called on the sensor thread (it must not block for long).
/// When the queue is full a new profile is dropped and counted (never blocks the device);
/// every delivered profile carries the cumulative dropped-frame count. stop() is idempotent
/// and joins the thread; the destructor of an implementation must call stop().

#include "core/device/CameraImage.h"
#include "core/device/LineProfile.h"
#include "core/device/SensorGeometry.h"
#include "core/device/SensorStatus.h"
#include "core/scan/ScanPass.h"

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

namespace qs {

class LineSensor {
public:
    using ProfileCallback = std::function<void(LineProfile&&)>;

    virtual ~LineSensor() = default;
    LineSensor(const LineSensor&) = delete;
    LineSensor& operator=(const LineSensor&) = delete;

    /// Human-readable name ("sim:0", "uvc:046d:0825 SN1234", "replay:/path").
    virtual std::string name() const = 0;
    /// What the mesher needs: fan angle range and nominal points per line.
    virtual SensorModel model() const = 0;
    /// Laser origin, fan-centre direction, laser-plane normal and fan range, machine frame.
    virtual SensorGeometry geometry() const = 0;

    /// Starts streaming. Throws qs::DeviceError when the device cannot be opened (the message
    /// names the device and the library's error, e.g. "no camera found"). Clears the queue
    /// and the counters. Calling start() on a running sensor does nothing.
    virtual void start() = 0;
    /// Stops streaming and joins the sensor thread. Idempotent; never throws.
    virtual void stop() = 0;

    /// The latest camera image with its extracted laser line, for display. Optional: the default
    /// returns std::nullopt (a sensor without camera access). Callable from any thread, also
    /// while streaming (it never takes profiles from the queue). Implementations say whether
    /// they need to be streaming: a camera sensor returns its most recent frame, the simulator
    /// renders one at the current stage pose on demand (on the caller's thread).
    virtual std::optional<CameraImage> cameraImage() { return std::nullopt; }

    SensorStatus status() const;
    bool isRunning() const { return status().state == SensorState::Running; }

    /// Waits up to `timeoutS` seconds for a profile. Returns std::nullopt on timeout, or at once
    /// when the queue is empty and the sensor is not running (stopped, faulted, end of replay).
    std::optional<LineProfile> waitProfile(double timeoutS);
    /// Returns a queued profile without waiting, or std::nullopt.
    std::optional<LineProfile> tryPopProfile();
    /// Profiles waiting in the queue.
    std::size_t queuedProfiles() const;

    /// Sets a callback that receives every profile on the sensor thread instead of the queue.
    /// Must be called while stopped (throws qs::InvalidArgument otherwise). Pass {} to clear.
    void setProfileCallback(ProfileCallback callback);
    /// Queue capacity in profiles (default 64, must be >= 1). Must be called while stopped.
    void setQueueCapacity(std::size_t capacity);
    std::size_t queueCapacity() const;

protected:
    LineSensor() = default;

    /// For implementations, called on the sensor thread.
    /// Resets the counters and the queue and sets Running (call at the start of start()).
    void beginRun();
    /// Counts one captured frame.
    void countFrame();
    /// Counts one dropped frame (device-side loss).
    void countDrop();
    /// Hands a profile over: sets profile.droppedFrames, then calls the callback or queues it
    /// (dropping it, and counting, when the queue is full).
    void publish(LineProfile&& profile);
    /// Sets the state with a reason and wakes waiting consumers.
    void setState(SensorState state, std::string message);

private:
    mutable std::mutex m_mutex;
    std::condition_variable m_cv;
    std::deque<LineProfile> m_queue;
    std::size_t m_capacity = 64;
    ProfileCallback m_callback;
    SensorState m_state = SensorState::Stopped;
    std::string m_message = "not started";
    std::atomic<std::uint64_t> m_framesCaptured{0};
    std::atomic<std::uint64_t> m_profilesDelivered{0};
    std::atomic<std::uint64_t> m_framesDropped{0};
};

}  // namespace qs
