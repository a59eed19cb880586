#include "coarsen.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModEdgeLengthT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/ModifiedButterFlyT.hh>

#include <algorithm>
#include <map>

namespace ft::bench {
namespace {

struct CoarseTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
};
using CoarseMesh = OpenMesh::TriMesh_ArrayKernelT<CoarseTraits>;

// The quadric alone lets a boundary vertex slide onto an interior one, which
// eats into the eye and mouth openings; a real coarse face keeps its holes,
// and their outline. A boundary vertex may only collapse along the boundary
// onto a neighbour, and only where the new edge passes it closely (within a
// quarter of its length), so the openings stay smooth polygons instead of
// growing notches.
template <class M>
class ModKeepBoundaryT : public OpenMesh::Decimater::ModBaseT<M> {
 public:
  DECIMATING_MODULE(ModKeepBoundaryT, M, KeepBoundary);
  explicit ModKeepBoundaryT(M& m) : Base(m, true) {}
  float collapse_priority(const CollapseInfo& ci) override {
    const M& mesh = Base::mesh();
    if (!mesh.is_boundary(ci.v0)) return Base::LEGAL_COLLAPSE;
    if (!mesh.is_boundary(mesh.edge_handle(ci.v0v1))) return Base::ILLEGAL_COLLAPSE;
    // v0's other boundary neighbour: the far end of the boundary edge at v0
    // that is not v0 -> v1.
    typename M::VertexHandle other;
    for (auto h : mesh.voh_range(ci.v0))
      if (mesh.to_vertex_handle(h) != ci.v1 && mesh.is_boundary(mesh.edge_handle(h))) other = mesh.to_vertex_handle(h);
    if (!other.is_valid()) return Base::ILLEGAL_COLLAPSE;
    const auto a = mesh.point(other), b = mesh.point(ci.v1), p = mesh.point(ci.v0);
    const auto d = b - a;
    const double len2 = d.sqrnorm();
    const double t = len2 > 0 ? std::clamp(OpenMesh::dot(p - a, d) / len2, 0.0, 1.0) : 0.0;
    const double off2 = (p - (a + t * d)).sqrnorm();
    return off2 <= 0.0625 * len2 ? Base::LEGAL_COLLAPSE : Base::ILLEGAL_COLLAPSE;
  }
};

// The mesh's triangles into om, its vertices with their indices.
std::vector<CoarseMesh::VertexHandle> addTriangles(const Mesh& m, CoarseMesh& om) {
  const Triangulation t = triangulate(m);
  std::vector<CoarseMesh::VertexHandle> vh;
  vh.reserve(m.vertexCount());
  for (const Vec3& p : m.positions) vh.push_back(om.add_vertex(CoarseMesh::Point(p.x(), p.y(), p.z())));
  for (const auto& tri : t.tris) om.add_face(vh[tri[0]], vh[tri[1]], vh[tri[2]]);
  return vh;
}

}  // namespace

Coarse decimate(const Mesh& m, size_t vertices, const Landmarks& lms, bool uniform, bool keepLandmarks) {
  CoarseMesh om;
  const std::vector<CoarseMesh::VertexHandle> vh = addTriangles(m, om);
  if (keepLandmarks) {
    for (int v : lms.vertex) om.status(vh[static_cast<size_t>(v)]).set_locked(true);
    om.status(vh[static_cast<size_t>(lms.forehead)]).set_locked(true);
    om.status(vh[static_cast<size_t>(lms.chin)]).set_locked(true);
  }
  om.update_normals();

  OpenMesh::Decimater::DecimaterT<CoarseMesh> dec(om);
  OpenMesh::Decimater::ModQuadricT<CoarseMesh>::Handle quadric;
  OpenMesh::Decimater::ModEdgeLengthT<CoarseMesh>::Handle length;
  OpenMesh::Decimater::ModAspectRatioT<CoarseMesh>::Handle aspect;
  OpenMesh::Decimater::ModNormalFlippingT<CoarseMesh>::Handle flips;
  ModKeepBoundaryT<CoarseMesh>::Handle boundary;
  if (uniform) {
    dec.add(length);
    dec.module(length).set_binary(false);
  } else {
    dec.add(quadric);
  }
  dec.add(aspect);
  dec.add(flips);
  dec.add(boundary);
  dec.module(aspect).set_aspect_ratio(4.0);  // no slivers: a coarse mesh made by a person has none
  dec.module(aspect).set_binary(true);
  dec.initialize();
  dec.decimate_to(vertices);

  Coarse c;
  c.mesh.name = m.name;
  c.newIndex.assign(m.vertexCount(), -1);
  for (auto v : om.vertices()) {
    if (om.status(v).deleted()) continue;
    c.newIndex[static_cast<size_t>(v.idx())] = static_cast<int>(c.original.size());
    c.original.push_back(v.idx());
    c.mesh.positions.push_back(m.positions[static_cast<size_t>(v.idx())]);
  }
  for (auto f : om.faces()) {
    if (om.status(f).deleted()) continue;
    std::vector<int> poly;
    for (auto v : om.fv_range(f)) poly.push_back(c.newIndex[static_cast<size_t>(v.idx())]);
    c.mesh.addPolygon(poly);
  }
  // A removed landmark vertex goes to the kept vertex nearest it.
  auto remap = [&](int v) {
    if (c.newIndex[static_cast<size_t>(v)] >= 0) return c.newIndex[static_cast<size_t>(v)];
    const Vec3& p = m.positions[static_cast<size_t>(v)];
    int best = 0;
    for (size_t k = 0; k < c.mesh.positions.size(); ++k)
      if ((c.mesh.positions[k] - p).squaredNorm() < (c.mesh.positions[static_cast<size_t>(best)] - p).squaredNorm())
        best = static_cast<int>(k);
    return best;
  };
  c.landmarks = lms;
  for (int& v : c.landmarks.vertex) v = remap(v);
  c.landmarks.forehead = remap(lms.forehead);
  c.landmarks.chin = remap(lms.chin);
  return c;
}

