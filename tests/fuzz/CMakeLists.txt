# libFuzzer targets for the readers of core/io (configured only with -DQS_BUILD_FUZZ=ON, needs
# clang). The io sources are compiled here once more into qs_io_fuzz with coverage and sanitizer
# instrumentation, so the fuzz build neither instruments nor depends on the rest of qs_core.
# scripts/fuzz.sh configures build-fuzz and runs every target for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "QS_BUILD_FUZZ needs clang (CC=clang CXX=clang++), got ${CMAKE_CXX_COMPILER_ID}")
endif()

set(QS_CORE_SOURCES "")
include(${PROJECT_SOURCE_DIR}/core/io/sources.cmake)
# QuadGrid.cpp advises huge pages for its buffers (common/MemoryAdvice.cpp); the mesh writers ask
# FaceOrientation.cpp for the winding.
set(_qs_io_sources ${QS_CORE_SOURCES} mesh/QuadGrid.cpp mesh/FaceOrientation.cpp common/MemoryAdvice.cpp)
list(TRANSFORM _qs_io_sources PREPEND ${PROJECT_SOURCE_DIR}/core/)
set(_qs_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# qs_warnings carries the GCC-only -Wshadow=local.
add_compile_options(-Wno-unknown-warning-option)

add_library(qs_io_fuzz STATIC ${_qs_io_sources})
target_include_directories(qs_io_fuzz PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qs_io_fuzz PUBLIC Eigen3::Eigen PRIVATE qs_warnings)
target_compile_options(qs_io_fuzz PRIVATE -fsanitize=fuzzer-no-link ${_qs_san})

set(QS_FUZZ_TARGETS fuzz_raw_scan_ply fuzz_range_grid_ply fuzz_pcd fuzz_qscan fuzz_mesh_ply fuzz_any_input)
foreach(t IN LISTS QS_FUZZ_TARGETS)
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE qs_io_fuzz qs_warnings)
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer ${_qs_san})
  target_link_options(${t} PRIVATE -fsanitize=fuzzer ${_qs_san})
endforeach()

# Seed generator (a plain program, same sanitizers): one small file per format/encoding.
add_executable(qs_fuzz_seeds MakeSeeds.cpp)
target_link_libraries(qs_fuzz_seeds PRIVATE qs_io_fuzz qs_warnings)
target_compile_options(qs_fuzz_seeds PRIVATE ${_qs_san})
target_link_options(qs_fuzz_seeds PRIVATE -fsanitize=fuzzer-no-link ${_qs_san})
add_custom_target(qs_fuzz DEPENDS ${QS_FUZZ_TARGETS} qs_fuzz_seeds)
