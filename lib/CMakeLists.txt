# The core: no Qt, no VTK. CGAL is confined to regions_exact.cpp.
add_library(facetransfer_core STATIC
  src/atomic_file.cpp
  src/base_model.cpp
  src/cluster_transfer.cpp
  src/eval.cpp
  src/gltf_io.cpp
  src/json_guard.cpp
  src/landmarks.cpp
  src/livelink.cpp
  src/matching.cpp
  src/mesh.cpp
  src/mesh_io.cpp
  src/normalize.cpp
  src/obj_io.cpp
  src/obj_sequence.cpp
  src/opening_sides.cpp
  src/closed_openings.cpp
  src/min_cut.cpp
  src/parallel.cpp
  src/point_cache.cpp
  src/progress.cpp
  src/regions.cpp
  src/regions_fmm.cpp
  src/registration.cpp
  src/pieces.cpp
  src/registration_transfer.cpp
  src/eyelid_closure.cpp
  src/sequence.cpp
  src/surface_index.cpp
  src/shape_aware.cpp
  src/smoothing.cpp
  src/timeline.cpp
  src/transfer.cpp
  src/vertex_transfer.cpp
)
target_include_directories(facetransfer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(facetransfer_core PRIVATE -Wall -Wextra)
# OpenMesh's own headers trip this GCC warning when its readers are
# instantiated (clang, which builds the sanitized tests, has no such option).
set_source_files_properties(src/mesh_io.cpp PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
# Boost's max-flow the same, in the one file that uses it.
set_source_files_properties(src/min_cut.cpp PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
target_include_directories(facetransfer_core PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(facetransfer_core
  PUBLIC Eigen3::Eigen Threads::Threads ${CHOLMOD_LIBRARY}
  PRIVATE Boost::headers OpenMeshCore nanoflann::nanoflann TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
# CGAL only where it is used: it brings -frounding-math and ~12 s compiles.
add_library(facetransfer_cgal OBJECT src/regions_exact.cpp)
target_include_directories(facetransfer_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(facetransfer_cgal PRIVATE CGAL::CGAL OpenMeshCore Eigen3::Eigen)
set_target_properties(facetransfer_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_sources(facetransfer_core PRIVATE $<TARGET_OBJECTS:facetransfer_cgal>)
target_link_libraries(facetransfer_core PRIVATE CGAL::CGAL)
set_target_properties(facetransfer_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
