#pragma once
// Test helper: an in-process StageSimulator on an ephemeral TCP port and a ModbusStage talking
// to it over real loopback sockets.

#include "hardware/modbus/ModbusStage.h"
#include "hardware/stagesim/StageSimulator.h"

#include <chrono>
#include <functional>
#include <memory>
#include <thread>
#include <string>
#include <vector>

namespace qs::test {

inline std::string profilePath(const std::string& name) {
    return std::string(QS_RESOURCES_DIR) + "/devices/" + name + ".json";
}

/// X, Y linear (100 steps/mm, soft limits +-100 mm), A rotary wrapping (100 steps/deg).
inline std::vector<StageAxisConfig> testAxes(const std::vector<std::string>& names) {
    std::vector<StageAxisConfig> out;
    for (const auto& n : names) {
        StageAxisConfig a;
        a.name = n;
        a.stepsPerUnit = 100.0;
        if (n == "A") {
            a.kind = AxisKind::Rotary;
            a.wrap = true;
            a.maxSpeed = 2000.0;
            a.maxAccel = 20000.0;
            a.defaultSpeed = 720.0;
            a.defaultAccel = 7200.0;
        } else {
            a.softMin = -100.0;
            a.softMax = 100.0;
            a.maxSpeed = 400.0;
            a.maxAccel = 8000.0;
            a.defaultSpeed = 200.0;
            a.defaultAccel = 4000.0;
        }
        out.push_back(a);
    }
    return out;
}

inline std::chrono::steady_clock::time_point in(double s) {
    return std::chrono::steady_clock::now() +
           std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

/// Polls `pred` until it holds or `s` seconds pass (no fixed sleeps: yields between checks).
inline bool eventually(const std::function<bool()>& pred, double s = 5.0) {
    const auto deadline = in(s);
    while (std::chrono::steady_clock::now() < deadline) {
        if (pred()) return true;
        std::this_thread::yield();
    }
    return pred();
}

struct StageRig {
    hw::StageProfile profile;
    std::unique_ptr<hw::StageSimulator> sim;
    std::unique_ptr<hw::ModbusStage> stage;
    int port = 0;

    explicit StageRig(const std::string& profileName, const std::vector<std::string>& names = {"X", "Y", "A"},
                      const std::function<void(std::vector<hw::SimAxisConfig>&)>& tweakSim = {},
                      const std::function<void(hw::ModbusStageConfig&)>& tweakStage = {},
                      const std::function<void(hw::StageProfile&)>& tweakProfile = {}) {
        profile = hw::loadStageProfile(profilePath(profileName));
        if (tweakProfile) tweakProfile(profile);
        auto simAxes = hw::makeSimAxes(profile, names);
        if (tweakSim) tweakSim(simAxes);
        sim = std::make_unique<hw::StageSimulator>(profile, simAxes);
        port = sim->listenTcp("127.0.0.1", 0);
        hw::ModbusStageConfig c;
        c.transport.kind = hw::ModbusTransport::Kind::Tcp;
        c.transport.host = "127.0.0.1";
        c.transport.port = port;
        c.transport.responseTimeoutS = 0.25;
        c.profile = profile;
        c.axes = testAxes(names);
        for (std::size_t i = 0; i < names.size(); ++i) {
            const auto [slave, channel] = hw::defaultBinding(profile, i);
            c.bindings.push_back({slave, channel});
        }
        c.stallTimeoutS = 0.2;
        if (tweakStage) tweakStage(c);
        stage = std::make_unique<hw::ModbusStage>(c);
    }
    ~StageRig() {
        stage.reset();
        sim->stop();
    }
    bool connected() { return stage->waitConnected(in(5.0)); }
};

}  // namespace qs::test
