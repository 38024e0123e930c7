#pragma once
/// \file GapTracker.h
/// Incremental gap finding over a quad grid that grows by rows (the streaming mesher's gap
/// report). Invalid knots of each new row are grouped into runs; runs are united with the
/// overlapping runs of the previous row (union-find, 4-neighbourhood), so a row costs
/// O(runs of this row and the previous one), never a pass over the whole grid.
///
/// Provisional until later rows arrive: a component that has knots in the newest row may still
/// grow, merge with others or, when the scan ends there, touch the last (border) row. Such
/// components are not reported. A component becomes final when a row arrives in which it has no
/// knot: it is then either outside (it touched row 0, the first or the last column) or a Gap,
/// which gets the next id, its statistics and its gap ids written into the grid. finish() ends
/// the scan: every still-open component touches the last row and is outside.
/// Hence the report after row r contains exactly the gaps of the final report whose rowMax < r.

#include "core/mesh/ChangedRegion.h"
#include "core/mesh/Gap.h"
#include "core/mesh/QuadGrid.h"

#include <cstdint>
#include <vector>

namespace qs {

class GapTracker {
public:
    /// fillLimitKnots: gaps of at most this many knots are flagged closable (0 = none).
    explicit GapTracker(int fillLimitKnots = 0) : m_fillLimit(fillLimitKnots) {}

    /// Processes row `row` of `grid`, which must be the row after the previous call's (starting
    /// at 0). Writes gap ids of completed gaps into the grid and extends `changed` by their bbox.
    /// Throws InvalidArgument when rows are skipped or repeated.
    void addRow(QuadGrid& grid, int row, ChangedRegion& changed);
    /// End of scan: open components touch the last row and are outside. Idempotent.
    void finish();
    /// Reserves the run and component tables for `runs` runs of invalid knots (in total, over
    /// all rows), the gap report for runs / 4 gaps and the per-row lists for `cols` columns, so
    /// that addRow() neither allocates nor copies a table before that many runs or gaps
    /// (streaming: no copy of the whole table in the middle of a push). pretouch = true also
    /// touches the run and component tables and the gap report once (no first-touch page faults in addRow()).
    void reserve(std::size_t runs, int cols, bool pretouch = false);

    /// Final gaps, in id order.
    const std::vector<Gap>& gaps() const noexcept { return m_gaps; }
    std::vector<Gap>& gaps() noexcept { return m_gaps; }
    /// Components that still have knots in the newest row (not yet classified).
    int provisionalComponents() const noexcept;
    /// Invalid knots finally classified as outside (connected to the border).
    std::size_t outsideKnots() const noexcept { return m_outsideKnots; }

private:
    struct Node {
        std::int32_t parent;
        std::int32_t row;
        std::int32_t c0;
        std::int32_t c1;
        std::int32_t nextRun;  ///< next run of the same component (list kept at the root)
    };
    struct Comp {  ///< valid at roots only
        std::size_t knots = 0;
        std::int32_t rowMin = 0, rowMax = 0, colMin = 0, colMax = 0;
        std::int32_t firstRun = -1;  ///< run list of the component (linked by Node::nextRun)
        std::int32_t lastRun = -1;
        bool border = false;
        bool done = false;
    };
    std::int32_t find(std::int32_t x) noexcept;
    std::int32_t unite(std::int32_t a, std::int32_t b) noexcept;
    void complete(QuadGrid& grid, std::int32_t root, ChangedRegion& changed);

    int m_fillLimit = 0;
    int m_nextRow = 0;
    bool m_finished = false;
    std::vector<Node> m_nodes;
    std::vector<Comp> m_comps;           ///< indexed like m_nodes
    std::vector<std::int32_t> m_prevRuns; ///< node ids of the previous row's runs, by column
    std::vector<std::int32_t> m_curRuns;
    std::vector<Gap> m_gaps;
    std::size_t m_outsideKnots = 0;
};

}  // namespace qs
