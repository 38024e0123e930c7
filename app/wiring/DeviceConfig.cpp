#include "app/wiring/DeviceConfig.h"

#include "app/wiring/Resources.h"
#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/common/JsonFields.h"
#include "hardware/camera/CameraFrame.h"
#include "hardware/camera/CameraLineSensor.h"
#include "hardware/camera/FrameReplay.h"
#include "hardware/camera/UvcCamera.h"
#include "hardware/camera/V4l2Camera.h"
#include "hardware/laser/SensorCalibration.h"
#include "hardware/modbus/ModbusStage.h"

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

namespace qs::app {

namespace fs = std::filesystem;

namespace {

struct SensorSpec {
    std::string kind;
    hw::UvcCameraConfig uvc;
    hw::V4l2CameraConfig v4l2;
    hw::FrameReplayConfig replay;
    std::string calibrationPath;
};

std::string resolve(const fs::path& base, const std::string& p) {
    const fs::path q(p);
    return q.is_absolute() ? q.string() : (base / q).string();
}

}  // namespace

struct RealDevices::Impl {
    std::shared_ptr<hw::ModbusStage> stage;
    std::vector<std::shared_ptr<LineSensor>> sensors;
    StageKinematics kinematics;
    std::string description;
};

RealDevices::RealDevices(const std::string& path) : m_impl(std::make_unique<Impl>()) {
    const Json root = Json::parseFile(path);
    const fs::path base = fs::path(path).parent_path();
    JsonFields top(root, path, "");
    const std::string format = top.string("format", "quadscan devices");
    if (format != "quadscan devices") top.fail("format", "expected \"quadscan devices\", got \"" + format + "\"");
    if (top.integer("version", 1, 0, 1000) != 1) top.fail("version", "unsupported version (this build reads 1)");

    const Json* stageJ = top.get("stage");
    if (!stageJ) top.fail("stage", "missing: name the stage configuration, e.g. {\"config\": \"stage.json\"}");
    JsonFields st(*stageJ, path, "stage");
    const std::string stageCfg = st.string("config", "");
    if (stageCfg.empty()) st.fail("config", "missing: the ModbusStage configuration file");
    st.rejectUnknown();

    const Json* sensorsJ = top.get("sensors");
    if (!sensorsJ || !sensorsJ->isArray() || sensorsJ->size() == 0)
        top.fail("sensors", "expected a non-empty array of sensors");
    top.rejectUnknown();

    std::vector<SensorSpec> specs;
    for (std::size_t i = 0; i < sensorsJ->size(); ++i) {
        JsonFields f((*sensorsJ)[i], path, "sensors[" + std::to_string(i) + "]");
        SensorSpec s;
        s.kind = f.string("kind", "");
        s.calibrationPath = f.string("calibration", "");
        if (s.calibrationPath.empty()) f.fail("calibration", "missing: each sensor needs its calibration file");
        s.calibrationPath = resolve(base, s.calibrationPath);
        if (s.kind == "uvc") {
            s.uvc.vendorId = f.integer("vendor_id", 0, 0, 0xFFFF);
            s.uvc.productId = f.integer("product_id", 0, 0, 0xFFFF);
            s.uvc.serial = f.string("serial", "");
            const std::string fmt = f.string("format", "mjpeg");
            if (fmt == "mjpeg") s.uvc.format = hw::UvcFormat::Mjpeg;
            else if (fmt == "yuyv") s.uvc.format = hw::UvcFormat::Yuyv;
            else f.fail("format", "expected \"mjpeg\" or \"yuyv\", got \"" + fmt + "\"");
            s.uvc.width = f.integer("width", s.uvc.width, 16, 16384);
            s.uvc.height = f.integer("height", s.uvc.height, 16, 16384);
            s.uvc.fps = f.integer("fps", s.uvc.fps, 1, 1000);
            s.uvc.exposure = f.integer("exposure", s.uvc.exposure, -1, 1 << 30);
            s.uvc.gain = f.integer("gain", s.uvc.gain, -1, 1 << 30);
        } else if (s.kind == "v4l2") {
            s.v4l2.device = f.string("device", s.v4l2.device);
            s.v4l2.width = f.integer("width", s.v4l2.width, 16, 16384);
            s.v4l2.height = f.integer("height", s.v4l2.height, 16, 16384);
            s.v4l2.fps = f.integer("fps", s.v4l2.fps, 1, 1000);
            s.v4l2.mjpeg = f.boolean("mjpeg", s.v4l2.mjpeg);
            s.v4l2.exposure = f.number("exposure", s.v4l2.exposure);
            s.v4l2.gain = f.number("gain", s.v4l2.gain);
        } else if (s.kind == "replay") {
            s.replay.path = f.string("path", "");
            if (s.replay.path.empty()) f.fail("path", "missing: the folder or video of recorded frames");
            s.replay.path = resolve(base, s.replay.path);
            s.replay.framePeriodS = f.number("frame_period_s", s.replay.framePeriodS);
            if (!(s.replay.framePeriodS >= 0.0)) f.fail("frame_period_s", "must be >= 0");
            s.replay.alternateOnOff = f.boolean("alternate_on_off", false);
            s.replay.loop = f.boolean("loop", false);
            s.replay.realTime = true;  // a device here: paced, stamped on the steady clock like a camera
        } else {
            f.fail("kind", "expected \"uvc\", \"v4l2\" or \"replay\", got \"" + s.kind + "\"");
        }
        f.rejectUnknown();
        specs.push_back(std::move(s));
    }

    // Everything parsed: load calibrations and the stage configuration, then construct.
    std::vector<hw::SensorCalibration> cals;
    for (const auto& s : specs) cals.push_back(hw::SensorCalibration::load(s.calibrationPath));
    std::string profileDir = base.string();
    const std::string stagePath = resolve(base, stageCfg);
    hw::ModbusStageConfig cfg;
    try {
        cfg = hw::loadModbusStageConfig(stagePath, profileDir);
    } catch (const FormatError&) {
        cfg = hw::loadModbusStageConfig(stagePath, resourcePath("devices"));
    }
    m_impl->kinematics = cals.front().stage;
    m_impl->stage = std::make_shared<hw::ModbusStage>(cfg);
    std::ostringstream d;
    d << "stage " << cfg.transport.describe() << " (" << cfg.axes.size() << " axes)";
    hw::ExtractionParams extraction;
    for (std::size_t i = 0; i < specs.size(); ++i) {
        std::unique_ptr<hw::FrameSource> src;
        if (specs[i].kind == "uvc") src = std::make_unique<hw::UvcCamera>(specs[i].uvc);
        else if (specs[i].kind == "v4l2") src = std::make_unique<hw::V4l2Camera>(specs[i].v4l2);
        else src = std::make_unique<hw::FrameReplay>(specs[i].replay);
        auto sensor = std::make_shared<hw::CameraLineSensor>(std::move(src), cals[i], extraction, std::uint32_t(i));
        d << "; sensor " << i << " " << sensor->name();
        m_impl->sensors.push_back(std::move(sensor));
    }
    m_impl->description = d.str();
}

RealDevices::~RealDevices() {
    if (!m_impl) return;
    for (auto& s : m_impl->sensors) s->stop();
}

SessionDevices RealDevices::devices() const {
    SessionDevices d;
    d.stage = m_impl->stage;
    d.sensors = m_impl->sensors;
    d.kinematics = m_impl->kinematics;
    return d;
}

std::string RealDevices::describe() const { return m_impl->description; }

}  // namespace qs::app
