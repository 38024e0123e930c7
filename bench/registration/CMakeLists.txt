qs_add_bench(bench_registration SOURCES RegistrationBench.cpp PclIcp.cpp LIBS qs_core)

# Optional side-by-side with PCL's point-to-plane ICP (libpcl-dev); never needed by the product.
find_package(PCL QUIET COMPONENTS common kdtree search registration)
if(PCL_FOUND)
  target_compile_definitions(bench_registration PRIVATE QS_HAVE_PCL=1)
  target_include_directories(bench_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(bench_registration PRIVATE ${PCL_LIBRARIES})
  message(STATUS "bench_registration: PCL ${PCL_VERSION} found, point-to-plane ICP comparison enabled")
else()
  message(STATUS "bench_registration: PCL not found, ICP comparison skipped")
endif()
if(PCL_FOUND)
  # GCC 12 reports -Warray-bounds inside Eigen's SSE loads instantiated by PCL's headers (not our code).
  set_source_files_properties(PclIcp.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
endif()
