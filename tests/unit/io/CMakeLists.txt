qs_add_test(test_io
  SOURCES
    Crc32LzfTest.cpp
    RawScanPlyTest.cpp
    RangeGridPlyTest.cpp
    PcdTest.cpp
    QscanTest.cpp
    MeshFormatsTest.cpp
    MeshFileWriterTest.cpp
    InputLoaderTest.cpp
    RobustnessTest.cpp
    ForeignInputsTest.cpp
  LIBS qs_core)
