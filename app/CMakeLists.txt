# Executables. Only app knows the concrete hardware classes and wires them in.

# qs_app_wiring: device wiring shared by quadscan-cli, the GUI and the tests (simulated backend,
# device configuration files, resource lookup).
if(QS_BUILD_HARDWARE)
  set(QS_WIRING_SOURCES "")
  include(${CMAKE_CURRENT_SOURCE_DIR}/wiring/sources.cmake)
  list(TRANSFORM QS_WIRING_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  add_library(qs_app_wiring STATIC ${QS_WIRING_SOURCES})
  target_include_directories(qs_app_wiring PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(qs_app_wiring PUBLIC qs_core qs_hardware PRIVATE qs_warnings)
  # Some hardware headers (sensor configuration) name OpenCV types; app may see every layer.
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
  target_include_directories(qs_app_wiring SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(qs_app_wiring PRIVATE QS_SOURCE_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources")
endif()
set(QS_CLI_SOURCES "")
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/sources.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cli/sources.cmake)
endif()
list(TRANSFORM QS_CLI_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)

# qs_exchange (exchange engineer): CAD exchange through OpenCASCADE -- STEP export and STEP/IGES
# read-back of NURBS surfaces. OCCT is optional: without it (or with -DQS_WITH_OCCT=OFF) the library
# still builds and its STEP functions throw "built without OpenCASCADE" (IGES is written by core).
option(QS_WITH_OCCT "Use OpenCASCADE for STEP export when it is installed" ON)
set(QS_EXCHANGE_SOURCES "")
include(${CMAKE_CURRENT_SOURCE_DIR}/exchange/sources.cmake)
list(TRANSFORM QS_EXCHANGE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
add_library(qs_exchange STATIC ${QS_EXCHANGE_SOURCES})
target_include_directories(qs_exchange PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qs_exchange PUBLIC qs_core PRIVATE qs_warnings)
if(QS_WITH_OCCT)
  # DataExchange's imported targets reference Visualization/ApplicationFramework ones (TKXCAF -> TKV3d...),
  # so those components must be loaded too, although only TKSTEP/TKIGES and their deps are linked.
  find_package(OpenCASCADE QUIET COMPONENTS FoundationClasses ModelingData ModelingAlgorithms Visualization
                                            ApplicationFramework DataExchange)
endif()
if(QS_WITH_OCCT AND OpenCASCADE_FOUND)
  target_include_directories(qs_exchange SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
  target_link_libraries(qs_exchange PRIVATE TKernel TKMath TKG2d TKG3d TKGeomBase TKBRep TKTopAlgo TKXSBase
                                            TKSTEPBase TKSTEP TKIGES)
  target_compile_definitions(qs_exchange PRIVATE QS_HAVE_OCCT=1)
  message(STATUS "qs_exchange: OpenCASCADE ${OpenCASCADE_VERSION} found, STEP export enabled")
else()
  message(STATUS "qs_exchange: built without OpenCASCADE, STEP export disabled")
endif()

add_executable(quadscan-cli ${QS_CLI_SOURCES})
target_link_libraries(quadscan-cli PRIVATE qs_core qs_exchange qs_warnings)
if(QS_BUILD_HARDWARE)
  target_link_libraries(quadscan-cli PRIVATE qs_hardware qs_app_wiring)
  target_compile_definitions(quadscan-cli PRIVATE QS_HAVE_HARDWARE=1)
endif()

# The workstation GUI: ui/ plus the device wiring (qs_app_wiring: simulated or real devices).
if(QS_BUILD_UI AND TARGET qs_app_wiring)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore RenderingOpenGL2 GUISupportQt)
  set(QS_GUI_SOURCES "")
  include(${CMAKE_CURRENT_SOURCE_DIR}/gui/sources.cmake)
  list(TRANSFORM QS_GUI_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  add_executable(quadscan ${QS_GUI_SOURCES})
  set_target_properties(quadscan PROPERTIES AUTOMOC ON)
  target_link_libraries(quadscan PRIVATE qs_ui qs_app_wiring qs_core qs_hardware qs_warnings ${VTK_LIBRARIES})
  vtk_module_autoinit(TARGETS quadscan MODULES ${VTK_LIBRARIES})
endif()
