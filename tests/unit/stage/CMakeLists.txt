qs_add_test(test_stage
  SOURCES
    StageCoreTest.cpp
    StageProfileTest.cpp
    ModbusStageTest.cpp
    StageFaultTest.cpp
    StageRtuTest.cpp
    StageJogTest.cpp
  LIBS qs_hardware qs_core util)

# The driver (and a scan session) against an independent Modbus peer written from docs/stage.md
# on raw sockets: no libmodbus and no stage simulator on the server side.
# (The simulated sensor's header brings OpenCV's.)
find_package(OpenCV 4 REQUIRED COMPONENTS core)
qs_add_test(test_stage_peer
  SOURCES
    IndependentPeerTest.cpp
  LIBS qs_hardware qs_core util ${OpenCV_LIBS})
target_include_directories(test_stage_peer SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(TARGET quadscan-cli)  # quadscan-cli scan --devices DEVICES.json against the peer
  add_dependencies(test_stage_peer quadscan-cli)
  target_compile_definitions(test_stage_peer PRIVATE QS_CLI_PATH="$<TARGET_FILE:quadscan-cli>")
endif()
