# libFuzzer targets, one per importer; fuzz/run.sh builds and runs them.
# Clang only: it brings libFuzzer. The core's sources are compiled once more
# here with coverage instrumentation and ASan + UBSan, and so is tinygltf's
# implementation (Debian's libtinygltf.so is not instrumented, so the fuzzer
# could neither see its branches nor catch its out-of-bounds reads).
# OpenMesh stays the system library: its readers run uninstrumented, but
# their crashes, leaks and allocations are still caught.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FACETRANSFER_BUILD_FUZZERS=ON needs clang: configure with "
                      "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
endif()

set(FT_FUZZ_SANITIZE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)

get_target_property(ft_core_sources facetransfer_core SOURCES)
get_target_property(ft_cgal_sources facetransfer_cgal SOURCES)
set(ft_fuzz_core_sources)
foreach(src IN LISTS ft_core_sources ft_cgal_sources)
  if(NOT src MATCHES "^\\$<")  # the CGAL object library's generator expression
    list(APPEND ft_fuzz_core_sources ${CMAKE_SOURCE_DIR}/lib/${src})
  endif()
endforeach()
list(REMOVE_DUPLICATES ft_fuzz_core_sources)

add_library(ft_fuzz_core STATIC ${ft_fuzz_core_sources} tinygltf_impl.cpp
            ${CMAKE_SOURCE_DIR}/app/gui/project_file.cpp)
target_include_directories(ft_fuzz_core PUBLIC ${CMAKE_SOURCE_DIR}/lib/include ${CMAKE_SOURCE_DIR}/app/gui)
target_compile_options(ft_fuzz_core PRIVATE -Wall -Wextra PUBLIC ${FT_FUZZ_SANITIZE})
get_target_property(ft_tinygltf_include TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(ft_fuzz_core SYSTEM PRIVATE ${ft_tinygltf_include} ${CHOLMOD_INCLUDE_DIR})
# In every file that sees tiny_gltf.h, or TinyGLTF's inline constructor
# would still refer to the stb image functions.
target_compile_definitions(ft_fuzz_core PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
target_link_libraries(ft_fuzz_core
  PUBLIC Eigen3::Eigen Threads::Threads ${CHOLMOD_LIBRARY}
  PRIVATE OpenMeshCore nanoflann::nanoflann nlohmann_json::nlohmann_json CGAL::CGAL)

add_custom_target(fuzzers)

# ft_fuzzer(NAME SOURCE SEEDS <globs relative to the repository>): one
# target, fuzz_NAME, and the list of its seed files for run.sh. A new
# importer's fuzzer is one more line at the end of this file.
function(ft_fuzzer name source)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "SEEDS")
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE ft_fuzz_core)
  target_compile_options(fuzz_${name} PRIVATE -Wall -Wextra)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(fuzzers fuzz_${name})
  set(seeds)
  foreach(g IN LISTS arg_SEEDS)
    file(GLOB found CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${g})
    list(APPEND seeds ${found})
  endforeach()
  list(JOIN seeds "\n" seed_text)
  file(WRITE ${CMAKE_BINARY_DIR}/fuzz-seeds/${name}.txt "${seed_text}\n")
endfunction()

ft_fuzzer(obj obj_fuzzer.cpp SEEDS fuzz/seeds/*.obj tests/data/bad/*.obj data/demo/target_coarse/neutral.obj)
ft_fuzzer(openmesh openmesh_fuzzer.cpp SEEDS fuzz/seeds/*.ply fuzz/seeds/*.off fuzz/seeds/*.stl
          tests/data/bad/*.ply tests/data/bad/*.off tests/data/bad/*.stl)
ft_fuzzer(gltf gltf_fuzzer.cpp SEEDS fuzz/seeds/*.gltf fuzz/seeds/*.glb tests/data/bad/*.gltf tests/data/bad/*.glb)
ft_fuzzer(landmarks landmarks_fuzzer.cpp SEEDS data/demo/*/landmarks.json tests/data/bad/landmarks_*.json)
ft_fuzzer(timeline timeline_fuzzer.cpp SEEDS data/demo-timeline.json tests/data/bad/timeline_*.json)
ft_fuzzer(project project_fuzzer.cpp SEEDS data/demo.ftproj tests/data/bad/*.ftproj)
ft_fuzzer(livelink livelink_fuzzer.cpp SEEDS tests/data/livelink_take.csv tests/data/bad/*.csv)
