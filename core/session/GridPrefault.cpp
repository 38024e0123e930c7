#include "core/session/GridPrefault.h"

#include "core/common/MemoryAdvice.h"

#include <algorithm>

namespace qs {
namespace {

template <class T>
void addRange(std::vector<T>& out, const char* base, std::size_t used, std::size_t capacity, std::size_t perRow) {
    if (capacity > used && perRow > 0) out.push_back(T{base + used, capacity - used, perRow});
}

}  // namespace

GridPrefault::GridPrefault(const QuadGrid& grid, int rowsPerChunk)
    : m_rowsPerChunk(std::size_t(std::max(rowsPerChunk, 1))) {
    const std::size_t cols = std::size_t(grid.cols());
    const std::size_t used = grid.knotCount();
    const auto bytesOf = [](const auto& v) { return reinterpret_cast<const char*>(v.data()); };
    addRange(m_ranges, bytesOf(grid.positions()), used * sizeof(Eigen::Vector3f),
             grid.positions().capacity() * sizeof(Eigen::Vector3f), cols * sizeof(Eigen::Vector3f));
    addRange(m_ranges, bytesOf(grid.weights()), used * sizeof(float), grid.weights().capacity() * sizeof(float),
             cols * sizeof(float));
    addRange(m_ranges, bytesOf(grid.validity()), used, grid.validity().capacity(), cols);
    addRange(m_ranges, bytesOf(grid.gapIds()), used * sizeof(std::int32_t),
             grid.gapIds().capacity() * sizeof(std::int32_t), cols * sizeof(std::int32_t));
    // The row metadata too (88 bytes per row): left to the pushes, every 46th of them took a
    // small-page fault of it (about 15 us on this VM, 2 % of the pushes: the benchmark's p99).
    const std::size_t rowsUsed = std::size_t(grid.rows());
    addRange(m_ranges, bytesOf(grid.rowInfos()), rowsUsed * sizeof(GridRowInfo),
             grid.rowInfos().capacity() * sizeof(GridRowInfo), sizeof(GridRowInfo));
    for (const Range& r : m_ranges) m_rows = std::max(m_rows, (r.bytes + r.bytesPerRow - 1) / r.bytesPerRow);
    if (m_ranges.empty()) {
        m_done.store(true, std::memory_order_release);
        return;
    }
    m_thread = std::thread([this] { run(); });
}

GridPrefault::~GridPrefault() { stop(); }

void GridPrefault::run() noexcept {
    for (std::size_t row = 0; row < m_rows; row += m_rowsPerChunk) {
        if (m_stop.load(std::memory_order_relaxed)) return;
        for (const Range& r : m_ranges) {
            const std::size_t begin = row * r.bytesPerRow;
            if (begin >= r.bytes) continue;
            const std::size_t len = std::min(r.bytes - begin, m_rowsPerChunk * r.bytesPerRow);
            if (!prefaultWritable(r.data + begin, len)) return;  // unsupported: the pushes fault as before
        }
    }
    m_done.store(true, std::memory_order_release);
}

void GridPrefault::stop() noexcept {
    m_stop.store(true, std::memory_order_relaxed);
    if (m_thread.joinable()) m_thread.join();
}

void GridPrefault::wait() noexcept {
    if (m_thread.joinable()) m_thread.join();
}

}  // namespace qs
