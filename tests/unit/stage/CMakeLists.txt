qs_add_test(test_stage
  SOURCES
    StageCoreTest.cpp
    StageProfileTest.cpp
    ModbusStageTest.cpp
    StageFaultTest.cpp
    StageRtuTest.cpp
    StageJogTest.cpp
  LIBS qs_hardware qs_core util)
