// OBJ: the full reader and the positions-only fast path used for shape files
// must agree on which files are valid and on the vertices.
#include "facetransfer/io.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string s = ftfuzz::text(data, size);
  ftfuzz::expectInputErrorOnly([&] {
    const ft::Mesh m = ft::parseObj(s, "fuzz.obj");
    for (int v : m.polyVerts)
      if (v < 0 || static_cast<size_t>(v) >= m.vertexCount()) __builtin_trap();
    for (size_t k = 0; k < m.polyUV.size(); ++k)
      if (m.polyUV[k] >= static_cast<int>(m.uvs.size())) __builtin_trap();
    for (size_t k = 0; k < m.polyNormal.size(); ++k)
      if (m.polyNormal[k] >= static_cast<int>(m.normals.size())) __builtin_trap();
    const ft::Points p = ft::parseObjPositions(s, "fuzz.obj");
    if (p.size() != m.vertexCount()) __builtin_trap();
    // What the pipeline does first with every mesh.
    const ft::Triangulation t = ft::triangulate(m);
    (void)ft::connectedComponents(ft::vertexAdjacency(m.vertexCount(), t.tris));
  });
  return 0;
}
