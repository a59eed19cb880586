# Developer tools. make_demo writes the synthetic demo head in data/demo (see its README).
add_executable(make_demo
  make_demo/make_demo.cpp
  make_demo/face_model.cpp
  make_demo/meshing.cpp)
target_link_libraries(make_demo PRIVATE Eigen3::Eigen)
target_compile_features(make_demo PRIVATE cxx_std_17)
# The committed data must come out byte for byte the same: no fused multiply-add
# contraction (GCC contracts by default where the CPU has FMA).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(make_demo PRIVATE -ffp-contract=off)
endif()
