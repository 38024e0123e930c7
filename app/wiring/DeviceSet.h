#pragma once
/// \file DeviceSet.h
/// The devices of the running application: either the simulated set (SimulatedBackend) or the
/// real devices of a DEVICES.json (RealDevices). One DeviceSet lives for as long as the operator
/// keeps that choice; the GUI's device panel and its session factory both take their devices
/// from it (the session owns them while it scans), so jogging, the live camera view and the
/// scan all act on the same stage and sensors.

#include "app/wiring/SimulatedBackend.h"
#include "core/session/ScanPlan.h"
#include "core/session/ScanSession.h"

#include <memory>
#include <string>

namespace qs::app {

class RealDevices;

class DeviceSet {
public:
    /// Starts the simulated devices (see SimulatedBackend; its errors propagate).
    static std::shared_ptr<DeviceSet> simulated(const SimulatedBackendParams& params);
    /// Opens the devices of a DEVICES.json: qs::FormatError naming the file, key and reason when
    /// it is invalid (nothing is opened then); the stage client connects in the background and
    /// cameras open when their sensor starts (errors show in their status then).
    static std::shared_ptr<DeviceSet> fromConfig(const std::string& devicesJson);
    ~DeviceSet();
    DeviceSet(const DeviceSet&) = delete;
    DeviceSet& operator=(const DeviceSet&) = delete;

    /// Devices for a ScanSession (shared with the set).
    SessionDevices devices() const;
    /// Simulated: the backend's plan over the object. Real: generateScanPlan's defaults over all
    /// sensors (the operator edits it).
    ScanPlan defaultPlan() const;
    /// "simulated: sphere, radius 50 mm ..." or "devices /path/DEVICES.json: stage tcp ...".
    std::string description() const;
    /// Simulated: the object (SimulatedBackend::objectDescription); real: description().
    std::string objectDescription() const;
    bool isSimulated() const noexcept { return m_sim != nullptr; }
    /// The parameters of a simulated set (defaults for a real one).
    const SimulatedBackendParams& simulatedParams() const noexcept { return m_simParams; }
    /// The simulated backend (fault injection in tests), nullptr for real devices.
    SimulatedBackend* simulatedBackend() const noexcept { return m_sim.get(); }

private:
    DeviceSet() = default;
    std::unique_ptr<SimulatedBackend> m_sim;
    std::unique_ptr<RealDevices> m_real;
    SimulatedBackendParams m_simParams;
    std::string m_description;
};

}  // namespace qs::app
