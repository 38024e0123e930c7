# GUI tests (label gui): run under Xvfb by scripts/test.sh.
find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore RenderingOpenGL2 GUISupportQt)
qs_add_test(test_ui GUI
  SOURCES UiTestMain.cpp UiTestSupport.cpp PreviewViewTest.cpp CurvatureInspectorTest.cpp GapListWidgetTest.cpp
  LIBS qs_ui qs_core ${VTK_LIBRARIES})
set_target_properties(test_ui PROPERTIES AUTOMOC ON)
vtk_module_autoinit(TARGETS test_ui MODULES ${VTK_LIBRARIES})
if(TARGET qs_app_wiring)
  qs_add_test(test_ui_scan GUI
    SOURCES UiTestMain.cpp GuiScanTest.cpp
    LIBS qs_ui qs_app_wiring qs_core qs_hardware ${VTK_LIBRARIES})
  set_target_properties(test_ui_scan PROPERTIES AUTOMOC ON)
  vtk_module_autoinit(TARGETS test_ui_scan MODULES ${VTK_LIBRARIES})
endif()

# Devices panel and calibration wizard on the simulated devices (owner: guidev).
if(TARGET qs_app_wiring)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Widgets Test)
  qs_add_test(test_ui_devices GUI
    SOURCES UiTestMain.cpp DevicePanelTest.cpp CalibrationWizardTest.cpp
            ${PROJECT_SOURCE_DIR}/app/gui/DeviceWiring.cpp ${PROJECT_SOURCE_DIR}/app/gui/CalibrationWiring.cpp
    LIBS qs_ui qs_app_wiring qs_core qs_hardware Qt5::Test ${VTK_LIBRARIES})
  set_target_properties(test_ui_devices PROPERTIES AUTOMOC ON)
  vtk_module_autoinit(TARGETS test_ui_devices MODULES ${VTK_LIBRARIES})
endif()
# Live-preview performance: band uploads, level of detail, live curvature (owner: guiperf).
qs_add_test(test_ui_preview GUI
  SOURCES UiTestMain.cpp UiTestSupport.cpp PreviewPerfTest.cpp
  LIBS qs_ui qs_core ${VTK_LIBRARIES})
set_target_properties(test_ui_preview PROPERTIES AUTOMOC ON)
vtk_module_autoinit(TARGETS test_ui_preview MODULES ${VTK_LIBRARIES})
# Principal-direction glyphs and cancelling a long fit (owner: guimain).
qs_add_test(test_ui_inspection GUI
  SOURCES UiTestMain.cpp UiTestSupport.cpp CurvatureDirectionsTest.cpp
  LIBS qs_ui qs_core ${VTK_LIBRARIES})
set_target_properties(test_ui_inspection PROPERTIES AUTOMOC ON)
vtk_module_autoinit(TARGETS test_ui_inspection MODULES ${VTK_LIBRARIES})
# Plan editor, rescan, open/save/recover sessions, exports on the simulated devices (owner: guimain).
if(TARGET qs_app_wiring)
  qs_add_test(test_ui_session GUI
    SOURCES UiTestMain.cpp GuiSessionTest.cpp
    LIBS qs_ui qs_app_wiring qs_core qs_hardware ${VTK_LIBRARIES})
  set_target_properties(test_ui_session PROPERTIES AUTOMOC ON)
  vtk_module_autoinit(TARGETS test_ui_session MODULES ${VTK_LIBRARIES})
endif()
# The workstation's unattended demo (quadscan --demo), run as a child process on the test's display.
if(TARGET quadscan)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Gui)
  qs_add_test(test_ui_demo GUI SOURCES GuiDemoTest.cpp LIBS qs_core Qt5::Gui)
  target_compile_definitions(test_ui_demo PRIVATE QS_GUI_PATH="$<TARGET_FILE:quadscan>")
  add_dependencies(test_ui_demo quadscan)
endif()
