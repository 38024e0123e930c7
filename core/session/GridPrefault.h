#pragma once
/// \file GridPrefault.h
/// Faults in the reserved, untouched storage of a streaming mesh grid on a background thread,
/// ahead of the mesher. The session reserves each pass's grid without touching it (touching
/// tens of MB on the mesher thread stalled the start of a pass); without this every push then
/// took the first-touch faults of its row, about 11 per 2048-column row and 150-170 us per push
/// on this VM (docs/mesher.md). The faults happen here instead, with the contents untouched
/// (prefaultWritable, MADV_POPULATE_WRITE), so the mesher may write rows at the same time.

#include "core/mesh/QuadGrid.h"

#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace qs {

class GridPrefault {
public:
    /// Starts faulting in the reserved capacity of `grid`'s knot arrays and row metadata beyond
    /// its current rows, `rowsPerChunk` rows of all of them at a time from the first unfilled row
    /// on (the order the mesher fills them). The grid's storage must stay allocated while this runs (stop() or
    /// destroy this first); it may be written meanwhile. Does nothing on systems without
    /// MADV_POPULATE_WRITE (the pushes then take the faults, as before).
    explicit GridPrefault(const QuadGrid& grid, int rowsPerChunk = 64);
    ~GridPrefault();
    GridPrefault(const GridPrefault&) = delete;
    GridPrefault& operator=(const GridPrefault&) = delete;

    /// Stops at the next chunk and joins the thread. Idempotent.
    void stop() noexcept;
    /// Waits until every chunk is done (or stopped), then joins. Idempotent.
    void wait() noexcept;
    /// Whether the thread has finished all chunks (false while running or when stopped early).
    bool done() const noexcept { return m_done.load(std::memory_order_acquire); }

private:
    struct Range {
        const char* data;  ///< first unfilled byte
        std::size_t bytes;
        std::size_t bytesPerRow;
    };
    void run() noexcept;

    std::vector<Range> m_ranges;
    std::size_t m_rows = 0;  ///< rows to fault in
    std::size_t m_rowsPerChunk = 64;
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_done{false};
    std::thread m_thread;
};

}  // namespace qs
