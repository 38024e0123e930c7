#include "core/session/PositionInterpolation.h"

#include <algorithm>
#include <cmath>

namespace qs {

double steadySeconds(const StagePositionSample& sample) {
    return std::chrono::duration<double>(sample.timestamp.time_since_epoch()).count();
}

namespace {

using Iter = std::deque<StagePositionSample>::const_iterator;

/// Whether the hole between *(b - 1) and *b may be bridged by a straight line: not too long,
/// and the velocity just before it equals the velocity just after it (within the error bound).
bool bridgeable(const std::deque<StagePositionSample>& history, Iter b, const PositionInterpolationParams& params) {
    const Iter a = b - 1;
    const double holeS = steadySeconds(*b) - steadySeconds(*a);
    if (holeS > params.maxBridgedGapS) return false;
    if (a == history.begin() || b + 1 == history.end()) return false;  // no velocity on one side
    // Velocities over at least velocityBaselineS on each side: over one poll period the
    // position quantisation and the timestamp jitter would dominate.
    Iter a0 = a - 1;
    while (a0 != history.begin() && steadySeconds(*a) - steadySeconds(*a0) < params.velocityBaselineS) --a0;
    Iter b1 = b + 1;
    while (b1 + 1 != history.end() && steadySeconds(*b1) - steadySeconds(*b) < params.velocityBaselineS) ++b1;
    const double dtBefore = steadySeconds(*a) - steadySeconds(*a0);
    const double dtAfter = steadySeconds(*b1) - steadySeconds(*b);
    if (!(dtBefore > 0.0) || !(dtAfter > 0.0)) return false;
    const std::size_t n = std::min({a0->positions.size(), a->positions.size(), b->positions.size(), b1->positions.size()});
    for (std::size_t k = 0; k < n; ++k) {
        const double vBefore = (a->positions[k] - a0->positions[k]) / dtBefore;
        const double vAfter = (b1->positions[k] - b->positions[k]) / dtAfter;
        if (std::fabs(vBefore - vAfter) * holeS / 4.0 > params.maxBridgeErrorMm) return false;
    }
    return true;
}

}  // namespace

PositionInterpolationResult interpolatePositions(const std::deque<StagePositionSample>& history, double tS,
                                                 const PositionInterpolationParams& params) {
    PositionInterpolationResult r;
    if (history.empty()) return r;
    // First sample strictly after t.
    auto it = std::upper_bound(history.begin(), history.end(), tS,
                               [](double v, const StagePositionSample& x) { return v < steadySeconds(x); });
    if (it == history.begin()) {
        r.status = PositionInterpolationStatus::BeforeFirstSample;
        return r;
    }
    const StagePositionSample& a = *(it - 1);
    const double t0 = steadySeconds(a);
    if (t0 == tS) {
        r.status = PositionInterpolationStatus::Interpolated;
        r.positions = a.positions;
        return r;
    }
    if (it == history.end()) {
        r.status = PositionInterpolationStatus::AfterLastSample;
        return r;
    }
    const StagePositionSample& b = *it;
    const double t1 = steadySeconds(b);
    r.bracketS = t1 - t0;
    if (r.bracketS > params.maxSampleGapS && !bridgeable(history, it, params)) {
        r.status = PositionInterpolationStatus::SampleGap;
        return r;
    }
    const double w = (tS - t0) / (t1 - t0);  // t0 < tS < t1
    r.positions = a.positions;
    for (std::size_t k = 0; k < r.positions.size() && k < b.positions.size(); ++k)
        r.positions[k] += w * (b.positions[k] - r.positions[k]);
    r.status = PositionInterpolationStatus::Interpolated;
    return r;
}

}  // namespace qs
