#pragma once
/// \file ModbusStageImpl.h
/// Private to hardware/modbus: the state of a ModbusStage and its device-thread machinery, shared
/// by ModbusStage.cpp (public calls, commands), ModbusStageThread.cpp (command queue, retries,
/// reconnects), ModbusStagePoll.cpp (polling, status, position stream) and ModbusStageJog.cpp
/// (velocity jog).

#include "core/common/Error.h"
#include "core/device/StageError.h"
#include "hardware/modbus/ModbusStage.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace qs::hw {

struct ModbusStage::Impl {
    using Clock = std::chrono::steady_clock;
    struct Command {
        std::function<void()> fn;
        std::promise<void> done;
        bool motion = false;   ///< cancelled by an emergency stop while queued
    };
    struct ReadSpan {
        int slave = 0;
        int address = 0;
        int count = 0;
        std::string label;
    };
    /// Thrown on the device thread when an emergency stop interrupts a poll or an unsent move.
    class EstopInterrupt {};
    static std::string fmt(double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    }

    explicit Impl(ModbusStageConfig c) : cfg(std::move(c)), link(cfg.transport), stream(cfg.streamCapacity) {}

    ModbusStageConfig cfg;
    ModbusLink link;
    std::thread thread;

    // Command queue (qMutex).
    std::mutex qMutex;
    std::condition_variable qCv;
    std::deque<Command> queue;
    bool stopping = false;
    std::atomic<bool> estopRequested{false};

    // Published state (sMutex).
    mutable std::mutex sMutex;
    mutable std::condition_variable sCv;
    StageStatus status;
    std::uint64_t statusSeq = 0;     ///< commandSeq when the published poll started
    std::uint64_t commandSeq = 0;    ///< bumped by every accepted motion command
    std::vector<double> commanded;
    std::vector<bool> commandedFromFeedback;

    // Device thread only.
    std::vector<ReadSpan> spans;
    std::map<int, std::vector<std::uint16_t>> image;   ///< per slave register image
    std::vector<std::uint32_t> commandShadow;
    std::vector<std::int64_t> lastMoveIdRead;
    std::vector<double> lastSteps;
    std::vector<Clock::time_point> lastChange;
    bool needResync = true;
    bool everConnected = false;
    std::uint16_t nextMoveId = 1;
    std::uint16_t nextJogId = 1;

    StagePositionQueue stream;
    std::mutex cbMutex;
    PositionCallback callback;

    std::atomic<std::uint64_t> polls{0}, pollFailures{0}, reconnects{0}, retries{0};

    // ------------------------------------------------------------ queue
    std::future<void> post(std::function<void()> fn, bool motion, bool front = false) {
        Command c;
        c.fn = std::move(fn);
        c.motion = motion;
        std::future<void> f = c.done.get_future();
        {
            std::lock_guard<std::mutex> lock(qMutex);
            if (stopping) throw DeviceError("motion stage: the stage is shutting down");
            if (front) queue.push_front(std::move(c));
            else queue.push_back(std::move(c));
        }
        qCv.notify_all();
        return f;
    }
    void call(std::function<void()> fn, bool motion) { post(std::move(fn), motion).get(); }

    void run();

    /// Waits `s` unless the stage stops or an emergency stop is requested.
    void backoffWait(double s);

    void ensureConnected();

    /// Runs one request with the retry policy. `mayRepeat`: the request is idempotent, so it may
    /// be sent again after a failure that happened after it could have reached the device.
    template <class F>
    auto transact(bool mayRepeat, bool interruptible, F&& f) -> decltype(f()) {
        double backoff = cfg.retryBackoffS;
        for (int attempt = 0;; ++attempt) {
            if (interruptible && estopRequested.load()) throw EstopInterrupt{};
            bool attempted = false;
            try {
                ensureConnected();
                attempted = true;
                return f();
            } catch (const ModbusExceptionError& e) {
                // The device answered and did not execute the request: nothing to retry, except
                // SLAVE DEVICE BUSY, which asks the client to send it again later (Modbus
                // application protocol, exception 06): safe even for a move.
                if (e.exceptionCode() != 0x06 || attempt >= cfg.maxRetries) throw;
                ++retries;
                backoffWait(backoff);
                backoff *= 2.0;
            } catch (const ModbusError&) {
                link.close();  // a late answer must never be read as the answer to the next request
                needResync = true;
                if (attempted && !mayRepeat) throw;
                if (attempt >= cfg.maxRetries) throw;
                ++retries;
                backoffWait(backoff);
                backoff *= 2.0;
            }
        }
    }

    std::vector<std::uint16_t> read(const ReadSpan& s, bool interruptible) {
        return transact(true, interruptible, [&] { return link.readRegisters(s.slave, s.address, s.count, s.label); });
    }

    // ------------------------------------------------------------ polling
    /// Read spans per slave: registers closer than mergeGap words share one request.
    void buildSpans(const std::vector<StageAxisConfig>& axes, int mergeGap);
    /// The spans were rebuilt without gaps after the device refused a merged read (ILLEGAL
    /// DATA ADDRESS: it maps only the documented registers).
    bool spansSplit = false;

    std::int64_t regValue(int slave, const ProfileRegister& r, int channel, bool isSigned) {
        const auto& img = image[slave];
        return decodeWords(&img[std::size_t(r.addressFor(channel))], r.words, cfg.profile.wordOrder, isSigned);
    }

    /// Reads all axes and publishes the status and a position sample. Returns false (and
    /// publishes the failure) when the link failed after all retries.
    bool pollOnce(const std::vector<StageAxisConfig>& axes);
    std::function<bool()> pollFn;
    bool pollOnce() { return pollFn(); }

    void bumpCommandSeq() {
        std::lock_guard<std::mutex> lock(sMutex);
        ++commandSeq;
    }

    // ------------------------------------------------------------ commands
    void writeCommandWord(std::size_t i, std::uint32_t value, bool mayRepeat, const std::string& axis);

    /// Sets a command bit and, unless the device clears it itself, clears it again.
    void pulse(std::size_t i, const std::string& bitName, bool mayRepeat, const std::string& axis);

    void resyncIfNeeded();

    std::string describeAxis(std::size_t i, const std::vector<StageAxisConfig>& axes);

    void cancelQueuedMotion();
};

}  // namespace qs::hw
