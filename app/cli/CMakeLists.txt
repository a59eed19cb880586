add_executable(facetransfer main.cpp)
target_link_libraries(facetransfer PRIVATE facetransfer_core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(facetransfer PRIVATE -Wall -Wextra)
target_compile_definitions(facetransfer PRIVATE FACETRANSFER_VERSION="${FACETRANSFER_VERSION_STRING}")
