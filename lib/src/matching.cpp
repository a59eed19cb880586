// METHOD.md §4.2: vertex matching with one kd-tree per region, replacing the
// thesis's scan of every base vertex of the region (O(n m)) by O(log m).
#include "facetransfer/matching.h"

#include "facetransfer/error.h"
#include "kdtree.h"
#include "parallel.h"

#include <algorithm>
#include <limits>

namespace ft {

std::array<double, 3> closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double t = d1 / (d1 - d3);
    return {1 - t, t, 0};
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    return {1 - t, 0, t};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - t, t};
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

namespace {

int regionCount(const std::vector<int>& landmarks) { return static_cast<int>(landmarks.size()); }

// Base points of each region, shifted so the region's landmark is at the
// origin: a target region vector then queries the tree directly.
std::vector<std::unique_ptr<PointTree>> regionTrees(const Points& base, const Regions& regions,
                                                    const std::vector<int>& landmarks) {
  const int R = regionCount(landmarks);
  std::vector<Points> pts(R);
  std::vector<std::vector<int>> ids(R);
  for (size_t v = 0; v < base.size(); ++v) {
    const int r = regions.label[v];
    if (r < 0) continue;
    pts[r].push_back(base[v] - base[landmarks[r]]);
    ids[r].push_back(static_cast<int>(v));
  }
  std::vector<std::unique_ptr<PointTree>> trees;
  for (int r = 0; r < R; ++r) trees.push_back(std::make_unique<PointTree>(std::move(pts[r]), std::move(ids[r])));
  return trees;
}

}  // namespace

Correspondence matchVertices(const Points& base, const std::vector<std::array<int, 3>>& baseTris,
                             const Regions& baseRegions, const std::vector<int>& baseLandmarks,
                             const Points& target, const Regions& targetRegions,
                             const std::vector<int>& targetLandmarks, MatchMode mode) {
  const auto trees = regionTrees(base, baseRegions, baseLandmarks);
  // Triangles around each base vertex, for the closest point on the surface.
  const VertexTriangles around =
      mode == MatchMode::Surface ? vertexTriangles(base.size(), baseTris) : VertexTriangles{};
  // A whole-surface tree for target vertices on pieces without a region.
  std::vector<int> allIds(base.size());
  for (size_t i = 0; i < base.size(); ++i) allIds[i] = static_cast<int>(i);
  const PointTree global(base, allIds);

  Correspondence c;
  c.vertex.resize(target.size());
  c.weight.resize(target.size());
  parallelFor(target.size(), [&](size_t v) {
    const int r = targetRegions.label[v];
    Vec3 q;
    const PointTree* tree;
    Vec3 shift = Vec3::Zero();  // from tree space back to base positions
    if (r >= 0 && !trees[r]->empty()) {
      q = target[v] - target[targetLandmarks[r]];
      tree = trees[r].get();
      shift = base[baseLandmarks[r]];
    } else {
      q = target[v];
      tree = &global;
    }
    if (mode == MatchMode::Vertex) {
      c.vertex[v] = {tree->nearest(q), 0, 0};
      c.weight[v] = {1, 0, 0};
      return;
    }
    // The closest point on the triangles around the few nearest vertices:
    // on a face mesh the closest surface point lies on one of them.
    constexpr size_t K = 6;
    int ids[K];
    double d2[K];
    const size_t found = tree->nearest(q, K, ids, d2);
    const Vec3 p = q + shift;
    double best = std::numeric_limits<double>::infinity();
    c.vertex[v] = {ids[0], ids[0], ids[0]};
    c.weight[v] = {1, 0, 0};
    // Neighbouring vertices share triangles; a triangle seen again cannot
    // win (the test below is strict), so it is skipped.
    int seen[64];
    size_t seenCount = 0;
    for (size_t k = 0; k < found; ++k)
      for (int i = around.start[ids[k]]; i < around.start[ids[k] + 1]; ++i) {
        const int ti = around.tri[i];
        if (std::find(seen, seen + seenCount, ti) != seen + seenCount) continue;
        if (seenCount < 64) seen[seenCount++] = ti;
        const auto& t = baseTris[ti];
        const auto w = closestOnTriangle(p, base[t[0]], base[t[1]], base[t[2]]);
        const double d = (w[0] * base[t[0]] + w[1] * base[t[1]] + w[2] * base[t[2]] - p).squaredNorm();
        if (d < best) {
          best = d;
          c.vertex[v] = t;
          c.weight[v] = w;
        }
      }
  }, 256);
  return c;
}

Correspondence matchVerticesBruteForce(const Points& base, const Regions& baseRegions,
                                       const std::vector<int>& baseLandmarks, const Points& target,
                                       const Regions& targetRegions,
                                       const std::vector<int>& targetLandmarks) {
  Correspondence c;
  c.vertex.resize(target.size());
  c.weight.assign(target.size(), {1, 0, 0});
  for (size_t v = 0; v < target.size(); ++v) {
    const int r = targetRegions.label[v];
    double best = std::numeric_limits<double>::infinity();
    int bestId = 0;
    for (size_t u = 0; u < base.size(); ++u) {
      if (r >= 0 && baseRegions.label[u] != r) continue;
      const Vec3 tv = r >= 0 ? Vec3(target[v] - target[targetLandmarks[r]]) : target[v];
      const Vec3 bv = r >= 0 ? Vec3(base[u] - base[baseLandmarks[r]]) : base[u];
      const double d = (tv - bv).squaredNorm();
      if (d < best) best = d, bestId = static_cast<int>(u);
    }
    c.vertex[v] = {bestId, 0, 0};
  }
  return c;
}

const char* toString(MatchMode m) { return m == MatchMode::Vertex ? "vertex" : "surface"; }

MatchMode matchModeFromString(const std::string& s) {
  if (s == "vertex") return MatchMode::Vertex;
  if (s == "surface") return MatchMode::Surface;
  throw InputError("", "unknown match mode '" + s + "' (use vertex or surface)");
}

}  // namespace ft
