#pragma once
/// \file SimulatedBackend.h
/// The simulated devices of `--devices sim` and of the GUI's default set-up: an in-process
/// Modbus TCP stage simulator on an ephemeral loopback port (a real Modbus server), a
/// ModbusStage client connected to it, and one or two simulated line sensors ray-casting a
/// sample object placed on the stage centre. Only app/ knows these concrete classes; the
/// session and the UI see core interfaces (SessionDevices).

#include "core/session/ScanPlan.h"
#include "core/session/ScanSession.h"

#include <memory>
#include <string>

namespace qs::app {

struct SimulatedBackendParams {
    /// A built-in sample name (see sampleObjectNames()) or a triangle mesh file (STL/PLY, mm).
    std::string object = "sphere";
    /// 1 or 2 sensors (two look at the part from both sides of the laser plane).
    int sensors = 2;
    /// true: sensors render camera images and run the real extraction (slower).
    bool renderImages = false;
    /// Gaussian depth noise of the simulated sensors, mm.
    double noiseMm = 0.01;
    /// Frame period of the simulated sensors when streaming, s (0.01 = 100 frames/s).
    double framePeriodS = 0.01;
    /// Fault injection string for the stage simulator (see docs/stage.md), "" = none.
    std::string stageFault;
};

class SimulatedBackend {
public:
    /// Starts the simulator and connects. Throws qs::Error with the reason (unknown object,
    /// unreadable mesh file, no free port).
    explicit SimulatedBackend(const SimulatedBackendParams& params);
    ~SimulatedBackend();
    SimulatedBackend(const SimulatedBackend&) = delete;
    SimulatedBackend& operator=(const SimulatedBackend&) = delete;

    /// Devices for a ScanSession (shared: the backend keeps them alive too).
    SessionDevices devices() const;
    /// A plan that covers the object's upper surface with all sensors.
    ScanPlan defaultPlan() const;
    /// Stops the Modbus server of the stage simulator (the stage client then reports a
    /// communication error): fault injection for tests of the error display.
    void stopStageSimulator();
    /// The TCP port the stage simulator listens on (127.0.0.1).
    int stagePort() const;
    /// Object description (name, bounding box) for reports.
    std::string objectDescription() const;

    struct Impl;

private:
    std::unique_ptr<Impl> m_impl;
};

/// Names accepted by SimulatedBackendParams::object.
std::vector<std::string> sampleObjectNames();

}  // namespace qs::app
