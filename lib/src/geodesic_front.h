// The shared start of the multi-source front propagations (edge Dijkstra in
// regions.cpp, fast marching in regions_fmm.cpp): every vertex unreached,
// each source at distance 0 with its own label, all sources on the heap.
#pragma once
#include "facetransfer/regions.h"

#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace ft {

struct Front {
  using Item = std::pair<double, int>;
  Regions regions;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;

  Front(size_t n, const std::vector<int>& sources) {
    regions.label.assign(n, -1);
    regions.distance.assign(n, std::numeric_limits<double>::infinity());
    for (size_t s = 0; s < sources.size(); ++s) {
      regions.distance[sources[s]] = 0;
      regions.label[sources[s]] = static_cast<int>(s);
      heap.emplace(0.0, sources[s]);
    }
  }
};

}  // namespace ft
