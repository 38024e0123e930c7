// Live preview under streaming: 2000 scanlines/s into a 2000 x 2000-knot mesh, published at
// 30 snapshots/s (67 rows each), as the session does, in a 1280 x 1024 window. Measures
//  - one incremental update (applySnapshot: mirror + the touched row bands; the frames between
//    updates are rendered untimed so the level of detail is the GUI's),
//  - one streaming frame (update + render with the streaming level of detail, GPU finished),
//  - one idle frame of the finished mesh (idle level of detail, bands in view),
//  - live curvature while streaming in real time (lag behind the scan front, worker CPU per s),
//  - the live-curvature worker's throughput on the streamed rows.
// Counters: median_ms / p99_ms of the wall time per iteration, cpu_ms (process CPU time per
// iteration, including the llvmpipe rasteriser threads), knots drawn, bands uploaded per frame.
// Needs a display: xvfb-run -a -s "-screen 0 1280x1024x24" build/bench/ui/bench_ui
#include "ui/views/PreviewCurvatureWorker.h"
#include "ui/views/PreviewView.h"

#include <QApplication>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace {

constexpr int kCols = 2000;
constexpr int kRows = 2000;
constexpr int kRowsPerSnapshot = 67;  // 2000 lines/s at 30 snapshots/s

qs::SessionSnapshot rowsSnapshot(int rowStart, int rowCount) {
    qs::SessionSnapshot s;
    s.progress.scanlinesTotal = kRows;
    qs::MeshRowsUpdate u;
    u.meshId = 0;
    u.rows = rowStart + rowCount;
    u.cols = kCols;
    u.rowStart = rowStart;
    u.rowCount = rowCount;
    u.finished = rowStart + rowCount == kRows;
    const std::size_t n = std::size_t(rowCount) * kCols;
    u.positions.resize(n);
    u.valid.assign(n, 1);
    u.gapIds.assign(n, -1);
    for (int r = 0; r < rowCount; ++r)
        for (int c = 0; c < kCols; ++c) {
            const float x = 0.05f * float(c), y = 0.05f * float(rowStart + r);
            u.positions[std::size_t(r) * kCols + std::size_t(c)] = {x, y, 2.0f * std::sin(0.1f * x) * std::cos(0.07f * y)};
        }
    s.meshes.push_back(std::move(u));
    return s;
}

struct Stream {
    std::vector<qs::SessionSnapshot> snapshots;
    Stream() {
        for (int r = 0; r < kRows; r += kRowsPerSnapshot) snapshots.push_back(rowsSnapshot(r, std::min(kRowsPerSnapshot, kRows - r)));
    }
};

const Stream& stream() {
    static const Stream s;
    return s;
}

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];
}

double processCpuMs() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

std::unique_ptr<qs::ui::PreviewView> makeView() {
    auto view = std::make_unique<qs::ui::PreviewView>();
    view->resize(1280, 1024);
    view->show();
    view->setSynchronousRendering(true);
    QApplication::processEvents();
    return view;
}

void report(benchmark::State& state, const std::vector<double>& ms, const std::vector<double>& cpu) {
    state.counters["median_ms"] = percentile(ms, 0.5);
    state.counters["p99_ms"] = percentile(ms, 0.99);
    state.counters["max_ms"] = percentile(ms, 1.0);
    state.counters["cpu_median_ms"] = percentile(cpu, 0.5);
    state.counters["cpu_p99_ms"] = percentile(cpu, 0.99);
}

