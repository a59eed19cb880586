# eval --heatmap end to end: VTK renders through GLX, so under Xvfb like the
# GUI tests. The PNGs are read back with VTK's PNG reader (ft_png_stats).
find_program(XVFB_RUN xvfb-run REQUIRED)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOImage)
add_executable(ft_png_stats png_stats.cpp)
target_link_libraries(ft_png_stats PRIVATE VTK::IOImage VTK::CommonDataModel)
target_compile_options(ft_png_stats PRIVATE -Wall -Wextra)
add_test(NAME render.eval_heatmap
  COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x800x24"
          ${CMAKE_CURRENT_SOURCE_DIR}/heatmap_test.sh $<TARGET_FILE:facetransfer> $<TARGET_FILE:ft_png_stats>
          ${CMAKE_SOURCE_DIR})
set_tests_properties(render.eval_heatmap PROPERTIES LABELS gui TIMEOUT 600)
if(FACETRANSFER_SANITIZE)
  # The GL dispatch library (libglvnd's libOpenGL) keeps ~240 bytes it never
  # frees at exit; LeakSanitizer would fail every render on that. Memory
  # errors and UB are still caught here, and leak checks stay on elsewhere.
  set_property(TEST render.eval_heatmap APPEND PROPERTY ENVIRONMENT
    "ASAN_OPTIONS=detect_leaks=0:detect_stack_use_after_return=1:strict_string_checks=1")
endif()
