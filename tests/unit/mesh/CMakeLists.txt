qs_add_test(test_mesh
  SOURCES
    QuadGridTest.cpp
    QuadMesherTest.cpp
    GapTest.cpp
    SmoothingTest.cpp
    TriangulationTest.cpp
    FaceOrientationTest.cpp
    RealDataTest.cpp
    MesherEquivalenceTest.cpp
    ProjectionKernelsTest.cpp
  LIBS qs_core)

# Own binary: replaces the global operator new with a counting one.
qs_add_test(test_mesh_alloc
  SOURCES
    StreamingAllocationTest.cpp
  LIBS qs_core)
