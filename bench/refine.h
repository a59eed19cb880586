// Mesh refinement for the benchmarks: more vertices on the same surface,
// the original vertices kept with their indices (so landmarks, and truth
// shapes scored on the original vertices, still apply).
//   m  midpoint subdivision (each triangle into four, vertices x4)
//   s  sqrt(3) split (a vertex at each triangle's centroid, the old edges
//      flipped to join neighbouring centroids; vertices x3)
#pragma once
#include "facetransfer/mesh.h"

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace ft::bench {

// A refined mesh and, for each vertex past the original ones, the original
// vertices it is the mean of: the same rule refines any per-vertex field.
struct Refined {
  Mesh mesh;
  std::vector<std::vector<int>> parents;
};

inline Refined midpointSplit(const Mesh& m) {
  const Triangulation t = triangulate(m);
  Refined r;
  r.mesh.name = m.name;
  r.mesh.positions = m.positions;
  std::map<std::pair<int, int>, int> mid;
  auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    r.mesh.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
    r.parents.push_back({a, b});
    return mid[key] = static_cast<int>(r.mesh.positions.size()) - 1;
  };
  for (const auto& tri : t.tris) {
    const int ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]), ca = midpoint(tri[2], tri[0]);
    r.mesh.addPolygon({tri[0], ab, ca});
    r.mesh.addPolygon({ab, tri[1], bc});
    r.mesh.addPolygon({ca, bc, tri[2]});
    r.mesh.addPolygon({ab, bc, ca});
  }
  return r;
}

inline Refined sqrt3Split(const Mesh& m) {
  const Triangulation t = triangulate(m);
  Refined r;
  r.mesh.name = m.name;
  r.mesh.positions = m.positions;
  const int n = static_cast<int>(m.positions.size());
  std::unordered_map<uint64_t, int> triOfEdge;  // directed edge a->b -> its triangle
  triOfEdge.reserve(t.tris.size() * 3);
  auto key = [](int a, int b) { return (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b); };
  for (size_t i = 0; i < t.tris.size(); ++i) {
    const auto& tri = t.tris[i];
    r.mesh.positions.push_back((m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3);
    r.parents.push_back({tri[0], tri[1], tri[2]});
    for (int k = 0; k < 3; ++k) triOfEdge.emplace(key(tri[k], tri[(k + 1) % 3]), static_cast<int>(i));
  }
  for (size_t i = 0; i < t.tris.size(); ++i) {
    const auto& tri = t.tris[i];
    const int c = n + static_cast<int>(i);
    for (int k = 0; k < 3; ++k) {
      const int a = tri[k], b = tri[(k + 1) % 3];
      const auto twin = triOfEdge.find(key(b, a));
      // Each side of a flipped edge gives one triangle, a boundary edge keeps its own.
      if (twin != triOfEdge.end()) r.mesh.addPolygon({a, n + twin->second, c});
      else r.mesh.addPolygon({a, b, c});
    }
  }
  return r;
}

inline Points refineField(const Points& p, const Refined& r) {
  Points out = p;
  out.reserve(p.size() + r.parents.size());
  for (const auto& par : r.parents) {
    Vec3 s = Vec3::Zero();
    for (int v : par) s += p[v];
    out.push_back(s / static_cast<double>(par.size()));
  }
  return out;
}

inline Refined refine(const Mesh& m, char op) {
  if (op == 'm') return midpointSplit(m);
  if (op == 's') return sqrt3Split(m);
  throw std::runtime_error(std::string("unknown refinement '") + op + "' (use m or s)");
}

}  // namespace ft::bench
