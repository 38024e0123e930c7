#include "ui/views/PreviewCurvatureWorker.h"

#include <algorithm>

#include "core/common/Error.h"

#include <chrono>
#include <ctime>
#include <limits>
#include <string>
#include <utility>

namespace qs::ui {
namespace {
std::int64_t threadCpuNs() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return std::int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

bool powerOfTwo(int s) { return s >= 1 && (s & (s - 1)) == 0; }
}  // namespace

int sampleColumnCount(int cols, int stride) noexcept {
    if (cols <= 0 || stride < 1) return 0;
    return (cols - 2 + stride) / stride + 1;  // ceil((cols - 1) / stride) multiples, then cols - 1
}

PreviewCurvatureWorker::PreviewCurvatureWorker(Deliver deliver, MeshCurvatureParams params)
    : m_deliver(std::move(deliver)), m_params(params) {
    if (!m_deliver) throw InvalidArgument("preview curvature worker: no result callback");
    m_params.threads = 1;  // the other core renders (llvmpipe) and meshes
    meshCurvatureAt(QuadGrid(1, 1), 0, 0, m_params);  // throws for bad parameters, here rather than on the thread
    m_thread = std::thread([this] { run(); });
}

PreviewCurvatureWorker::~PreviewCurvatureWorker() {
    m_cancel.cancel();
    m_jobs.close();
    m_thread.join();
}

bool PreviewCurvatureWorker::submit(CurvatureJob job) {
    for (const CurvatureSegment& s : job.segments) {
        const int last = s.firstRow + s.rows.rows() - 1;
        if (s.rows.cols() != job.cols)
            throw InvalidArgument("preview curvature worker: mesh " + std::to_string(job.meshId) + " segment at row " +
                                  std::to_string(s.firstRow) + " has " + std::to_string(s.rows.cols()) +
                                  " columns, the job " + std::to_string(job.cols));
        for (const CurvatureTarget& t : s.targets)
            if (t.row < s.firstRow || t.row > last || !powerOfTwo(t.stride))
                throw InvalidArgument("preview curvature worker: mesh " + std::to_string(job.meshId) + " target row " +
                                      std::to_string(t.row) + " (stride " + std::to_string(t.stride) +
                                      ") is not inside its segment's rows " + std::to_string(s.firstRow) + ".." +
                                      std::to_string(last) + " or the stride is not a power of two");
    }
    return m_jobs.tryPush(std::move(job));
}

void PreviewCurvatureWorker::run() {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    while (auto job = m_jobs.pop()) {
        if (m_cancel.cancelled()) break;
        const auto t0 = std::chrono::steady_clock::now();
        const std::int64_t cpu0 = threadCpuNs();
        CurvatureRows out;
        out.meshId = job->meshId;
        out.generation = job->generation;
        out.cols = job->cols;
        std::size_t knots = 0;
        for (const CurvatureSegment& s : job->segments)
            for (const CurvatureTarget& t : s.targets) knots += std::size_t(sampleColumnCount(job->cols, t.stride));
        MeshCurvatureParams params = m_params;
        params.rowStride = std::max(1, job->rowStride);
        params.colStride = std::max(1, job->colStride);
        out.gaussian.reserve(knots);
        out.mean.reserve(knots);
        for (const CurvatureSegment& s : job->segments) {
            for (const CurvatureTarget& t : s.targets) {
                if (m_cancel.cancelled()) return;
                const int n = sampleColumnCount(job->cols, t.stride), r = t.row - s.firstRow;
                for (int j = 0; j < n; ++j) {
                    // The same fit and float conversion as meshCurvature's field (CurvatureField::set).
                    const CurvatureSample c = meshCurvatureAt(s.rows, r, sampleColumn(j, job->cols, t.stride), params);
                    out.gaussian.push_back(c.valid ? float(c.gaussian) : nan);
                    out.mean.push_back(c.valid ? float(c.mean) : nan);
                }
                out.targets.push_back(t);
            }
        }
        m_knotsFitted += knots;
        m_rowsComputed += out.targets.size();
        m_cpuNs += threadCpuNs() - cpu0;
        m_busyNs += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
        m_deliver(std::move(out));
    }
}

}  // namespace qs::ui
