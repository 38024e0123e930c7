#include "hardware/modbus/ModbusStageImpl.h"

#include <cmath>
#include <set>

namespace qs::hw {

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------- Impl: commands

void ModbusStage::Impl::writeCommandWord(std::size_t i, std::uint32_t value, bool mayRepeat, const std::string& axis) {
    const auto& b = cfg.bindings[i];
    const ProfileBitRegister& c = cfg.profile.command;
    std::vector<std::uint16_t> w(std::size_t(c.words));
    encodeWords(std::int64_t(value), c.words, cfg.profile.wordOrder, w.data());
    transact(mayRepeat, false, [&] { link.writeRegisters(b.slave, c.addressFor(b.channel), w, axis); });
}

/// Sets a command bit and, unless the device clears it itself, clears it again.
void ModbusStage::Impl::pulse(std::size_t i, const std::string& bitName, bool mayRepeat, const std::string& axis) {
    const std::uint32_t mask = 1u << cfg.profile.command.bit(bitName);
    writeCommandWord(i, commandShadow[i] | mask, mayRepeat, axis);
    if (!cfg.profile.commandSelfClearing) writeCommandWord(i, commandShadow[i] & ~mask, true, axis);
}

void ModbusStage::Impl::resyncIfNeeded() {
    if (!needResync) return;
    bool ok = false;
    try {
        ok = pollOnce();
    } catch (const EstopInterrupt&) {
        throw DeviceError("motion stage: command cancelled by an emergency stop");
    }
    if (!ok) {
        std::lock_guard<std::mutex> lock(sMutex);
        throw DeviceError("motion stage: cannot re-read the stage state after reconnecting, no move sent: " +
                          status.commError);
    }
}

std::string ModbusStage::Impl::describeAxis(std::size_t i, const std::vector<StageAxisConfig>& axes) {
    std::lock_guard<std::mutex> lock(sMutex);
    if (!status.connected || i >= status.axes.size()) return "state could not be re-read (" + status.commError + ")";
    const AxisStatus& a = status.axes[i];
    return "state re-read after reconnect: position " + fmt(a.position) +
           (axes[i].kind == AxisKind::Linear ? " mm" : " deg") + ", " + (a.moving ? "moving" : "not moving") +
           (a.alarm ? ", alarm " + a.alarmText : "");
}


// ---------------------------------------------------------------- ModbusStage

ModbusStage::ModbusStage(ModbusStageConfig config)
    : MotionStage(config.axes), m_impl(std::make_unique<Impl>(std::move(config))) {
    Impl& m = *m_impl;
    const std::size_t n = axes().size();
    if (m.cfg.bindings.size() != n)
        throw InvalidArgument("ModbusStage: " + std::to_string(m.cfg.bindings.size()) + " bindings for " +
                              std::to_string(n) + " axes (one slave/channel per axis)");
    std::set<std::pair<int, int>> used;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& b = m.cfg.bindings[i];
        if (b.slave < 0 || b.slave > 247 || b.channel < 0 || b.channel > 255)
            throw InvalidArgument("ModbusStage: axis " + axes()[i].name + ": slave " + std::to_string(b.slave) +
                                  " / channel " + std::to_string(b.channel) + " out of range (slave 0..247, channel 0..255)");
        if (!used.insert({b.slave, b.channel}).second)
            throw InvalidArgument("ModbusStage: axis " + axes()[i].name + " shares slave " + std::to_string(b.slave) +
                                  " channel " + std::to_string(b.channel) + " with another axis");
        if (axes()[i].wrap && !m.cfg.profile.moveTypes.count("wrapShortest"))
            throw InvalidArgument("ModbusStage: axis " + axes()[i].name + " wraps but profile \"" + m.cfg.profile.name +
                                  "\" has no wrap move types");
    }
    for (const auto& o : m.cfg.profile.outputs)
        if (std::size_t(o.second.axis) >= n)
            throw InvalidArgument("ModbusStage: output \"" + o.first + "\" refers to axis index " +
                                  std::to_string(o.second.axis) + " but only " + std::to_string(n) + " axes are configured");
    if (m.cfg.maxRetries < 0 || !(m.cfg.retryBackoffS >= 0.0) || !(m.cfg.pollPeriodS >= 0.0) || !(m.cfg.stallTimeoutS > 0.0))
        throw InvalidArgument("ModbusStage: maxRetries, retryBackoffS, pollPeriodS must be >= 0 and stallTimeoutS > 0");
    m.commanded.assign(n, 0.0);
    m.commandedFromFeedback.assign(n, true);
    m.commandShadow.assign(n, 0);
    m.lastMoveIdRead.assign(n, -1);
    m.lastSteps.assign(n, 0.0);
    m.lastChange.assign(n, Clock::now());
    m.status.axes.resize(n);
    m.nextMoveId = std::uint16_t(1 + (std::chrono::steady_clock::now().time_since_epoch().count() % 60000));
    m.buildSpans(axes(), m.cfg.profile.pollMergeGap);
    const auto* axesPtr = &axes();
    m.pollFn = [&m, axesPtr] { return m.pollOnce(*axesPtr); };
    m.thread = std::thread([&m] { m.run(); });
}

