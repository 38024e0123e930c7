qs_add_bench(bench_mesh SOURCES MeshBench.cpp PclCompare.cpp LIBS qs_core)

# Optional side-by-side with PCL's OrganizedFastMesh (libpcl-dev); never needed by the product.
find_package(PCL QUIET COMPONENTS common surface)
if(PCL_FOUND)
  target_compile_definitions(bench_mesh PRIVATE QS_HAVE_PCL=1)
  target_include_directories(bench_mesh SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(bench_mesh PRIVATE ${PCL_LIBRARIES})
  message(STATUS "bench_mesh: PCL ${PCL_VERSION} found, OrganizedFastMesh comparison enabled")
else()
  message(STATUS "bench_mesh: PCL not found, OrganizedFastMesh comparison skipped")
endif()

# Not a benchmark (scripts/bench.sh runs bench_*): the streaming push in a plain loop, for
# valgrind instruction counts per push (see PushProbe.cpp).
add_executable(mesh_push_probe PushProbe.cpp)
target_link_libraries(mesh_push_probe PRIVATE qs_core qs_warnings)
