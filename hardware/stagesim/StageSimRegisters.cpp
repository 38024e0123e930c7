// StageSimulator: the register image, writes that start or stop motion, and one request with its faults.
#include "hardware/stagesim/StageSimulatorImpl.h"


namespace qs::hw {

using Clock = StageSimulator::Clock;
using namespace simdetail;

void StageSimulator::Impl::refresh(int slave, Clock::time_point now) {
    modbus_mapping_t* m = mappings.at(slave);
    const auto& f = profile.flags;
    for (auto& a : axes) {
        if (a.cfg.slave != slave) continue;
        update(a, now);
        const double p = current(a, now);
        const int ch = a.cfg.channel;
        put(m, profile.position, ch, std::int64_t(reported(a, now)));
        std::uint32_t bits = 0;
        auto set = [&](const char* name, bool on) {
            if (on && f.has(name)) bits |= 1u << f.bit(name);
        };
        const bool mv = isMoving(a);
        set("moving", mv);
        set("inPosition", !mv && a.alarm == 0);
        set("ready", !mv && a.alarm == 0);
        set("homed", a.homed);
        set("alarm", a.alarm != 0);
        set("limitPlus", a.cfg.wrapSteps <= 0 && p >= a.cfg.maxSteps);
        set("limitMinus", a.cfg.wrapSteps <= 0 && p <= a.cfg.minSteps);
        // Command bits the driver owns (outputs) share the register with read-only flags on
        // no profile; flags are read-only here.
        put(m, f, ch, bits);
        put(m, profile.alarmCode, ch, a.alarm);
        if (profile.lastMoveId) put(m, *profile.lastMoveId, ch, a.lastMoveId);
    }
}

void StageSimulator::Impl::react(int slave, int addr, int count, Clock::time_point now, std::uint64_t req) {
    modbus_mapping_t* m = mappings.at(slave);
    const int end = addr + count;
    for (auto& a : axes) {
        if (a.cfg.slave != slave) continue;
        const int ch = a.cfg.channel;
        // Move block: a write covering the start field with a non-zero value starts a move.
        const int block = profile.moveBlockAddress + profile.moveBlockStride * ch;
        const MoveBlockField& sf = profile.moveFields.at(profile.startField);
        const int sAddr = block + sf.offset;
        if (addr <= sAddr && sAddr < end && block + profile.moveBlockLength <= m->nb_registers) {
            const std::int64_t startValue = fieldValue(m, block, sf, false);
            if (startValue != 0) {
                if (profile.startField == "moveId") a.lastMoveId = startValue;
                else encodeWords(0, sf.words, profile.wordOrder, &m->tab_registers[sAddr]);  // trigger re-arms
                startFromBlock(a, m, block, now, req);
            }
        }
        // Jog block: a write covering jogId with a non-zero value starts or keeps alive a jog.
        if (profile.jog) {
            const JogBlock& jb = *profile.jog;
            const int jBlock = jb.addressFor(ch);
            const int idAddr = jBlock + jb.field("jogId").offset;
            if (addr <= idAddr && idAddr < end && jBlock + jb.length <= m->nb_registers &&
                fieldValue(m, jBlock, jb.field("jogId"), false) != 0)
                jogFromBlock(a, m, jBlock, now);
        }
        // Command register: act on rising edges.
        const int cAddr = profile.command.addressFor(ch);
        if (cAddr < end && addr < cAddr + profile.command.words) {
            const auto value = std::uint32_t(
                decodeWords(&m->tab_registers[cAddr], profile.command.words, profile.wordOrder, false));
            const std::uint32_t rising = value & ~a.prevCommand;
            a.prevCommand = profile.commandSelfClearing ? 0 : value;
            if (profile.commandSelfClearing)
                encodeWords(0, profile.command.words, profile.wordOrder, &m->tab_registers[cAddr]);
            auto has = [&](const char* name) {
                return profile.command.has(name) && (rising >> profile.command.bit(name)) & 1u;
            };
            if (has("emergencyStop")) halt(a, true, now, req);
            else if (has("stop")) halt(a, false, now, req);
            if (has("alarmReset")) {
                update(a, now);
                a.alarm = 0;
            }
            if (has("home")) {
                update(a, now);
                double target = 0.0;
                const double p = current(a, now);
                if (a.cfg.wrapSteps > 0) {
                    const double w = double(a.cfg.wrapSteps);
                    double d = -floorMod(p, w);
                    if (d < -w / 2) d += w;
                    target = p + d;
                }
                startMove(a, target, a.cfg.homeSpeedStepsPerS, a.cfg.homeAccelStepsPerS2, a.cfg.homeAccelStepsPerS2,
                          now, req, true);
            }
        }
    }
}

void StageSimulator::Impl::startFromBlock(AxisState& a, modbus_mapping_t* m, int block, Clock::time_point now,
                                          std::uint64_t req) {
    auto val = [&](const char* name, bool isSigned) -> std::int64_t {
        const MoveBlockField* f = profile.field(name);
        return f ? fieldValue(m, block, *f, isSigned) : 0;
    };
    auto scaled = [&](const char* name) {
        const MoveBlockField* f = profile.field(name);
        return double(val(name, false)) / (f ? f->scale : 1.0);
    };
    const std::int64_t type = val("type", false);
    const double v = scaled("speed"), acc = scaled("accel"), dec = scaled("decel");
    const double value = double(val("position", true));
    update(a, now);
    if (!(v > 0) || !(acc > 0) || !(dec > 0)) {
        a.alarm = profile.simDataAlarm;
        return;
    }
    const double p = current(a, now);
    const double w = double(a.cfg.wrapSteps);
    auto typeIs = [&](const char* name) {
        auto it = profile.moveTypes.find(name);
        return it != profile.moveTypes.end() && it->second == type;
    };
    double target;
    if (typeIs("incremental")) {
        target = p + value;
    } else if (typeIs("absolute")) {
        target = w > 0 ? p + (floorMod(value, w) - floorMod(p, w)) : value;
    } else if (w > 0 && typeIs("wrapShortest")) {
        double d = floorMod(value - floorMod(p, w), w);
        if (d > w / 2) d -= w;
        target = p + d;
    } else if (w > 0 && typeIs("wrapForward")) {
        target = p + floorMod(value - floorMod(p, w), w);
    } else if (w > 0 && typeIs("wrapReverse")) {
        target = p - floorMod(floorMod(p, w) - value, w);
    } else {
        a.alarm = profile.simDataAlarm;
        return;
    }
    startMove(a, target, v, acc, dec, now, req, false);
}

/// Handles one request; `offset` is the libmodbus header length (7 TCP, 1 RTU).
StageSimulator::Impl::Outcome StageSimulator::Impl::handle(modbus_t* ctx, const std::uint8_t* req, int len, int offset,
                                                           bool rtu) {
    const int slave = req[offset - 1];
    const int fc = req[offset];
    const int addr = len > offset + 2 ? (req[offset + 1] << 8) | req[offset + 2] : 0;
    int count = 1;
    if ((fc >= 1 && fc <= 4) || fc == 15 || fc == 16) count = len > offset + 4 ? (req[offset + 3] << 8) | req[offset + 4] : 0;
    const bool isWrite = fc == 5 || fc == 6 || fc == 15 || fc == 16;

    std::unique_lock<std::mutex> lock(mutex);
    const std::uint64_t index = ++requestCount;
    if (isWrite) ++writeCount;
    std::optional<SimFault> fired;
    for (auto it = faults.begin(); it != faults.end(); ++it) {
        if (it->fault.writesOnly && !isWrite) continue;
        if (it->seen >= it->fault.afterRequests) {
            fired = it->fault;
            faults.erase(it);
            break;
        }
        ++it->seen;
    }
    if (fired && fired->kind == SimFault::Kind::DelayResponse) {
        stopCv.wait_for(lock, std::chrono::duration<double>(fired->delayS), [&] { return stopping.load(); });
        if (stopping) return Outcome::Close;
    }
    auto mit = mappings.find(slave);
    if (mit == mappings.end()) {
        if (rtu) return Outcome::Continue;  // another drop on the line would answer
        modbus_reply_exception(ctx, req, MODBUS_EXCEPTION_GATEWAY_TARGET);
        return Outcome::Continue;
    }
    modbus_mapping_t* m = mit->second;
    if (fired && fired->kind == SimFault::Kind::ExceptionResponse) {
        modbus_reply_exception(ctx, req, unsigned(fired->exceptionCode));
        return Outcome::Continue;
    }
    const auto now = Clock::now();
    refresh(slave, now);
    if (fired && fired->kind == SimFault::Kind::DropConnection) {
        // Execute, then lose the answer: the worst case for a client (did it happen?).
        if (isWrite && storeWrite(m, fc, req, len, offset, addr, count)) react(slave, addr, count, now, index);
        return Outcome::Close;
    }
    modbus_set_slave(ctx, slave);
    modbus_reply(ctx, req, len, m);
    if (isWrite && addr + count <= m->nb_registers) react(slave, addr, count, now, index);
    return Outcome::Continue;
}

/// The write part of modbus_reply for the dropped-answer path.
bool StageSimulator::Impl::storeWrite(modbus_mapping_t* m, int fc, const std::uint8_t* req, int len, int offset, int addr,
                                      int count) {
    if (fc == 6 && len >= offset + 5 && addr < m->nb_registers) {
        m->tab_registers[addr] = std::uint16_t((req[offset + 3] << 8) | req[offset + 4]);
        return true;
    }
    if (fc == 16 && addr + count <= m->nb_registers && len >= offset + 6 + 2 * count) {
        for (int k = 0; k < count; ++k)
            m->tab_registers[addr + k] = std::uint16_t((req[offset + 6 + 2 * k] << 8) | req[offset + 7 + 2 * k]);
        return true;
    }
    if (fc == 5 && addr < m->nb_bits && len >= offset + 5) {
        m->tab_bits[addr] = req[offset + 3] == 0xFF ? 1 : 0;
        return true;
    }
    return false;
}

}  // namespace qs::hw
