list(APPEND QS_CLI_SOURCES
  cli/main.cpp
  cli/Args.cpp
  cli/ProgressBar.cpp
  cli/MeshCommand.cpp
  cli/MeshOutput.cpp
  cli/GridInput.cpp
  cli/DemoCommand.cpp
  cli/ScanCommand.cpp
  cli/ProcessCommand.cpp
  cli/StageSimCommand.cpp
  cli/FitCommand.cpp
  cli/CurvatureCommand.cpp
  cli/RegisterCommand.cpp
  cli/TransformFile.cpp
  cli/MergeCommand.cpp
)
