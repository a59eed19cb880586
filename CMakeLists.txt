cmake_minimum_required(VERSION 3.20)
# C is enabled because Debian's VTK links MPI, whose CMake module wants it.
project(FaceTransfer VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
include(GNUInstallDirs)

option(FACETRANSFER_BUILD_GUI "Build the Qt/VTK desktop app" ON)
option(FACETRANSFER_BUILD_TESTS "Build the tests" ON)
option(FACETRANSFER_SANITIZE "Build with ASan + UBSan" OFF)
option(FACETRANSFER_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; see fuzz/run.sh)" OFF)

if(FACETRANSFER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The one version string: --version, the app's About box and the Debian
# package all show it. The project's version, plus git describe when built
# from git, with describe's hyphens turned into dots: a hyphen in a Debian
# version would start a Debian revision ("0.1.0+gabc1234.dirty", not
# "0.1.0+gabc1234-dirty").
set(FACETRANSFER_VERSION_STRING ${PROJECT_VERSION})
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE FT_GIT_DESCRIBE
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(FT_GIT_DESCRIBE)
    string(REPLACE "-" "." FT_GIT_DESCRIBE "${FT_GIT_DESCRIBE}")
    set(FACETRANSFER_VERSION_STRING "${PROJECT_VERSION}+g${FT_GIT_DESCRIBE}")
  endif()
endif()
# Names the .desktop entry, the AppStream component and the icon. Not reverse
# DNS because the project has no domain yet (appstreamcli warns about that).
set(FACETRANSFER_APP_ID facetransfer)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(CGAL REQUIRED)
find_package(Boost REQUIRED)
find_package(nanoflann REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(lib)
add_subdirectory(tools)
add_subdirectory(app)
add_subdirectory(bench)
if(FACETRANSFER_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(FACETRANSFER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(packaging)
