#include "test_support.h"

#include <filesystem>

namespace ft::test {

std::string sourceDir() { return FT_SOURCE_DIR; }

std::string tempDir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path p = fs::path(FT_BINARY_DIR) / "test-tmp" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string ictDir() {
  namespace fs = std::filesystem;
  const fs::path p = fs::path(FT_SOURCE_DIR) / ".." / "shared" / "data" / "ict";
  return fs::exists(p / "base" / "neutral.obj") ? fs::canonical(p).string() : std::string();
}

Mesh gridMesh(int nx, int ny, double w, double h, bool uv) {
  Mesh m;
  m.name = "grid";
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      m.positions.emplace_back(w * i / nx, h * j / ny, 0.0);
      if (uv) m.uvs.emplace_back(double(i) / nx, double(j) / ny);
    }
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      std::vector<int> q{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      m.addPolygon(q, uv ? q : std::vector<int>{});
    }
  return m;
}

}  // namespace ft::test
