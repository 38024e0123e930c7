list(APPEND QS_UI_SOURCES
  calibration/CalibrationStepPage.cpp
  calibration/CalibrationWizard.cpp
)
