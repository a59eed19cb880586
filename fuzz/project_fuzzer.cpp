// The app's project file, through the Qt-free parser that Project::fromJson
// uses (app/gui/project_file.cpp); the embedded landmark objects are then
// checked against a small mesh, as the app does once the meshes are loaded.
#include "facetransfer/landmarks.h"
#include "fuzz_support.h"
#include "project_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const ft::Mesh mesh = [] {
    ft::Mesh m;
    m.name = "fuzz-mesh";
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) m.positions.emplace_back(i, j, 0.1 * i * j);
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) m.addPolygon({j * 6 + i, j * 6 + i + 1, j * 6 + i + 7, j * 6 + i + 6});
    return m;
  }();
  ftfuzz::expectInputErrorOnly([&] {
    const ftgui::ProjectFile p = ftgui::parseProjectFile(ftfuzz::text(data, size), "fuzz.ftproj");
    if (p.settings && (p.settings->smoothDepth < 0 || p.settings->smoothDepth > 10)) __builtin_trap();
    for (const std::string* l : {&p.baseLandmarks, &p.targetLandmarks})
      if (!l->empty()) ftfuzz::expectInputErrorOnly([&] { (void)ft::parseLandmarks(*l, "fuzz.ftproj", mesh); });
  });
  return 0;
}
