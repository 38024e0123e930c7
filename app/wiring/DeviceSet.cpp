#include "app/wiring/DeviceSet.h"

#include "app/wiring/DeviceConfig.h"

namespace qs::app {

std::shared_ptr<DeviceSet> DeviceSet::simulated(const SimulatedBackendParams& params) {
    std::shared_ptr<DeviceSet> d(new DeviceSet());
    d->m_sim = std::make_unique<SimulatedBackend>(params);
    d->m_simParams = params;
    d->m_description = "simulated devices: " + d->m_sim->objectDescription();
    return d;
}

std::shared_ptr<DeviceSet> DeviceSet::fromConfig(const std::string& devicesJson) {
    std::shared_ptr<DeviceSet> d(new DeviceSet());
    d->m_real = std::make_unique<RealDevices>(devicesJson);
    d->m_description = "devices " + devicesJson + ": " + d->m_real->describe();
    return d;
}

DeviceSet::~DeviceSet() = default;

SessionDevices DeviceSet::devices() const { return m_sim ? m_sim->devices() : m_real->devices(); }

ScanPlan DeviceSet::defaultPlan() const {
    if (m_sim) return m_sim->defaultPlan();
    PlanGeneratorParams g;
    g.sensors.clear();
    for (std::size_t k = 0; k < m_real->devices().sensors.size(); ++k) g.sensors.push_back(int(k));
    ScanPlan plan = generateScanPlan(g);
    plan.name = "default plan";
    return plan;
}

std::string DeviceSet::description() const { return m_description; }
std::string DeviceSet::objectDescription() const { return m_sim ? m_sim->objectDescription() : m_description; }

}  // namespace qs::app
