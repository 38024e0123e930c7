#include "app/wiring/SimulatedBackend.h"

#include "app/wiring/Resources.h"
#include "core/common/Error.h"
#include "core/scene/MeshShape.h"
#include "core/scene/Scene.h"
#include "core/scene/SphereShape.h"
#include "core/scene/TriangleMeshIo.h"
#include "hardware/modbus/ModbusStage.h"
#include "hardware/modbus/StageProfile.h"
#include "hardware/sensorsim/SimulatedLineSensor.h"
#include "hardware/stagesim/SimFault.h"
#include "hardware/stagesim/StageSimulator.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace qs::app {

namespace fs = std::filesystem;

namespace {

constexpr double kLinearStepsPerMm = 1000.0;  // 1 um steps
constexpr double kRotaryStepsPerDeg = 100.0;  // 36000 steps per revolution
constexpr double kSphereRadiusMm = 50.0;

std::vector<StageAxisConfig> simAxes() {
    std::vector<StageAxisConfig> axes(3);
    for (int i = 0; i < 2; ++i) {
        StageAxisConfig& a = axes[std::size_t(i)];
        a.name = i == 0 ? "X" : "Y";
        a.kind = AxisKind::Linear;
        a.stepsPerUnit = kLinearStepsPerMm;
        a.softMin = -400.0;
        a.softMax = 400.0;
        a.maxSpeed = 400.0;
        a.maxAccel = 20000.0;
        a.defaultSpeed = 200.0;
        a.defaultAccel = 10000.0;
        a.homeSpeed = 50.0;
        a.inPositionTolerance = 0.002;
    }
    StageAxisConfig& r = axes[2];
    r.name = "A";
    r.kind = AxisKind::Rotary;
    r.stepsPerUnit = kRotaryStepsPerDeg;
    r.wrap = true;
    r.maxSpeed = 720.0;
    r.maxAccel = 20000.0;
    r.defaultSpeed = 360.0;
    r.defaultAccel = 10000.0;
    r.homeSpeed = 90.0;
    r.inPositionTolerance = 0.02;
    return axes;
}

}  // namespace

std::vector<std::string> sampleObjectNames() {
    std::vector<std::string> names{"sphere"};
    std::error_code ec;
    const fs::path dir = fs::path(resourcesDir()) / "objects";
    if (fs::is_directory(dir, ec)) {
        for (const auto& e : fs::directory_iterator(dir, ec)) {
            const std::string ext = e.path().extension().string();
            if (ext == ".stl" || ext == ".ply") names.push_back(e.path().stem().string());
        }
    }
    std::sort(names.begin() + 1, names.end());
    return names;
}

struct SimulatedBackend::Impl {
    SimulatedBackendParams params;
    std::shared_ptr<Scene> scene;
    Aabb objectBounds;
    std::string description;
    std::shared_ptr<hw::StageSimulator> simulator;  // shared: the sensors' laser source watches it
    int port = 0;
    std::shared_ptr<hw::ModbusStage> stage;
    std::vector<std::shared_ptr<hw::SimulatedLineSensor>> sensors;
    StageKinematics kinematics;
};

