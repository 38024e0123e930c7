// Velocity jog (MotionStage::jogVelocity) over real loopback Modbus TCP: ModbusStage with the
// generic profile's jog block against the simulator's velocity mode, and the fallback (a move to
// the soft limit) of a profile without one. Test axes: 100 steps/mm, soft limits +-100 mm,
// defaultAccel 4000 mm/s^2 = 400000 steps/s^2 (ramp up and down); keep-alive 300 ms.

#include "StageRig.h"

#include "core/common/Error.h"
#include "core/device/StageError.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

using namespace qs;
using namespace qs::hw;
using test::eventually;
using test::in;
using test::StageRig;

namespace {

constexpr double kAccelStepsPerS2 = 4000.0 * 100.0;

/// Re-sends the jog every `resendS` (the caller's keep-alive) until `done` or `s` seconds pass.
bool keepJogging(StageRig& r, const std::string& axis, double velocity, const std::function<bool()>& done, double s,
                 double resendS = 0.03) {
    using Clock = std::chrono::steady_clock;
    const auto deadline = in(s);
    auto next = Clock::now();
    while (Clock::now() < deadline) {
        if (done()) return true;
        if (Clock::now() >= next) {
            r.stage->jogVelocity(axis, velocity);
            next = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(resendS));
        }
        std::this_thread::yield();
    }
    return done();
}

}  // namespace

TEST(StageJog, VelocityIsReachedAndHeldWhileTheMasterKeepsItAlive) {
    // A 1 s keep-alive here (re-sent every 30 ms): a test thread starved for 300 ms on a loaded
    // machine must not count as a missed keep-alive.
    StageRig r("generic", {"X", "Y", "A"}, {}, {}, [](StageProfile& p) { p.jog->keepAliveTimeoutS = 1.0; });
    ASSERT_TRUE(r.connected());
    const JogCapability cap = r.stage->jogCapability();
    EXPECT_TRUE(cap.velocityMode);
    EXPECT_DOUBLE_EQ(cap.keepAliveTimeoutS, 1.0);
    r.stage->jogVelocity("X", 50.0);  // 5000 steps/s, reached after 12.5 ms
    ASSERT_TRUE(keepJogging(r, "X", 50.0, [&] { return r.sim->velocityStepsPerS("X") == 5000.0; }, 5.0));
    const auto jog = r.sim->currentMotion("X");
    ASSERT_TRUE(jog.has_value());
    EXPECT_DOUBLE_EQ(jog->move.vPeak, 5000.0);
    EXPECT_DOUBLE_EQ(jog->move.accel, kAccelStepsPerS2);
    EXPECT_DOUBLE_EQ(jog->move.decel, kAccelStepsPerS2);
    EXPECT_DOUBLE_EQ(jog->move.target, 10000.0);  // the soft limit +100 mm: where a jog kept alive ends
    // Kept alive for 1.5 keep-alive periods (75 mm of travel): still at speed, never timed out.
    const double from = r.sim->positionSteps("X");
    ASSERT_FALSE(keepJogging(r, "X", 50.0, [&] { return !r.sim->jogging("X"); }, 1.5));
    EXPECT_DOUBLE_EQ(r.sim->velocityStepsPerS("X"), 5000.0);
    EXPECT_GT(r.sim->positionSteps("X") - from, 5000.0);
    const auto counters = r.sim->jogCounters("X");
    EXPECT_EQ(counters.jogs, 1u);
    EXPECT_EQ(counters.timeouts, 0u);
    EXPECT_GT(counters.keepAlives, 10u);
    ASSERT_TRUE(eventually([&] { return r.stage->status().axes[0].moving; }));
    r.stage->stopJog("X");
    ASSERT_TRUE(eventually([&] { return !r.sim->moving("X"); }));
    EXPECT_FALSE(r.sim->jogging("X"));
    EXPECT_EQ(r.sim->alarmCode("X"), 0u);
    EXPECT_EQ(r.sim->positionSteps("Y"), 0.0);  // only X moved
}

TEST(StageJog, StopDeceleratesAlongTheJogRamp) {
    StageRig r("generic");
    ASSERT_TRUE(r.connected());
    r.stage->jogVelocity("Y", -80.0);  // -8000 steps/s
    ASSERT_TRUE(keepJogging(r, "Y", -80.0, [&] { return r.sim->velocityStepsPerS("Y") == -8000.0; }, 5.0));
    r.stage->stopJog("Y");
    const auto ramp = r.sim->currentMotion("Y");
    ASSERT_TRUE(ramp.has_value());
    // A stop from 8000 steps/s at 400000 steps/s^2: 20 ms and v^2 / 2a = 80 steps, not a halt.
    EXPECT_DOUBLE_EQ(ramp->move.v0, 8000.0);
    EXPECT_DOUBLE_EQ(ramp->move.decel, kAccelStepsPerS2);
    EXPECT_NEAR(ramp->move.start - ramp->move.target, 8000.0 * 8000.0 / (2.0 * kAccelStepsPerS2), 1e-9);
    ASSERT_TRUE(eventually([&] { return !r.sim->moving("Y"); }));
    EXPECT_EQ(r.sim->positionSteps("Y"), std::round(ramp->move.target));
    EXPECT_FALSE(r.sim->jogging("Y"));
    EXPECT_FALSE(r.sim->lastHaltRequest("Y").has_value());  // decelerated, not halted
    // The stage reports the stop; a relative move then starts from where the jog stopped.
    ASSERT_TRUE(r.stage->waitInPosition(in(5.0), {"Y"}));
    const double stoppedMm = r.stage->status().axes[1].position;
    EXPECT_DOUBLE_EQ(stoppedMm, std::round(ramp->move.target) / 100.0);
    r.stage->moveRelative({{"Y", 1.0}});
    ASSERT_TRUE(r.stage->waitInPosition(in(5.0), {"Y"}));
    EXPECT_EQ(r.sim->positionSteps("Y"), std::round(ramp->move.target) + 100.0);
}

