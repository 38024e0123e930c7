#pragma once
/// \file ScanlinePreprocess.h
/// Scanline pre-processing before meshing (Teutsch et al. 2005, section 3.2): per-point quality
/// weights from the measuring geometry, outlier removal, edge-preserving noise reduction with a
/// bounded displacement, and resampling through a least-squares B-spline curve (NURBS with unit
/// weights) refined by knot insertion until it meets a maximum deviation. Every step is optional.
/// The weights land in Scanline::quality, which QuadMesher carries into the grid's knot weights.

#include "core/common/ProgressSink.h"
#include "core/scan/ScanPass.h"
#include "core/scan/Scanline.h"

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

namespace qs {

/// Quality weight w in [0, 1] per point:
///   w = clamp(wGeom + (1 - wGeom) * e) * q^qualityExponent,
///   wGeom = |n . v|^viewExponent * |n . l|^laserExponent,
/// n = local surface normal: t x s (t = chord p[i+k] - p[i-k] along the line, s = direction
/// across to the nearest points of the previous/next scanline) when neighbours are given, else
/// t x (laser-plane normal), the normal within the laser plane. v = unit direction from the point
/// to the camera, l = unit direction from the point to the laser origin. e = edge term from the
/// turning angle phi between p[i] - p[i-k] and p[i+k] - p[i]: 0 below edgeMinDeg, 1 above
/// edgeFullDeg, linear in cos(phi) between (e = (cos edgeMin - cos phi) / (cos edgeMin -
/// cos edgeFull): no angle is computed), so that corners and steps (whose normal estimate is
/// poor) are not down-weighted as noise. q = the extraction quality the line already carries (1
/// when absent). Computed in single precision (the points are float) on structure-of-arrays
/// buffers; the neighbour lines' nearest points are tracked by a cursor per line.
struct WeightParams {
    bool enabled = false;
    /// Camera position, world frame, mm (preferred). When absent, cameraDirection is used.
    std::optional<Eigen::Vector3d> cameraPositionMm;
    /// Unit direction from the scene towards the camera, world frame (a far camera). When both
    /// are absent the camera is taken at the laser origin (viewing direction = laser direction).
    std::optional<Eigen::Vector3d> cameraDirection;
    /// Chord half-width k for the tangent and turning angle, points (>= 1). Default 3.
    int baselinePoints = 3;
    /// Exponents of the view and laser cosines (>= 0). Default 1 each.
    double viewExponent = 1.0;
    double laserExponent = 1.0;
    /// Edge term ramp, degrees (0 <= min < full <= 180). Defaults 10 and 45.
    double edgeMinDeg = 10.0;
    double edgeFullDeg = 45.0;
    /// Exponent of the existing extraction quality (>= 0; 0 ignores it). Default 1.
    double qualityExponent = 1.0;
    /// Search half-window, points, for the nearest point of a neighbouring scanline. Default 16.
    int neighbourWindow = 16;
};

/// Why a point was removed.
enum class RemovalReason {
    NotFinite,  ///< NaN/inf coordinates (empty cell of an organized grid)
    Isolated,   ///< part of a run of fewer than minRunPoints points between gaps > gapMm
    Spike       ///< farther than spikeMm from both neighbours, which are close to each other
};

struct OutlierParams {
    bool enabled = false;
    /// Gap that separates runs, mm; 0 = gapFactor * median point spacing. Default 0.
    double gapMm = 0.0;
    double gapFactor = 8.0;
    /// Runs with fewer points are removed as isolated (>= 1). Default 3.
    int minRunPoints = 3;
    /// Spike distance, mm; 0 = spikeFactor * median spacing. Default 0.
    double spikeMm = 0.0;
    double spikeFactor = 4.0;
};

/// Bilateral smoothing along the line: each point moves along the component of
///   sum_j ws_j wr_j (p_j - p_i) / sum_j ws_j wr_j   normal to the local tangent,
/// w_j = g(s^2 / (2 (radiusPoints * spacing)^2) + h^2 / (2 rangeSigmaMm^2)), g(x) = 1 / (1 + x + x^2/2)
/// (a cheap stand-in for exp(-x)), s the tangential and h the normal distance of p_j from p_i
/// (edge-preserving: points across a step have large h). The displacement of every point from its input position is then clipped
/// to toleranceMm (a hard bound).
struct LineSmoothingParams {
    bool enabled = false;
    /// Maximum displacement of any point, mm (> 0). Default 0.05.
    double toleranceMm = 0.05;
    /// Range sigma, mm; 0 = 2 * toleranceMm. Default 0.
    double rangeSigmaMm = 0.0;
    /// Window half-width, points (>= 1). Default 6.
    int radiusPoints = 6;
    /// Passes (>= 1); the bound is always against the input position. Default 2.
    int iterations = 2;
};

enum class ResampleSpacing {
    ArcLength,       ///< equal arc length along the curve
    ProjectionAngle  ///< equal fan angle seen from the laser origin (falls back to arc length
                     ///< where the angle is not monotonic along the curve)
};

/// Cubic least-squares B-spline per run (chord-length parameters, point weights = the quality
/// weights when present), starting from max(initialSpans, points / 48) uniform spans; every span whose largest point
/// deviation |C(u_i) - p_i| exceeds maxDeviationMm gets a knot inserted at its middle and the
/// curve is refitted, until all deviations are within it. Then it is sampled at equal spacing.
/// A run whose fit does not get within maxDeviationMm (maxRounds reached, or no span can be
/// split) is passed through unchanged, so the output never deviates more; fitStop reports it.
/// Runs of fewer than 4 points are passed through too.
struct ResampleParams {
    bool enabled = false;
    /// Maximum deviation of the curve from any input point, mm (> 0). Default 0.02.
    double maxDeviationMm = 0.02;
    /// Output spacing: mm for ArcLength, degrees for ProjectionAngle; 0 = keep the run's point
    /// count. Default 0.
    double spacing = 0.0;
    ResampleSpacing mode = ResampleSpacing::ArcLength;
    /// Initial spans per run (>= 1) and refinement rounds (>= 1). Defaults 4 and 32.
    int initialSpans = 4;
    int maxRounds = 32;
};

struct PreprocessParams {
    WeightParams weights;
    OutlierParams outliers;
    LineSmoothingParams smoothing;
    ResampleParams resample;
};

struct RemovedPoint {
    std::size_t index = 0;  ///< index in the input line
    RemovalReason reason = RemovalReason::Isolated;
};

/// Why the resampling of a run stopped.
enum class ResampleStop { NotRun, Converged, MaxRounds, CannotRefine };

struct PreprocessResult {
    /// The processed line: same geometry fields, points after removal/smoothing/resampling,
    /// quality = the weights (when weights were computed or the input had quality).
    Scanline line;
    /// Removed input points with their reason, in index order.
    std::vector<RemovedPoint> removed;
    /// Largest smoothing displacement, mm (<= toleranceMm).
    double maxDisplacementMm = 0.0;
    /// Largest |C(u_i) - p_i| over the resampled runs, mm (passed-through runs count 0); poles
    /// over all runs.
    double maxFitDeviationMm = 0.0;
    int fitPoles = 0;
    /// Worst stop over the runs (Converged < MaxRounds < CannotRefine); NotRun when not enabled.
    ResampleStop fitStop = ResampleStop::NotRun;
};

/// Pre-processes one scanline. prev/next (optional) are the neighbouring scanlines of the pass,
/// used only for the across-line normal of the weights. Non-finite points are always dropped
/// (reason NotFinite). Throws qs::InvalidArgument for params outside their documented ranges or a
/// quality vector whose size differs from the points'. Allocates its buffers per call: for a
/// stream of lines use ScanlinePreprocessor, which reuses them.
PreprocessResult preprocessScanline(const Scanline& line, const PreprocessParams& params,
                                    const Scanline* prev = nullptr, const Scanline* next = nullptr);

/// The same steps as preprocessScanline with buffers kept between calls (no allocation per line
/// once the buffers have grown to the longest line) and the parameters validated once. One
/// instance per thread; the result reference is valid until the next call.
///
/// Organized lines (a ScanPass with gridCols > 0: one point per grid cell, NaN = empty cell) keep
/// their layout with processOrganized: the output has exactly as many points as the input, a
/// removed point becomes a NaN cell (quality 0), and resampling re-distributes each run's points
/// at regular spacing over the same cells (ResampleParams::spacing is ignored; the count is kept).
class ScanlinePreprocessor {
public:
    /// Throws qs::InvalidArgument for params outside their documented ranges.
    explicit ScanlinePreprocessor(const PreprocessParams& params);
    ~ScanlinePreprocessor();
    ScanlinePreprocessor(ScanlinePreprocessor&&) noexcept;
    ScanlinePreprocessor& operator=(ScanlinePreprocessor&&) noexcept;
    ScanlinePreprocessor(const ScanlinePreprocessor&) = delete;
    ScanlinePreprocessor& operator=(const ScanlinePreprocessor&) = delete;

