find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
qs_add_test(test_sensor
  SOURCES
    SceneTest.cpp
    ExtractionTest.cpp
    SimulatedSensorTest.cpp
    CalibrationTest.cpp
    CameraReplayTest.cpp
    SampleObjectsTest.cpp
    ProfileRayCasterTest.cpp
    CalibrationTargetTest.cpp
    BoardTargetTrackerTest.cpp
    CameraCaptureTest.cpp
  LIBS qs_hardware qs_core ${OpenCV_LIBS})
target_include_directories(test_sensor SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The generator of the shipped sample objects (run: qs_generate_sample_objects resources/objects).
add_executable(qs_generate_sample_objects ${PROJECT_SOURCE_DIR}/resources/objects/GenerateSampleObjects.cpp)
target_link_libraries(qs_generate_sample_objects PRIVATE qs_core qs_warnings)
