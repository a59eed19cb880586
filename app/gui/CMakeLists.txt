# The desktop app: a static library with the document, views and panels (so
# the GUI tests link the same code) and a thin executable on top.
find_package(Qt5 REQUIRED COMPONENTS Widgets Svg Test Concurrent)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore FiltersSources
  RenderingCore RenderingOpenGL2 InteractionStyle RenderingFreeType RenderingAnnotation
  GUISupportQt IOImage)

set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

add_library(facetransfer_gui STATIC
  commands.cpp
  export.cpp
  landmark_panel.cpp
  main_window.cpp
  mesh_view.cpp
  project.cpp
  project_file.cpp
  timeline_widget.cpp
  ${CMAKE_SOURCE_DIR}/resources/resources.qrc
)
target_include_directories(facetransfer_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(facetransfer_gui PRIVATE -Wall -Wextra)
target_link_libraries(facetransfer_gui
  PUBLIC facetransfer_core Qt5::Widgets Qt5::Svg Qt5::Concurrent ${VTK_LIBRARIES}
  PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(facetransfer_gui PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(FaceTransfer main.cpp)
target_compile_options(FaceTransfer PRIVATE -Wall -Wextra)
target_link_libraries(FaceTransfer PRIVATE facetransfer_gui)
# Without the autoinit the VTK factories are empty and the app segfaults.
vtk_module_autoinit(TARGETS facetransfer_gui FaceTransfer MODULES ${VTK_LIBRARIES})