SimulatedBackend::SimulatedBackend(const SimulatedBackendParams& params) : m_impl(std::make_unique<Impl>()) {
    Impl& m = *m_impl;
    m.params = params;
    if (params.sensors < 1 || params.sensors > 2)
        throw InvalidArgument("simulated devices: sensors must be 1 or 2, got " + std::to_string(params.sensors));
    if (!(params.noiseMm >= 0.0)) throw InvalidArgument("simulated devices: noise must be >= 0 mm");
    if (!(params.framePeriodS >= 0.0)) throw InvalidArgument("simulated devices: frame period must be >= 0 s");

    // The object, placed on the stage centre (bounding-box centre at x = y = 0, bottom at z = 0;
    // the analytic sphere has its centre at z = 0 so the sensors see its upper hemisphere).
    m.scene = std::make_shared<Scene>();
    if (params.object == "sphere") {
        m.scene->add("sphere r50", std::make_shared<SphereShape>(kSphereRadiusMm));
        m.description = "sphere, radius 50 mm, centre at the stage origin";
    } else {
        fs::path file = params.object;
        if (!fs::exists(file)) {
            for (const char* ext : {".stl", ".ply"}) {
                const fs::path p = fs::path(resourcesDir()) / "objects" / (params.object + ext);
                if (fs::exists(p)) {
                    file = p;
                    break;
                }
            }
        }
        if (!fs::exists(file)) {
            std::string names;
            for (const auto& n : sampleObjectNames()) names += (names.empty() ? "" : ", ") + n;
            throw InvalidArgument("simulated devices: unknown object '" + params.object +
                                  "': neither a sample name (" + names + ") nor a mesh file");
        }
        TriangleMesh mesh = loadTriangleMesh(file.string());
        if (mesh.faceCount() == 0)
            throw InvalidArgument("simulated devices: object " + file.string() + " has no triangles (" +
                                  std::to_string(mesh.vertices.size()) +
                                  " vertices): the simulated sensors need a triangle mesh (STL, PLY with element face, "
                                  "OBJ with f lines)");
        const Aabb b = mesh.bounds();
        Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
        t.translation() = Eigen::Vector3d(-(b.min.x() + b.max.x()) / 2, -(b.min.y() + b.max.y()) / 2, -b.min.z());
        mesh.transform(t);
        std::ostringstream d;
        d << file.filename().string() << ", " << mesh.faceCount() << " triangles, " << (b.max - b.min).x() << " x "
          << (b.max - b.min).y() << " x " << (b.max - b.min).z() << " mm";
        m.description = d.str();
        m.scene->add(file.stem().string(), std::make_shared<MeshShape>(std::move(mesh)));
    }
    m.objectBounds = m.scene->bounds();

    // The stage: a real Modbus TCP server on an ephemeral loopback port, and our client.
    const hw::StageProfile profile = hw::loadStageProfile(resourcePath("devices/generic.json"));
    std::vector<hw::SimFault> faults;
    if (!params.stageFault.empty()) faults.push_back(hw::parseSimFault(params.stageFault));
    auto simAxesCfg = hw::makeSimAxes(profile, {"X", "Y", "A"}, std::int64_t(360 * kRotaryStepsPerDeg));
    for (auto& a : simAxesCfg) a.startHomed = false;
    m.simulator = std::make_shared<hw::StageSimulator>(profile, simAxesCfg, faults);
    m.port = m.simulator->listenTcp("127.0.0.1", 0);

    hw::ModbusStageConfig cfg;
    cfg.transport.kind = hw::ModbusTransport::Kind::Tcp;
    cfg.transport.host = "127.0.0.1";
    cfg.transport.port = m.port;
    cfg.profile = profile;
    cfg.axes = simAxes();
    for (std::size_t i = 0; i < cfg.axes.size(); ++i) {
        const auto b = hw::defaultBinding(profile, i);
        cfg.bindings.push_back({b.first, b.second});
    }
    m.stage = std::make_shared<hw::ModbusStage>(cfg);
    if (!m.stage->waitConnected(std::chrono::steady_clock::now() + std::chrono::seconds(5)))
        throw DeviceError("simulated devices: the stage client could not connect to the simulator on 127.0.0.1:" +
                          std::to_string(m.port) + " (" + m.stage->status().commError + ")");

    // The sensors, reading the stage pose from the stage's latest poll.
    std::weak_ptr<hw::ModbusStage> weakStage = m.stage;
    for (int k = 0; k < params.sensors; ++k) {
        hw::SimSensorConfig sc = hw::SimSensorConfig::standard(std::uint32_t(k));
        sc.mode = params.renderImages ? hw::SimOutputMode::Images : hw::SimOutputMode::Profiles;
        // Depth noise of noiseMm corresponds to about noiseMm * f / z px across the stripe.
        sc.pixelNoisePx = params.noiseMm > 0.0 ? params.noiseMm * sc.truth.intrinsics.fx / 250.0 : 0.0;
        sc.seed = 1000 + std::uint64_t(k);
        sc.framePeriodS = params.framePeriodS;
        auto sensor = std::make_shared<hw::SimulatedLineSensor>(m.scene, sc);
        // The sensor sees the stage where the simulator truly has it at the frame's timestamp
        // (as a real sensor sees the part at its exposure), whatever the stage driver's poll
        // thread is doing; the session must find that pose from the polled position stream.
        std::weak_ptr<hw::StageSimulator> weakTruth = m.simulator;
        const std::vector<StageAxisConfig> axesCfg = cfg.axes;
        sensor->setTimedPoseSource([weakTruth, axesCfg]() {
            using Clock = std::chrono::steady_clock;
            hw::SimulatedLineSensor::TimedPose tp;
            const auto t0 = Clock::now();
            if (auto sim = weakTruth.lock(); sim && axesCfg.size() >= 3) {
                tp.pose.xMm = axesCfg[0].fromSteps(sim->positionSteps(axesCfg[0].name));
                tp.pose.yMm = axesCfg[1].fromSteps(sim->positionSteps(axesCfg[1].name));
                tp.pose.aDeg = axesCfg[2].fromSteps(sim->positionSteps(axesCfg[2].name));
            }
            const auto t1 = Clock::now();
            tp.validAtS = std::chrono::duration<double>((t0 + (t1 - t0) / 2).time_since_epoch()).count();
            return tp;
        });
        // The camera image shows the stripe only while the stage's "laser" output is on.
        std::weak_ptr<hw::StageSimulator> weakSim = m.simulator;
        sensor->setLaserSource([weakSim]() {
            auto sim = weakSim.lock();
            return sim && sim->output("laser");
        });
        if (k == 0) m.kinematics = sc.truth.stage;
        m.sensors.push_back(std::move(sensor));
    }
}

