list(APPEND QS_UI_SOURCES
  dialogs/PlanEditorDialog.cpp
  dialogs/PlanGeneratorDialog.cpp
)