void streamLoop(benchmark::State& state, bool render) {
    auto view = makeView();
    std::size_t next = 0;
    std::vector<double> ms, cpu;
    double knots = 0, uploads = 0;
    for (auto _ : state) {
        if (next == stream().snapshots.size()) {
            // Mesh complete: start a new one (outside the timing).
            state.PauseTiming();
            view->clear();
            next = 0;
            state.ResumeTiming();
        }
        const double c0 = processCpuMs();
        const auto t0 = std::chrono::steady_clock::now();
        view->applySnapshot(stream().snapshots[next++]);
        if (render) view->renderNow();
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        cpu.push_back(processCpuMs() - c0);
        if (!render) {
            // The frames between updates keep the level of detail as in the GUI (not timed).
            state.PauseTiming();
            view->renderNow();
            state.ResumeTiming();
        }
        knots += double(view->frameStats().drawnKnots);
        uploads += double(view->frameStats().lastUploads);
    }
    report(state, ms, cpu);
    state.counters["rows_per_update"] = kRowsPerSnapshot;
    if (render) {
        state.counters["knots_drawn"] = knots / double(ms.size());
        state.counters["bands_uploaded"] = uploads / double(ms.size());
        const QSize vp = view->viewportSize();
        state.counters["viewport_px"] = double(vp.width()) * vp.height();
    }
}

void BM_PreviewIncrementalUpdate(benchmark::State& state) { streamLoop(state, false); }
void BM_PreviewStreamingFrame(benchmark::State& state) { streamLoop(state, true); }

// The finished mesh, idle: the bands in view refined to one knot per pixel, then re-rendered.
void BM_PreviewIdleFrame(benchmark::State& state) {
    auto view = makeView();
    for (const auto& s : stream().snapshots) view->applySnapshot(s);
    view->setLodParams(qs::ui::PreviewLodParams{1.0, 1.0 / 64.0, 0});  // idle at once
    for (int i = 0; i < 100 && view->frameStats().drawnKnots == 0; ++i) view->renderNow();
    for (int i = 0; i < 100; ++i) {  // until refined
        const std::size_t before = view->frameStats().drawnKnots;
        view->renderNow();
        if (view->frameStats().drawnKnots == before && view->frameStats().lastUploads == 0) break;
    }
    std::vector<double> ms, cpu;
    for (auto _ : state) {
        const double c0 = processCpuMs();
        const auto t0 = std::chrono::steady_clock::now();
        view->renderNow();
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        cpu.push_back(processCpuMs() - c0);
    }
    report(state, ms, cpu);
    state.counters["knots_drawn"] = double(view->frameStats().drawnKnots);
}

// Live curvature while streaming in real time, as in the GUI: one snapshot of 67 rows every 1/30 s
// (2000 lines/s) into the 2000 x 2000 mesh coloured by K; between snapshots the event loop runs
// (the worker's results arrive over queued calls, the view renders on its own frame timer). One
// iteration = one snapshot interval. Counters: the live-curvature lag in rows behind the scan
// front (PreviewMeshLayer::curvatureLagRows: mesh rows minus the lowest drawn row whose K is not
// current) at every rendered frame and just before each next snapshot, the frames' render time
// (renderNow: LOD, band rebuilds, render), the worker's CPU per second and the lines per second
// achieved (a loaded machine renders slower than the snapshots come: fewer than 2000).
void BM_PreviewStreamingCurvature(benchmark::State& state) {
    auto view = makeView();
    view->setColorMode(qs::ui::PreviewColorMode::Gaussian);
    std::vector<double> lagFrame, lagBefore, renderMs;
    QObject::connect(view.get(), &qs::ui::PreviewView::frameRendered, [&](double ms) {
        renderMs.push_back(ms);
        lagFrame.push_back(double(view->frameStats().curvatureLagRows));
    });
    std::size_t next = 0;
    double rowsStreamed = 0;
    const auto period = std::chrono::microseconds(33333);
    const auto start = std::chrono::steady_clock::now();
    auto tick = start;
    const auto stats0 = view->liveCurvatureStats();
    for (auto _ : state) {
        if (next == stream().snapshots.size()) {
            view->clear();
            next = 0;
        }
        view->applySnapshot(stream().snapshots[next++]);
        rowsStreamed += double(stream().snapshots[next - 1].meshes[0].rowCount);
        tick += period;
        do {
            QApplication::processEvents(QEventLoop::AllEvents, 2);
            if (std::chrono::steady_clock::now() < tick) std::this_thread::sleep_for(std::chrono::microseconds(300));
        } while (std::chrono::steady_clock::now() < tick);
        tick = std::max(tick, std::chrono::steady_clock::now() - period / 2);  // no catching up after an overrun
        lagBefore.push_back(double(view->liveCurvatureStats().lagRows));
    }
    const double wallS = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto stats = view->liveCurvatureStats();
    state.counters["render_median_ms"] = percentile(renderMs, 0.5);
    state.counters["render_p99_ms"] = percentile(renderMs, 0.99);
    state.counters["frames"] = double(renderMs.size());
    state.counters["lag_frame_median"] = percentile(lagFrame, 0.5);
    state.counters["lag_frame_p99"] = percentile(lagFrame, 0.99);
    state.counters["lag_before_next_median"] = percentile(lagBefore, 0.5);
    state.counters["lag_before_next_max"] = percentile(lagBefore, 1.0);
    state.counters["lines_per_s"] = rowsStreamed / wallS;
    state.counters["worker_cpu_ms_per_s"] = (stats.workerCpuMs - stats0.workerCpuMs) / wallS;
    state.counters["knots_fitted_per_s"] = double(stats.knotsFitted - stats0.knotsFitted) / wallS;
    state.counters["knots_drawn"] = double(view->frameStats().drawnKnots);
}

