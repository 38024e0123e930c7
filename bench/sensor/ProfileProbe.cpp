// sensor_profile_probe: the simulated-profile stages of bench_sensor in plain loops, for
// instruction counts under valgrind (repeatable on a shared machine where timings are not) and
// for A/B timings alternating two builds. Scene: the benchmark's 1 M-triangle wavy mesh
// (WavyMesh.h), standard rig 0, 2048 rays, 25 fixed stage poses x = -48 .. 48 mm (4 mm steps:
// consecutive profiles share few BVH nodes, so the caches are cold), or with --fine the
// benchmark's 500 poses x = -50 .. 49.8 mm in 0.2 mm steps (warm caches, as in a scan; other
// hashes).
// Stages, each in its own function (for --toggle-collect):
//   probeFan        qs::castFan, the 2048 fan rays
//   probeVisibility qs::occludedTowards, one ray from each fan hit to the camera centre
//                   (prepared outside, as BM_ProfileStage1MTriangles does)
//   probeCast       hw::LaserFanCaster::cast (fan + facing/projection + visibility)
//   probeProfile    hw::SimulatedLineSensor::captureProfile (cast + triangulation)
// Instruction counts per profile (the printed "profiles" per stage divide the collected Ir):
//   valgrind --tool=callgrind --collect-atstart=no --toggle-collect='probeFan*'
//            build/bench/sensor/sensor_profile_probe --stage fan   (one command line)
// (or one run with --toggle-collect='probeAll*' and callgrind_annotate --inclusive=yes for all
// stages and the functions below them). Timing: --reps N repeats every pose N times per stage
// and prints thread-CPU medians per profile (us). The printed hashes (FNV-1a over the hits'
// bits, the visible points and the profile points) must not change between builds when a change
// claims identical results.
#include "bench/sensor/WavyMesh.h"
#include "core/scene/ProfileRayCaster.h"
#include "hardware/sensorsim/LaserFanCaster.h"
#include "hardware/sensorsim/SimulatedLineSensor.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <time.h>
#include <vector>

using namespace qs;
using namespace qs::hw;