ModbusStage::~ModbusStage() {
    {
        std::lock_guard<std::mutex> lock(m_impl->qMutex);
        m_impl->stopping = true;
    }
    m_impl->qCv.notify_all();
    if (m_impl->thread.joinable()) m_impl->thread.join();
}

void ModbusStage::executeMoves(const std::vector<AxisMoveCommand>& moves) {
    Impl& m = *m_impl;
    const auto& ax = axes();
    m.call(
        [&m, &ax, moves] {
            m.resyncIfNeeded();
            const StageProfile& p = m.cfg.profile;
            for (const AxisMoveCommand& mv : moves) {
                const StageAxisConfig& a = ax[mv.axis];
                const auto& b = m.cfg.bindings[mv.axis];
                std::vector<std::uint16_t> block(std::size_t(p.moveBlockLength), 0);
                auto put = [&](const char* name, std::int64_t v) {
                    if (const MoveBlockField* f = p.field(name)) encodeWords(v, f->words, p.wordOrder, &block[std::size_t(f->offset)]);
                };
                for (const auto& kv : p.moveFields)
                    if (kv.second.value) put(kv.first.c_str(), *kv.second.value);
                std::int64_t type = p.moveTypes.at("absolute");
                if (mv.kind == AxisMoveCommand::Kind::Relative) {
                    type = p.moveTypes.at("incremental");
                } else if (a.wrap) {
                    const char* t = mv.direction == RotaryDirection::Forward   ? "wrapForward"
                                    : mv.direction == RotaryDirection::Reverse ? "wrapReverse"
                                                                               : "wrapShortest";
                    if (!p.moveTypes.count(t))
                        throw InvalidArgument("axis " + a.name + ": profile \"" + p.name + "\" has no move type " + t);
                    type = p.moveTypes.at(t);
                }
                put("type", type);
                put("position", mv.steps);
                auto scaled = [&](const char* name, double v) {
                    const MoveBlockField* f = p.field(name);
                    return std::int64_t(std::llround(v * (f ? f->scale : 1.0)));
                };
                put("speed", std::max<std::int64_t>(1, scaled("speed", mv.speedStepsPerS)));
                put("accel", std::max<std::int64_t>(1, scaled("accel", mv.accelStepsPerS2)));
                put("decel", std::max<std::int64_t>(1, scaled("decel", mv.decelStepsPerS2)));
                std::uint16_t id = m.nextMoveId++;
                if (id == 0) id = m.nextMoveId++;
                put("moveId", id);
                const int address = p.moveBlockAddress + p.moveBlockStride * b.channel;
                try {
                    // Interruptible: an emergency stop requested meanwhile cancels the (unsent) move.
                    m.transact(false, true, [&] { m.link.writeRegisters(b.slave, address, block, a.name); });
                } catch (const Impl::EstopInterrupt&) {
                    throw DeviceError("axis " + a.name + ": move cancelled by an emergency stop before it was sent");
                } catch (const ModbusExceptionError&) {
                    throw;
                } catch (const ModbusError& e) {
                    // The request may have reached the drive: never send it again. Reconnect,
                    // re-read the state and find out what we can.
                    bool reread = false;
                    try {
                        reread = m.pollOnce();
                    } catch (const Impl::EstopInterrupt&) {
                    }
                    const bool executed = reread && p.lastMoveId && m.lastMoveIdRead[mv.axis] == std::int64_t(id);
                    {
                        std::lock_guard<std::mutex> lock(m.sMutex);
                        m.commanded[mv.axis] = mv.target;
                        m.commandedFromFeedback[mv.axis] = false;
                        ++m.commandSeq;
                    }
                    if (executed) continue;  // the move id proves it was accepted: transparent
                    throw MoveOutcomeUnknownError(a.name, "axis " + a.name + ": move to " + Impl::fmt(mv.target) +
                                                              (a.kind == AxisKind::Linear ? " mm" : " deg") +
                                                              " may or may not have been executed (" + e.what() +
                                                              "); it was not re-sent; " + m.describeAxis(mv.axis, ax));
                }
                std::lock_guard<std::mutex> lock(m.sMutex);
                m.commanded[mv.axis] = mv.target;
                m.commandedFromFeedback[mv.axis] = false;
                ++m.commandSeq;
            }
        },
        true);
}

