# Scene of analytic shapes and triangle meshes for the simulated sensor (pure geometry).
list(APPEND QS_CORE_SOURCES
  scene/Bvh.cpp
  scene/ProfileRayCaster.cpp
  scene/ProfileVisibility.cpp
  scene/Scene.cpp
  scene/Shapes.cpp
  scene/TriangleMesh.cpp
  scene/TriangleMeshIo.cpp
)
