// mergeMeshes on two simulated sensors' grids (the test scene of tests/unit/merge, denser): overlap
// test, seam zipper and bookkeeping; the optional NURBS gap closing separately.

#include "tests/unit/merge/MergeTestScenes.h"

#include "core/mesh/MeshMerge.h"

#include <benchmark/benchmark.h>

#include <map>

namespace {

using namespace qs;

/// 2 x (points x lines) knots; cached per size.
const std::vector<MergeInput>& scene(int points, int lines) {
    static std::map<std::pair<int, int>, std::vector<MergeInput>> cache;
    auto& in = cache[{points, lines}];
    if (in.empty()) {
        const SyntheticSurface object = test::bumpyObject();
        const double step = 80.0 / lines;
        in.resize(2);
        in[0].grid = test::sensorGrid(object, -test::kSensorXMm, points, lines, step);
        in[1].grid = test::sensorGrid(object, test::kSensorXMm, points, lines, step);
    }
    return in;
}

void BM_MergeTwoSensors(benchmark::State& state) {
    const auto& in = scene(int(state.range(0)), int(state.range(1)));
    MergeParams p;
    p.closeGapsWithNurbs = state.range(2) != 0;
    std::size_t tris = 0;
    for (auto _ : state) {
        const MergeResult r = mergeMeshes(in, p);
        tris = r.mesh.faces.size();
        benchmark::DoNotOptimize(tris);
    }
    state.counters["knots"] = double(in[0].grid.validCount() + in[1].grid.validCount());
    state.counters["triangles"] = double(tris);
}
BENCHMARK(BM_MergeTwoSensors)
    ->Args({256, 160, 0})
    ->Args({512, 400, 0})
    ->Args({512, 400, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