SimulatedBackend::~SimulatedBackend() {
    if (!m_impl) return;
    for (auto& s : m_impl->sensors) s->stop();
    m_impl->sensors.clear();
    m_impl->stage.reset();  // joins the device thread before the server goes away
    if (m_impl->simulator) m_impl->simulator->stop();
}

SessionDevices SimulatedBackend::devices() const {
    SessionDevices d;
    d.stage = m_impl->stage;
    for (const auto& s : m_impl->sensors) d.sensors.push_back(s);
    d.kinematics = m_impl->kinematics;
    return d;
}

ScanPlan SimulatedBackend::defaultPlan() const {
    const Impl& m = *m_impl;
    // Stage X positions that bring every part of the object under every sensor's laser plane:
    // the laser meets the part where stage x + object x = laser origin x (plane normal ~ machine x).
    double lo = 1e300, hi = -1e300;
    for (const auto& s : m.sensors) {
        const double lx = s->geometry().laserOrigin.x();
        lo = std::min(lo, lx - m.objectBounds.max.x());
        hi = std::max(hi, lx - m.objectBounds.min.x());
    }
    PlanGeneratorParams g;
    g.rotations = 1;
    g.rotationStepDeg = 0.0;
    g.sweepAxis = "X";
    g.startMm = std::floor(lo - 2.0);
    g.endMm = std::ceil(hi + 2.0);
    g.stepMm = 0.5;
    g.sensors.clear();
    for (int k = 0; k < int(m.sensors.size()); ++k) g.sensors.push_back(k);
    g.mesher.cols = 0;
    ScanPlan plan = generateScanPlan(g);
    plan.name = "upper surface of " + m.params.object;
    plan.passes[0].name = "top";
    return plan;
}

void SimulatedBackend::stopStageSimulator() {
    if (m_impl->simulator) m_impl->simulator->stop();
}

int SimulatedBackend::stagePort() const { return m_impl->port; }
std::string SimulatedBackend::objectDescription() const { return m_impl->description; }

}  // namespace qs::app
