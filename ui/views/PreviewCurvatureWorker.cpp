#include "ui/views/PreviewCurvatureWorker.h"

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
}  // namespace

PreviewCurvatureWorker::PreviewCurvatureWorker(Deliver deliver, MeshCurvatureParams params)
    : m_deliver(std::move(deliver)), m_params(params) {
    if (!m_deliver) throw InvalidArgument("preview curvature worker: no result callback");
    m_params.threads = 1;  // the other core renders (llvmpipe) and meshes
    m_thread = std::thread([this] { run(); });
}

PreviewCurvatureWorker::~PreviewCurvatureWorker() {
    m_cancel.cancel();
    m_jobs.close();
    m_thread.join();
}

bool PreviewCurvatureWorker::submit(CurvatureJob job) {
    const int last = job.firstRow + job.rows.rows() - 1;
    if (job.rowLo < job.firstRow || job.rowHi > last || job.rowHi < job.rowLo)
        throw InvalidArgument("preview curvature worker: mesh " + std::to_string(job.meshId) + " rows " +
                              std::to_string(job.rowLo) + ".." + std::to_string(job.rowHi) +
                              " are not inside the job's rows " + std::to_string(job.firstRow) + ".." +
                              std::to_string(last));
    return m_jobs.tryPush(std::move(job));
}

void PreviewCurvatureWorker::run() {
    while (auto job = m_jobs.pop()) {
        if (m_cancel.cancelled()) break;
        const auto t0 = std::chrono::steady_clock::now();
        const std::int64_t cpu0 = threadCpuNs();
        const CurvatureField f = meshCurvature(job->rows, m_params, &m_cancel);
        if (m_cancel.cancelled()) break;
        CurvatureRows out;
        out.meshId = job->meshId;
        out.generation = job->generation;
        out.rowLo = job->rowLo;
        out.rowHi = job->rowHi;
        out.cols = job->rows.cols();
        const std::size_t n = std::size_t(job->rowHi - job->rowLo + 1) * std::size_t(out.cols);
        out.gaussian.resize(n);
        out.mean.resize(n);
        const float nan = std::numeric_limits<float>::quiet_NaN();
        const std::size_t base = f.index(job->rowLo - job->firstRow, 0);
        for (std::size_t i = 0; i < n; ++i) {
            const bool ok = f.valid[base + i] != 0;
            out.gaussian[i] = ok ? f.gaussian[base + i] : nan;
            out.mean[i] = ok ? f.mean[base + i] : nan;
        }
        m_knotsFitted += job->rows.knotCount();
        m_rowsComputed += std::size_t(job->rowHi - job->rowLo + 1);
        m_cpuNs += threadCpuNs() - cpu0;
        m_busyNs += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
        m_deliver(std::move(out));
    }
}

}  // namespace qs::ui
