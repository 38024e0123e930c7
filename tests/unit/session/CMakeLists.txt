qs_add_test(test_session SOURCES ScanPlanTest.cpp PositionInterpolationTest.cpp ScanlinePoolTest.cpp JournalBatchTest.cpp GridPrefaultTest.cpp LIBS qs_core)
if(TARGET qs_app_wiring)
  qs_add_test(test_scan_session SOURCES ScanSessionTest.cpp LIBS qs_app_wiring)
endif()
