qs_add_test(test_analysis
  SOURCES
    CurvatureTest.cpp
    CurvatureEquivalenceTest.cpp
    MeshCurvatureTest.cpp
    CancelTest.cpp
    SurfaceProjectorTest.cpp
    SegmentationTest.cpp
    SimulatedScanTest.cpp
    RealDataTest.cpp
  LIBS qs_core)
