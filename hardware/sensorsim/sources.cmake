# Simulated line-laser sensor (ray casting + stripe image rendering).
list(APPEND QS_HARDWARE_SOURCES
  sensorsim/CalibrationTargetPoses.cpp
  sensorsim/CalibrationTargetRenderer.cpp
  sensorsim/CalibrationTargetTruth.cpp
  sensorsim/LaserFanCaster.cpp
  sensorsim/SimSensorConfig.cpp
  sensorsim/SimulatedLineSensor.cpp
  sensorsim/StripeRenderer.cpp
)
