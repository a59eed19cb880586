add_executable(facetransfer_bench bench.cpp)
target_link_libraries(facetransfer_bench PRIVATE facetransfer_core)
target_compile_options(facetransfer_bench PRIVATE -Wall -Wextra)

add_executable(facetransfer_accuracy accuracy.cpp)
target_link_libraries(facetransfer_accuracy PRIVATE facetransfer_core)
target_compile_options(facetransfer_accuracy PRIVATE -Wall -Wextra)
target_compile_definitions(facetransfer_accuracy PRIVATE FT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
