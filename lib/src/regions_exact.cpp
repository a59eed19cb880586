// Exact polyhedral geodesic distances with CGAL's Surface_mesh_shortest_path
// (Xin & Wang's window propagation), run with every landmark as a source at
// once: one pass gives each vertex its distance and its nearest landmark.
// The only translation unit that instantiates it (it takes ~12 s to compile).
#include "facetransfer/regions.h"

#include "facetransfer/error.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh_shortest_path.h>
#include <CGAL/boost/graph/graph_traits_TriMesh_ArrayKernelT.h>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <limits>

namespace ft {
namespace {

struct OMTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<OMTraits>;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SPTraits = CGAL::Surface_mesh_shortest_path_traits<Kernel, TriMesh>;
using ShortestPath = CGAL::Surface_mesh_shortest_path<SPTraits>;

}  // namespace

Regions exactGeodesicRegions(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                             const std::vector<int>& sources) {
  const size_t n = positions.size();
  Regions r;
  r.label.assign(n, -1);
  r.distance.assign(n, std::numeric_limits<double>::infinity());

  // Only the pieces that hold a source: isolated vertices and unrelated
  // pieces (eyeballs, teeth) have crashed CGAL's shortest path, and they get
  // no region anyway.
  const Adjacency adj = vertexAdjacency(n, tris);
  const auto comp = connectedComponents(adj);
  std::vector<char> keepComp(n, 0);
  for (int s : sources) keepComp[comp[s]] = 1;

  // OpenMesh refuses faces that would make an edge non-manifold. Find which
  // it accepts on a trial mesh, then build the real one from the accepted
  // faces alone, so that no vertex is left without a face (CGAL must not see
  // isolated vertices). Refused faces' vertices still join a region through
  // the faces that remain.
  std::vector<std::array<int, 3>> accepted;
  {
    TriMesh trial;
    for (size_t v = 0; v < n; ++v) trial.add_vertex(TriMesh::Point(0, 0, 0));
    for (const auto& t : tris) {
      if (!keepComp[comp[t[0]]]) continue;
      const auto fh = trial.add_face(TriMesh::VertexHandle(t[0]), TriMesh::VertexHandle(t[1]),
                                     TriMesh::VertexHandle(t[2]));
      if (fh.is_valid()) accepted.push_back(t);
    }
  }
  std::vector<int> local(n, -1), global;
  for (const auto& t : accepted)
    for (int v : t)
      if (local[v] < 0) {
        local[v] = static_cast<int>(global.size());
        global.push_back(v);
      }
  for (int s : sources)
    if (local[s] < 0) throw InputError("", "landmark vertex " + std::to_string(s) + " has no usable face");
  TriMesh mesh;
  for (int g : global) mesh.add_vertex(TriMesh::Point(positions[g].x(), positions[g].y(), positions[g].z()));
  for (const auto& t : accepted)
    mesh.add_face(TriMesh::VertexHandle(local[t[0]]), TriMesh::VertexHandle(local[t[1]]),
                  TriMesh::VertexHandle(local[t[2]]));

  ShortestPath sp(mesh);
  std::vector<ShortestPath::Source_point_iterator> added;
  for (int s : sources) added.push_back(sp.add_source_point(TriMesh::VertexHandle(local[s])));
  sp.build_sequence_tree();
  for (auto vh : mesh.vertices()) {
    const auto res = sp.shortest_distance_to_source_points(vh);
    if (res.first < 0 || res.second == sp.source_points_end()) continue;
    const int g = global[vh.idx()];
    r.distance[g] = res.first;
    for (size_t k = 0; k < added.size(); ++k)
      if (added[k] == res.second) r.label[g] = static_cast<int>(k);
  }
  return r;
}

}  // namespace ft
