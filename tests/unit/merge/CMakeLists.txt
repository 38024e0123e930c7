# Merging registered grid meshes (core/mesh/MeshMerge.h), the triangle-mesh writers and `quadscan-cli merge`.
qs_add_test(test_merge
  SOURCES
    MeshMergeTest.cpp
    TriangleMeshWritersTest.cpp
    MergeCliTest.cpp
  LIBS qs_core)
add_dependencies(test_merge quadscan-cli)
target_compile_definitions(test_merge PRIVATE QS_CLI_PATH="$<TARGET_FILE:quadscan-cli>")
