// A minimum cut between two terminals, for small graphs (closed_openings.cpp
// cuts a closing out of the triangles round an opening with it). Boost's
// Boykov-Kolmogorov max-flow does the work, in min_cut.cpp only: its
// templates are slow to compile and warn under -Wextra.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

namespace ft {

struct CutGraph {
  /// Per node: what cutting it from the source costs, and from the sink.
  std::vector<double> source, sink;
  /// Undirected links between nodes and what cutting each costs.
  struct Link {
    size_t a, b;
    double cost;
  };
  std::vector<Link> links;
};

/// Per node: 1 where it stays with the source in a cheapest cut.
std::vector<char> sourceSide(const CutGraph& g);

}  // namespace ft
