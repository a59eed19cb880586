// METHOD.md §4.2: vertex matching. In region R_n with landmark L_n every
// vertex has the region vector L_n -> V; a target vertex matches the base
// point of the same region whose region vector ends closest to its own.
#pragma once
#include "facetransfer/mesh.h"
#include "facetransfer/regions.h"
#include <array>
#include <vector>

namespace ft {

enum class MatchMode {
  Vertex,   ///< the closest base vertex (the thesis)
  Surface,  ///< the closest point on the base surface, as barycentric weights
};

/// Each target vertex as a weighted combination of up to three base vertices.
struct Correspondence {
  std::vector<std::array<int, 3>> vertex;
  std::vector<std::array<double, 3>> weight;
  size_t size() const { return vertex.size(); }
};

/// Both point sets are in the common normalized frame; `landmarks` are the
/// region sources (vertex indices) of each model, in the same order.
Correspondence matchVertices(const Points& base, const std::vector<std::array<int, 3>>& baseTris,
                             const Regions& baseRegions, const std::vector<int>& baseLandmarks,
                             const Points& target, const Regions& targetRegions,
                             const std::vector<int>& targetLandmarks, MatchMode mode);

/// The thesis's scan: every target vertex against every base vertex of its
/// region. O(n m); kept for the benchmark and as a test oracle.
Correspondence matchVerticesBruteForce(const Points& base, const Regions& baseRegions,
                                       const std::vector<int>& baseLandmarks, const Points& target,
                                       const Regions& targetRegions,
                                       const std::vector<int>& targetLandmarks);

const char* toString(MatchMode m);
MatchMode matchModeFromString(const std::string& s);

}  // namespace ft