Mesh butterflyRefine(const Mesh& m) {
  CoarseMesh om;
  addTriangles(m, om);
  OpenMesh::Subdivider::Uniform::ModifiedButterflyT<CoarseMesh> butterfly;
  butterfly.attach(om);
  butterfly(1);
  butterfly.detach();
  // New vertices come after the old ones, which the scheme does not move.
  Mesh out;
  out.name = m.name;
  for (auto v : om.vertices()) {
    const auto& p = om.point(v);
    out.positions.push_back(Vec3(p[0], p[1], p[2]));
  }
  for (auto f : om.faces()) {
    std::vector<int> poly;
    for (auto v : om.fv_range(f)) poly.push_back(v.idx());
    out.addPolygon(poly);
  }
  return out;
}

bool closeOpening(Mesh& m, const Vec3& near, double limit) {
  // Directed boundary edges: a polygon's edge whose reverse no polygon has.
  std::map<std::pair<int, int>, int> count;
  for (size_t p = 0; p < m.polygonCount(); ++p)
    for (int k = m.polyStart[p]; k < m.polyStart[p + 1]; ++k) {
      const int next = k + 1 < m.polyStart[p + 1] ? k + 1 : m.polyStart[p];
      ++count[{m.polyVerts[static_cast<size_t>(k)], m.polyVerts[static_cast<size_t>(next)]}];
    }
  std::vector<std::pair<int, int>> boundary;
  for (const auto& [e, n] : count)
    if (!count.count({e.second, e.first})) boundary.push_back(e);
  // Loops by union of the boundary edges' ends.
  std::vector<int> root(m.vertexCount());
  for (size_t v = 0; v < root.size(); ++v) root[v] = static_cast<int>(v);
  auto find = [&](int v) {
    while (root[static_cast<size_t>(v)] != v) v = root[static_cast<size_t>(v)] = root[static_cast<size_t>(root[static_cast<size_t>(v)])];
    return v;
  };
  for (const auto& [a, b] : boundary) root[static_cast<size_t>(find(a))] = find(b);
  int best = -1;
  double bestD = limit;
  for (const auto& e : boundary) {
    const double d = (m.positions[static_cast<size_t>(e.first)] - near).norm();
    if (d < bestD) bestD = d, best = find(e.first);
  }
  if (best < 0) return false;
  std::vector<std::pair<int, int>> loop;
  Vec3 centre = Vec3::Zero();
  for (const auto& e : boundary)
    if (find(e.first) == best) loop.push_back(e), centre += m.positions[static_cast<size_t>(e.first)];
  const int c = static_cast<int>(m.positions.size());
  m.positions.push_back(centre / static_cast<double>(loop.size()));
  // (b, a, centre) turns as the polygon that has a -> b does.
  for (const auto& [a, b] : loop) {
    for (int v : {b, a, c}) {
      m.polyVerts.push_back(v);
      if (!m.polyUV.empty()) m.polyUV.push_back(-1);
      if (!m.polyNormal.empty()) m.polyNormal.push_back(-1);
    }
    m.polyStart.push_back(static_cast<int>(m.polyVerts.size()));
  }
  return true;
}

}  // namespace ft::bench
