list(APPEND QS_HARDWARE_SOURCES
  stagesim/SimFault.cpp
  stagesim/StageSimDynamics.cpp
  stagesim/StageSimJog.cpp
  stagesim/StageSimRegisters.cpp
  stagesim/StageSimServers.cpp
  stagesim/StageSimulator.cpp
  stagesim/TrapezoidMove.cpp
)
