find_package(GTest REQUIRED)
include(GoogleTest)

# Real data files copied from ../shared/data (see tests/data/SOURCES.md).
set(QS_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# qs_add_test(<name> SOURCES ... [LIBS ...] [GUI])
# One GoogleTest executable per topic; every TEST becomes a ctest entry.
function(qs_add_test name)
  cmake_parse_arguments(ARG "GUI" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main qs_warnings)
  target_compile_definitions(${name} PRIVATE QS_TEST_DATA_DIR="${QS_TEST_DATA_DIR}"
                                             QS_RESOURCES_DIR="${PROJECT_SOURCE_DIR}/resources"
                                             QS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set(_props "")
  if(ARG_GUI)
    set(_props LABELS gui)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 ${_props})
endfunction()

# The layering rule is also a ctest entry, so a violation shows in the test report.
add_test(NAME layering.core_has_no_gui_or_device_headers
         COMMAND ${CMAKE_COMMAND} -DQS_SOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayering.cmake)

foreach(topic common io mesh sim nurbs analysis stage sensor preprocess registration merge exchange report session app ui)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${topic}/CMakeLists.txt)
    add_subdirectory(unit/${topic})
  endif()
endforeach()
