list(APPEND QS_UI_SOURCES
  models/CurvatureModel.cpp
  models/Exports.cpp
  models/SessionController.cpp
  models/SessionDirectory.cpp
)