// Live curvature of one snapshot's rows at full resolution (67 changed rows + 2 x 2 rows of
// window border, 2000 columns, every column: stride 1) on the worker thread: the fit's throughput.
void BM_PreviewCurvatureJob(benchmark::State& state) {
    std::mutex m;
    std::condition_variable cv;
    std::size_t done = 0;
    qs::ui::PreviewCurvatureWorker worker([&](qs::ui::CurvatureRows) {
        std::lock_guard<std::mutex> lock(m);
        ++done;
        cv.notify_all();
    });
    const auto& u = stream().snapshots[5].meshes[0];
    qs::ui::CurvatureJob job;
    job.cols = kCols;
    qs::ui::CurvatureSegment seg;
    seg.firstRow = 0;
    const int rowLo = 4, rowHi = rowLo + kRowsPerSnapshot + 3;
    seg.rows = qs::QuadGrid(rowHi + 5, kCols);
    for (int r = 0; r < seg.rows.rows(); ++r)
        for (int c = 0; c < kCols; ++c) seg.rows.setKnot(r, c, u.positions[std::size_t(r % u.rowCount) * kCols + std::size_t(c)] + Eigen::Vector3f(0, 0.05f * float(r / u.rowCount) * 67.0f, 0));
    for (int r = rowLo; r <= rowHi; ++r) seg.targets.push_back({r, 1, 0});
    job.segments.push_back(std::move(seg));
    std::vector<double> ms;
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        std::unique_lock<std::mutex> lock(m);
        const std::size_t target = done + 1;
        lock.unlock();
        worker.submit(job);
        lock.lock();
        cv.wait(lock, [&] { return done >= target; });
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    state.counters["median_ms"] = percentile(ms, 0.5);
    state.counters["rows"] = rowHi - rowLo + 1;
    state.counters["knots_per_s"] = double(worker.knotsFitted()) / (worker.busyMs() * 1e-3);
    state.counters["knots_per_cpu_s"] = double(worker.knotsFitted()) / (worker.cpuMs() * 1e-3);
}

BENCHMARK(BM_PreviewIncrementalUpdate)->Unit(benchmark::kMillisecond)->Iterations(300);
BENCHMARK(BM_PreviewStreamingFrame)->Unit(benchmark::kMillisecond)->Iterations(300);
BENCHMARK(BM_PreviewStreamingCurvature)->Unit(benchmark::kMillisecond)->Iterations(150);
BENCHMARK(BM_PreviewIdleFrame)->Unit(benchmark::kMillisecond)->Iterations(20);
BENCHMARK(BM_PreviewCurvatureJob)->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace

int main(int argc, char** argv) {
    QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
    QApplication app(argc, argv);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
