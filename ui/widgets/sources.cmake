list(APPEND QS_UI_SOURCES
  widgets/GapListWidget.cpp
  widgets/HistogramWidget.cpp
  widgets/ProgressPanel.cpp
  widgets/ScanControls.cpp
  widgets/TaskProgressDialog.cpp
)
