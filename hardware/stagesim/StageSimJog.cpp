// StageSimulator: the velocity (jog) mode of the profile's jog block: ramps, limits, keep-alive.
#include "hardware/stagesim/StageSimulatorImpl.h"

#include <algorithm>

namespace qs::hw {

using Clock = StageSimulator::Clock;
using namespace simdetail;

void StageSimulator::Impl::jogFromBlock(AxisState& a, modbus_mapping_t* m, int block, Clock::time_point now) {
    const JogBlock& jb = *profile.jog;
    auto val = [&](const char* name, bool isSigned) {
        return double(fieldValue(m, block, jb.field(name), isSigned)) / jb.field(name).scale;
    };
    const double v = val("velocity", true);
    const double acc = val("accel", false);
    const double dec = val("decel", false);
    const auto lo = fieldValue(m, block, jb.field("limitMin"), true);
    const auto hi = fieldValue(m, block, jb.field("limitMax"), true);
    startJog(a, v, acc, dec, lo, hi, now);
}

void StageSimulator::Impl::startJog(AxisState& a, double v, double acc, double dec, std::int64_t lo, std::int64_t hi,
                                    Clock::time_point now) {
    update(a, now);
    if (a.alarm != 0) return;  // a drive in alarm refuses to start
    if (!(acc > 0.0) || !(dec > 0.0) || v == 0.0 || lo >= hi) {
        a.alarm = profile.simDataAlarm;
        return;
    }
    const auto deadline =
        now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(profile.jog->keepAliveTimeoutS));
    if (a.jogging && a.move && a.jogVelocity == v && a.jogLimitMin == lo && a.jogLimitMax == hi) {
        a.jogDeadline = deadline;  // the master re-sent the same jog: keep-alive
        ++a.jogKeepAlives;
        return;
    }
    const double p = current(a, now);
    const double vNow = a.move && !a.stalled ? a.move->velocityAt(secondsSince(a.t0, now)) : 0.0;
    if (vNow * v < 0.0) {
        // Reversal: decelerate to rest first; the next re-send starts the new direction.
        halt(a, false, now, 0);
        return;
    }
    const double target = v > 0.0 ? double(hi) : double(lo);
    a.pos = p;
    a.stalled = false;
    a.homing = false;
    a.tStall = a.tAlarm = a.tLimit = kInf;
    if ((v > 0.0 && p >= target) || (v < 0.0 && p <= target)) {
        a.move.reset();  // already at (or beyond) the limit in that direction: nothing to do
        a.jogging = false;
        return;
    }
    // Ramps from the present speed (a faster re-send accelerates on); decelerates to rest at
    // the limit, which is where a jog that is kept alive long enough ends.
    a.move = TrapezoidMove::plan(p, target, std::fabs(v), acc, dec, std::fabs(vNow));
    a.t0 = now;
    planLimitSwitch(a, target);
    a.jogging = true;
    a.jogVelocity = v;
    a.jogLimitMin = lo;
    a.jogLimitMax = hi;
    a.jogDeadline = deadline;
    ++a.jogs;
}

void StageSimulator::Impl::jogWatchdog(AxisState& a, Clock::time_point now) {
    if (!a.jogging || now < a.jogDeadline) return;
    a.jogging = false;
    if (!a.move || a.stalled) return;
    const double tD = secondsSince(a.t0, a.jogDeadline);
    const double tEvent = std::min({a.tStall, a.tAlarm, a.tLimit});
    if (tD >= a.move->duration() || tD >= tEvent) return;  // the jog ended (or faulted) before the deadline
    // The master stopped talking: a decelerating stop that began at the deadline.
    const double p = a.move->positionAt(tD);
    const double v = a.move->velocityAt(tD);
    const double dec = a.move->decel;
    a.pos = p;
    a.move = TrapezoidMove::stopFrom(p, v, dec);
    a.t0 = a.jogDeadline;
    a.tStall = a.tAlarm = a.tLimit = kInf;
    ++a.jogTimeouts;
}

}  // namespace qs::hw
