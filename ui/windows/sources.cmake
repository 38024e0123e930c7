list(APPEND QS_UI_SOURCES
  windows/MainWindow.cpp
  windows/SessionFileActions.cpp
)
