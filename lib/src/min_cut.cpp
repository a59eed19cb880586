#include "min_cut.h"

#include <algorithm>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

namespace ft {

std::vector<char> sourceSide(const CutGraph& cut) {
  using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
  using Graph = boost::adjacency_list<
      boost::vecS, boost::vecS, boost::directedS,
      boost::property<boost::vertex_index_t, long,
                      boost::property<boost::vertex_color_t, boost::default_color_type,
                                      boost::property<boost::vertex_distance_t, long,
                                                      boost::property<boost::vertex_predecessor_t,
                                                                      Traits::edge_descriptor>>>>,
      boost::property<boost::edge_capacity_t, double,
                      boost::property<boost::edge_residual_capacity_t, double,
                                      boost::property<boost::edge_reverse_t, Traits::edge_descriptor>>>>;
  const size_t n = cut.source.size();
  Graph g(n + 2);
  const size_t source = n, sink = n + 1;
  auto capacity = boost::get(boost::edge_capacity, g);
  auto reverse = boost::get(boost::edge_reverse, g);
  const auto link = [&](size_t a, size_t b, double ab, double ba) {
    const auto e = boost::add_edge(a, b, g).first, r = boost::add_edge(b, a, g).first;
    capacity[e] = ab, capacity[r] = ba;
    reverse[e] = r, reverse[r] = e;
  };
  for (size_t i = 0; i < n; ++i) {
    if (cut.source[i] > 0) link(source, i, cut.source[i], 0);
    if (cut.sink[i] > 0) link(i, sink, cut.sink[i], 0);
  }
  for (const auto& l : cut.links) link(l.a, l.b, l.cost, l.cost);
  boost::boykov_kolmogorov_max_flow(g, source, sink);
  // The source's side: what it still reaches through unsaturated edges.
  // (Rounding may leave a saturated edge a hair of capacity.)
  auto residual = boost::get(boost::edge_residual_capacity, g);
  double largest = 0;
  for (const auto& l : cut.links) largest = std::max(largest, l.cost);
  const double spent = 1e-9 * largest;
  std::vector<char> reached(n + 2, 0);
  std::vector<size_t> queue{source};
  reached[source] = 1;
  for (size_t i = 0; i < queue.size(); ++i)
    for (auto [e, end] = boost::out_edges(queue[i], g); e != end; ++e) {
      const size_t v = boost::target(*e, g);
      if (!reached[v] && residual[*e] > spent) reached[v] = 1, queue.push_back(v);
    }
  reached.resize(n);
  return reached;
}

}  // namespace ft
