#include "core/mesh/GapTracker.h"

#include "core/common/Error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>
#include <utility>

namespace qs {

std::int32_t GapTracker::find(std::int32_t x) noexcept {
    while (m_nodes[std::size_t(x)].parent != x) {
        auto& n = m_nodes[std::size_t(x)];
        n.parent = m_nodes[std::size_t(n.parent)].parent;  // path halving
        x = n.parent;
    }
    return x;
}

std::int32_t GapTracker::unite(std::int32_t a, std::int32_t b) noexcept {
    std::int32_t ra = find(a), rb = find(b);
    if (ra == rb) return ra;
    if (m_comps[std::size_t(ra)].knots < m_comps[std::size_t(rb)].knots) std::swap(ra, rb);
    Comp& big = m_comps[std::size_t(ra)];
    const Comp& small = m_comps[std::size_t(rb)];
    m_nodes[std::size_t(rb)].parent = ra;
    big.knots += small.knots;
    big.rowMin = std::min(big.rowMin, small.rowMin);
    big.rowMax = std::max(big.rowMax, small.rowMax);
    big.colMin = std::min(big.colMin, small.colMin);
    big.colMax = std::max(big.colMax, small.colMax);
    big.border = big.border || small.border;
    m_nodes[std::size_t(big.lastRun)].nextRun = small.firstRun;
    big.lastRun = small.lastRun;
    return ra;
}

void GapTracker::addRow(QuadGrid& grid, int row, ChangedRegion& changed) {
    if (m_finished) throw InvalidArgument("GapTracker::addRow: called after finish()");
    if (row != m_nextRow)
        throw InvalidArgument("GapTracker::addRow: expected row " + std::to_string(m_nextRow) + ", got " +
                              std::to_string(row));
    if (row >= grid.rows())
        throw InvalidArgument("GapTracker::addRow: row " + std::to_string(row) + " is not in the grid (" +
                              std::to_string(grid.rows()) + " rows)");
    const int cols = grid.cols();
    const std::uint8_t* v = grid.validity().data() + grid.index(row, 0);

    // Runs of invalid knots of this row.
    m_curRuns.clear();
    int c = 0;
    while (c < cols) {
        const void* hit = std::memchr(v + c, 0, std::size_t(cols - c));
        if (!hit) break;
        const int c0 = int(static_cast<const std::uint8_t*>(hit) - v);
        int c1 = c0;
        while (c1 + 1 < cols && v[c1 + 1] == 0) ++c1;
        const auto id = std::int32_t(m_nodes.size());
        m_nodes.push_back(Node{id, row, c0, c1, -1});
        Comp comp;
        comp.knots = std::size_t(c1 - c0 + 1);
        comp.rowMin = comp.rowMax = row;
        comp.colMin = c0;
        comp.colMax = c1;
        comp.firstRun = comp.lastRun = id;
        comp.border = row == 0 || c0 == 0 || c1 == cols - 1;
        m_comps.push_back(comp);
        m_curRuns.push_back(id);
        c = c1 + 1;
    }

    // 4-neighbour unions with the previous row's runs (both lists sorted by column).
    std::size_t i = 0, j = 0;
    while (i < m_prevRuns.size() && j < m_curRuns.size()) {
        const Node& p = m_nodes[std::size_t(m_prevRuns[i])];
        const Node& q = m_nodes[std::size_t(m_curRuns[j])];
        const int pc1 = p.c1, qc1 = q.c1;
        if (p.c0 <= qc1 && q.c0 <= pc1) unite(m_prevRuns[i], m_curRuns[j]);
        if (pc1 < qc1) ++i;
        else ++j;
    }

    // Components of the previous row that did not reach this row are complete.
    for (const std::int32_t run : m_prevRuns) {
        const std::int32_t r = find(run);
        Comp& comp = m_comps[std::size_t(r)];
        if (!comp.done && comp.rowMax < row) complete(grid, r, changed);
    }
    std::swap(m_prevRuns, m_curRuns);
    ++m_nextRow;
}

void GapTracker::complete(QuadGrid& grid, std::int32_t root, ChangedRegion& changed) {
    Comp& comp = m_comps[std::size_t(root)];
    comp.done = true;
    if (comp.border) {
        m_outsideKnots += comp.knots;
        return;
    }
    Gap g;
    g.id = std::int32_t(m_gaps.size());
    g.knots = comp.knots;
    g.rowMin = comp.rowMin;
    g.rowMax = comp.rowMax;
    g.colMin = comp.colMin;
    g.colMax = comp.colMax;
    g.closable = m_fillLimit > 0 && comp.knots <= std::size_t(m_fillLimit);

    const int rows = grid.rows();
    const int cols = grid.cols();
    const auto& pos = grid.positions();
    const auto& val = grid.validity();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    double areaSum = 0.0;
    std::size_t areaSamples = 0, rim = 0;
    auto isValid = [&](int r, int cc) { return r >= 0 && cc >= 0 && r < rows && cc < cols && val[grid.index(r, cc)] != 0; };
    // A rim sample: a valid knot next to the gap. Knots next to several gap knots count once per
    // adjacency (a weighting towards concave rim parts, deterministic).
    auto addRim = [&](int r, int cc) {
        if (!isValid(r, cc)) return;
        const Eigen::Vector3d p = pos[grid.index(r, cc)].cast<double>();
        sum += p;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        ++rim;
        Eigen::Vector3d ec, er;
        bool hasC = true, hasR = true;
        if (isValid(r, cc + 1)) ec = pos[grid.index(r, cc + 1)].cast<double>() - p;
        else if (isValid(r, cc - 1)) ec = p - pos[grid.index(r, cc - 1)].cast<double>();
        else hasC = false;
        if (isValid(r + 1, cc)) er = pos[grid.index(r + 1, cc)].cast<double>() - p;
        else if (isValid(r - 1, cc)) er = p - pos[grid.index(r - 1, cc)].cast<double>();
        else hasR = false;
        if (hasC && hasR) {
            areaSum += ec.cross(er).norm();
            ++areaSamples;
        }
    };
    // Rim samples are visited in the same order as by calling addRim for the knots above and
    // below every gap knot; only calls that would return at once (invalid or outside neighbour:
    // most of them inside a large gap) are skipped by testing the validity bytes directly, so the
    // sums are bit for bit those of the plain loop. O(knots of the gap), a byte test per knot.
    static const std::uint8_t kNone[1] = {0};
    for (std::int32_t run = comp.firstRun; run >= 0; run = m_nodes[std::size_t(run)].nextRun) {
        const Node& nd = m_nodes[std::size_t(run)];
        std::fill_n(grid.gapIds().data() + grid.index(nd.row, nd.c0), std::size_t(nd.c1 - nd.c0 + 1), g.id);
        addRim(nd.row, nd.c0 - 1);
        addRim(nd.row, nd.c1 + 1);
        // Validity of the rows above and below (a row of zeros outside the grid, stride 0).
        const bool hasUp = nd.row - 1 >= 0, hasDown = nd.row + 1 < rows;
        const std::uint8_t* up = hasUp ? val.data() + grid.index(nd.row - 1, 0) : kNone;
        const std::uint8_t* down = hasDown ? val.data() + grid.index(nd.row + 1, 0) : kNone;
        const int upStride = hasUp ? 1 : 0, downStride = hasDown ? 1 : 0;
        for (int cc = nd.c0; cc <= nd.c1; ++cc) {
            const std::uint8_t u = up[cc * upStride], dn = down[cc * downStride];
            if ((u | dn) == 0) continue;
            if (u) addRim(nd.row - 1, cc);
            if (dn) addRim(nd.row + 1, cc);
        }
    }
    g.rimKnots = rim;
    if (rim > 0) {
        g.centroidMm = sum / double(rim);
        g.bboxMinMm = lo;
        g.bboxMaxMm = hi;
    }
    if (areaSamples > 0) g.areaMm2 = double(g.knots) * areaSum / double(areaSamples);
    m_gaps.push_back(g);
    changed.include(g.rowMin, g.rowMax, g.colMin, g.colMax);
    ++changed.gapsCompleted;
}

void GapTracker::reserve(std::size_t runs, int cols, bool pretouch) {
    if (pretouch && runs > m_nodes.size()) {
        // Grow, then shrink: the capacity and its mapped pages stay.
        const std::size_t keep = m_nodes.size();
        m_nodes.resize(runs);
        m_comps.resize(runs);
        m_nodes.resize(keep);
        m_comps.resize(keep);
    } else {
        m_nodes.reserve(runs);
        m_comps.reserve(runs);
    }
    if (pretouch && runs / 4 > m_gaps.size()) {
        const std::size_t keep = m_gaps.size();
        m_gaps.resize(runs / 4);
        m_gaps.resize(keep);
    } else {
        m_gaps.reserve(runs / 4);
    }
    // At most one run per two columns (runs are separated by valid knots).
    const std::size_t perRow = std::size_t(std::max(cols, 0)) / 2 + 1;
    m_prevRuns.reserve(perRow);
    m_curRuns.reserve(perRow);
}

void GapTracker::finish() {
    if (m_finished) return;
    for (const std::int32_t run : m_prevRuns) {
        const std::int32_t r = find(run);
        Comp& comp = m_comps[std::size_t(r)];
        if (comp.done) continue;
        comp.done = true;
        m_outsideKnots += comp.knots;  // touches the last row, i.e. the border
    }
    m_prevRuns.clear();
    m_finished = true;
}

int GapTracker::provisionalComponents() const noexcept {
    std::vector<std::int32_t> roots;
    roots.reserve(m_prevRuns.size());
    for (std::int32_t x : m_prevRuns) {
        while (m_nodes[std::size_t(x)].parent != x) x = m_nodes[std::size_t(x)].parent;
        if (!m_comps[std::size_t(x)].done) roots.push_back(x);
    }
    std::sort(roots.begin(), roots.end());
    return int(std::unique(roots.begin(), roots.end()) - roots.begin());
}

}  // namespace qs
