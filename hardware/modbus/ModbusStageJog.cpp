// ModbusStage: velocity jog through the profile's jog block (see ModbusStage.h, docs/stage.md).
#include "hardware/modbus/ModbusStageImpl.h"

#include <cmath>

namespace qs::hw {

JogCapability ModbusStage::jogCapability() const {
    JogCapability c;
    const StageProfile& p = m_impl->cfg.profile;
    c.velocityMode = p.jog.has_value();
    c.keepAliveTimeoutS = p.jog ? p.jog->keepAliveTimeoutS : 0.0;
    return c;
}

void ModbusStage::executeJog(const AxisJogCommand& jog) {
    Impl& m = *m_impl;
    if (!m.cfg.profile.jog)
        throw DeviceError("motion stage: profile \"" + m.cfg.profile.name + "\" has no jog block");
    const std::string name = axes()[jog.axis].name;
    m.call(
        [&m, jog, name] {
            m.resyncIfNeeded();
            const StageProfile& p = m.cfg.profile;
            const JogBlock& jb = *p.jog;
            const auto& b = m.cfg.bindings[jog.axis];
            std::vector<std::uint16_t> block(std::size_t(jb.length), 0);
            auto put = [&](const char* field, std::int64_t v) {
                const MoveBlockField& f = jb.field(field);
                encodeWords(v, f.words, p.wordOrder, &block[std::size_t(f.offset)]);
            };
            auto scaled = [&](const char* field, double v) { return std::int64_t(std::llround(v * jb.field(field).scale)); };
            std::int64_t v = scaled("velocity", jog.velocityStepsPerS);
            if (v == 0) v = jog.velocityStepsPerS > 0.0 ? 1 : -1;  // a slow jog is still a jog
            put("velocity", v);
            put("accel", std::max<std::int64_t>(1, scaled("accel", jog.accelStepsPerS2)));
            put("decel", std::max<std::int64_t>(1, scaled("decel", jog.decelStepsPerS2)));
            put("limitMin", jog.limitMinSteps);
            put("limitMax", jog.limitMaxSteps);
            std::uint16_t id = m.nextJogId++;
            if (id == 0) id = m.nextJogId++;
            put("jogId", id);
            // Repeatable: the same jog block sent twice is the same jog (and one more keep-alive).
            m.transact(true, false, [&] { m.link.writeRegisters(b.slave, jb.addressFor(b.channel), block, name); });
            std::lock_guard<std::mutex> lock(m.sMutex);
            m.commandedFromFeedback[jog.axis] = true;  // relative moves after a jog start from where it stopped
            ++m.commandSeq;
        },
        true);
}

void ModbusStage::stopJog(const std::string& axis) {
    Impl& m = *m_impl;
    const std::size_t i = axisIndex(axis);
    m.call(
        [&m, i, axis] {
            m.pulse(i, "stop", true, axis);
            std::lock_guard<std::mutex> lock(m.sMutex);
            m.commandedFromFeedback[i] = true;
            ++m.commandSeq;
        },
        false);
}

}  // namespace qs::hw
