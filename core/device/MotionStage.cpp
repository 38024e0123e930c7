#include "core/device/MotionStage.h"

#include "core/device/StageError.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace qs {

MotionStage::MotionStage(std::vector<StageAxisConfig> axes) : m_axes(std::move(axes)) {
    validateStageAxes(m_axes);
}

std::size_t MotionStage::axisIndex(const std::string& name) const {
    for (std::size_t i = 0; i < m_axes.size(); ++i)
        if (m_axes[i].name == name) return i;
    std::string list;
    for (const auto& a : m_axes) list += (list.empty() ? "" : ", ") + a.name;
    throw InvalidArgument("motion stage: unknown axis \"" + name + "\" (configured: " + list + ")");
}

std::vector<std::size_t> MotionStage::resolveAxes(const std::vector<std::string>& names) const {
    std::vector<std::size_t> out;
    if (names.empty()) {
        for (std::size_t i = 0; i < m_axes.size(); ++i) out.push_back(i);
        return out;
    }
    for (const auto& n : names) out.push_back(axisIndex(n));
    return out;
}

namespace {
std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}
const char* unit(const StageAxisConfig& a) { return a.kind == AxisKind::Linear ? "mm" : "deg"; }
}  // namespace

std::vector<AxisMoveCommand> MotionStage::plan(const std::vector<AxisTarget>& targets, const MoveParams& params,
                                               bool relative) const {
    if (targets.empty()) throw InvalidArgument("motion stage: a move needs at least one axis target");
    std::set<std::size_t> seen;
    std::vector<AxisMoveCommand> out;
    for (const AxisTarget& t : targets) {
        const std::size_t i = axisIndex(t.axis);
        const StageAxisConfig& a = m_axes[i];
        if (!seen.insert(i).second) throw InvalidArgument("motion stage: axis " + a.name + " given twice in one move");
        if (!std::isfinite(t.position))
            throw InvalidArgument("motion stage: axis " + a.name + ": target is not a finite number");
        const double speed = params.speed > 0.0 ? params.speed : a.defaultSpeed;
        const double accel = params.accel > 0.0 ? params.accel : a.defaultAccel;
        const double decel = params.decel > 0.0 ? params.decel : accel;
        if (params.speed < 0.0 || params.accel < 0.0 || params.decel < 0.0)
            throw InvalidArgument("motion stage: negative speed or acceleration for axis " + a.name);
        if (speed > a.maxSpeed)
            throw SoftLimitError(a.name, "axis " + a.name + ": speed " + fmt(speed) + " " + unit(a) +
                                             "/s exceeds maxSpeed " + fmt(a.maxSpeed));
        if (accel > a.maxAccel || decel > a.maxAccel)
            throw SoftLimitError(a.name, "axis " + a.name + ": acceleration " + fmt(std::max(accel, decel)) + " " +
                                             unit(a) + "/s^2 exceeds maxAccel " + fmt(a.maxAccel));
        AxisMoveCommand c;
        c.axis = i;
        c.speedStepsPerS = speed * a.stepsPerUnit;
        c.accelStepsPerS2 = accel * a.stepsPerUnit;
        c.decelStepsPerS2 = decel * a.stepsPerUnit;
        c.direction = params.direction;
        if (a.wrap) {
            if (relative) {
                c.kind = AxisMoveCommand::Kind::Relative;
                c.steps = a.toSteps(t.position);
                c.target = wrapDeg(commandedPosition(i) + double(c.steps) / a.stepsPerUnit);
            } else {
                c.kind = AxisMoveCommand::Kind::Absolute;
                const std::int64_t rev = a.stepsPerRevolution();
                std::int64_t s = a.toSteps(wrapDeg(t.position)) % rev;
                if (s < 0) s += rev;
                c.steps = s;
                c.target = double(s) / a.stepsPerUnit;
            }
        } else {
            const double target = relative ? commandedPosition(i) + t.position : t.position;
            if (target < a.softMin || target > a.softMax)
                throw SoftLimitError(a.name, "axis " + a.name + ": target " + fmt(target) + " " + unit(a) +
                                                 " is outside the soft limits [" + fmt(a.softMin) + ", " +
                                                 fmt(a.softMax) + "]" +
                                                 (relative ? " (relative move of " + fmt(t.position) + ")" : ""));
            c.kind = AxisMoveCommand::Kind::Absolute;
            c.steps = a.toSteps(target);
            c.target = double(c.steps) / a.stepsPerUnit;
        }
        out.push_back(c);
    }
    return out;
}

void MotionStage::moveAbsolute(const std::vector<AxisTarget>& targets, const MoveParams& params) {
    executeMoves(plan(targets, params, false));
}

void MotionStage::moveRelative(const std::vector<AxisTarget>& deltas, const MoveParams& params) {
    executeMoves(plan(deltas, params, true));
}

void MotionStage::jogVelocity(const std::string& axis, double signedVelocity) {
    const std::size_t i = axisIndex(axis);
    const StageAxisConfig& a = m_axes[i];
    if (!std::isfinite(signedVelocity) || signedVelocity == 0.0)
        throw InvalidArgument("motion stage: axis " + a.name + ": jog velocity must be a finite non-zero number, got " +
                              fmt(signedVelocity));
    const double speed = std::fabs(signedVelocity);
    if (speed > a.maxSpeed)
        throw SoftLimitError(a.name, "axis " + a.name + ": jog speed " + fmt(speed) + " " + unit(a) + "/s exceeds maxSpeed " +
                                         fmt(a.maxSpeed));
    if (!jogCapability().velocityMode) {
        // Fallback: a move to the soft limit in the direction of travel (stopJog stops it).
        const double limit = signedVelocity > 0.0 ? a.softMax : a.softMin;
        if (a.wrap || !std::isfinite(limit))
            throw InvalidArgument("motion stage: axis " + a.name + " has no finite soft limit towards " +
                                  (signedVelocity > 0.0 ? "+" : "-") +
                                  "; without a velocity mode (profile jog block) a jog moves to the soft limit");
        MoveParams p;
        p.speed = speed;
        moveAbsolute({{a.name, limit}}, p);
        return;
    }
    // 32-bit drive registers: infinite limits (and wrapping axes) become the register range.
    auto limitSteps = [&](double units, bool upper) -> std::int64_t {
        constexpr double kMax = 2147483647.0, kMin = -2147483648.0;
        if (a.wrap || !std::isfinite(units)) return std::int64_t(upper ? kMax : kMin);
        return std::int64_t(std::llround(std::clamp(units * a.stepsPerUnit, kMin, kMax)));
    };
    AxisJogCommand c;
    c.axis = i;
    c.velocityStepsPerS = signedVelocity * a.stepsPerUnit;
    c.accelStepsPerS2 = a.defaultAccel * a.stepsPerUnit;
    c.decelStepsPerS2 = c.accelStepsPerS2;
    c.limitMinSteps = limitSteps(a.softMin, false);
    c.limitMaxSteps = limitSteps(a.softMax, true);
    executeJog(c);
}

void MotionStage::stopJog(const std::string& axis) {
    (void)axisIndex(axis);  // refuses unknown names
    stop();
}

void MotionStage::executeJog(const AxisJogCommand& jog) {
    throw DeviceError("motion stage: axis " + m_axes.at(jog.axis).name + ": this stage has no velocity jog");
}

}  // namespace qs