TEST(StageJog, TheSoftLimitEndsAJogExactlyAtTheLimit) {
    StageRig r("generic", {"X", "Y", "A"}, {}, [](ModbusStageConfig& c) { c.axes[0].softMax = 5.0; });
    ASSERT_TRUE(r.connected());
    ASSERT_TRUE(keepJogging(r, "X", 200.0, [&] { return r.sim->positionSteps("X") > 0.0 && !r.sim->moving("X"); }, 5.0));
    EXPECT_EQ(r.sim->positionSteps("X"), 500.0);  // decelerated to rest on +5 mm
    EXPECT_EQ(r.sim->alarmCode("X"), 0u);
    EXPECT_FALSE(r.sim->jogging("X"));
    ASSERT_TRUE(eventually([&] { return r.stage->status().axes[0].position == 5.0 && !r.stage->status().axes[0].moving; }));
    // At the limit a further jog outwards does nothing; inwards it moves away again.
    r.stage->jogVelocity("X", 200.0);
    EXPECT_FALSE(r.sim->moving("X"));
    EXPECT_EQ(r.sim->positionSteps("X"), 500.0);
    ASSERT_TRUE(keepJogging(r, "X", -20.0, [&] { return r.sim->positionSteps("X") < 450.0; }, 5.0));
    r.stage->stopJog("X");
    ASSERT_TRUE(eventually([&] { return !r.sim->moving("X"); }));
}

TEST(StageJog, WithoutKeepAliveTheDriveStopsTheAxis) {
    StageRig r("generic");
    ASSERT_TRUE(r.connected());
    r.stage->jogVelocity("X", 50.0);  // sent once: the master "freezes" after it
    ASSERT_TRUE(eventually([&] { return r.sim->jogCounters("X").timeouts == 1u && !r.sim->moving("X"); }, 10.0));
    EXPECT_FALSE(r.sim->jogging("X"));
    EXPECT_EQ(r.sim->alarmCode("X"), 0u);
    // The watchdog stopped it decelerating from the 300 ms deadline: with equal ramps the travel
    // is v * 300 ms = 5000 steps/s * 0.3 s = 1500 steps exactly, wherever the test looked.
    EXPECT_EQ(r.sim->positionSteps("X"), 1500.0);
    const auto counters = r.sim->jogCounters("X");
    EXPECT_EQ(counters.jogs, 1u);
    EXPECT_EQ(counters.keepAlives, 0u);  // the driver never keeps a jog alive on its own
    ASSERT_TRUE(eventually([&] { return r.stage->status().axes[0].position == 15.0 && !r.stage->status().axes[0].moving; }));
}

TEST(StageJog, AProfileWithoutAJogBlockFallsBackToAMoveToTheSoftLimit) {
    StageRig r("az");
    ASSERT_TRUE(r.connected());
    ASSERT_FALSE(r.profile.jog.has_value());
    const JogCapability cap = r.stage->jogCapability();
    EXPECT_FALSE(cap.velocityMode);
    EXPECT_EQ(cap.keepAliveTimeoutS, 0.0);
    r.stage->jogVelocity("X", -50.0);
    const auto move = r.sim->lastMove("X");
    ASSERT_TRUE(move.has_value());
    EXPECT_DOUBLE_EQ(move->move.target, -10000.0);  // softMin -100 mm
    EXPECT_DOUBLE_EQ(move->move.vPeak, 5000.0);     // at the jog speed
    ASSERT_TRUE(eventually([&] { return r.sim->positionSteps("X") < -200.0; }));
    r.stage->stopJog("X");
    ASSERT_TRUE(eventually([&] { return !r.sim->moving("X"); }));
    EXPECT_GT(r.sim->positionSteps("X"), -10000.0);
    EXPECT_EQ(r.sim->jogCounters("X").jogs, 0u);
    // A wrapping axis has no soft limit to move to: refused with the reason, nothing sent.
    const std::uint64_t writes = r.sim->writes();
    EXPECT_THROW(r.stage->jogVelocity("A", 10.0), InvalidArgument);
    EXPECT_EQ(r.sim->writes(), writes);
}

TEST(StageJog, JogRequestsAreCheckedBeforeAnythingIsSent) {
    StageRig r("generic");
    ASSERT_TRUE(r.connected());
    const std::uint64_t writes = r.sim->writes();
    EXPECT_THROW(r.stage->jogVelocity("X", 401.0), SoftLimitError);  // maxSpeed 400 mm/s
    EXPECT_THROW(r.stage->jogVelocity("X", 0.0), InvalidArgument);
    EXPECT_THROW(r.stage->jogVelocity("X", std::nan("")), InvalidArgument);
    EXPECT_THROW(r.stage->jogVelocity("Z", 1.0), InvalidArgument);
    EXPECT_EQ(r.sim->writes(), writes);
}
