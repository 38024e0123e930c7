list(APPEND QS_UI_SOURCES
  common/CameraFit.cpp
  common/GridNormals.cpp
  common/GridPolyData.cpp
  common/CurvatureColorScale.cpp
  common/PreviewColors.cpp
  common/SessionObserverAdapter.cpp
)
