#pragma once
/// \file MotionStage.h
/// The motion stage interface: the part is moved in front of the sensors by translations and a
/// rotation (paper section 3). Axes are named and come from configuration (linear axes in mm,
/// rotary axes in degrees). Drivers (qs::hw::ModbusStage) implement it; the session and the
/// acquisition use only this interface.
///
/// Threading: every public member may be called from any thread. Drivers serialise device access
/// on their own device thread; calls block until the device acknowledged the command (moves
/// return when the move was accepted, not when it finished: use waitInPosition()).
///
/// Soft limits and speed/acceleration maxima are checked here, in the caller's thread, before
/// anything is sent (SoftLimitError). Relative moves are relative to the commanded position
/// (the last accepted target, or the feedback position after a stop, an alarm or a reconnect).

#include "core/device/StageAxis.h"
#include "core/device/StagePositionQueue.h"
#include "core/device/StageStatus.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace qs {

/// Path of an absolute move on a wrapping rotary axis.
enum class RotaryDirection { Shortest, Forward, Reverse };

/// Dynamics of a move. 0 means the axis default (StageAxisConfig::defaultSpeed / defaultAccel;
/// decel 0 = accel). Units: axis units / s and axis units / s^2.
struct MoveParams {
    double speed = 0.0;
    double accel = 0.0;
    double decel = 0.0;
    RotaryDirection direction = RotaryDirection::Shortest;
};

/// A target (absolute moves) or a displacement (relative moves) for one named axis, axis units.
struct AxisTarget {
    std::string axis;
    double position = 0.0;
};

/// A checked, converted move for one axis, as handed to the driver.
struct AxisMoveCommand {
    enum class Kind { Absolute, Relative };
    std::size_t axis = 0;          ///< index into axes()
    Kind kind = Kind::Absolute;    ///< Relative only on wrapping axes (may turn several revolutions)
    std::int64_t steps = 0;        ///< absolute target (wrapping axes: in [0, stepsPerRevolution)) or delta
    double target = 0.0;           ///< expected final position, axis units (wrapped on wrapping axes)
    double speedStepsPerS = 0.0;
    double accelStepsPerS2 = 0.0;
    double decelStepsPerS2 = 0.0;
    RotaryDirection direction = RotaryDirection::Shortest;
};

/// How MotionStage::jogVelocity moves an axis on a given stage (capability flag).
struct JogCapability {
    /// true: the drive's velocity mode: it ramps to the jog speed, stops decelerating at the soft
    /// limit, on stopJog() or when the caller stops keeping the jog alive. false: the fallback, a
    /// move to the soft limit at the jog speed (stopJog() is then a stop() of all axes).
    bool velocityMode = false;
    /// Velocity mode: the drive stops a jog that was not re-sent (jogVelocity again) within this
    /// time, s; callers re-send at a fraction of it. A frozen caller thus never leaves an axis
    /// running. 0 for the fallback.
    double keepAliveTimeoutS = 0.0;
};

/// A checked velocity jog for one axis, as handed to the driver.
struct AxisJogCommand {
    std::size_t axis = 0;               ///< index into axes()
    double velocityStepsPerS = 0.0;     ///< signed: the direction of travel
    double accelStepsPerS2 = 0.0;       ///< ramp up (axis defaultAccel)
    double decelStepsPerS2 = 0.0;       ///< ramp down at a stop, a soft limit or a keep-alive timeout
    std::int64_t limitMinSteps = 0;     ///< soft limits in steps; infinite limits (and wrapping
    std::int64_t limitMaxSteps = 0;     ///< axes) give the 32-bit range
};

class MotionStage {
public:
    using PositionCallback = std::function<void(const StagePositionSample&)>;

    virtual ~MotionStage() = default;
    MotionStage(const MotionStage&) = delete;
    MotionStage& operator=(const MotionStage&) = delete;

    const std::vector<StageAxisConfig>& axes() const noexcept { return m_axes; }
    /// Throws qs::InvalidArgument listing the configured axes when `name` is unknown.
    std::size_t axisIndex(const std::string& name) const;

