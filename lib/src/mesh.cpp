#include "facetransfer/mesh.h"

#include <algorithm>
#include <limits>
#include <queue>

namespace ft {

void Mesh::addPolygon(const std::vector<int>& verts, const std::vector<int>& uv,
                      const std::vector<int>& nrm) {
  // Per-corner attribute lists stay aligned with polyVerts: a mesh whose first
  // polygons had no UVs gets -1 for them once a later polygon brings some.
  const size_t before = polyVerts.size();
  polyVerts.insert(polyVerts.end(), verts.begin(), verts.end());
  auto append = [&](std::vector<int>& dst, const std::vector<int>& src) {
    if (src.empty() && dst.empty()) return;
    dst.resize(before, -1);
    if (src.empty())
      dst.insert(dst.end(), verts.size(), -1);
    else
      dst.insert(dst.end(), src.begin(), src.end());
  };
  append(polyUV, uv);
  append(polyNormal, nrm);
  polyStart.push_back(static_cast<int>(polyVerts.size()));
}

Triangulation triangulate(const Mesh& mesh) {
  Triangulation t;
  const auto& P = mesh.positions;
  t.tris.reserve(mesh.polyVerts.size());
  for (size_t p = 0; p + 1 < mesh.polyStart.size(); ++p) {
    const int b = mesh.polyStart[p], e = mesh.polyStart[p + 1];
    // Fan from the first corner: exact for the convex quads and triangles of
    // face models, and it keeps every triangle inside its polygon.
    for (int k = b + 1; k + 1 < e; ++k) {
      std::array<int, 3> tri{mesh.polyVerts[b], mesh.polyVerts[k], mesh.polyVerts[k + 1]};
      const bool repeated = tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2];
      const double area2 = repeated ? 0.0 : (P[tri[1]] - P[tri[0]]).cross(P[tri[2]] - P[tri[0]]).norm();
      if (!(area2 > 0.0)) {
        ++t.skippedDegenerate;
        continue;
      }
      t.tris.push_back(tri);
      t.polygonOf.push_back(static_cast<int>(p));
    }
  }
  return t;
}

Adjacency vertexAdjacency(size_t n, const std::vector<std::array<int, 3>>& tris) {
  // Bucketed by vertex, then each short row sorted: one global sort of all
  // 6 * triangles edge pairs was most of the landmark check on big meshes.
  std::vector<int> start(n + 1, 0);
  for (const auto& t : tris)
    for (int v : t) start[v + 1] += 2;
  for (size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<int> all(start.back());
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      all[fill[a]++] = b;
      all[fill[b]++] = a;
    }
  Adjacency adj;
  adj.start.assign(n + 1, 0);
  adj.nbr.reserve(all.size() / 2 + n);
  for (size_t v = 0; v < n; ++v) {
    const auto b = all.begin() + start[v], e = all.begin() + start[v + 1];
    std::sort(b, e);
    adj.nbr.insert(adj.nbr.end(), b, std::unique(b, e));
    adj.start[v + 1] = static_cast<int>(adj.nbr.size());
  }
  return adj;
}

VertexTriangles vertexTriangles(size_t n, const std::vector<std::array<int, 3>>& tris) {
  VertexTriangles vt;
  vt.start.assign(n + 1, 0);
  for (const auto& t : tris)
    for (int v : t) ++vt.start[v + 1];
  for (size_t i = 0; i < n; ++i) vt.start[i + 1] += vt.start[i];
  vt.tri.resize(vt.start.back());
  std::vector<int> fill(vt.start.begin(), vt.start.end() - 1);
  for (size_t t = 0; t < tris.size(); ++t)
    for (int v : tris[t]) vt.tri[fill[v]++] = static_cast<int>(t);
  return vt;
}

std::vector<int> connectedComponents(const Adjacency& adj) {
  const int n = static_cast<int>(adj.start.size()) - 1;
  std::vector<int> comp(n, -1);
  int next = 0;
  std::vector<int> stack;
  for (int s = 0; s < n; ++s) {
    if (comp[s] >= 0) continue;
    comp[s] = next;
    stack.push_back(s);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int k = adj.start[v]; k < adj.start[v + 1]; ++k)
        if (comp[adj.nbr[k]] < 0) {
          comp[adj.nbr[k]] = next;
          stack.push_back(adj.nbr[k]);
        }
    }
    ++next;
  }
  return comp;
}

Points vertexNormals(const Points& positions, const std::vector<std::array<int, 3>>& tris) {
  Points n(positions.size(), Vec3::Zero());
  for (const auto& t : tris) {
    const Vec3 fn = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    for (int k = 0; k < 3; ++k) n[t[k]] += fn;  // |fn| = 2 * area: area weighting
  }
  for (auto& v : n) {
    const double len = v.norm();
    v = len > 0 ? Vec3(v / len) : Vec3(0, 0, 1);
  }
  return n;
}

double boundingDiagonal(const Points& p) {
  if (p.empty()) return 0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& x : p) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  return (hi - lo).norm();
}

}  // namespace ft
