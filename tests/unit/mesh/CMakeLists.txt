qs_add_test(test_mesh
  SOURCES
    QuadGridTest.cpp
    QuadMesherTest.cpp
    GapTest.cpp
    SmoothingTest.cpp
    TriangulationTest.cpp
    RealDataTest.cpp
    MesherEquivalenceTest.cpp
  LIBS qs_core)
