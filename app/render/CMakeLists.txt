# Error heatmaps drawn with VTK: offscreen PNGs for `facetransfer eval
# --heatmap`, and the colours and colour bar of the app's heatmap view.
# VTK but no Qt, so the command-line tool stays free of Qt.
add_library(facetransfer_render STATIC heatmap.cpp)
target_include_directories(facetransfer_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(facetransfer_render PRIVATE -Wall -Wextra)
# X11 only to ask for a display before VTK would abort for want of one.
target_link_libraries(facetransfer_render PUBLIC facetransfer_core ${FT_RENDER_VTK_LIBRARIES} PRIVATE X11::X11)
set_target_properties(facetransfer_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Without the autoinit the VTK factories are empty and the first render segfaults.
vtk_module_autoinit(TARGETS facetransfer_render MODULES ${FT_RENDER_VTK_LIBRARIES})
