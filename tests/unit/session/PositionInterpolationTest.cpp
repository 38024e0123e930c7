// interpolatePositions: stage positions at a frame time from the timestamped position stream.

#include "core/session/PositionInterpolation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace qs;

namespace {

using Clock = std::chrono::steady_clock;

StagePositionSample sampleAt(double tS, std::vector<double> positions) {
    StagePositionSample s;
    s.timestamp = Clock::time_point(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(tS)));
    s.positions = std::move(positions);
    return s;
}

/// A known motion: x = 3 + 40 t mm (constant velocity), a = 90 - 10 t deg, sampled every 1 ms
/// from t = 100 s (steady-clock seconds), samples 10..14 missing (a hole of 6 ms).
std::deque<StagePositionSample> knownMotion() {
    std::deque<StagePositionSample> h;
    for (int i = 0; i <= 40; ++i) {
        if (i >= 10 && i < 15) continue;
        const double t = 100.0 + 0.001 * i;
        h.push_back(sampleAt(t, {3.0 + 40.0 * (t - 100.0), 90.0 - 10.0 * (t - 100.0)}));
    }
    return h;
}

}  // namespace

TEST(PositionInterpolation, RecoversAKnownConstantVelocityMotionBetweenSamples) {
    const auto h = knownMotion();
    for (double dt : {0.0, 0.0003, 0.0017, 0.0095, 0.0124, 0.0311, 0.04}) {
        const double t = steadySeconds(h.front()) + dt;
        const PositionInterpolationResult r = interpolatePositions(h, t);
        ASSERT_TRUE(r.ok()) << "dt = " << dt;
        ASSERT_EQ(r.positions.size(), 2u);
        // Tolerance: timestamps are whole steady-clock ticks (1 ns: 4e-8 mm at 40 mm/s).
        EXPECT_NEAR(r.positions[0], 3.0 + 40.0 * (t - 100.0), 1e-7) << "dt = " << dt;
        EXPECT_NEAR(r.positions[1], 90.0 - 10.0 * (t - 100.0), 1e-7) << "dt = " << dt;
    }
}

TEST(PositionInterpolation, ExactlyOnASampleGivesThatSample) {
    const auto h = knownMotion();
    const PositionInterpolationResult r = interpolatePositions(h, steadySeconds(h[7]));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.positions, h[7].positions);
    EXPECT_EQ(r.bracketS, 0.0);
}

TEST(PositionInterpolation, NeverExtrapolatesBeyondTheHistory) {
    const auto h = knownMotion();
    const PositionInterpolationResult before = interpolatePositions(h, steadySeconds(h.front()) - 1e-4);
    EXPECT_EQ(before.status, PositionInterpolationStatus::BeforeFirstSample);
    EXPECT_TRUE(before.positions.empty());
    const PositionInterpolationResult after = interpolatePositions(h, steadySeconds(h.back()) + 1e-4);
    EXPECT_EQ(after.status, PositionInterpolationStatus::AfterLastSample);
    EXPECT_TRUE(after.positions.empty());
    EXPECT_EQ(interpolatePositions({}, 100.0).status, PositionInterpolationStatus::NoSamples);
}

TEST(PositionInterpolation, AHoleInTheStreamWiderThanTheBoundGivesNoPosition) {
    const auto h = knownMotion();
    const double inHole = 100.0 + 0.0121;  // between the samples at 9 ms and 15 ms
    PositionInterpolationParams tight;
    tight.maxSampleGapS = 0.005;
    tight.maxBridgedGapS = 0.0;  // no bridging
    const PositionInterpolationResult r = interpolatePositions(h, inHole, tight);
    EXPECT_EQ(r.status, PositionInterpolationStatus::SampleGap);
    EXPECT_NEAR(r.bracketS, 0.006, 1e-9);
    EXPECT_TRUE(r.positions.empty());
    PositionInterpolationParams loose;
    loose.maxSampleGapS = 0.01;
    const PositionInterpolationResult ok = interpolatePositions(h, inHole, loose);
    ASSERT_TRUE(ok.ok());
    EXPECT_NEAR(ok.positions[0], 3.0 + 40.0 * 0.0121, 1e-7);
}

TEST(PositionInterpolation, AHoleOnAConstantVelocitySweepIsBridgedButNotAVelocityChange) {
    PositionInterpolationParams pp;
    pp.maxSampleGapS = 0.005;  // the 6 ms hole is wider: only bridging can place t
    const double inHole = 100.0 + 0.0121;
    const PositionInterpolationResult bridged = interpolatePositions(knownMotion(), inHole, pp);
    ASSERT_TRUE(bridged.ok());
    EXPECT_NEAR(bridged.positions[0], 3.0 + 40.0 * 0.0121, 1e-7);
    EXPECT_NEAR(bridged.positions[1], 90.0 - 10.0 * 0.0121, 1e-7);
    // The axis stops inside the hole (x = 3 + 40 t until 12 ms, then stands still): 40 mm/s
    // before, 0 after; |dv| * hole / 4 = 0.06 mm > 0.05 mm, so no position is given.
    std::deque<StagePositionSample> h;
    for (int i = 0; i <= 40; ++i) {
        if (i >= 10 && i < 15) continue;
        const double t = 100.0 + 0.001 * i;
        h.push_back(sampleAt(t, {3.0 + 40.0 * std::min(t - 100.0, 0.012), 90.0}));
    }
    const PositionInterpolationResult r = interpolatePositions(h, inHole, pp);
    EXPECT_EQ(r.status, PositionInterpolationStatus::SampleGap);
    EXPECT_TRUE(r.positions.empty());
    // Longer than maxBridgedGapS: not bridged even at constant velocity.
    pp.maxBridgedGapS = 0.0055;
    EXPECT_EQ(interpolatePositions(knownMotion(), inHole, pp).status, PositionInterpolationStatus::SampleGap);
}