namespace {

double threadCpuUs() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return 1e6 * double(ts.tv_sec) + 1e-3 * double(ts.tv_nsec);
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Hash {
    std::uint64_t h = 1469598103934665603ULL;
    // FNV-1a over 8-byte words (the tail bytewise): cheap next to the stages it checks.
    void bytes(const void* p, std::size_t n) {
        const auto* c = static_cast<const unsigned char*>(p);
        std::size_t i = 0;
        for (; i + 8 <= n; i += 8) {
            std::uint64_t w;
            std::memcpy(&w, c + i, 8);
            h = (h ^ w) * 1099511628211ULL;
        }
        for (; i < n; ++i) h = (h ^ c[i]) * 1099511628211ULL;
    }
    template <class T>
    void value(const T& v) {
        bytes(&v, sizeof v);
    }
};

struct Pose {
    StagePose stage;
    Eigen::Vector3d origin, cam;
    std::vector<Eigen::Vector3d> dirs;
    std::vector<Ray> vis;
    std::vector<double> visMin, visMax;
};

struct Probe {
    std::shared_ptr<Scene> scene = std::make_shared<Scene>();
    SimSensorConfig cfg = SimSensorConfig::standard(0);
    std::vector<Pose> poses;
    ProfileRayCasterWorkspace ws;
    std::vector<RayHit> hits;
    std::vector<char> occ;
    std::vector<FanHit> fanHits;
    LineProfile profile;
    std::vector<double> cpu;  // per profile, us (empty: not timing)
    Hash hash;
    std::size_t count = 0;  // hits / occluded / visible / points of the stage, summed
};

void prepare(Probe& pr, bool fine) {
    pr.scene->add("part", qs::bench::wavyMesh(1000000));
    pr.cfg.raysPerProfile = 2048;
    const SensorGeometry geom = pr.cfg.truth.geometry();
    for (int k = 0; k < (fine ? 500 : 25); ++k) {
        Pose p;
        p.stage = {fine ? -50.0 + 0.2 * k : -48.0 + 4.0 * k, 0, 0};
        const Eigen::Isometry3d m2s = pr.cfg.truth.stage.machineToStage(p.stage);
        p.origin = m2s * geom.laserOrigin;
        p.cam = m2s * pr.cfg.truth.cameraToMachine.translation();
        const Eigen::Vector3d d = m2s.linear() * geom.fanDirection, l = m2s.linear() * geom.lateral();
        for (int i = 0; i < 2048; ++i) {
            const double a = (geom.fanMinDeg + (geom.fanMaxDeg - geom.fanMinDeg) * i / 2047.0) * M_PI / 180.0;
            p.dirs.push_back(std::cos(a) * d + std::sin(a) * l);
        }
        std::vector<RayHit> hits;
        for (const Eigen::Vector3d& dir : p.dirs) {
            RayHit h;
            if (!pr.scene->intersect(Ray{p.origin, dir}, 1e-6, 1e7, h)) continue;
            const Eigen::Vector3d toCam = p.cam - h.point;
            const double dist = toCam.norm();
            p.vis.push_back(Ray{h.point + 1e-4 * toCam / dist, toCam / dist});
            p.visMin.push_back(0.0);
            p.visMax.push_back(dist - 2e-4);
        }
        pr.poses.push_back(std::move(p));
    }
}

__attribute__((noinline)) void probeFan(Probe& pr, int reps) {
    for (int r = 0; r < reps; ++r)
        for (const Pose& p : pr.poses) {
            const double c0 = pr.cpu.capacity() ? threadCpuUs() : 0.0;
            pr.count += std::size_t(castFan(*pr.scene, p.origin, p.dirs, 1e-6, 1e7, pr.hits, pr.ws));
            if (pr.cpu.capacity()) pr.cpu.push_back(threadCpuUs() - c0);
            if (r == 0)
                for (const RayHit& h : pr.hits) {
                    pr.hash.value(h.t);
                    pr.hash.bytes(h.point.data(), 3 * sizeof(double));
                    pr.hash.bytes(h.normal.data(), 3 * sizeof(double));
                    pr.hash.value(h.primitiveIndex);
                    pr.hash.value(h.objectIndex);
                }
        }
}

__attribute__((noinline)) void probeVisibility(Probe& pr, int reps) {
    for (int r = 0; r < reps; ++r)
        for (const Pose& p : pr.poses) {
            const double c0 = pr.cpu.capacity() ? threadCpuUs() : 0.0;
            occludedTowards(*pr.scene, p.cam, p.vis, p.visMin, p.visMax, pr.occ, pr.ws);
            if (pr.cpu.capacity()) pr.cpu.push_back(threadCpuUs() - c0);
            for (const char o : pr.occ) pr.count += std::size_t(o != 0);
            if (r == 0) pr.hash.bytes(pr.occ.data(), pr.occ.size());
        }
}

__attribute__((noinline)) void probeCast(Probe& pr, const LaserFanCaster& caster, int reps) {
    for (int r = 0; r < reps; ++r)
        for (const Pose& p : pr.poses) {
            const double c0 = pr.cpu.capacity() ? threadCpuUs() : 0.0;
            caster.cast(p.stage, 2048, pr.fanHits);
            if (pr.cpu.capacity()) pr.cpu.push_back(threadCpuUs() - c0);
            pr.count += pr.fanHits.size();
            if (r == 0)
                for (const FanHit& f : pr.fanHits) {
                    pr.hash.value(f.fanAngleDeg);
                    pr.hash.bytes(f.pointMachine.data(), 3 * sizeof(double));
                    pr.hash.bytes(f.pixel.data(), 2 * sizeof(double));
                    pr.hash.value(f.brightness);
                    pr.hash.value(f.objectIndex);
                }
        }
}

__attribute__((noinline)) void probeProfile(Probe& pr, SimulatedLineSensor& sensor, int reps) {
    for (int r = 0; r < reps; ++r)
        for (const Pose& p : pr.poses) {
            const double c0 = pr.cpu.capacity() ? threadCpuUs() : 0.0;
            sensor.captureProfile(p.stage, pr.profile);
            if (pr.cpu.capacity()) pr.cpu.push_back(threadCpuUs() - c0);
            pr.count += pr.profile.points.size();
            if (r == 0)
                for (const ProfilePoint& q : pr.profile.points) {
                    pr.hash.value(q.lateralMm);
                    pr.hash.value(q.depthMm);
                    pr.hash.value(q.intensity);
                    pr.hash.value(q.quality);
                }
        }
}

/// All stages in one collected function (callgrind --toggle-collect='probeAll*').
__attribute__((noinline)) void probeAll(Probe& pr, const std::string& stage, int reps, const LaserFanCaster& caster,
                                        SimulatedLineSensor& sensor) {
    auto run = [&](const char* name, auto&& body) {
        if (stage != "all" && stage != name) return;
        pr.cpu.clear();
        if (reps > 0) pr.cpu.reserve(std::size_t(reps) * pr.poses.size());
        pr.hash = Hash{};
        pr.count = 0;
        body(std::max(reps, 1));
        const double profiles = double(std::max(reps, 1)) * double(pr.poses.size());
        std::printf("%-10s profiles %6.0f  per profile %8.1f  hash %016llx", name, profiles, double(pr.count) / profiles,
                    static_cast<unsigned long long>(pr.hash.h));
        if (reps > 0) std::printf("  cpu_us median %7.1f", median(pr.cpu));
        std::printf("\n");
        std::fflush(stdout);
    };
    run("fan", [&](int n) { probeFan(pr, n); });
    run("vis", [&](int n) { probeVisibility(pr, n); });
    run("cast", [&](int n) { probeCast(pr, caster, n); });
    run("profile", [&](int n) { probeProfile(pr, sensor, n); });
}

}  // namespace

int main(int argc, char** argv) {
    try {
        std::string stage = "all";
        int reps = 0;  // 0: one pass, no timing
        bool fine = false;
        for (int i = 1; i < argc; ++i) {
            if (!std::strcmp(argv[i], "--stage") && i + 1 < argc) stage = argv[++i];
            else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::atoi(argv[++i]);
            else if (!std::strcmp(argv[i], "--fine")) fine = true;
            else {
                std::fprintf(stderr, "usage: sensor_profile_probe [--stage fan|vis|cast|profile|all] [--reps N] [--fine]\n");
                return 2;
            }
        }
        if (stage != "all" && stage != "fan" && stage != "vis" && stage != "cast" && stage != "profile") {
            std::fprintf(stderr, "sensor_profile_probe: unknown --stage '%s' (fan, vis, cast, profile or all)\n",
                         stage.c_str());
            return 2;
        }
        Probe pr;
        prepare(pr, fine);
        LaserFanCaster caster(pr.scene, pr.cfg.truth);
        SimulatedLineSensor sensor(pr.scene, pr.cfg);
        probeAll(pr, stage, reps, caster, sensor);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sensor_profile_probe: %s\n", e.what());
        return 1;
    }
}
