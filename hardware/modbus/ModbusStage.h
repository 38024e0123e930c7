#pragma once
/// \file ModbusStage.h
/// qs::MotionStage over Modbus TCP or RTU, driven by a device profile (StageProfile).
///
/// Threading: one device thread owns the libmodbus context. It executes queued commands (moves,
/// home, stop, outputs) in order and polls the axes every pollPeriodS in between; the emergency
/// stop jumps the queue, interrupts a poll between two requests and cancels queued motion
/// commands. Public calls post a command and wait for its result (a future); errors raised on
/// the device thread (typed ModbusError, MoveOutcomeUnknownError ...) are rethrown to the caller.
///
/// Failures: reads, stop, emergency stop, alarm reset and outputs are retried up to maxRetries
/// times with exponential backoff; every transport error closes the connection first (so a late
/// answer is never taken for the next one) and the next attempt reconnects. After a reconnect the
/// state is re-read before the next move is sent. A move (or home) request that may have reached
/// the device is never sent again: the stage reconnects, re-reads the state and either
/// recognises the move as executed (profiles with lastMoveId) or throws MoveOutcomeUnknownError.
/// Modbus exception answers are not retried (the device refused the request).
///
/// Jog: with a profile jog block, jogVelocity writes the block (velocity, ramps, soft limits in
/// steps, a fresh jogId) in one request, each call again: the re-sent block is the keep-alive the
/// drive needs within JogBlock::keepAliveTimeoutS. The driver never re-sends on its own, so a
/// caller that stops calling (a frozen GUI) lets the drive stop the axis. stopJog pulses the
/// stop bit of that axis only (with or without a jog block).

#include "core/device/MotionStage.h"
#include "hardware/modbus/ModbusLink.h"
#include "hardware/modbus/StageProfile.h"

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace qs::hw {

/// Where an axis lives on the bus: slave (unit id) and channel (register block index).
struct ModbusAxisBinding {
    int slave = 1;
    int channel = 0;
};

struct ModbusStageConfig {
    ModbusTransport transport;
    StageProfile profile;
    std::vector<StageAxisConfig> axes;
    std::vector<ModbusAxisBinding> bindings;   ///< one per axis, same order
    int maxRetries = 3;                        ///< extra attempts for repeatable requests
    double retryBackoffS = 0.002;              ///< first backoff; doubles per attempt
    double reconnectBackoffMaxS = 0.25;        ///< cap of the backoff between failed polls
    double pollPeriodS = 0.001;                ///< 0 = poll back to back
    double stallTimeoutS = 0.5;                ///< moving without position change for this long = stalled
    std::size_t streamCapacity = 8192;         ///< position samples kept for a slow consumer
};

class ModbusStage final : public MotionStage {
public:
    struct Statistics {
        std::uint64_t requests = 0;      ///< Modbus requests attempted
        std::uint64_t polls = 0;         ///< successful polls
        std::uint64_t pollFailures = 0;  ///< polls that failed after all retries
        std::uint64_t reconnects = 0;    ///< connections opened after the first
        std::uint64_t retries = 0;
    };

    /// Validates the configuration (qs::InvalidArgument) and starts the device thread, which
    /// connects on its first poll.
    explicit ModbusStage(ModbusStageConfig config);
    ~ModbusStage() override;

    void home(const std::vector<std::string>& axes = {}) override;
    void stop() override;
    void emergencyStop() override;
    void resetAlarm(const std::vector<std::string>& axes = {}) override;
    StageStatus status() const override;
    bool waitInPosition(std::chrono::steady_clock::time_point deadline,
                        const std::vector<std::string>& axes = {}) override;
    double commandedPosition(std::size_t axis) const override;
    StagePositionQueue& positionStream() override;
    void setPositionCallback(PositionCallback callback) override;
    std::vector<std::string> outputNames() const override;
    void setOutput(const std::string& name, bool on) override;
    void stopJog(const std::string& axis) override;
    JogCapability jogCapability() const override;

    /// Waits for the first successful poll; false when the deadline passes first.
    bool waitConnected(std::chrono::steady_clock::time_point deadline) const;
    Statistics statistics() const;
    const StageProfile& profile() const;

protected:
    void executeMoves(const std::vector<AxisMoveCommand>& moves) override;
    void executeJog(const AxisJogCommand& jog) override;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// Reads a stage configuration file:
/// {"transport": {"kind": "tcp", "host": "...", "port": 502, "responseTimeoutS": 0.2, ...} or
///  {"kind": "rtu", "device": "/dev/ttyUSB0", "baud": 115200, "parity": "E", "dataBits": 8,
///   "stopBits": 1, "rs485": true},
///  "profile": "az.json" (resolved relative to `profileDir`),
///  "axes": [ {StageAxisConfig keys..., "slave": 1, "channel": 0} ],
///  "maxRetries": 3, "retryBackoffS": ..., "pollPeriodS": ..., "stallTimeoutS": ...}
/// Errors: qs::FormatError naming the file, key and reason.
ModbusStageConfig loadModbusStageConfig(const std::string& path, const std::string& profileDir);

}  // namespace qs::hw
