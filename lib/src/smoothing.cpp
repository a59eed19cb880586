// METHOD.md §4.4: optional smoothing of the transferred *displacement* (not
// the positions, which would flatten the target's own face) over each
// vertex's k-ring, to soften steps at region borders. Folded into the map.
#include "facetransfer/transfer.h"

#include <algorithm>

namespace ft {

void TransferSetup::applySmoothing(const Triangulation& tt) {
  const Adjacency adj = vertexAdjacency(targetCount_, tt.tris);
  const int depth = settings_.smoothDepth;
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<int> ring, mark(targetCount_, -1);
  for (size_t v = 0; v < targetCount_; ++v) {
    // Breadth-first rings along mesh edges, so the average never crosses the
    // mouth or the eyes.
    ring.assign(1, static_cast<int>(v));
    mark[v] = static_cast<int>(v);
    size_t begin = 0;
    for (int d = 0; d < depth; ++d) {
      const size_t end = ring.size();
      for (size_t i = begin; i < end; ++i)
        for (int k = adj.start[ring[i]]; k < adj.start[ring[i] + 1]; ++k) {
          const int w = adj.nbr[k];
          if (mark[w] != static_cast<int>(v)) {
            mark[w] = static_cast<int>(v);
            ring.push_back(w);
          }
        }
      begin = end;
    }
    const double w = 1.0 / static_cast<double>(ring.size());
    for (int u : ring) trip.emplace_back(static_cast<int>(v), u, w);
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> S(static_cast<Eigen::Index>(targetCount_),
                                                 static_cast<Eigen::Index>(targetCount_));
  S.setFromTriplets(trip.begin(), trip.end());
  map_ = (S * map_).pruned();
}

}  // namespace ft