    const PreprocessParams& params() const noexcept { return m_params; }
    /// As preprocessScanline (points may be dropped or resampled to a new count).
    const PreprocessResult& process(const Scanline& line, const Scanline* prev = nullptr, const Scanline* next = nullptr);
    /// Keeps line.points.size() (see the class comment).
    const PreprocessResult& processOrganized(const Scanline& line, const Scanline* prev = nullptr,
                                             const Scanline* next = nullptr);

private:
    struct Workspace;
    const PreprocessResult& run(const Scanline& line, const Scanline* prev, const Scanline* next, bool organized);
    PreprocessParams m_params;
    std::unique_ptr<Workspace> m_ws;
    PreprocessResult m_result;
};

/// Throws qs::InvalidArgument naming the first parameter outside its documented range
/// ("preprocess: smoothing.toleranceMm must be > 0, got -1").
void validatePreprocessParams(const PreprocessParams& params);

struct PassPreprocessResult {
    std::size_t inputPoints = 0;
    std::size_t outputPoints = 0;
    std::size_t removedIsolated = 0;
    std::size_t removedSpikes = 0;
    std::size_t removedNotFinite = 0;
    double maxDisplacementMm = 0.0;
    /// Largest fit deviation over all lines, mm (may exceed the request on non-converged lines).
    double maxFitDeviationMm = 0.0;
    /// Lines whose resampling fit converged / stopped otherwise (lines with a fitted run only).
    std::size_t linesConverged = 0;
    std::size_t linesNotConverged = 0;
    bool cancelled = false;
};

/// Pre-processes every line of a pass in place (neighbours taken from the input, i.e. the raw
/// lines i-1 and i+1). An organized pass stays organized (ScanlinePreprocessor::processOrganized:
/// same gridCols, removed points become NaN cells). Cancelled: the pass is left untouched.
PassPreprocessResult preprocessPass(ScanPass& pass, const PreprocessParams& params, ProgressSink* progress = nullptr);

/// Adds the counters of one line's result to a pass result (used by preprocessPass and by the
/// streaming session pipeline, so both report the same figures).
void accumulatePreprocessResult(PassPreprocessResult& pass, const PreprocessResult& line);

/// True when at least one step is enabled.
bool anyPreprocessStep(const PreprocessParams& params) noexcept;

}  // namespace qs
