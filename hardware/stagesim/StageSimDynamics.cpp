// StageSimulator: axis dynamics (trapezoidal moves, limit switches, injected stalls and alarms, stops).
#include "hardware/stagesim/StageSimulatorImpl.h"

#include <algorithm>

namespace qs::hw {

using Clock = StageSimulator::Clock;
using namespace simdetail;

void StageSimulator::Impl::update(AxisState& a, Clock::time_point now) {
    if (a.jogging) jogWatchdog(a, now);
    if (!a.move || a.stalled) return;
    const double t = secondsSince(a.t0, now);
    const double tEvent = std::min({a.tStall, a.tAlarm, a.tLimit});
    if (tEvent <= t && tEvent <= a.move->duration()) {
        if (tEvent == a.tStall) {
            a.stalled = true;
            a.stallPos = a.move->positionAt(a.tStall);
            return;
        }
        if (tEvent == a.tAlarm) {
            a.pos = a.move->positionAt(a.tAlarm);
            a.alarm = a.pendingAlarmCode;
        } else {
            a.pos = a.limitPos;
            a.alarm = profile.simOvertravelAlarm;
        }
        a.move.reset();
        a.homing = false;
        a.jogging = false;
        return;
    }
    if (t >= a.move->duration()) {
        a.pos = a.move->target;
        a.move.reset();
        a.jogging = false;  // a jog ends here at its limit
        if (a.homing) {
            a.homed = true;
            a.homing = false;
        }
    }
}

void StageSimulator::Impl::startMove(AxisState& a, double target, double v, double acc, double dec, Clock::time_point now,
                                     std::uint64_t req, bool homing) {
    update(a, now);
    if (a.alarm != 0) return;  // a drive in alarm refuses to start (real drives do the same)
    a.pos = current(a, now);
    a.stalled = false;
    a.move = TrapezoidMove::plan(a.pos, target, v, acc, dec);
    a.t0 = now;
    a.homing = homing;
    a.jogging = false;
    a.tStall = a.tAlarm = a.tLimit = kInf;
    const double dur = a.move->duration();
    planLimitSwitch(a, target);
    if (!homing) {
        if (a.stallFault) {
            a.tStall = a.stallFault->atFraction * dur;
            a.stallFault.reset();
        }
        if (a.alarmFault) {
            a.tAlarm = a.alarmFault->atFraction * dur;
            a.pendingAlarmCode = a.alarmFault->alarmCode ? a.alarmFault->alarmCode : profile.simInjectedAlarm;
            a.alarmFault.reset();
        }
        ++a.executed;
        a.last = StageSimulator::MoveRecord{now, *a.move, req};
    }
}

void StageSimulator::Impl::planLimitSwitch(AxisState& a, double target) {
    if (a.cfg.wrapSteps > 0) return;
    const double lim = target > a.pos ? a.cfg.maxSteps : a.cfg.minSteps;
    if ((target > a.pos && target > lim) || (target < a.pos && target < lim)) {
        double lo = 0.0, hi = a.move->duration();
        for (int k = 0; k < 80; ++k) {
            const double mid = 0.5 * (lo + hi);
            const double p = a.move->positionAt(mid);
            ((target > a.pos) ? (p >= lim) : (p <= lim)) ? hi = mid : lo = mid;
        }
        a.tLimit = hi;
        a.limitPos = lim;
    }
}

void StageSimulator::Impl::halt(AxisState& a, bool immediate, Clock::time_point now, std::uint64_t req) {
    update(a, now);
    a.jogging = false;
    if (!a.move) return;
    const double p = current(a, now);
    if (immediate || a.stalled) {
        a.pos = p;
        a.move.reset();
        a.stalled = false;
        a.homing = false;
        a.haltRequest = req;
        return;
    }
    const double v = a.move->velocityAt(secondsSince(a.t0, now));
    const double dec = a.move->decel;
    a.pos = p;
    a.move = TrapezoidMove::stopFrom(p, v, dec);
    a.t0 = now;
    a.homing = false;
    a.tStall = a.tAlarm = a.tLimit = kInf;
}

}  // namespace qs::hw
