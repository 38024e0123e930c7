#pragma once
/// \file DeviceService.h
/// How the device panel gets its devices without knowing concrete hardware classes: the app
/// passes std::functions that open a device choice and validate a DEVICES.json. The panel calls
/// them on a worker thread, never on the GUI thread.

#include "core/device/LineSensor.h"
#include "core/device/MotionStage.h"

#include <QString>

#include <functional>
#include <memory>
#include <vector>

namespace qs::ui {

/// An opened device set, seen through core interfaces.
struct DeviceHandles {
    std::shared_ptr<MotionStage> stage;
    std::vector<std::shared_ptr<LineSensor>> sensors;
    /// Shown in the panel ("simulated devices: sphere ...").
    QString description;
    bool simulated = false;
    /// Keeps the concrete device set alive (the app's DeviceSet); released on a worker.
    std::shared_ptr<void> owner;

    bool empty() const noexcept { return !stage && sensors.empty(); }
};

/// The choice "sim" means the simulated devices; anything else is a DEVICES.json path.
inline const QString& simulatedChoice() {
    static const QString s = QStringLiteral("sim");
    return s;
}

struct DeviceService {
    /// Opens a choice. Throws qs::Error with the reason (FormatError names file, key, reason).
    std::function<DeviceHandles(const QString& choice)> open;
    /// Checks a DEVICES.json without keeping anything open; returns "" when valid, else the
    /// error message. Empty function: no validation offered.
    std::function<QString(const QString& path)> validate;
};

}  // namespace qs::ui
