add_subdirectory(cli)
if(FACETRANSFER_BUILD_GUI)
  add_subdirectory(gui)
endif()
