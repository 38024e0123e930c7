// bench_registration: ICP between two 500 x 500 (250 000-knot) grid meshes of a bumpy 200 mm height
// field, the source moved by 1 degree and 2 mm (1 % of the size), single thread, until converged.
//   BM_GridIcpPointToPlane   grid correspondences (voxel seed + window walk), point-to-plane, Huber
//   BM_KdTreeIcpPointToPlane nanoflann k-d tree correspondences + PCA normals, same metric
//   BM_PclIcpPointToPlane    (when PCL is found) pcl::IterativeClosestPointWithNormals, point-to-plane
//                            LLS, same clouds, same grid normals given to it, 10 mm pair distance; counter
//                            ratio = its CPU time / the CPU time of our grid ICP measured in the same run
// Counters: iterations, rot_err_deg / trans_err_mm against the known motion (the half-knot-shifted,
// noisy sampling keeps them above zero), and items = source points.
#include "bench/registration/PclIcp.h"
#include "core/registration/GridIcp.h"
#include "tests/unit/registration/RegistrationTestGrids.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>

namespace {

using namespace qs;

struct Data {
    QuadGrid source, target;
    Eigen::Isometry3d motion;
};

const Data& data() {
    static const Data d = [] {
        Data x;
        x.motion = test::makeMotion(1.0, {0.3, -0.5, 1.0}, {1.6, -1.0, 0.6});  // |t| = 2 mm
        x.target = test::bumpyGrid(500, 500, 0.4, -100.0, -100.0, Eigen::Isometry3d::Identity(), 0.02, 1);
        x.source = test::bumpyGrid(500, 500, 0.4, -99.8, -99.8, x.motion.inverse(), 0.02, 2);
        return x;
    }();
    return d;
}

void report(benchmark::State& state, const RegistrationResult& r) {
    const auto [rot, tr] = test::poseError(data().motion, r.transform);
    state.counters["iterations"] = r.iterations;
    state.counters["rot_err_deg"] = rot * 180.0 / M_PI;
    state.counters["trans_err_mm"] = tr;
    state.counters["fitness"] = r.fitness;
    state.counters["converged"] = r.converged() ? 1 : 0;
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(data().source.validCount()));
}

void BM_GridIcpPointToPlane(benchmark::State& state) {
    const Data& d = data();
    RegistrationResult r;
    for (auto _ : state) {
        r = registerGrids(d.source, d.target, Eigen::Isometry3d::Identity(), IcpParams{});
        benchmark::DoNotOptimize(r.transform);
    }
    report(state, r);
}
BENCHMARK(BM_GridIcpPointToPlane)->Unit(benchmark::kMillisecond);

std::vector<Eigen::Vector3f> points(const QuadGrid& g) {
    std::vector<Eigen::Vector3f> p;
    for (std::size_t i = 0; i < g.knotCount(); ++i)
        if (g.validity()[i]) p.push_back(g.positions()[i]);
    return p;
}

void BM_KdTreeIcpPointToPlane(benchmark::State& state) {
    const std::vector<Eigen::Vector3f> s = points(data().source), t = points(data().target);
    RegistrationResult r;
    for (auto _ : state) {
        r = registerClouds(s, t, Eigen::Isometry3d::Identity(), IcpParams{});
        benchmark::DoNotOptimize(r.transform);
    }
    report(state, r);
}
BENCHMARK(BM_KdTreeIcpPointToPlane)->Unit(benchmark::kMillisecond);

#if QS_HAVE_PCL
/// xyz triples and normals of the valid knots (normals from the grid, as our ICP uses).
void cloudOf(const QuadGrid& g, std::vector<float>& xyz, std::vector<float>& nrm) {
    const std::vector<Eigen::Vector3f> n = gridNormals(g);
    for (std::size_t i = 0; i < g.knotCount(); ++i) {
        if (!g.validity()[i] || n[i].squaredNorm() == 0.0f) continue;
        xyz.insert(xyz.end(), {g.positions()[i].x(), g.positions()[i].y(), g.positions()[i].z()});
        nrm.insert(nrm.end(), {n[i].x(), n[i].y(), n[i].z()});
    }
}

double cpuSeconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

void BM_PclIcpPointToPlane(benchmark::State& state) {
    const Data& d = data();
    // Our grid ICP in the same run: median CPU time of 5.
    std::vector<double> ours;
    for (int k = 0; k < 5; ++k) {
        const double t0 = cpuSeconds();
        benchmark::DoNotOptimize(registerGrids(d.source, d.target, Eigen::Isometry3d::Identity(), IcpParams{}).transform);
        ours.push_back(cpuSeconds() - t0);
    }
    std::nth_element(ours.begin(), ours.begin() + 2, ours.end());
    std::vector<float> sx, sn, tx, tn;
    cloudOf(d.source, sx, sn);
    cloudOf(d.target, tx, tn);
    bench::PclPointToPlaneIcp icp(sx, sn, tx, tn);
    bench::PclIcpResult r;
    double cpu = 0.0;
    for (auto _ : state) {
        const double t0 = cpuSeconds();
        r = icp.run(IcpParams{}.maxDistanceMm, 50, 1e-10);
        cpu += cpuSeconds() - t0;
    }
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) t.matrix()(i, j) = r.transform[std::size_t(4 * i + j)];
    const auto [rot, tr] = test::poseError(d.motion, t);
    state.counters["iterations"] = r.iterations;
    state.counters["converged"] = r.converged ? 1 : 0;
    state.counters["rot_err_deg"] = rot * 180.0 / M_PI;
    state.counters["trans_err_mm"] = tr;
    state.counters["grid_icp_cpu_ms"] = ours[2] * 1e3;
    state.counters["ratio"] = cpu / double(state.iterations()) / ours[2];
}
BENCHMARK(BM_PclIcpPointToPlane)->Unit(benchmark::kMillisecond)->Iterations(3);
#endif

}  // namespace

BENCHMARK_MAIN();
