// tinygltf's implementation, compiled with the fuzzers' instrumentation
// instead of linking Debian's prebuilt libtinygltf.so. Images are never
// decoded (gltf_io.cpp installs a loader that skips them), so stb is not
// needed: fuzz/CMakeLists.txt defines TINYGLTF_NO_STB_IMAGE(_WRITE).
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
