#include "app/gui/DeviceWiring.h"

#include "app/gui/CalibrationWiring.h"
#include "app/wiring/DeviceConfig.h"
#include "core/common/Error.h"
#include "ui/devices/DevicePanel.h"
#include "ui/windows/MainWindow.h"

#include <exception>

namespace qs::app {

ui::DeviceHandles deviceHandles(const std::shared_ptr<DeviceSet>& set) {
    ui::DeviceHandles h;
    if (!set) return h;
    const SessionDevices d = set->devices();
    h.stage = d.stage;
    h.sensors = d.sensors;
    h.description = QString::fromStdString(set->description());
    h.simulated = set->isSimulated();
    h.owner = set;
    return h;
}

std::shared_ptr<DeviceSet> deviceSetOf(const ui::DeviceHandles& handles) {
    // Only deviceHandles() fills `owner`, always with a DeviceSet.
    return std::static_pointer_cast<DeviceSet>(handles.owner);
}

ui::DeviceService deviceService(const SimulatedBackendParams& simParams) {
    ui::DeviceService s;
    s.open = [simParams](const QString& choice) {
        if (choice == ui::simulatedChoice()) return deviceHandles(DeviceSet::simulated(simParams));
        return deviceHandles(DeviceSet::fromConfig(choice.toStdString()));
    };
    s.validate = [](const QString& path) -> QString {
        try {
            RealDevices devices(path.toStdString());
        } catch (const std::exception& e) {
            return QString::fromStdString(e.what());
        }
        return QString();
    };
    return s;
}

DeviceSet* CurrentDevices::operator->() const {
    if (!*m_set) throw DeviceError("no devices connected: use Devices > Connect");
    return m_set->get();
}

void wireDevices(ui::MainWindow& window, const CurrentDevices& devices) {
    ui::DevicePanel* panel = window.devicePanel();
    const std::shared_ptr<DeviceSet> initial = devices.get();
    panel->setService(deviceService(initial ? initial->simulatedParams() : SimulatedBackendParams{}));
    panel->setCalibrationServiceFactory([devices] { return calibrationService(devices.get()); });
    if (initial) {
        panel->setChoice(initial->isSimulated() ? ui::simulatedChoice() : QString());
        panel->setDevices(deviceHandles(initial));
    }
    QObject::connect(panel, &ui::DevicePanel::devicesChanged, panel, [panel, devices] { devices.set(deviceSetOf(panel->devices())); });
}

}  // namespace qs::app
