// Sensor hot paths: stripe extraction at 1280 x 960, simulated profiles against a 1 M-triangle
// mesh, triangulation.
#include "bench/sensor/WavyMesh.h"
#include "core/scene/MeshShape.h"
#include "core/scene/PlaneShape.h"
#include "core/scene/ProfileRayCaster.h"
#include "hardware/laser/LineExtractor.h"
#include "hardware/laser/Triangulator.h"
#include "hardware/sensorsim/LaserFanCaster.h"
#include "hardware/sensorsim/SimulatedLineSensor.h"
#include "hardware/sensorsim/StripeRenderer.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

using namespace qs;
using namespace qs::hw;

namespace {

const std::shared_ptr<const MeshShape>& millionTriangles() {
    static const auto mesh = qs::bench::wavyMesh(1000000);
    return mesh;
}

void renderedFrame(cv::Mat& on, cv::Mat& off) {
    auto scene = std::make_shared<Scene>();
    scene->add("table", std::make_shared<PlaneShape>(300.0, 300.0));
    SimSensorConfig cfg = SimSensorConfig::standard(0);
    StripeRenderer r(scene, cfg.truth, cfg.image);
    std::mt19937_64 rng(1);
    r.render({}, on, rng);
    r.renderBackground(off, rng);
}

void BM_ExtractPerColumn1280x960(benchmark::State& state) {
    cv::Mat on, off;
    renderedFrame(on, off);
    ExtractionParams p;
    p.direction = ScanDirection::PerColumn;
    LineExtractor ex(p);
    ExtractionResult r;
    for (auto _ : state) {
        ex.extract(on, state.range(0) ? off : cv::Mat(), r);
        benchmark::DoNotOptimize(r.points.data());
    }
    state.counters["frames/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["points"] = double(r.points.size());
}
BENCHMARK(BM_ExtractPerColumn1280x960)->Arg(0)->Arg(1)->ArgName("background")->Unit(benchmark::kMillisecond);

void BM_ExtractPerRow960x1280(benchmark::State& state) {
    cv::Mat on, off;
    renderedFrame(on, off);
    cv::Mat t, toff;
    cv::transpose(on, t);
    cv::transpose(off, toff);
    ExtractionParams p;
    p.direction = ScanDirection::PerRow;
    LineExtractor ex(p);
    ExtractionResult r;
    for (auto _ : state) {
        ex.extract(t, toff, r);
        benchmark::DoNotOptimize(r.points.data());
    }
    state.counters["frames/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ExtractPerRow960x1280)->Unit(benchmark::kMillisecond);

void BM_SimulatedProfile1MTriangles(benchmark::State& state) {
    auto scene = std::make_shared<Scene>();
    scene->add("part", millionTriangles());
    SimSensorConfig cfg = SimSensorConfig::standard(0);
    cfg.raysPerProfile = 2048;
    SimulatedLineSensor sensor(scene, cfg);
    LineProfile p;
    double x = -50;
    for (auto _ : state) {
        sensor.captureProfile({x, 0, 0}, p);
        x = x > 50 ? -50 : x + 0.2;
        benchmark::DoNotOptimize(p.points.data());
    }
    state.counters["profiles/s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["points"] = double(p.size());
    state.counters["bvhDepth"] = millionTriangles()->bvh().depth();
}
BENCHMARK(BM_SimulatedProfile1MTriangles)->Unit(benchmark::kMicrosecond);

// The fan + visibility cast alone: batched (LaserFanCaster::cast, arg 1) against one BVH
// traversal per ray (castPerRay, arg 0), same poses, so both figures share the machine's load.
void BM_FanCast2048Rays1MTriangles(benchmark::State& state) {
    auto scene = std::make_shared<Scene>();
    scene->add("part", millionTriangles());
    const SimSensorConfig cfg = SimSensorConfig::standard(0);
    LaserFanCaster caster(scene, cfg.truth);
    std::vector<FanHit> hits;
    double x = -50;
    for (auto _ : state) {
        if (state.range(0))
            caster.cast({x, 0, 0}, 2048, hits);
        else
            caster.castPerRay({x, 0, 0}, 2048, hits);
        x = x > 50 ? -50 : x + 0.2;
        benchmark::DoNotOptimize(hits.data());
    }
    state.counters["visible"] = double(hits.size());
}
BENCHMARK(BM_FanCast2048Rays1MTriangles)->Arg(0)->Arg(1)->ArgName("batched")->Unit(benchmark::kMicrosecond);

// The two stages of the batched cast alone, on the standard rig's fan at the same poses:
// stage 0 = qs::castFan (2048 fan rays), stage 1 = qs::occludedTowards (one visibility ray from
// each hit towards the camera centre, prepared outside the timed loop).
void BM_ProfileStage1MTriangles(benchmark::State& state) {
    Scene scene;
    scene.add("part", millionTriangles());
    const SimSensorConfig cfg = SimSensorConfig::standard(0);
    const SensorGeometry geom = cfg.truth.geometry();
    struct Pose {
        Eigen::Vector3d origin, cam;
        std::vector<Eigen::Vector3d> dirs;
        std::vector<Ray> vis;
        std::vector<double> visMin, visMax;
    };
    std::vector<Pose> poses;
    ProfileRayCasterWorkspace ws;
    std::vector<RayHit> hits;
    for (double x = -50; x <= 50; x += 0.2) {
        Pose p;
        const Eigen::Isometry3d m2s = cfg.truth.stage.machineToStage({x, 0, 0});
        p.origin = m2s * geom.laserOrigin;
        p.cam = m2s * cfg.truth.cameraToMachine.translation();
        const Eigen::Vector3d d = m2s.linear() * geom.fanDirection, l = m2s.linear() * geom.lateral();
        for (int i = 0; i < 2048; ++i) {
            const double a = (geom.fanMinDeg + (geom.fanMaxDeg - geom.fanMinDeg) * i / 2047.0) * M_PI / 180.0;
            p.dirs.push_back(std::cos(a) * d + std::sin(a) * l);
        }
        castFan(scene, p.origin, p.dirs, 1e-6, 1e7, hits, ws);
        for (const RayHit& h : hits) {
            if (!h.hit()) continue;
            const Eigen::Vector3d toCam = p.cam - h.point;
            const double dist = toCam.norm();
            p.vis.push_back(Ray{h.point + 1e-4 * toCam / dist, toCam / dist});
            p.visMin.push_back(0.0);
            p.visMax.push_back(dist - 2e-4);
        }
        poses.push_back(std::move(p));
    }
    std::vector<char> occ;
    std::size_t k = 0, blocked = 0;
    for (auto _ : state) {
        const Pose& p = poses[k++ % poses.size()];
        if (state.range(0) == 0) {
            castFan(scene, p.origin, p.dirs, 1e-6, 1e7, hits, ws);
            benchmark::DoNotOptimize(hits.data());
        } else {
            occludedTowards(scene, p.cam, p.vis, p.visMin, p.visMax, occ, ws);
            for (const char o : occ) blocked += std::size_t(o);
        }
    }
    benchmark::DoNotOptimize(blocked);
    // Triangles the last fan query collected (leaves straddling the laser plane).
    if (state.range(0) == 0) state.counters["candidates"] = double(ws.tris.size());
}
BENCHMARK(BM_ProfileStage1MTriangles)->Arg(0)->Arg(1)->ArgName("stage")->Unit(benchmark::kMicrosecond);

void BM_Bvh2048Rays1MTriangles(benchmark::State& state) {
    const auto& mesh = millionTriangles();
    std::vector<Ray> rays;
    for (int i = 0; i < 2048; ++i) {
        const double a = (-25.0 + 50.0 * i / 2047) * M_PI / 180.0;
        rays.push_back({{0, 0, 250}, {0, std::sin(a), -std::cos(a)}});
    }
    std::size_t hits = 0;
    for (auto _ : state) {
        for (const Ray& r : rays) {
            RayHit h;
            hits += mesh->intersect(r, 0, 1e9, h);
        }
    }
    benchmark::DoNotOptimize(hits);
    state.counters["rays/s"] = benchmark::Counter(double(state.iterations()) * 2048.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Bvh2048Rays1MTriangles)->Unit(benchmark::kMicrosecond);

void BM_BvhBuild1MTriangles(benchmark::State& state) {
    for (auto _ : state) {
        auto m = qs::bench::wavyMesh(1000000);
        benchmark::DoNotOptimize(m.get());
    }
    // The tree's size: binary nodes (32 B), 4-wide nodes (128 B), all BVH arrays in MB.
    const Bvh& bvh = millionTriangles()->bvh();
    state.counters["nodes"] = double(bvh.nodeCount());
    state.counters["nodes4"] = double(bvh.node4Count());
    state.counters["MB"] = double(bvh.memoryBytes()) / 1e6;
}
BENCHMARK(BM_BvhBuild1MTriangles)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Triangulate(benchmark::State& state) {
    SimSensorConfig cfg = SimSensorConfig::standard(0);
    if (state.range(0)) {
        cfg.truth.intrinsics.k1 = -0.2;
        cfg.truth.intrinsics.k2 = 0.1;
        cfg.truth.intrinsics.p1 = 0.001;
    }
    Triangulator tri(cfg.truth);
    ExtractionResult stripe;
    for (int x = 0; x < 1280; ++x) stripe.points.push_back({float(x), 480.0f + 30.0f * std::sin(x * 0.01f), 200, 3, 1});
    LineProfile out;
    for (auto _ : state) {
        tri.triangulate(stripe, out);
        benchmark::DoNotOptimize(out.points.data());
    }
    state.counters["points/s"] = benchmark::Counter(double(state.iterations()) * 1280.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Triangulate)->Arg(0)->Arg(1)->ArgName("distortion")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
