# VTK is found once here for the renderer and the app: its imported targets
# and their dependencies (MPI, Qt5::OpenGL) must live in one directory scope.
set(FT_RENDER_VTK_COMPONENTS CommonCore CommonDataModel RenderingCore RenderingOpenGL2
  RenderingFreeType RenderingAnnotation IOImage)
if(FACETRANSFER_BUILD_GUI)
  find_package(VTK REQUIRED COMPONENTS ${FT_RENDER_VTK_COMPONENTS}
    FiltersCore FiltersSources InteractionStyle GUISupportQt)
  find_package(X11 REQUIRED)
else()
  # Without VTK the CLI builds without eval --heatmap.
  find_package(VTK QUIET COMPONENTS ${FT_RENDER_VTK_COMPONENTS})
  find_package(X11 QUIET)
endif()
if(VTK_FOUND AND X11_FOUND)
  # Named modules, not ${VTK_LIBRARIES}: the CLI must not pull in VTK's Qt module.
  set(FT_RENDER_VTK_LIBRARIES)
  foreach(c IN LISTS FT_RENDER_VTK_COMPONENTS)
    list(APPEND FT_RENDER_VTK_LIBRARIES VTK::${c})
  endforeach()
  add_subdirectory(render)
else()
  message(STATUS "VTK or X11 not found: facetransfer eval will have no --heatmap")
endif()
add_subdirectory(cli)
if(FACETRANSFER_BUILD_GUI)
  add_subdirectory(gui)
endif()
