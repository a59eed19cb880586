find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary for the core; each lib/ step has its own *_test.cpp file.
file(GLOB FT_LIB_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*_test.cpp)
# The app's project parser is plain C++ (no Qt), so core-only builds test it too.
add_executable(ft_tests ${FT_LIB_TESTS} lib/test_support.cpp ${CMAKE_SOURCE_DIR}/app/gui/project_file.cpp)
target_link_libraries(ft_tests PRIVATE facetransfer_core ft_coarsen GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(ft_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/lib ${CMAKE_SOURCE_DIR}/lib/src
  ${CMAKE_SOURCE_DIR}/app/gui)
target_compile_options(ft_tests PRIVATE -Wall -Wextra)
target_compile_definitions(ft_tests PRIVATE
  FT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FT_BINARY_DIR="${CMAKE_BINARY_DIR}")
gtest_discover_tests(ft_tests DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES TIMEOUT 600)

# The command-line contract, run against the built tool and the demo data.
add_test(NAME cli_contract
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:facetransfer> ${CMAKE_SOURCE_DIR})
# The longest test (125 s under ASan): a fresh clone has no timings for ctest
# to order by, so the cost says to start it first, beside the others.
set_tests_properties(cli_contract PROPERTIES TIMEOUT 300 COST 1000)

# data/demo is what tools/make_demo writes, byte for byte.
add_test(NAME demo_data_reproducible
  COMMAND ${CMAKE_SOURCE_DIR}/tools/make_demo/check_reproducible.sh $<TARGET_FILE:make_demo> ${CMAKE_SOURCE_DIR})

# Interchange checked by the real reader: the Khronos glTF-Validator (npm).
add_test(NAME gltf_validator
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interop/gltf_validator_test.sh $<TARGET_FILE:facetransfer>
          ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/interop)
set_tests_properties(gltf_validator PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS interop)
# Blender (headless) imports our glb, OBJ frames and point caches. test.sh
# installs Blender (install-deps.sh --test-tools); without it these tests skip.
foreach(check gltf obj_seq point_cache)
  add_test(NAME blender_${check}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/interop/blender_test.sh $<TARGET_FILE:facetransfer>
            ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/interop ${check})
  set_tests_properties(blender_${check} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS interop)
endforeach()
if(TARGET facetransfer_render)
  add_subdirectory(render)
endif()
add_subdirectory(gui)
