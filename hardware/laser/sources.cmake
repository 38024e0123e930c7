# Laser-line extraction, triangulation and calibration (OpenCV).
list(APPEND QS_HARDWARE_SOURCES
  laser/CameraIntrinsics.cpp
  laser/LineExtractor.cpp
  laser/SensorCalibration.cpp
  laser/Triangulator.cpp
)
list(APPEND QS_HARDWARE_SOURCES
  laser/CameraCalibration.cpp
  laser/LaserPlaneFit.cpp
  laser/StageCalibration.cpp
)
list(APPEND QS_HARDWARE_SOURCES
  laser/CalibrationProcedure.cpp
)
list(APPEND QS_HARDWARE_SOURCES
  laser/BoardTargetTracker.cpp
)
