list(APPEND QS_CORE_SOURCES
  mesh/QuadGrid.cpp
  mesh/ColumnLayout.cpp
  mesh/GapTracker.cpp
  mesh/QuadMesher.cpp
  mesh/ProjectionKernels.cpp
  mesh/GapClosing.cpp
  mesh/LaplacianSmoothing.cpp
  mesh/FaceOrientation.cpp
  mesh/GridTriangulation.cpp
  mesh/MeshPass.cpp
  mesh/MeshBoundary.cpp
  mesh/TriangleHashGrid.cpp
  mesh/MeshMerge.cpp
)
