#include "core/mesh/QuadGrid.h"

#include "core/common/Error.h"
#include "core/common/MemoryAdvice.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace qs {

QuadGrid::QuadGrid(int rows, int cols) {
    if (rows < 0 || cols < 0)
        throw InvalidArgument("QuadGrid: rows and cols must be >= 0, got " + std::to_string(rows) +
                              " x " + std::to_string(cols));
    m_cols = cols;
    resizeRows(rows);
}

void QuadGrid::resizeRows(int rows) {
    if (rows < 0) throw InvalidArgument("QuadGrid::resizeRows: rows must be >= 0, got " + std::to_string(rows));
    m_rows = rows;
    const std::size_t n = knotCount();
    const std::size_t old = m_pos.size();
    // Eigen's default constructor leaves the coordinates uninitialised: fill the new knots with
    // one memset (all-zero bytes are 0.0f) instead of an element-by-element copy of Zero().
    m_pos.resize(n);
    if (n > old) std::memset(static_cast<void*>(m_pos.data() + old), 0, (n - old) * sizeof(Eigen::Vector3f));
    m_weight.resize(n, 0.0f);
    m_valid.resize(n, 0);
    m_gapId.resize(n, -1);
    m_rowInfo.resize(std::size_t(rows));
}

int QuadGrid::appendRowPositionsUnset() {
    const int row = m_rows;
    ++m_rows;
    const std::size_t n = knotCount();
    // Eigen's default constructor leaves the coordinates uninitialised: no pass over the row.
    m_pos.resize(n);
    m_weight.resize(n, 0.0f);
    m_valid.resize(n, 0);
    m_gapId.resize(n, -1);
    m_rowInfo.emplace_back();
    return row;
}

void QuadGrid::reset(int cols) {
    if (cols < 0) throw InvalidArgument("QuadGrid::reset: cols must be >= 0, got " + std::to_string(cols));
    m_rows = 0;
    m_cols = cols;
    m_pos.clear();
    m_weight.clear();
    m_valid.clear();
    m_gapId.clear();
    m_rowInfo.clear();
    m_thetaMinRad = m_thetaStepRad = 0.0;
    m_hasAngles = false;
    m_winding = FaceWinding::Auto;
}

void QuadGrid::reserveRows(int rows, bool pretouch) {
    if (rows < 0) throw InvalidArgument("QuadGrid::reserveRows: rows must be >= 0, got " + std::to_string(rows));
    if (rows <= m_rows) return;
    const std::size_t n = std::size_t(rows) * std::size_t(m_cols);
    m_pos.reserve(n);
    m_weight.reserve(n);
    m_valid.reserve(n);
    m_gapId.reserve(n);
    m_rowInfo.reserve(std::size_t(rows));
    // Touch the reserved memory once (grow, then shrink: the capacity and its mapped pages stay),
    // so that later rows never take first-touch page faults in the middle of a push().
    if (!pretouch) return;
    // Huge pages for the knot arrays, advised before the touch (THP "madvise" or "always"; the
    // faults are all taken here): a 2048-column row spans 11 small pages of the four arrays, whose
    // TLB misses every push then took. Untouched reservations are left to the caller (the
    // session advises and faults them in off the mesher thread, core/session/GridPrefault.h).
    adviseHugePages(m_pos.data(), m_pos.capacity() * sizeof(Eigen::Vector3f));
    adviseHugePages(m_weight.data(), m_weight.capacity() * sizeof(float));
    adviseHugePages(m_valid.data(), m_valid.capacity());
    adviseHugePages(m_gapId.data(), m_gapId.capacity() * sizeof(std::int32_t));
    const int keep = m_rows;
    resizeRows(rows);
    resizeRows(keep);
}

std::size_t QuadGrid::validCount() const noexcept {
    return std::size_t(std::count(m_valid.begin(), m_valid.end(), std::uint8_t(1)));
}

std::size_t QuadGrid::memoryBytes() const noexcept {
    return m_pos.capacity() * sizeof(Eigen::Vector3f) + m_weight.capacity() * sizeof(float) +
           m_valid.capacity() * sizeof(std::uint8_t) + m_gapId.capacity() * sizeof(std::int32_t) +
           m_rowInfo.capacity() * sizeof(GridRowInfo);
}

}  // namespace qs
