// Sustained session pipeline throughput: two simulated sensors of 2048 rays per line, a
// continuous sweep with position-based capture, end to end (stage over Modbus TCP loopback,
// sensors, write-ahead journal, two streaming meshers, snapshots at 30 Hz).
// Counters: scanlines/s achieved, overflow/drops, capture-to-snapshot latency (median, p99).

#include "app/wiring/SimulatedBackend.h"
#include "core/device/LineSensor.h"
#include "core/io/QscanReader.h"
#include "core/session/ScanSession.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include <dirent.h>
#include <time.h>

namespace {

using namespace qs;

class LatencyRecorder : public SessionObserver {
public:
    void onSnapshot(const SessionSnapshotPtr& s) override {
        if (s->newestCaptureS <= 0.0) return;
        const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
        std::lock_guard<std::mutex> l(m);
        // Capture-to-snapshot latency of snapshots that bring a new capture (the end-of-pass
        // snapshot, published once the axis has come to rest, brings none).
        if (s->newestCaptureS > lastNewest) latencies.push_back(now - s->newestCaptureS);
        lastNewest = std::max(lastNewest, s->newestCaptureS);
        for (const auto& u : s->meshes) rowsCopied += std::size_t(u.rowCount);
        ++snapshots;
    }
    std::mutex m;
    std::vector<double> latencies;
    double lastNewest = 0.0;
    std::size_t rowsCopied = 0;  ///< rows carried by all snapshots (copy volume)
    std::size_t snapshots = 0;
};

/// On-CPU time of every live thread of this process, seconds, by thread id (Linux
/// /proc/self/task/<tid>/schedstat, first field: nanoseconds run).
std::map<int, double> threadCpuS() {
    std::map<int, double> out;
    DIR* d = opendir("/proc/self/task");
    if (!d) return out;
    while (dirent* e = readdir(d)) {
        const int tid = std::atoi(e->d_name);
        if (tid <= 0) continue;
        const std::string path = std::string("/proc/self/task/") + e->d_name + "/schedstat";
        if (FILE* f = std::fopen(path.c_str(), "r")) {
            unsigned long long ns = 0;
            if (std::fscanf(f, "%llu", &ns) == 1) out[tid] = 1e-9 * double(ns);
            std::fclose(f);
        }
    }
    closedir(d);
    return out;
}

/// CPU seconds of the sensor threads of the benchmark's own sensors (measured by each thread).
std::atomic<double>& sensorThreadCpuS() {
    static std::atomic<double> s{0.0};
    return s;
}

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

/// Runs one scan and reports throughput, overflow and capture-to-snapshot latency as counters.
void runScan(benchmark::State& state, const ScanPlan& plan, const SessionDevices& devices, const char* dirName) {
    SessionParams sp;
    sp.outputDir = (std::filesystem::temp_directory_path() / dirName).string();
    std::filesystem::remove_all(sp.outputDir);
    sp.writeResults = false;
    ScanSession session(plan, devices, sp);
    LatencyRecorder lat;
    session.addObserver(&lat);
    auto cpuNowS = [] {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
    };
    // Threads alive before the scan: this one and the stage's (driver, poll, simulator). Their
    // CPU is read again at the end; the sensors measure their own; the rest is the pipeline
    // (controller, journal and mesher threads, which have ended by then).
    const std::map<int, double> before = threadCpuS();
    sensorThreadCpuS() = 0.0;
    const double cpu0 = cpuNowS();
    const auto t0 = std::chrono::steady_clock::now();
    session.start();
    session.waitFinished(std::chrono::steady_clock::now() + std::chrono::minutes(5));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = cpuNowS() - cpu0;  // all threads: sensors, stage client, pipeline
    for (auto& sensor : devices.sensors) sensor->stop();  // the precomputed sensors report their CPU on stop
    const std::map<int, double> after = threadCpuS();
    double preexisting = 0.0;
    for (const auto& [tid, c] : after) {
        auto it = before.find(tid);
        if (it != before.end()) preexisting += c - it->second;
    }
    const Json sum = session.summary();
    const SessionProgress pr = session.progress();
    state.counters["lines"] = double(pr.scanlinesDone);
    state.counters["lines_per_s"] = double(pr.scanlinesDone) / s;
    state.counters["missed_captures"] = sum.at("overflow").at("missed_captures").asNumber();
    state.counters["sensor_drops"] = double(pr.sensorFramesDropped);
    state.counters["back_pressure"] = double(pr.backPressureEvents);
    state.counters["journal_q_waits"] = sum.at("overflow").at("journal_queue_back_pressure").asNumber();
    state.counters["mesher_q_waits"] = sum.at("overflow").at("mesher_queue_back_pressure").asNumber();
    // Load-independent cost: process CPU time per scanline (all threads, including the sensors
    // and the stage simulator's client); 2000 lines/s need it below 1000 us on 2 cores.
    const double perLine = 1e6 / std::max(1.0, double(pr.scanlinesDone));
    state.counters["cpu_us_per_line"] = cpu * perLine;
    // Split (precomputed sensors only; 0 for the simulated ones, which are not instrumented):
    // the stage's threads and the main thread, the sensors' threads, and the rest = the session's
    // controller, journal and mesher threads.
    const double sensorsCpu = sensorThreadCpuS().load();
    state.counters["stage_cpu_us_per_line"] = preexisting * perLine;
    state.counters["sensor_cpu_us_per_line"] = sensorsCpu * perLine;
    if (sensorsCpu > 0.0) state.counters["pipeline_cpu_us_per_line"] = (cpu - preexisting - sensorsCpu) * perLine;
    {
        std::lock_guard<std::mutex> l(lat.m);
        state.counters["latency_p50_ms"] = 1000.0 * percentile(lat.latencies, 0.5);
        state.counters["latency_p99_ms"] = 1000.0 * percentile(lat.latencies, 0.99);
        state.counters["snapshots"] = double(lat.snapshots);
        state.counters["snapshot_rows_per_line"] = double(lat.rowsCopied) / std::max(1.0, double(pr.scanlinesDone));
    }
    // Sustained rate of the sweep itself (start-up moves and homing excluded): journaled lines
    // over the span of their capture times.
    const QscanReadResult j = readQscan((std::filesystem::path(sp.outputDir) / "journal.qscan").string());
    double t0c = 1e300, t1c = -1e300;
    std::size_t n = 0;
    for (const auto& p : j.passes)
        for (const auto& l : p.lines) {
            ++n;
            if (l.timestampS <= 0.0) continue;  // empty row of a missed capture
            t0c = std::min(t0c, l.timestampS);
            t1c = std::max(t1c, l.timestampS);
        }
    state.counters["sweep_lines_per_s"] = t1c > t0c ? double(n) / (t1c - t0c) : 0.0;
    // Start-up (connect, homing, moves to the start, run-up) excluded from the sustained rate:
    // session start to the first capture.
    state.counters["startup_s"] = t1c > t0c ? t0c - std::chrono::duration<double>(t0.time_since_epoch()).count() : 0.0;
    std::filesystem::remove_all(sp.outputDir);
}

void BM_SessionPipeline_TwoSensorsContinuous(benchmark::State& state) {
    const double linesPerSensorPerS = double(state.range(0)) / 2.0;
    for (auto _ : state) {
        app::SimulatedBackendParams bp;
        bp.sensors = 2;
        bp.noiseMm = 0.01;
        bp.framePeriodS = 0.5 / linesPerSensorPerS;  // frames at twice the capture rate
        app::SimulatedBackend backend(bp);
        ScanPlan plan = backend.defaultPlan();
        PassPlan& p = plan.passes[0];
        p.mode = SweepMode::Continuous;
        p.captureSpacingMm = 0.05;
        p.velocityMmS = linesPerSensorPerS * p.captureSpacingMm;
        runScan(state, plan, backend.devices(), "qs_bench_session");
    }
}
BENCHMARK(BM_SessionPipeline_TwoSensorsContinuous)->Arg(2000)->Unit(benchmark::kSecond)->Iterations(1);

/// A sensor that emits one precomputed 2048-point profile of a plane at a fixed frame rate: the
/// pipeline is measured without the cost of simulating the sensor.
class PrecomputedSensor : public LineSensor {
public:
    PrecomputedSensor(std::uint32_t id, double framePeriodS) : m_id(id), m_period(framePeriodS) {
        m_geometry.laserOrigin = Eigen::Vector3d(0, 0, 250);
        m_geometry.fanDirection = Eigen::Vector3d(0, 0, -1);
        m_geometry.planeNormal = Eigen::Vector3d(1, 0, 0);
        m_geometry.fanMinDeg = -25;
        m_geometry.fanMaxDeg = 25;
        for (int i = 0; i < 2048; ++i) {
            const double a = (-25.0 + 50.0 * i / 2047.0) * 3.14159265358979 / 180.0;
            ProfilePoint p;
            p.depthMm = 250.0f;
            p.lateralMm = float(250.0 * std::tan(a));
            p.intensity = 200;
            p.quality = 1;
            m_points.push_back(p);
        }
    }
    ~PrecomputedSensor() override { stop(); }
    std::string name() const override { return "precomputed" + std::to_string(m_id); }
    SensorModel model() const override {
        SensorModel m;
        m.name = name();
        m.fanMinDeg = -25;
        m.fanMaxDeg = 25;
        m.nominalPointsPerLine = 2048;
        return m;
    }
    SensorGeometry geometry() const override { return m_geometry; }
    void start() override {
        if (m_thread.joinable()) return;
        beginRun();
        m_stop = false;
        m_thread = std::thread([this] {
            timespec c0{};
            clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
            auto next = std::chrono::steady_clock::now();
            std::int64_t seq = 0;
            while (!m_stop) {
                next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(m_period));
                std::this_thread::sleep_until(next);  // frame pacing of the generator, not synchronisation
                LineProfile p;
                p.sequence = seq++;
                p.sensorId = m_id;
                // Stamped with the exposure time, as a hardware-timed camera stamps its frames
                // (UVC/V4L2 buffer timestamps): a generator thread that the OS wakes late delivers
                // its frames late, but they keep their exposure times, so they are placed at the
                // stage position of their exposure. Stamping the wake-up time instead made every
                // scheduling delay of this thread a missed capture, which measured the OS, not
                // the pipeline.
                p.timestampS = std::chrono::duration<double>(next.time_since_epoch()).count();
                p.points = m_points;
                countFrame();
                publish(std::move(p));
            }
            timespec c1{};
            clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
            const double used = double(c1.tv_sec - c0.tv_sec) + 1e-9 * double(c1.tv_nsec - c0.tv_nsec);
            double cur = sensorThreadCpuS().load();
            while (!sensorThreadCpuS().compare_exchange_weak(cur, cur + used)) {}
        });
    }
    void stop() override {
        m_stop = true;
        if (m_thread.joinable()) m_thread.join();
        setState(SensorState::Stopped, "stopped");
    }

private:
    std::uint32_t m_id;
    double m_period;
    SensorGeometry m_geometry;
    std::vector<ProfilePoint> m_points;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
};

/// The same pipeline fed by precomputed sensors: journal + meshers + snapshots at the target rate.
void BM_SessionPipeline_PrecomputedSensors(benchmark::State& state) {
    const double linesPerSensorPerS = double(state.range(0)) / 2.0;
    for (auto _ : state) {
        app::SimulatedBackendParams bp;
        bp.sensors = 1;
        app::SimulatedBackend backend(bp);  // for its Modbus stage (simulator over loopback)
        SessionDevices devices = backend.devices();
        devices.sensors.clear();
        for (std::uint32_t k = 0; k < 2; ++k)
            devices.sensors.push_back(std::make_shared<PrecomputedSensor>(k, 0.5 / linesPerSensorPerS));
        PlanGeneratorParams g;
        g.rotations = 1;
        g.startMm = -50;
        g.endMm = 50;
        g.stepMm = 0.05;
        g.mode = SweepMode::Continuous;
        g.velocityMmS = linesPerSensorPerS * g.stepMm;
        g.sensors = {0, 1};
        ScanPlan plan = generateScanPlan(g);
        runScan(state, plan, devices, "qs_bench_session2");
    }
}
BENCHMARK(BM_SessionPipeline_PrecomputedSensors)->Arg(2000)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
