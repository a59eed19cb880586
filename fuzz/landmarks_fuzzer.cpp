// Landmark JSON against a small fixed mesh: two separate sheets, so the
// "different connected pieces" check is reachable too.
#include "facetransfer/landmarks.h"
#include "fuzz_support.h"

namespace {

ft::Mesh twoSheets() {
  ft::Mesh m;
  m.name = "fuzz-mesh";
  for (int sheet = 0; sheet < 2; ++sheet) {
    const int first = static_cast<int>(m.positions.size());
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) m.positions.emplace_back(i + 10.0 * sheet, j, 0.0);
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        const int a = first + j * 5 + i;
        m.addPolygon({a, a + 1, a + 6, a + 5});
      }
  }
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ft::Mesh mesh = twoSheets();
  ftfuzz::expectInputErrorOnly([&] {
    const ft::Landmarks l = ft::parseLandmarks(ftfuzz::text(data, size), "fuzz.json", mesh);
    // Accepted landmarks must be usable: in range, and writable again.
    for (int v : l.vertex)
      if (v < 0 || static_cast<size_t>(v) >= mesh.vertexCount()) __builtin_trap();
    (void)ft::parseLandmarks(ft::landmarksToJson(l), "fuzz-again.json", mesh);
  });
  return 0;
}