    /// Absolute move of the named axes (others keep their state). Throws SoftLimitError before
    /// sending anything when a target, speed or acceleration is out of range.
    void moveAbsolute(const std::vector<AxisTarget>& targets, const MoveParams& params = {});
    /// Relative move by the given displacements (see the file comment for the reference).
    void moveRelative(const std::vector<AxisTarget>& deltas, const MoveParams& params = {});

    /// Continuous jog of `axis` at `signedVelocity` (axis units / s, the sign gives the direction)
    /// until stopJog() / stop(), the soft limit (a decelerating stop that ends on it) or, in
    /// velocity mode, a keep-alive timeout: call it again with the same velocity at least every
    /// jogCapability().keepAliveTimeoutS / 3 while the jog should go on (a changed velocity ramps
    /// to the new one). Without velocity mode it is a move to the soft limit in that direction at
    /// |signedVelocity|. Throws SoftLimitError when |signedVelocity| exceeds maxSpeed,
    /// InvalidArgument when it is 0 or not finite, or (fallback only) when the axis has no finite
    /// soft limit in that direction.
    void jogVelocity(const std::string& axis, double signedVelocity);
    /// Decelerating stop of a jog of `axis` (default: stop() of all axes; drivers may stop only
    /// that axis).
    virtual void stopJog(const std::string& axis);
    /// Whether jogVelocity is a real velocity mode on this stage, and its keep-alive timeout.
    virtual JogCapability jogCapability() const { return {}; }

    /// Starts homing of the named axes (all when empty). Returns when the drives accepted it.
    virtual void home(const std::vector<std::string>& axes = {}) = 0;
    /// Decelerating stop of all axes.
    virtual void stop() = 0;
    /// Immediate stop of all axes; jumps ahead of every queued command. Not a safety function:
    /// a real emergency stop must cut the drives' power stage in hardware.
    virtual void emergencyStop() = 0;
    /// Clears alarms of the named axes (all when empty).
    virtual void resetAlarm(const std::vector<std::string>& axes = {}) = 0;

    /// The latest polled status (no device access).
    virtual StageStatus status() const = 0;
    /// Waits until the named axes (all when empty) are in position and not moving, judged on a
    /// status read after the last accepted command. Returns false when `deadline` passes first.
    /// Throws StageAlarmError, StageStallError or a DeviceError when the link is lost.
    virtual bool waitInPosition(std::chrono::steady_clock::time_point deadline,
                                const std::vector<std::string>& axes = {}) = 0;
    /// The commanded position of an axis (reference of relative moves), axis units.
    virtual double commandedPosition(std::size_t axis) const = 0;

    /// Position stream: one sample per poll, bounded (oldest dropped when the consumer lags).
    virtual StagePositionQueue& positionStream() = 0;
    /// Optional callback per sample, called on the device thread: must be quick and not call
    /// back into the stage. Pass an empty function to remove it.
    virtual void setPositionCallback(PositionCallback callback) = 0;

    /// Digital outputs named in the device profile (e.g. "laser").
    virtual std::vector<std::string> outputNames() const = 0;
    /// Throws qs::InvalidArgument for an unknown name.
    virtual void setOutput(const std::string& name, bool on) = 0;

protected:
    /// Validates the axes (validateStageAxes).
    explicit MotionStage(std::vector<StageAxisConfig> axes);
    /// Sends checked moves. Called from the caller's thread after all checks passed.
    virtual void executeMoves(const std::vector<AxisMoveCommand>& moves) = 0;
    /// Sends a checked velocity jog (only called when jogCapability().velocityMode). The default
    /// throws qs::DeviceError: drivers with a velocity mode override it.
    virtual void executeJog(const AxisJogCommand& jog);
    /// Resolves names (empty = all) to indices, refusing unknown names.
    std::vector<std::size_t> resolveAxes(const std::vector<std::string>& names) const;

private:
    std::vector<AxisMoveCommand> plan(const std::vector<AxisTarget>& targets, const MoveParams& params,
                                      bool relative) const;
    std::vector<StageAxisConfig> m_axes;
};

}  // namespace qs
