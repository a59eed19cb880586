add_executable(facetransfer_bench bench.cpp)
target_link_libraries(facetransfer_bench PRIVATE facetransfer_core)
target_compile_options(facetransfer_bench PRIVATE -Wall -Wextra)
