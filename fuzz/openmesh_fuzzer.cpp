// PLY, OFF and STL go through OpenMesh, which reads only from files: each
// input is written to a file in /dev/shm (memory) and read back. The format
// comes from the first bytes, as a user's file would announce it, so the
// seeds are the plain files; whatever is neither PLY nor OFF is read as STL.
#include "facetransfer/io.h"
#include "fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string head = ftfuzz::text(data, size < 16 ? size : 16);
  const char* ext = head.rfind("ply", 0) == 0 ? "ply" : head.find("OFF") != std::string::npos ? "off" : "stl";
  const std::string path = "/dev/shm/ft-fuzz-" + std::to_string(::getpid()) + "." + ext;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  ftfuzz::expectInputErrorOnly([&] {
    const ft::Mesh m = ft::readMesh(path);
    for (int v : m.polyVerts)
      if (v < 0 || static_cast<size_t>(v) >= m.vertexCount()) __builtin_trap();
  });
  std::remove(path.c_str());
  return 0;
}
