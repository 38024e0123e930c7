// ModbusStage: the device thread (command queue between polls, backoff, connection).
#include "hardware/modbus/ModbusStageImpl.h"

namespace qs::hw {

using Clock = std::chrono::steady_clock;

void ModbusStage::Impl::run() {
    auto nextPoll = Clock::now();
    double failBackoff = cfg.retryBackoffS;
    for (;;) {
        Command cmd;
        bool have = false;
        {
            std::unique_lock<std::mutex> lock(qMutex);
            qCv.wait_until(lock, nextPoll, [&] { return stopping || !queue.empty(); });
            if (stopping) break;
            if (!queue.empty()) {
                cmd = std::move(queue.front());
                queue.pop_front();
                have = true;
            }
        }
        if (have) {
            try {
                cmd.fn();
                cmd.done.set_value();
            } catch (...) {
                cmd.done.set_exception(std::current_exception());
            }
            continue;
        }
        if (Clock::now() < nextPoll) continue;
        const auto start = Clock::now();
        bool ok = false;
        try {
            ok = pollOnce();
        } catch (const EstopInterrupt&) {
            continue;
        }
        if (ok) {
            failBackoff = cfg.retryBackoffS;
            nextPoll = std::max(start + std::chrono::duration_cast<Clock::duration>(
                                            std::chrono::duration<double>(cfg.pollPeriodS)),
                                Clock::now());
        } else {
            failBackoff = std::min(failBackoff * 2.0, cfg.reconnectBackoffMaxS);
            nextPoll = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(failBackoff));
        }
    }
    std::deque<Command> rest;
    {
        std::lock_guard<std::mutex> lock(qMutex);
        rest.swap(queue);
    }
    for (auto& c : rest)
        c.done.set_exception(std::make_exception_ptr(DeviceError("motion stage: shut down before the command ran")));
    link.close();
}

/// Waits `s` unless the stage stops or an emergency stop is requested.
void ModbusStage::Impl::backoffWait(double s) {
    std::unique_lock<std::mutex> lock(qMutex);
    qCv.wait_for(lock, std::chrono::duration<double>(s), [&] { return stopping || estopRequested.load(); });
}

void ModbusStage::Impl::ensureConnected() {
    if (link.connected()) return;
    link.connect();
    if (everConnected) ++reconnects;
    everConnected = true;
    needResync = true;
}

void ModbusStage::Impl::cancelQueuedMotion() {
    std::deque<Command> cancelled;
    {
        std::lock_guard<std::mutex> lock(qMutex);
        for (auto it = queue.begin(); it != queue.end();) {
            if (it->motion) {
                cancelled.push_back(std::move(*it));
                it = queue.erase(it);
            } else {
                ++it;
            }
        }
    }
    for (auto& c : cancelled)
        c.done.set_exception(std::make_exception_ptr(DeviceError("motion stage: command cancelled by an emergency stop")));
}

}  // namespace qs::hw
