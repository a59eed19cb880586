// glTF and GLB bytes through the in-memory readers: the mesh reader, and the
// base reader that also decodes morph targets and weight animations.
#include "facetransfer/gltf_io.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string s = ftfuzz::text(data, size);
  const char* name = size >= 4 && s.compare(0, 4, "glTF") == 0 ? "fuzz.glb" : "fuzz.gltf";
  ftfuzz::expectInputErrorOnly([&] {
    const ft::Mesh m = ft::parseGltfMesh(s, name);
    for (int v : m.polyVerts)
      if (v < 0 || static_cast<size_t>(v) >= m.vertexCount()) __builtin_trap();
  });
  ftfuzz::expectInputErrorOnly([&] {
    const ft::BaseModel b = ft::parseGltfBase(s, name);
    for (const auto& p : b.poses)
      if (p.displacement.size() != b.neutral.vertexCount()) __builtin_trap();
    for (const auto& q : b.sequences)
      for (const auto& w : q.weights)
        if (w.size() != b.poses.size()) __builtin_trap();
  });
  return 0;
}
