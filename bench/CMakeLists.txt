add_executable(facetransfer_bench bench.cpp)
target_link_libraries(facetransfer_bench PRIVATE facetransfer_core)
target_compile_options(facetransfer_bench PRIVATE -Wall -Wextra)

# Harder variants of the ICT cases, shared by the accuracy tool and the ICT tests.
add_library(ft_coarsen STATIC coarsen.cpp)
target_include_directories(ft_coarsen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ft_coarsen PUBLIC facetransfer_core PRIVATE OpenMeshCore OpenMeshTools)
target_compile_options(ft_coarsen PRIVATE -Wall -Wextra)
# OpenMesh's own headers trip this warning when its decimater is instantiated.
set_source_files_properties(coarsen.cpp PROPERTIES COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")

add_executable(facetransfer_accuracy accuracy.cpp)
target_link_libraries(facetransfer_accuracy PRIVATE facetransfer_core ft_coarsen)
target_compile_options(facetransfer_accuracy PRIVATE -Wall -Wextra)
target_compile_definitions(facetransfer_accuracy PRIVATE FT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