void ModbusStage::home(const std::vector<std::string>& names) {
    Impl& m = *m_impl;
    const auto idx = resolveAxes(names);
    const auto& ax = axes();
    m.call(
        [&m, &ax, idx] {
            m.resyncIfNeeded();
            for (std::size_t i : idx) {
                if (m.estopRequested)
                    throw DeviceError("axis " + ax[i].name + ": homing cancelled by an emergency stop before it was sent");
                try {
                    m.pulse(i, "home", false, ax[i].name);
                } catch (const ModbusExceptionError&) {
                    throw;
                } catch (const ModbusError& e) {
                    bool reread = false;
                    try {
                        reread = m.pollOnce();
                    } catch (const Impl::EstopInterrupt&) {
                    }
                    (void)reread;
                    m.bumpCommandSeq();
                    throw MoveOutcomeUnknownError(ax[i].name, "axis " + ax[i].name + ": homing may or may not have started (" +
                                                                  e.what() + "); it was not re-sent; " + m.describeAxis(i, ax));
                }
                std::lock_guard<std::mutex> lock(m.sMutex);
                m.commandedFromFeedback[i] = true;
                ++m.commandSeq;
            }
        },
        true);
}

void ModbusStage::stop() {
    Impl& m = *m_impl;
    const auto& ax = axes();
    m.call(
        [&m, &ax] {
            for (std::size_t i = 0; i < ax.size(); ++i) m.pulse(i, "stop", true, ax[i].name);
            std::lock_guard<std::mutex> lock(m.sMutex);
            for (std::size_t i = 0; i < ax.size(); ++i) m.commandedFromFeedback[i] = true;
            ++m.commandSeq;
        },
        false);
}

void ModbusStage::emergencyStop() {
    Impl& m = *m_impl;
    const auto& ax = axes();
    m.estopRequested = true;
    m.qCv.notify_all();
    m.post(
         [&m, &ax] {
             m.estopRequested = false;
             m.cancelQueuedMotion();
             std::exception_ptr first;
             // Every axis gets its stop even when one of them fails.
             for (std::size_t i = 0; i < ax.size(); ++i) {
                 try {
                     m.pulse(i, "emergencyStop", true, ax[i].name);
                 } catch (...) {
                     if (!first) first = std::current_exception();
                 }
             }
             {
                 std::lock_guard<std::mutex> lock(m.sMutex);
                 for (std::size_t i = 0; i < ax.size(); ++i) m.commandedFromFeedback[i] = true;
                 ++m.commandSeq;
             }
             if (first) std::rethrow_exception(first);
         },
         false, true)
        .get();
}

void ModbusStage::resetAlarm(const std::vector<std::string>& names) {
    Impl& m = *m_impl;
    const auto idx = resolveAxes(names);
    const auto& ax = axes();
    m.call(
        [&m, &ax, idx] {
            for (std::size_t i : idx) m.pulse(i, "alarmReset", true, ax[i].name);
            std::lock_guard<std::mutex> lock(m.sMutex);
            for (std::size_t i : idx) m.commandedFromFeedback[i] = true;
            ++m.commandSeq;
        },
        false);
}

StageStatus ModbusStage::status() const {
    std::lock_guard<std::mutex> lock(m_impl->sMutex);
    return m_impl->status;
}

