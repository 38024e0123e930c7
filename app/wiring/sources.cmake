list(APPEND QS_WIRING_SOURCES
  wiring/Resources.cpp
  wiring/SimulatedBackend.cpp
  wiring/DeviceConfig.cpp
  wiring/DeviceSet.cpp
)
