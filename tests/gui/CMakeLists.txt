# GUI tests: Qt Test binaries run under Xvfb (Debian's VTK needs an X server).
if(NOT TARGET facetransfer_gui)
  return()
endif()
find_package(Qt5 REQUIRED COMPONENTS Test)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel FiltersCore FiltersSources
  RenderingCore RenderingOpenGL2 InteractionStyle RenderingFreeType RenderingAnnotation
  GUISupportQt IOImage)
set(CMAKE_AUTOMOC ON)

add_executable(ft_gui_tests gui_test.cpp gui_test_support.h)
target_link_libraries(ft_gui_tests PRIVATE facetransfer_gui Qt5::Test nlohmann_json::nlohmann_json)
target_compile_options(ft_gui_tests PRIVATE -Wall -Wextra)
target_compile_definitions(ft_gui_tests PRIVATE
  FT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" FT_GUI_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  FT_CLI="$<TARGET_FILE:facetransfer>")
# The export tests read their files back with the CLI's `info`.
add_dependencies(ft_gui_tests facetransfer)
vtk_module_autoinit(TARGETS ft_gui_tests MODULES ${VTK_LIBRARIES})

add_executable(ft_gui_screenshot screenshot_driver.cpp)
target_link_libraries(ft_gui_screenshot PRIVATE facetransfer_gui)
target_compile_options(ft_gui_screenshot PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS ft_gui_screenshot MODULES ${VTK_LIBRARIES})

# Not a test: how long the UI thread blocks on a 50k-vertex target (README,
# Desktop app). Run: xvfb-run -a -s "-screen 0 1600x1000x24" bin/ft_gui_responsiveness
add_executable(ft_gui_responsiveness responsiveness.cpp)
target_link_libraries(ft_gui_responsiveness PRIVATE facetransfer_gui nlohmann_json::nlohmann_json)
target_compile_options(ft_gui_responsiveness PRIVATE -Wall -Wextra)
target_compile_definitions(ft_gui_responsiveness PRIVATE FT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
vtk_module_autoinit(TARGETS ft_gui_responsiveness MODULES ${VTK_LIBRARIES})

find_program(XVFB_RUN xvfb-run REQUIRED)
add_test(NAME gui.app COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24" $<TARGET_FILE:ft_gui_tests>)
set_tests_properties(gui.app PROPERTIES LABELS gui TIMEOUT 900)
