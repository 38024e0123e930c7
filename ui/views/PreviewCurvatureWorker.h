#pragma once
/// \file PreviewCurvatureWorker.h
/// The live-curvature worker of the preview: one thread that computes the mesh-quadric curvature
/// (core/analysis/MeshCurvature.h) off the GUI thread, only at the knots the preview draws: per
/// target row, the columns of its level-of-detail stride (PreviewLod.h: every stride-th column
/// plus the last one). A job holds copies of the rows those knots need (each target row +- the
/// fit radius, clipped to the mesh, merged where they overlap: an immutable value), so the worker
/// never touches the GUI's mirror grid, and the fit at a target knot sees exactly the whole-mesh
/// neighbourhood: the values equal a whole-mesh meshCurvature there.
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

/// The drawn columns of a row at column stride `stride` (PreviewMeshLayer's sampling): 0, s,
/// 2 s, ... below cols - 1, then cols - 1. sampleColumnCount is their number (0 for cols <= 0).
int sampleColumnCount(int cols, int stride) noexcept;
inline int sampleColumn(int j, int cols, int stride) noexcept { return j * stride < cols - 1 ? j * stride : cols - 1; }

/// One mesh row to compute at a column stride. `epoch` is the epoch of the row's last change when
/// the job was taken (unique over all layers; a result for an older epoch is shown but the row
/// stays stale).
struct CurvatureTarget {
    int row = 0;
    int stride = 1;
    std::uint32_t epoch = 0;
};

/// Mesh rows [firstRow, firstRow + rows.rows()) and the targets among them; every target row has
/// its fit window's reach of rows (radius x rowStride) inside the segment, or the segment reaches
/// the mesh's first/last row.
struct CurvatureSegment {
    int firstRow = 0;
    QuadGrid rows;
    std::vector<CurvatureTarget> targets;  ///< ascending rows
};

struct CurvatureJob {
    int meshId = 0;
    /// The fit window's strides for this mesh (MeshCurvatureParams; PreviewMeshLayer chooses them
    /// once per mesh with meshCurvatureAuto), overriding the worker's parameters.
    int rowStride = 1, colStride = 1;
    std::uint64_t generation = 0;  ///< the view's generation (results of an older one are dropped)
    int cols = 0;
    std::vector<CurvatureSegment> segments;  ///< ascending rows, disjoint
};

/// K (1/mm^2) and H (1/mm) at the targets' knots, target after target, each over its
/// sampleColumnCount(cols, stride) columns; NaN where undefined.
struct CurvatureRows {
    int meshId = 0;
    std::uint64_t generation = 0;
    int cols = 0;
    std::vector<CurvatureTarget> targets;
    std::vector<float> gaussian, mean;
};

class PreviewCurvatureWorker {
public:
    using Deliver = std::function<void(CurvatureRows)>;
    /// Starts the thread. `deliver` is called on it for every finished job, in submission order.
    explicit PreviewCurvatureWorker(Deliver deliver, MeshCurvatureParams params = {});
    /// Cancels the running job and joins (at most the rest of one target row's fits).
    ~PreviewCurvatureWorker();
    PreviewCurvatureWorker(const PreviewCurvatureWorker&) = delete;
    PreviewCurvatureWorker& operator=(const PreviewCurvatureWorker&) = delete;

    /// Queues a job without blocking; false when the queue (kQueueCapacity) is full: the caller
    /// keeps the rows stale and submits them again later. Throws InvalidArgument for a job whose
    /// segments have another column count, or a target row / stride outside its segment.
    bool submit(CurvatureJob job);
    /// Neighbourhood half-width of the fit (rows of margin a target needs on each side).
    int radius() const noexcept { return m_params.radius; }
    /// Target rows computed so far (summed over finished jobs).
    std::size_t rowsComputed() const noexcept { return m_rowsComputed.load(); }
    /// Knots fitted so far (the targets' drawn knots), the worker's busy wall time and its
    /// thread CPU time in ms (the CPU time is what a quiet machine would take).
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
