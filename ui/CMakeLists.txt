# qs_ui: Qt widgets, VTK adapters and view models. Sees devices only through core interfaces.
find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets Test Concurrent)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonColor CommonExecutionModel
  FiltersSources FiltersCore FiltersGeneral RenderingCore RenderingOpenGL2 RenderingAnnotation
  RenderingFreeType InteractionStyle InteractionWidgets GUISupportQt IOImage)

set(QS_UI_SOURCES "")
foreach(topic common models views widgets devices calibration dialogs windows)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${topic}/sources.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${topic}/sources.cmake)
  endif()
endforeach()
list(TRANSFORM QS_UI_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)

add_library(qs_ui STATIC ${QS_UI_SOURCES})
set_target_properties(qs_ui PROPERTIES AUTOMOC ON)
target_include_directories(qs_ui PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(qs_ui PUBLIC qs_core Qt5::Widgets Qt5::Concurrent PRIVATE qs_warnings ${VTK_LIBRARIES})
# Without autoinit, VTK factory classes (vtkRenderWindow::New) crash.
vtk_module_autoinit(TARGETS qs_ui MODULES ${VTK_LIBRARIES})
