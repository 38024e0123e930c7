list(APPEND QS_CORE_SOURCES
  session/JournalProcessing.cpp
  session/GridPrefault.cpp
  session/PositionInterpolation.cpp
  session/ScanPlan.cpp
  session/ScanlinePool.cpp
  session/ScanSession.cpp
  session/SessionController.cpp
  session/SessionPipeline.cpp
  session/SessionResults.cpp
)
