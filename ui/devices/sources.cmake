list(APPEND QS_UI_SOURCES
  devices/CameraImageWidget.cpp
  devices/DeviceChooserDialog.cpp
  devices/DevicePanel.cpp
  devices/ProfilePlotWidget.cpp
  devices/StageControlsWidget.cpp
)
