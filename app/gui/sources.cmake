list(APPEND QS_GUI_SOURCES
  gui/main.cpp
  gui/DemoRunner.cpp
  gui/DeviceWiring.cpp
  gui/CalibrationWiring.cpp
)