bool ModbusStage::waitInPosition(std::chrono::steady_clock::time_point deadline, const std::vector<std::string>& names) {
    Impl& m = *m_impl;
    const auto idx = resolveAxes(names);
    std::unique_lock<std::mutex> lock(m.sMutex);
    const std::uint64_t need = m.commandSeq;
    for (;;) {
        const std::uint64_t gen = m.status.generation;
        if (gen > 0 && m.statusSeq >= need) {
            if (!m.status.connected)
                throw DeviceError("motion stage: lost the connection while waiting for the axes: " + m.status.commError);
            bool all = true;
            for (std::size_t i : idx) {
                const AxisStatus& a = m.status.axes[i];
                const std::string& name = axes()[i].name;
                if (a.alarm)
                    throw StageAlarmError(name, a.alarmCode, a.alarmText,
                                          "axis " + name + ": drive alarm " + std::to_string(a.alarmCode) + " (" +
                                              a.alarmText + ") at position " + Impl::fmt(a.position));
                if (a.stalled)
                    throw StageStallError(name, "axis " + name + ": stalled at " + Impl::fmt(a.position) +
                                                    " (reports moving but the position has not changed for " +
                                                    Impl::fmt(m.cfg.stallTimeoutS) + " s)");
                if (!a.inPosition || a.moving) all = false;
            }
            if (all) return true;
        }
        if (!m.sCv.wait_until(lock, deadline, [&] { return m.status.generation != gen; })) return false;
    }
}

double ModbusStage::commandedPosition(std::size_t axis) const {
    std::lock_guard<std::mutex> lock(m_impl->sMutex);
    if (axis >= m_impl->commanded.size()) throw InvalidArgument("motion stage: axis index out of range");
    if (m_impl->commandedFromFeedback[axis] && axis < m_impl->status.axes.size())
        return m_impl->status.axes[axis].position;
    return m_impl->commanded[axis];
}

StagePositionQueue& ModbusStage::positionStream() { return m_impl->stream; }

void ModbusStage::setPositionCallback(PositionCallback callback) {
    std::lock_guard<std::mutex> lock(m_impl->cbMutex);
    m_impl->callback = std::move(callback);
}

std::vector<std::string> ModbusStage::outputNames() const {
    std::vector<std::string> out;
    for (const auto& kv : m_impl->cfg.profile.outputs) out.push_back(kv.first);
    return out;
}

void ModbusStage::setOutput(const std::string& name, bool on) {
    Impl& m = *m_impl;
    auto it = m.cfg.profile.outputs.find(name);
    if (it == m.cfg.profile.outputs.end()) {
        std::string list;
        for (const auto& n : outputNames()) list += (list.empty() ? "" : ", ") + n;
        throw InvalidArgument("motion stage: profile \"" + m.cfg.profile.name + "\" has no output \"" + name +
                              "\" (outputs: " + list + ")");
    }
    const ProfileOutput o = it->second;
    const std::string label = "output " + name;
    m.call(
        [&m, o, on, label] {
            const std::size_t i = std::size_t(o.axis);
            const auto& b = m.cfg.bindings[i];
            if (o.kind == ProfileOutput::Kind::Coil) {
                m.transact(true, false, [&] { m.link.writeCoil(b.slave, o.address, on, label); });
            } else {
                std::uint32_t v = m.commandShadow[i];
                v = on ? (v | (1u << o.bit)) : (v & ~(1u << o.bit));
                m.writeCommandWord(i, v, true, label);
                m.commandShadow[i] = v;
            }
        },
        false);
}

bool ModbusStage::waitConnected(std::chrono::steady_clock::time_point deadline) const {
    std::unique_lock<std::mutex> lock(m_impl->sMutex);
    return m_impl->sCv.wait_until(lock, deadline, [&] { return m_impl->status.connected && m_impl->status.generation > 0; });
}

ModbusStage::Statistics ModbusStage::statistics() const {
    Statistics s;
    s.polls = m_impl->polls;
    s.pollFailures = m_impl->pollFailures;
    s.reconnects = m_impl->reconnects;
    s.retries = m_impl->retries;
    s.requests = m_impl->link.requests();
    return s;
}

const StageProfile& ModbusStage::profile() const { return m_impl->cfg.profile; }

}  // namespace qs::hw
