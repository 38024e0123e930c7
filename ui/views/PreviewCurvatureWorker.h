#pragma once
/// \file PreviewCurvatureWorker.h
/// The live-curvature worker of the preview: one thread that computes the mesh-quadric curvature
/// (core/analysis/MeshCurvature.h) of the rows a snapshot changed, off the GUI thread. A job is a
/// copy of the changed rows plus a margin of the neighbourhood radius on each side (an immutable
/// value), so the worker never touches the GUI's mirror grid; the result holds K and H of the
/// changed rows only, which are exactly the values a whole-mesh computation gives there.
/// The callback receives results on the worker thread (PreviewView forwards them to the GUI
/// thread over a queued call). No Qt/VTK types.

#include "core/analysis/MeshCurvature.h"
#include "core/common/BoundedQueue.h"
#include "core/common/ProgressSink.h"
#include "core/mesh/QuadGrid.h"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace qs::ui {

/// Rows [rowLo, rowHi] of mesh `meshId` to compute; `rows` holds mesh rows
/// [firstRow, firstRow + rows.rows()) with firstRow <= rowLo - radius (or 0) and the margin
/// after rowHi likewise (or up to the mesh's last row).
struct CurvatureJob {
    int meshId = 0;
    std::uint64_t generation = 0;  ///< the view's generation (results of an older one are dropped)
    int firstRow = 0;
    int rowLo = 0, rowHi = -1;
    QuadGrid rows;
};

/// K (1/mm^2) and H (1/mm) of mesh rows [rowLo, rowHi], row-major, NaN where undefined.
struct CurvatureRows {
    int meshId = 0;
    std::uint64_t generation = 0;
    int rowLo = 0, rowHi = -1;
    int cols = 0;
    std::vector<float> gaussian, mean;
};

class PreviewCurvatureWorker {
public:
    using Deliver = std::function<void(CurvatureRows)>;
    /// Starts the thread. `deliver` is called on it for every finished job, in submission order.
    explicit PreviewCurvatureWorker(Deliver deliver, MeshCurvatureParams params = {});
    /// Cancels the running job and joins (at most the rest of one row band's fit).
    ~PreviewCurvatureWorker();
    PreviewCurvatureWorker(const PreviewCurvatureWorker&) = delete;
    PreviewCurvatureWorker& operator=(const PreviewCurvatureWorker&) = delete;

    /// Queues a job without blocking; false when the queue (kQueueCapacity) is full: the caller
    /// keeps the rows dirty and submits them again later. Throws InvalidArgument for a job whose
    /// row range is not inside its rows.
    bool submit(CurvatureJob job);
    /// Neighbourhood half-width of the fit (rows of margin a job needs on each side).
    int radius() const noexcept { return m_params.radius; }
    /// Mesh rows computed so far (rowHi - rowLo + 1 summed over finished jobs).
    std::size_t rowsComputed() const noexcept { return m_rowsComputed.load(); }
    /// Knots fitted so far (including the margins), the worker's busy wall time and its thread
    /// CPU time in ms (the CPU time is what a quiet machine would take).
    std::size_t knotsFitted() const noexcept { return m_knotsFitted.load(); }
    double busyMs() const noexcept { return double(m_busyNs.load()) * 1e-6; }
    double cpuMs() const noexcept { return double(m_cpuNs.load()) * 1e-6; }

    static constexpr std::size_t kQueueCapacity = 8;

private:
    void run();

    Deliver m_deliver;
    MeshCurvatureParams m_params;
    BoundedQueue<CurvatureJob> m_jobs{kQueueCapacity};
    CancelFlag m_cancel;
    std::atomic<std::size_t> m_rowsComputed{0};
    std::atomic<std::size_t> m_knotsFitted{0};
    std::atomic<std::int64_t> m_busyNs{0};
    std::atomic<std::int64_t> m_cpuNs{0};
    std::thread m_thread;
};

}  // namespace qs::ui
