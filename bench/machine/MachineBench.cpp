// bench_machine: what this machine does to short timings, with no project code involved, so
// that a latency percentile measured by another benchmark (the mesher's push p99, say) can be
// read against the machine's own floor in the same minutes.
//
//   BM_HostInterruptions   spins on steady_clock for 2 s and records every gap > 2 us between
//                          two consecutive reads: time the thread did not run although it never
//                          blocked (host preemption, hypervisor exits, interrupts). Counters:
//                          gaps_per_s, gap_p50_us / gap_p90_us / gap_p99_us, lost_pct (share of
//                          the wall time lost in gaps), guest_switches_per_s (involuntary
//                          context switches of this thread: the gaps the guest kernel caused by
//                          running another thread; the rest is the host's). Run it quiet.
//   BM_FixedWork/<us>      a fixed, cache-resident, dependent arithmetic chain calibrated to
//                          take <us> microseconds when undisturbed, timed 20000 times with the
//                          thread's CPU clock. Its p99/p50 is the tail the machine adds to any
//                          task of that length: on a quiet bare-metal core it is ~1.0-1.1.
//                          Counters: cpu_p50_us, cpu_p99_us, cpu_p999_us, p99_over_p50.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <sys/resource.h>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double threadCpuUs() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e6 + double(t.tv_nsec) * 1e-3;
}

long involuntarySwitches() {
    rusage u{};
    getrusage(RUSAGE_THREAD, &u);
    return u.ru_nivcsw;
}

double pct(std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    const auto k = static_cast<std::size_t>(p * double(v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

// A dependent chain of multiply-adds: its duration is set by the core's latency only (no memory,
// no branches to mispredict), so every variation of its time comes from outside the program.
double chain(std::int64_t steps, double x) {
    for (std::int64_t i = 0; i < steps; ++i) x = x * 1.0000001 + 1e-9;
    return x;
}

void BM_HostInterruptions(benchmark::State& state) {
    std::vector<double> gaps;
    double wallUs = 0.0;
    long switches = 0;
    for (auto _ : state) {
        const long s0 = involuntarySwitches();
        gaps.clear();
        const auto start = Clock::now();
        auto prev = start;
        for (;;) {
            const auto t = Clock::now();
            const double d = std::chrono::duration<double, std::micro>(t - prev).count();
            if (d > 2.0) gaps.push_back(d);
            prev = t;
            if (t - start > std::chrono::seconds(2)) break;
        }
        wallUs = std::chrono::duration<double, std::micro>(prev - start).count();
        switches = involuntarySwitches() - s0;
    }
    double lost = 0.0;
    for (double g : gaps) lost += g;
    state.counters["gaps_per_s"] = double(gaps.size()) / (wallUs * 1e-6);
    state.counters["gap_p50_us"] = pct(gaps, 0.50);
    state.counters["gap_p90_us"] = pct(gaps, 0.90);
    state.counters["gap_p99_us"] = pct(gaps, 0.99);
    state.counters["lost_pct"] = 100.0 * lost / wallUs;
    state.counters["guest_switches_per_s"] = double(switches) / (wallUs * 1e-6);
}
BENCHMARK(BM_HostInterruptions)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_FixedWork(benchmark::State& state) {
    const double targetUs = double(state.range(0));
    // Calibrate: the fastest of a few runs of a probe chain gives the undisturbed rate.
    const std::int64_t probe = 200000;
    double best = 1e30, x = 1.0;
    for (int i = 0; i < 50; ++i) {
        const double c0 = threadCpuUs();
        x = chain(probe, x);
        best = std::min(best, threadCpuUs() - c0);
    }
    const auto steps = static_cast<std::int64_t>(double(probe) * targetUs / best);
    std::vector<double> cpu;
    cpu.reserve(20000);
    for (auto _ : state) {
        cpu.clear();
        for (int i = 0; i < 20000; ++i) {
            const double c0 = threadCpuUs();
            x = chain(steps, x);
            cpu.push_back(threadCpuUs() - c0);
        }
    }
    benchmark::DoNotOptimize(x);
    const double p50 = pct(cpu, 0.50), p99 = pct(cpu, 0.99);
    state.counters["cpu_p50_us"] = p50;
    state.counters["cpu_p99_us"] = p99;
    state.counters["cpu_p999_us"] = pct(cpu, 0.999);
    state.counters["p99_over_p50"] = p99 / p50;
}
BENCHMARK(BM_FixedWork)->Arg(5)->Arg(10)->Arg(20)->Arg(30)->Arg(50)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
