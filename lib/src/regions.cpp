// METHOD.md §4.1: geodesic Voronoi regions. This file holds the dispatch and
// the edge-Dijkstra variant; the exact CGAL variant is in regions_exact.cpp
// (kept apart because CGAL's shortest path is slow to compile).
#include "facetransfer/regions.h"

#include "geodesic_front.h"

#include "facetransfer/error.h"

#include <limits>
#include <queue>

namespace ft {

Regions dijkstraRegions(const Points& positions, const Adjacency& adj, const std::vector<int>& sources,
                        double radius) {
  const size_t n = positions.size();
  Front front(n, sources);
  Regions& r = front.regions;
  auto& heap = front.heap;
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > r.distance[v]) continue;
    for (int k = adj.start[v]; k < adj.start[v + 1]; ++k) {
      const int w = adj.nbr[k];
      const double nd = d + (positions[v] - positions[w]).norm();
      if (radius >= 0 && nd > radius) continue;
      if (nd < r.distance[w]) {
        r.distance[w] = nd;
        r.label[w] = r.label[v];
        heap.emplace(nd, w);
      }
    }
  }
  return std::move(r);  // r refers into the front
}

Regions geodesicRegions(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                        const std::vector<int>& sources, GeodesicAlgorithm algorithm,
                        const ProgressFn& progress) {
  report(progress, "geodesic regions", 0.0);
  Regions r;
  switch (algorithm) {
    case GeodesicAlgorithm::Exact:
      r = exactGeodesicRegions(positions, tris, sources);
      break;
    case GeodesicAlgorithm::Dijkstra:
      r = dijkstraRegions(positions, vertexAdjacency(positions.size(), tris), sources);
      break;
    case GeodesicAlgorithm::FastMarching:
      r = fastMarchingRegions(positions, tris, sources);
      break;
  }
  report(progress, "geodesic regions", 1.0);
  return r;
}

const char* toString(GeodesicAlgorithm a) {
  switch (a) {
    case GeodesicAlgorithm::Exact: return "exact";
    case GeodesicAlgorithm::Dijkstra: return "dijkstra";
    case GeodesicAlgorithm::FastMarching: return "fmm";
  }
  return "?";
}

GeodesicAlgorithm geodesicAlgorithmFromString(const std::string& s) {
  if (s == "exact") return GeodesicAlgorithm::Exact;
  if (s == "dijkstra") return GeodesicAlgorithm::Dijkstra;
  if (s == "fmm") return GeodesicAlgorithm::FastMarching;
  throw InputError("", "unknown geodesic algorithm '" + s + "' (use exact, fmm or dijkstra)");
}

}  // namespace ft
