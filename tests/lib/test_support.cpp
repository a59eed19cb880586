#include "test_support.h"

#include "facetransfer/io.h"

#include <fstream>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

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

Mesh slitFace(int nx, int ny, Landmarks* lms) {
  Mesh m;
  m.name = "slitFace";
  const int slitRow = static_cast<int>(std::lround(0.4 / 1.2 * ny));
  auto pos = [&](int i, int j) {
    const double x = double(i) / nx, y = 1.2 * j / ny;
    return Vec3(x, y, 0.3 * std::sin(M_PI * x) + 0.1 * std::sin(2.5 * y));
  };
  std::vector<int> id((nx + 1) * (ny + 1)), lower((nx + 1) * (ny + 1), -1);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      id[j * (nx + 1) + i] = static_cast<int>(m.positions.size());
      m.positions.push_back(pos(i, j));
    }
  auto inSlit = [&](int i) { const double x = double(i) / nx; return x > 0.3 && x < 0.7; };
  for (int i = 0; i <= nx; ++i)
    if (inSlit(i)) {
      lower[slitRow * (nx + 1) + i] = static_cast<int>(m.positions.size());
      m.positions.push_back(pos(i, slitRow) - Vec3(0, 0.002, 0));
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      auto v = [&](int a, int b) {
        const int k = b * (nx + 1) + a;
        // Quads below the slit use the lower copies of the slit vertices.
        return (b == slitRow && j < slitRow && lower[k] >= 0) ? lower[k] : id[k];
      };
      m.addPolygon({v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  if (lms) {
    auto at = [&](double x, double y) { return id[std::lround(y / 1.2 * ny) * (nx + 1) + std::lround(x * nx)]; };
    const int mid = nx / 2;
    lms->vertex = {at(0.15, 1.0), at(0.4, 1.0), at(0.85, 1.0), at(0.6, 1.0),  // brows (right = low x)
                   at(0.25, 0.85), at(0.25, 0.75), at(0.75, 0.85), at(0.75, 0.75),  // eyelids
                   at(0.15, 0.55), at(0.85, 0.55), at(0.5, 0.7),                  // cheeks, nose
                   id[slitRow * (nx + 1) + mid], lower[slitRow * (nx + 1) + mid],  // lips
                   at(0.5, 0.1)};
    lms->forehead = at(0.5, 1.15);
    lms->chin = lms->vertex[13];
  }
  return m;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::vector<int> permutation(size_t n, unsigned seed) {
  std::vector<int> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = static_cast<int>(i);
  std::mt19937 rng(seed);
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

Mesh permuted(const Mesh& m, const std::vector<int>& perm) {
  Mesh out = m;
  for (size_t i = 0; i < perm.size(); ++i) out.positions[perm[i]] = m.positions[i];
  for (auto& v : out.polyVerts) v = perm[v];
  return out;
}

Landmarks permuted(const Landmarks& l, const std::vector<int>& perm) {
  Landmarks out = l;
  for (int& v : out.vertex) v = perm[static_cast<size_t>(v)];
  out.forehead = perm[static_cast<size_t>(l.forehead)];
  out.chin = perm[static_cast<size_t>(l.chin)];
  return out;
}

std::vector<int> keyPoints(const Landmarks& l) {
  std::vector<int> k(l.vertex.begin(), l.vertex.end());
  k.push_back(l.forehead);
  k.push_back(l.chin);
  return k;
}

std::vector<int> identity(size_t n) {
  std::vector<int> r(n);
  for (size_t i = 0; i < n; ++i) r[i] = static_cast<int>(i);
  return r;
}

Vec3 basePoint(const Correspondence& c, const Points& base, size_t v) {
  Vec3 q = Vec3::Zero();
  for (size_t k = 0; k < 3; ++k) q += c.weight[v][k] * base[static_cast<size_t>(c.vertex[v][k])];
  return q;
}

int nearestVertex(const Mesh& m, const Vec3& p, int preferred) {
  int best = preferred;
  for (size_t v = 0; v < m.vertexCount(); ++v)
    if ((m.positions[v] - p).squaredNorm() < (m.positions[static_cast<size_t>(best)] - p).squaredNorm())
      best = static_cast<int>(v);
  return best;
}

Landmarks jittered(const Mesh& target, Landmarks l, unsigned seed) {
  const auto& P = target.positions;
  const double r = 3.0 / 146.0 * (P[static_cast<size_t>(l.forehead)] - P[static_cast<size_t>(l.chin)]).norm();
  std::mt19937 rng(seed);
  auto move = [&](int v) {
    std::vector<int> ring;
    for (size_t u = 0; u < P.size(); ++u) {
      const double d = (P[u] - P[static_cast<size_t>(v)]).norm();
      if (d > 0.75 * r && d < 1.25 * r) ring.push_back(static_cast<int>(u));
    }
    return ring.empty() ? v : ring[std::uniform_int_distribution<size_t>(0, ring.size() - 1)(rng)];
  };
  for (int& v : l.vertex) v = move(v);
  l.forehead = move(l.forehead);
  l.chin = move(l.chin);
  return l;
}

std::string demoDir() { return sourceDir() + "/data/demo"; }

const BaseModel& demoBase() {
  static const BaseModel b = loadBaseObjFolder(demoDir() + "/base/neutral.obj", demoDir() + "/base/shapes");
  return b;
}

const Landmarks& demoLandmarks() {
  static const Landmarks l = readLandmarks(demoDir() + "/base/landmarks.json", demoBase().neutral);
  return l;
}

}  // namespace ft::test
