// METHOD.md §3: weighted clusters. Only the landmarks move the target: each
// target landmark drives the vertices within geodesic radius r with weight
// b * exp(-a (d/r)^p), and the weights are not normalized (localized blend
// skinning: a vertex may follow no landmark, one, or several).
#include "facetransfer/transfer.h"

#include "facetransfer/error.h"

#include <cmath>

namespace ft {

double clusterWeight(double d, const ClusterParams& p) {
  if (!(d <= p.radius)) return 0.0;
  return p.b * std::exp(-p.a * std::pow(d / p.radius, p.p));
}

void TransferSetup::buildClusterMap(const Triangulation& tt, const ProgressFn& pf) {
  const ClusterParams& cp = settings_.cluster;
  if (!(cp.radius > 0)) throw InputError("", "the cluster radius r must be positive");
  const Adjacency adj = vertexAdjacency(targetCount_, tt.tris);
  std::vector<Eigen::Triplet<double>> trip;
  for (int l = 0; l < kLandmarkCount; ++l) {
    report(pf, "clusters", l / double(kLandmarkCount));
    // Geodesic, not straight-line, distance: the upper-lip landmark must not
    // grab the lower lip across the mouth.
    const Regions reach = dijkstraRegions(targetCommon_, adj, {targetSources_[l]}, cp.radius);
    for (size_t v = 0; v < targetCount_; ++v) {
      if (reach.label[v] < 0) continue;
      const double w = clusterWeight(reach.distance[v], cp);
      if (w > 0) trip.emplace_back(static_cast<int>(v), baseSources_[l], w);
    }
  }
  map_.resize(static_cast<Eigen::Index>(targetCount_), static_cast<Eigen::Index>(baseCount_));
  map_.setFromTriplets(trip.begin(), trip.end());  // duplicates (shared landmark columns) add up
}

}  // namespace ft
