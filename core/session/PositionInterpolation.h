#pragma once
/// \file PositionInterpolation.h
/// Stage positions at a frame's capture time, interpolated from the stage's timestamped position
/// stream (continuous sweeps, docs/session.md "Pose synchronisation").

#include "core/device/StageStatus.h"

#include <deque>
#include <vector>

namespace qs {

struct PositionInterpolationParams {
    /// Two bracketing samples further apart than this give no position: the stream has a hole
    /// there (dropped samples, a starved poll thread) and a straight line across it can be far
    /// off while the axis accelerates. Seconds; default 0.025 (25 polls at the 1 ms poll period).
    double maxSampleGapS = 0.025;
    /// A wider hole, up to this long, is still bridged when the axes move at the same velocity
    /// on both sides of it (the samples just before and just after the hole), so a straight line
    /// across it is the motion: a starved poll thread on a constant-velocity sweep loses no
    /// frame. Seconds; default 0.5; <= maxSampleGapS disables bridging.
    double maxBridgedGapS = 0.5;
    /// Bridging bound: |v_before - v_after| * hole / 4 (the largest deviation from the chord of
    /// a velocity change inside the hole), per axis, in axis units (mm | deg). Default 0.05:
    /// a start or stop inside a 0.1 s hole of a 40 mm/s sweep deviates by about 1 mm, while the
    /// timestamp jitter of the samples next to a hole (a starved poll thread) reaches 0.02 mm.
    double maxBridgeErrorMm = 0.05;
    /// The velocities either side of a hole are taken over at least this long (or as many
    /// samples as there are), s: over one poll the step quantisation and timestamp jitter rule.
    double velocityBaselineS = 0.05;
};

/// Why interpolatePositions() gave a position or not.
enum class PositionInterpolationStatus {
    Interpolated,       ///< between two samples at most maxSampleGapS apart (or exactly on one)
    NoSamples,          ///< the history is empty
    BeforeFirstSample,  ///< t precedes the oldest sample: would be an extrapolation
    AfterLastSample,    ///< t follows the newest sample: would be an extrapolation
    SampleGap,          ///< the bracketing samples are too far apart (and the hole not bridged)
};

struct PositionInterpolationResult {
    PositionInterpolationStatus status = PositionInterpolationStatus::NoSamples;
    /// Axis positions at t (axis units, MotionStage::axes() order); empty unless Interpolated.
    std::vector<double> positions;
    /// Time between the bracketing samples, s (0 when t is exactly on a sample or none bracket it).
    double bracketS = 0.0;

    bool ok() const noexcept { return status == PositionInterpolationStatus::Interpolated; }
};

/// Linear interpolation of the axis positions at steady-clock time `tS` (seconds since the
/// steady clock's epoch) between the two samples of `history` that bracket it (a hole wider than
/// maxSampleGapS only when PositionInterpolationParams allows bridging it). Never
/// extrapolates: a time outside the history, or inside a hole of the stream, gives no position
/// and says why. Precondition: `history` is ordered by timestamp (as the stream delivers it);
/// samples with fewer positions than others interpolate only the axes both have.
PositionInterpolationResult interpolatePositions(const std::deque<StagePositionSample>& history, double tS,
                                                 const PositionInterpolationParams& params = {});

/// Seconds since the steady clock's epoch, the time base of LineProfile::timestampS.
double steadySeconds(const StagePositionSample& sample);

}  // namespace qs
