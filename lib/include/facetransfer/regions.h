// METHOD.md §4.1: the landmark-based surface subdivision. Every vertex joins
// the region of the landmark nearest to it along the surface (a geodesic
// Voronoi partition), so the upper-lip region never takes lower-lip vertices
// across the mouth.
#pragma once
#include "facetransfer/mesh.h"
#include "facetransfer/progress.h"
#include <vector>

namespace ft {

enum class GeodesicAlgorithm {
  Exact,     ///< CGAL Surface_mesh_shortest_path (exact polyhedral geodesics)
  Dijkstra,  ///< shortest paths along mesh edges (fast; errs near region borders)
  FastMarching,  ///< fast marching with unfolded triangle updates (fast, near-exact)
};

struct Regions {
  std::vector<int> label;        ///< per vertex: index into the sources, -1 if unreachable
  std::vector<double> distance;  ///< geodesic distance to that source
};

/// Geodesic Voronoi regions of `sources` (vertex indices) on the triangles.
/// Vertices on pieces without a source get label -1.
Regions geodesicRegions(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                        const std::vector<int>& sources, GeodesicAlgorithm algorithm,
                        const ProgressFn& progress = {});

/// Exact geodesic distance and nearest source through CGAL (regions_exact.cpp).
Regions exactGeodesicRegions(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                             const std::vector<int>& sources);

/// Multi-source Dijkstra on mesh edges, optionally stopping at `radius`.
Regions dijkstraRegions(const Points& positions, const Adjacency& adj,
                        const std::vector<int>& sources, double radius = -1);

/// Multi-source fast marching (regions_fmm.cpp).
Regions fastMarchingRegions(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                            const std::vector<int>& sources);

const char* toString(GeodesicAlgorithm a);
GeodesicAlgorithm geodesicAlgorithmFromString(const std::string& s);

}  // namespace ft
