#pragma once
/// \file QuadMesher.h
/// The streaming grid-projection quad mesher (Teutsch et al. 2005, section 3.3). Rows are
/// scanlines; columns are equal steps of the projection angle
///     theta = atan2((p - o) . (n x d), (p - o) . d)
/// of a point p in the laser plane of its line (o laser origin, d fan-centre direction,
/// n plane normal; theta grows from d towards n x d, |theta| < 90 deg).
///
/// Per pushed scanline, in O(points of the line + knots of the row):
///  - Each knot gets the 3D position on the segment between the two consecutive points whose
///    thetas bracket the knot's theta (exact ray/segment intersection in the laser plane), when
///    the two points are at most maxGapFactor * expected spacing apart (MesherParams); else the
///    knot stays invalid (a dummy knot).
///  - Monotonicity rule: the line is split into maximal runs of strictly monotonic theta
///    (increasing or decreasing); the segment where theta reverses joins two runs and is never
///    interpolated. Where runs overlap in theta, a knot keeps the candidate nearest to the laser
///    origin (a z-buffer): the laser lights only the first surface along each ray, so a farther
///    point at the same theta cannot be a direct reflection of that ray (it is a multipath echo,
///    a reflection or a point from another surface seen out of order). The rule is independent
///    of the order of the runs. Points behind the laser ((p - o) . d <= 0) and NaN points are
///    skipped and break the line (no interpolation across them).
///  - Organized range grids (ScanPass::isOrganized()) map point c of a line to column c
///    (NaN = invalid), resampling linearly when cols != gridCols.
///  - The gap tracker (GapTracker) classifies the invalid knots incrementally.
/// The batch function meshPass() runs this same class over a whole pass.

#include "core/mesh/ChangedRegion.h"
#include "core/mesh/ColumnLayout.h"
#include "core/mesh/GapTracker.h"
#include "core/mesh/MesherParams.h"
#include "core/mesh/QuadGrid.h"
#include "core/scan/ScanPass.h"
#include "core/scan/Scanline.h"

#include <cstddef>
#include <vector>

namespace qs {

/// Counters of a mesher run.
struct MesherStats {
    std::size_t linesPushed = 0;
    std::size_t pointsIn = 0;
    /// Points skipped: NaN, or behind the laser.
    std::size_t pointsSkipped = 0;
    /// Monotonic runs over all lines (1 per line for a well-behaved sensor).
    std::size_t runs = 0;
    /// Knots written by a later run over an earlier one's knot of the same row (z-buffer hits).
    std::size_t overlapKnots = 0;
};

class QuadMesher {
public:
    /// Streaming mesher for a sensor: angular columns over the sensor's fan range.
    /// Throws InvalidArgument for unusable parameters (see ColumnLayout::fromSensor).
    QuadMesher(const MesherParams& params, const SensorModel& sensor);
    /// Same, building into the storage of `storage` (see the layout overload below): a session
    /// that hands the previous pass's grid back gets a new pass whose pushes neither allocate nor
    /// take first-touch page faults up to the old grid's size, without pre-touching.
    QuadMesher(const MesherParams& params, const SensorModel& sensor, QuadGrid&& storage);
    /// Mesher with an explicit column layout (meshPass uses ColumnLayout::fromPass).
    QuadMesher(const MesherParams& params, const ColumnLayout& layout);
    /// Same, building into the storage of `storage` (its contents are discarded, its capacity
    /// and touched pages are kept: see QuadGrid::reset). Repeated passes then do not allocate.
    QuadMesher(const MesherParams& params, const ColumnLayout& layout, QuadGrid&& storage);

    /// Appends the row of `line` and returns the changed region (the new row, plus the rows of
    /// gaps completed by it). Throws InvalidArgument when the line's geometry is unusable
    /// (d or n not unit, not orthogonal, non-finite origin) or, for an organized layout, the
    /// line does not hold gridCols points; the grid is unchanged then. Throws std::logic_error
    /// after finish().
    ChangedRegion push(const Scanline& line);
    /// Reserves storage for `rows` rows: the grid (see QuadGrid::reserveRows) and the gap
    /// tracker's tables for 8 runs of invalid knots per row (GapTracker::reserve), so that push()
    /// neither reallocates nor copies a table before that many rows. The gap tables (480 bytes
    /// per row) are always touched once; pretouch = true also touches the grid (21 bytes per
    /// knot), so that push() takes no first-touch page faults at all (the constructor does this
    /// for MesherParams::reserveRows). Without it each push faults in its row's pages (about 11
    /// faults for 2048 columns, measured 150-170 us per push on this VM: bench_mesh
    /// BM_StreamingPush2048NoPretouch); a reused grid (QuadGrid&& constructors) avoids both.
    /// Throws InvalidArgument for rows < 0.
    void reserve(int rows, bool pretouch = true);
    /// End of the scan: open gap components touching the last row become outside, and the grid
    /// stores its face winding (decideFaceWinding: faces towards the sensor). Idempotent.
    void finish();
    bool finished() const noexcept { return m_finished; }

    const QuadGrid& grid() const noexcept { return m_grid; }
    /// Moves the grid out (the mesher is then finished and empty).
    QuadGrid takeGrid();
    /// Final gaps so far (see GapTracker for what is provisional).
    const std::vector<Gap>& gaps() const noexcept { return m_gaps.gaps(); }
    const GapTracker& gapTracker() const noexcept { return m_gaps; }
    std::vector<Gap> takeGaps() { return std::move(m_gaps.gaps()); }
    const ColumnLayout& layout() const noexcept { return m_layout; }
    const MesherParams& params() const noexcept { return m_params; }
    const MesherStats& stats() const noexcept { return m_stats; }

private:
    void projectAngular(const Scanline& line, int row);
    /// The single-run fast path; false (row partly written) when the line is not one strictly
    /// monotonic run in direction dir.
    bool projectSingleRun(const Scanline& line, int row, double maxGap2, int dir);
    void mapOrganized(const Scanline& line, int row);
    /// (maxGapFactor x expected spacing)^2 of the line; allFinite: every point is known to be
    /// finite (no per-sample test).
    double maxGapSquared(const Scanline& line, bool allFinite);

    MesherParams m_params;
    ColumnLayout m_layout;
    QuadGrid m_grid;
    GapTracker m_gaps;
    MesherStats m_stats;
    bool m_finished = false;
    /// The AVX2 kernels of ProjectionKernels.h are used (decided at construction).
    bool m_avx2 = false;
    /// tan(theta_c) of the column rays.
    std::vector<double> m_tan;
    /// End tolerance of a run, in tan(theta) (1/1000 of a column).
    double m_endTolTan = 0.0;
    /// tan(theta_c) - tol for c < cols, then +inf; and -inf, then tan(theta_c) + tol (index c + 1).
    std::vector<double> m_tanLo, m_tanHi;
    /// Scratch: sampled segment lengths for the median spacing.
    std::vector<double> m_samples;
    /// Scratch: plane coordinates of the points of the line being pushed.
    std::vector<double> m_a, m_b;
    /// Scratch: squared length of the segment ending at each point (index 0 unused).
    std::vector<double> m_len2;
    /// Scratch of projectSingleRun: the segment (end point index, 0 = none) owning each column.
    std::vector<std::int32_t> m_seg;
};

}  // namespace qs
