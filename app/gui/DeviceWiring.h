#pragma once
/// \file DeviceWiring.h
/// Connects the app's DeviceSet to the GUI's device panel: the DeviceService the panel calls
/// (open "sim" or a DEVICES.json, validate a DEVICES.json) and the conversion of a DeviceSet
/// into the core-typed handles the panel sees.

#include "app/wiring/DeviceSet.h"
#include "ui/devices/DeviceService.h"

#include <memory>

namespace qs::ui {
class MainWindow;
}

namespace qs::app {

/// The app's current device set, shared by the session factory and the device panel: a
/// copyable handle (GUI thread only) whose -> reaches the set, or throws qs::DeviceError
/// "no devices connected" after Devices > Disconnect.
class CurrentDevices {
public:
    explicit CurrentDevices(std::shared_ptr<DeviceSet> initial)
        : m_set(std::make_shared<std::shared_ptr<DeviceSet>>(std::move(initial))) {}
    DeviceSet* operator->() const;
    std::shared_ptr<DeviceSet> get() const { return *m_set; }
    void set(std::shared_ptr<DeviceSet> devices) const { *m_set = std::move(devices); }

private:
    std::shared_ptr<std::shared_ptr<DeviceSet>> m_set;
};

/// Gives the window's device panel the current set, the service that opens others (simulated
/// with the current set's parameters, or DEVICES.json) and the calibration service; keeps
/// `devices` pointing at whatever the panel opens.
void wireDevices(ui::MainWindow& window, const CurrentDevices& devices);

/// Handles of `set` (stage, sensors, description); the handles' owner keeps `set` alive.
ui::DeviceHandles deviceHandles(const std::shared_ptr<DeviceSet>& set);
/// The DeviceSet behind handles made by deviceHandles() (nullptr for empty handles).
std::shared_ptr<DeviceSet> deviceSetOf(const ui::DeviceHandles& handles);
/// "sim" opens DeviceSet::simulated(simParams); a path opens DeviceSet::fromConfig(path).
/// validate: parses and constructs the real devices once, returns "" or the error message.
ui::DeviceService deviceService(const SimulatedBackendParams& simParams);

}  // namespace qs::app
