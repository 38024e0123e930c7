list(APPEND QS_CORE_SOURCES
  io/Crc32.cpp
  io/FileBytes.cpp
  io/InputLoader.cpp
  io/Lzf.cpp
  io/MeshObj.cpp
  io/MeshPly.cpp
  io/MeshStl.cpp
  io/Pcd.cpp
  io/PlyBodyReader.cpp
  io/PlyHeader.cpp
  io/QscanReader.cpp
  io/QscanWriter.cpp
  io/RangeGridPly.cpp
  io/RawScanPly.cpp
  io/TextCursor.cpp
  io/TriangleMeshWriters.cpp
)
