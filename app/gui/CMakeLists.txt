# The desktop app: a static library with the document, views and panels (so
# the GUI tests link the same code) and a thin executable on top.
find_package(Qt5 REQUIRED COMPONENTS Widgets Svg Test Concurrent)
# VTK comes from app/CMakeLists.txt (one find_package for the app and the renderer).

if(NOT TARGET facetransfer_render)
  message(FATAL_ERROR "The app needs facetransfer_render (app/render): VTK's rendering modules and X11")
endif()

set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

add_library(facetransfer_gui STATIC
  commands.cpp
  data_dir.cpp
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
  PUBLIC facetransfer_core facetransfer_render Qt5::Widgets Qt5::Svg Qt5::Concurrent ${VTK_LIBRARIES}
  PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(facetransfer_gui PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(FaceTransfer main.cpp)
target_compile_options(FaceTransfer PRIVATE -Wall -Wextra)
target_link_libraries(FaceTransfer PRIVATE facetransfer_gui)
# On main.cpp only, so a new git hash rebuilds one file, not the whole GUI.
target_compile_definitions(FaceTransfer PRIVATE FACETRANSFER_VERSION="${FACETRANSFER_VERSION_STRING}"
  FACETRANSFER_APP_ID="${FACETRANSFER_APP_ID}")
# Without the autoinit the VTK factories are empty and the app segfaults.
vtk_module_autoinit(TARGETS facetransfer_gui FaceTransfer MODULES ${VTK_LIBRARIES})

install(TARGETS FaceTransfer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The build tree mirrors the installed layout (bin/ beside share/facetransfer/)
# so data_dir.cpp finds the demo the same way in both.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share)
file(CREATE_LINK ${CMAKE_SOURCE_DIR}/data ${CMAKE_BINARY_DIR}/share/facetransfer SYMBOLIC)
