#pragma once
/// \file StageSimulator.h
/// A simulated stage behind a real libmodbus server: Modbus TCP (thread per connection) and
/// Modbus RTU on an already open file descriptor (e.g. the master side of an openpty() pair,
/// answering every slave id of its axes as a multi-drop line would). It implements a device
/// profile (StageProfile): move blocks start trapezoidal moves in real time (steady clock),
/// command bits stop, halt, home and reset alarms, limit switches end a move with the profile's
/// overtravel alarm, and faults (SimFault) can be injected per run or at any time. Profiles with
/// a jog block get a velocity mode: ramps, a decelerating stop at the commanded limits or on the
/// stop bit, and a keep-alive watchdog that stops a jog the master did not re-send in time.
///
/// Observation functions are for tests and are thread safe. Simulation is lazy: the state of an
/// axis is evaluated analytically whenever a request or an observer looks at it.

#include "hardware/modbus/StageProfile.h"
#include "hardware/stagesim/SimFault.h"
#include "hardware/stagesim/TrapezoidMove.h"

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace qs::hw {

struct SimAxisConfig {
    std::string name;
    int slave = 1;
    int channel = 0;
    double initialSteps = 0.0;
    double minSteps = -1e9;          ///< negative limit switch position
    double maxSteps = 1e9;           ///< positive limit switch position
    std::int64_t wrapSteps = 0;      ///< > 0: rotary axis reporting positions modulo this
    double homeSpeedStepsPerS = 20000.0;
    double homeAccelStepsPerS2 = 200000.0;
    bool startHomed = false;
};

/// Axes for names like "X,Y,A": A, B, C are wrapping rotary axes with `stepsPerRevolution`,
/// others linear with limit switches at +-linearTravelSteps; bus positions from defaultBinding().
std::vector<SimAxisConfig> makeSimAxes(const StageProfile& profile, const std::vector<std::string>& names,
                                       std::int64_t stepsPerRevolution = 36000, double linearTravelSteps = 1e7);

class StageSimulator {
public:
    using Clock = std::chrono::steady_clock;

    StageSimulator(StageProfile profile, std::vector<SimAxisConfig> axes, std::vector<SimFault> faults = {});
    ~StageSimulator();
    StageSimulator(const StageSimulator&) = delete;
    StageSimulator& operator=(const StageSimulator&) = delete;

    /// Starts a TCP server; port 0 binds an ephemeral port. Returns the bound port.
    /// Throws qs::DeviceError with the libmodbus message when it cannot listen.
    int listenTcp(const std::string& host = "127.0.0.1", int port = 0);
    /// Serves Modbus RTU frames on `fd` (not owned; must stay open until stop()).
    void serveRtu(int fd);
    /// Stops all servers and joins their threads (also done by the destructor).
    void stop();

    /// Arms a fault; request faults count matching requests from now on.
    void injectFault(const SimFault& fault);

    struct MoveRecord {
        Clock::time_point start;
        TrapezoidMove move;
        std::uint64_t requestIndex = 0;   ///< request that started it
    };

    std::uint64_t requests() const;       ///< all requests received (including faulted ones)
    std::uint64_t writes() const;
    std::uint64_t connections() const;    ///< TCP connections accepted
    std::uint64_t executedMoves() const;  ///< moves started, all axes (homing excluded)
    std::uint64_t executedMoves(const std::string& axis) const;
    double positionSteps(const std::string& axis) const;   ///< as reported (wrapped on rotary axes)
    bool moving(const std::string& axis) const;
    bool homed(const std::string& axis) const;
    std::uint32_t alarmCode(const std::string& axis) const;
    std::optional<MoveRecord> lastMove(const std::string& axis) const;
    /// Request index of the last immediate halt (emergency stop) of the axis.
    std::optional<std::uint64_t> lastHaltRequest(const std::string& axis) const;
    /// Signed velocity of the axis now, steps/s (0 at rest).
    double velocityStepsPerS(const std::string& axis) const;
    /// Whether the axis runs a velocity jog (false once it stops, times out or reaches a limit).
    bool jogging(const std::string& axis) const;
    struct JogCounters {
        std::uint64_t jogs = 0;        ///< jogs started (and re-started after a reversal or a timeout)
        std::uint64_t keepAlives = 0;  ///< re-sends of the running jog
        std::uint64_t timeouts = 0;    ///< jogs the keep-alive watchdog stopped
    };
    JogCounters jogCounters(const std::string& axis) const;
    /// The motion the axis follows now (a move, a jog or a stop ramp) and when it began; nullopt
    /// at rest.
    std::optional<MoveRecord> currentMotion(const std::string& axis) const;
    /// State of a profile output (coil or command bit).
    bool output(const std::string& name) const;
    const StageProfile& profile() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace qs::hw
