find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
qs_add_bench(bench_sensor SOURCES SensorBench.cpp LIBS qs_hardware qs_core ${OpenCV_LIBS})
target_include_directories(bench_sensor SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Not a benchmark (scripts/bench.sh runs bench_*): the profile stages in plain loops, for
# valgrind instruction counts per profile and A/B timings (see ProfileProbe.cpp).
add_executable(sensor_profile_probe ProfileProbe.cpp)
target_link_libraries(sensor_profile_probe PRIVATE qs_hardware qs_core qs_warnings ${OpenCV_LIBS})
target_include_directories(sensor_profile_probe SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
