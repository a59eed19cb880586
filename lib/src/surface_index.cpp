#include "surface_index.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <utility>

namespace ft {

namespace {

// One undirected edge of a triangle: the larger vertex and the triangle,
// filed under the smaller vertex.
struct EdgeRef {
  int high, tri;
};

// Every triangle's edges grouped by their lower vertex (edges of vertex a at
// start[a] .. start[a+1]-1), each group sorted by (higher vertex, triangle):
// the order one sort of all (low, high, triangle) gives, but by a counting
// sort and tiny sorts, which took a third of the time of that sort (630k
// edges for a 100k-vertex mesh).
std::vector<EdgeRef> groupedEdges(const std::vector<std::array<int, 3>>& tris, std::vector<int>& start) {
  int top = -1;
  for (const auto& t : tris) top = std::max({top, t[0], t[1], t[2]});
  start.assign(static_cast<size_t>(top) + 2, 0);
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) ++start[static_cast<size_t>(std::min(t[k], t[(k + 1) % 3])) + 1];
  for (size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
  std::vector<EdgeRef> edges(static_cast<size_t>(start.back()));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (size_t i = 0; i < tris.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int a = tris[i][k], b = tris[i][(k + 1) % 3];
      edges[static_cast<size_t>(fill[static_cast<size_t>(std::min(a, b))]++)] = {std::max(a, b), static_cast<int>(i)};
    }
  for (size_t v = 0; v + 1 < start.size(); ++v)
    std::sort(edges.begin() + start[v], edges.begin() + start[v + 1],
              [](const EdgeRef& x, const EdgeRef& y) { return x.high != y.high ? x.high < y.high : x.tri < y.tri; });
  return edges;
}

}  // namespace

std::vector<BoundaryEdge> boundaryEdges(const std::vector<std::array<int, 3>>& tris) {
  // An edge used by exactly one triangle is a boundary edge.
  std::vector<int> start;
  const std::vector<EdgeRef> edges = groupedEdges(tris, start);
  std::vector<BoundaryEdge> out;
  for (size_t a = 0; a + 1 < start.size(); ++a)
    for (int i = start[a]; i < start[a + 1];) {
      int j = i + 1;
      const EdgeRef& e = edges[static_cast<size_t>(i)];
      while (j < start[a + 1] && edges[static_cast<size_t>(j)].high == e.high) ++j;
      if (j - i == 1) out.push_back({e.tri, static_cast<int>(a), e.high});
      i = j;
    }
  return out;
}

std::vector<char> boundaryVertices(size_t vertexCount, const std::vector<std::array<int, 3>>& tris) {
  std::vector<char> out(vertexCount, 0);
  for (const BoundaryEdge& e : boundaryEdges(tris)) out[static_cast<size_t>(e.a)] = out[static_cast<size_t>(e.b)] = 1;
  return out;
}

SurfaceHit BoundaryCurve::closest(const Points& positions, const Vec3& p, int side) const {
  SurfaceHit best;
  best.dist2 = std::numeric_limits<double>::infinity();
  const int opposite = oppositeSide(side);
  for (const BoundaryEdge& e : edges_) {
    const auto a = static_cast<size_t>(e.a), b = static_cast<size_t>(e.b);
    if (side != NoSide && !sides_.empty() && (sides_[a] == opposite || sides_[b] == opposite)) continue;
    const Vec3 d = positions[b] - positions[a];
    const double len2 = d.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - positions[a]).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Vec3 q = positions[a] + t * d;
    const double d2 = (p - q).squaredNorm();
    if (d2 >= best.dist2) continue;
    best.dist2 = d2;
    best.point = q;
    best.tri = e.tri;
    const auto& tri = (*tris_)[static_cast<size_t>(e.tri)];
    for (int k = 0; k < 3; ++k) best.bary[k] = tri[k] == e.a ? 1.0 - t : tri[k] == e.b ? t : 0.0;
  }
  if (best.tri < 0) best.dist2 = 0;
  return best;
}

std::vector<int> coincidentRepresentatives(const Points& positions) {
  std::vector<int> order(positions.size()), rep(positions.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  auto key = [&](int i) { const Vec3& p = positions[static_cast<size_t>(i)]; return std::make_tuple(p.x(), p.y(), p.z()); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  for (size_t k = 0; k < order.size(); ++k) {
    const int v = order[k];
    rep[static_cast<size_t>(v)] = (k > 0 && key(order[k - 1]) == key(v)) ? rep[static_cast<size_t>(order[k - 1])] : v;
  }
  return rep;
}

std::vector<std::array<int, 3>> weldedAndOriented(const std::vector<std::array<int, 3>>& tris,
                                                  const std::vector<int>& rep) {
  std::vector<std::array<int, 3>> t;
  t.reserve(tris.size());
  for (const auto& tri : tris) {
    const std::array<int, 3> w{rep[static_cast<size_t>(tri[0])], rep[static_cast<size_t>(tri[1])],
                               rep[static_cast<size_t>(tri[2])]};
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2]) t.push_back(w);
  }
  // Triangles across each manifold edge, to walk each piece across its
  // edges; a triangle has at most three.
  std::vector<int> edgeStart;
  const std::vector<EdgeRef> edges = groupedEdges(t, edgeStart);
  std::vector<std::array<int, 3>> nbrOf(t.size());
  std::vector<unsigned char> nbrCount(t.size(), 0);
  auto link = [&](int from, int to) {
    auto& c = nbrCount[static_cast<size_t>(from)];
    if (c < 3) nbrOf[static_cast<size_t>(from)][c++] = to;
  };
  for (size_t a = 0; a + 1 < edgeStart.size(); ++a)
    for (int i = edgeStart[a]; i < edgeStart[a + 1];) {
      int j = i + 1;
      while (j < edgeStart[a + 1] && edges[static_cast<size_t>(j)].high == edges[static_cast<size_t>(i)].high) ++j;
      if (j - i == 2) {  // a manifold edge; non-manifold ones decide nothing
        link(edges[static_cast<size_t>(i)].tri, edges[static_cast<size_t>(i) + 1].tri);
        link(edges[static_cast<size_t>(i) + 1].tri, edges[static_cast<size_t>(i)].tri);
      }
      i = j;
    }
  auto hasDirected = [](const std::array<int, 3>& tri, int a, int b) {
    for (int k = 0; k < 3; ++k)
      if (tri[k] == a && tri[(k + 1) % 3] == b) return true;
    return false;
  };
  std::vector<char> seen(t.size(), 0), flipped(t.size(), 0);
  for (size_t start = 0; start < t.size(); ++start) {
    if (seen[start]) continue;
    std::vector<int> piece{static_cast<int>(start)};
    seen[start] = 1;
    for (size_t q = 0; q < piece.size(); ++q) {
      const auto cur = static_cast<size_t>(piece[q]);
      for (int m = 0; m < nbrCount[cur]; ++m) {
        const int nb = nbrOf[cur][static_cast<size_t>(m)];
        const auto o = static_cast<size_t>(nb);
        if (seen[o]) continue;
        seen[o] = 1;
        // Consistent neighbours run their shared edge in opposite directions.
        bool same = false;
        for (int k = 0; k < 3; ++k)
          if (hasDirected(t[o], t[cur][k], t[cur][(k + 1) % 3])) same = true;
        if (same) {
          std::swap(t[o][1], t[o][2]);
          flipped[o] = !flipped[o];
        }
        piece.push_back(nb);
      }
    }
    size_t flips = 0;
    for (int i : piece) flips += flipped[static_cast<size_t>(i)];
    if (2 * flips > piece.size())
      for (int i : piece) std::swap(t[static_cast<size_t>(i)][1], t[static_cast<size_t>(i)][2]);
  }
  return t;
}

AffineMap affineFit(const Points& from, const Points& to, const std::vector<char>& use) {
  Vec3 cf = Vec3::Zero(), ct = Vec3::Zero();
  double n = 0;
  for (size_t i = 0; i < from.size(); ++i)
    if (use[i]) cf += from[i], ct += to[i], n += 1;
  AffineMap out;
  if (n < 4) return out;
  cf /= n, ct /= n;
  Eigen::Matrix3d ff = Eigen::Matrix3d::Zero(), tf = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < from.size(); ++i)
    if (use[i]) {
      const Vec3 a = from[i] - cf, b = to[i] - ct;
      ff += a * a.transpose();
      tf += b * a.transpose();
    }
  if (std::abs(ff.determinant()) < 1e-18) return out;
  out.linear = tf * ff.inverse();
  out.shift = ct - out.linear * cf;
  return out;
}

namespace {

// Spreads the low 21 bits of x to every third bit.
uint64_t spreadBits(uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

}  // namespace

std::vector<size_t> spatialOrder(const Points& x) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : x) box.extend(p);
  const Vec3 scale = ((1 << 21) - 1) * box.sizes().cwiseMax(1e-300).cwiseInverse();
  std::vector<std::pair<uint64_t, size_t>> key(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const Vec3 q = (x[i] - box.min()).cwiseProduct(scale);
    key[i] = {spreadBits(static_cast<uint64_t>(q.x())) | spreadBits(static_cast<uint64_t>(q.y())) << 1 |
                  spreadBits(static_cast<uint64_t>(q.z())) << 2,
              i};
  }
  std::sort(key.begin(), key.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    const Vec3 &p = x[a.second], &q = x[b.second];
    return std::make_tuple(p.x(), p.y(), p.z(), a.second) < std::make_tuple(q.x(), q.y(), q.z(), b.second);
  });
  std::vector<size_t> order(x.size());
  for (size_t i = 0; i < x.size(); ++i) order[i] = key[i].second;
  return order;
}

SurfaceIndex::SurfaceIndex(const std::vector<std::array<int, 3>>& tris, std::vector<signed char> sides,
                           size_t vertexCount)
    : tris_(&tris), sides_(std::move(sides)), boundary_(boundaryVertices(vertexCount, tris)) {
  if (sides_.size() != vertexCount) sides_.assign(vertexCount, NoSide);
  static_assert(kSeamSideCount <= 8, "side bits must fit a byte");
}

void SurfaceIndex::build(const Points& positions) {
  const auto& tris = *tris_;
  // Internal vertices: those on a triangle, along the Z-curve.
  std::vector<char> used(positions.size(), 0);
  for (const auto& t : tris) used[static_cast<size_t>(t[0])] = used[static_cast<size_t>(t[1])] = used[static_cast<size_t>(t[2])] = 1;
  std::vector<int> internal(positions.size(), -1);
  position_.clear();
  side_.clear();
  for (size_t v : spatialOrder(positions)) {
    if (!used[v]) continue;
    internal[v] = static_cast<int>(position_.size());
    position_.push_back(positions[v]);
    side_.push_back(sides_[v]);
  }
  // Internal triangles along the Z-curve of their centroids.
  Points centre(tris.size());
  for (size_t t = 0; t < tris.size(); ++t)
    centre[t] = (positions[static_cast<size_t>(tris[t][0])] + positions[static_cast<size_t>(tris[t][1])] +
                 positions[static_cast<size_t>(tris[t][2])]) / 3.0;
  const std::vector<size_t> triOrder = spatialOrder(centre);
  corner_.resize(tris.size());
  original_.resize(tris.size());
  triSides_.assign(tris.size(), 0);
  geometry_.resize(tris.size());
  for (size_t i = 0; i < tris.size(); ++i) {
    const size_t t = triOrder[i];
    original_[i] = static_cast<int>(t);
    for (int k = 0; k < 3; ++k) {
      corner_[i][k] = internal[static_cast<size_t>(tris[t][k])];
      triSides_[i] |= static_cast<unsigned char>(1u << side_[static_cast<size_t>(corner_[i][k])]);
    }
    const Vec3 &a = position_[static_cast<size_t>(corner_[i][0])], &b = position_[static_cast<size_t>(corner_[i][1])],
               &c = position_[static_cast<size_t>(corner_[i][2])];
    TriangleGeometry& g = geometry_[i];
    g.normal = (b - a).cross(c - a);
    g.normalLength = g.normal.norm();
    g.centre = centre[t];
    g.radius = std::sqrt(std::max({(a - g.centre).squaredNorm(), (b - g.centre).squaredNorm(), (c - g.centre).squaredNorm()}));
  }
  around_ = vertexTriangles(position_.size(), corner_);
  // One tree for every side: a query leaves out the excluded side's points
  // as it searches (PointTree::nearestWhere), which costs less than building
  // a tree per side (7 of them, rebuilt at each affine iteration for the base).
  std::vector<int> ids(position_.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
  tree_ = std::make_unique<PointTree>(position_, std::move(ids));
}

size_t SurfaceIndex::nearestAllowed(const Vec3& p, int excluded, size_t k, int* ids, double* d2) const {
  if (excluded == NoSide) return tree_->nearest(p, k, ids, d2);
  return tree_->nearestWhere(p, k, ids, d2, [&](int v) { return side_[static_cast<size_t>(v)] != excluded; });
}

SurfaceHit SurfaceIndex::closest(const Vec3& p, int side, const Vec3* normal, double cosMax) const {
  const int excluded = oppositeSide(side);
  // On a face mesh the closest surface point lies on a triangle around one of
  // the few nearest vertices.
  constexpr size_t K = 8;
  int ids[K];
  double d2[K];
  const size_t found = nearestAllowed(p, excluded, K, ids, d2);
  SurfaceHit best;
  best.dist2 = std::numeric_limits<double>::infinity();
  // The nearest vertices are neighbours, so their fans overlap: each
  // triangle is tested once (a repeat could never be strictly closer, so
  // skipping it changes no result). Past the list's room, repeats are
  // simply tested again.
  constexpr size_t kRoom = 96;
  int tested[kRoom];
  size_t testedCount = 0;
  const unsigned excludedBit = excluded != NoSide ? 1u << excluded : 0u;
  double bestDist = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < found; ++k)
    for (int i = around_.start[static_cast<size_t>(ids[k])]; i < around_.start[static_cast<size_t>(ids[k]) + 1]; ++i) {
      const int ti = around_.tri[static_cast<size_t>(i)];
      if (std::find(tested, tested + testedCount, ti) != tested + testedCount) continue;
      if (testedCount < kRoom) tested[testedCount++] = ti;
      if (triSides_[static_cast<size_t>(ti)] & excludedBit) continue;
      // No point of the triangle is nearer than its bounding sphere: one
      // that cannot beat the best so far is skipped (it could never have
      // replaced it), which leaves ~5 of the ~25 triangles to the full test.
      // The margin keeps rounding from skipping a tie.
      const TriangleGeometry& g = geometry_[static_cast<size_t>(ti)];
      const double reach = g.radius + bestDist;
      if ((g.centre - p).squaredNorm() > reach * reach * (1 + 1e-9)) continue;
      if (normal && (!(g.normalLength > 0) || g.normal.dot(*normal) < cosMax * g.normalLength)) continue;
      const auto& c = corner_[static_cast<size_t>(ti)];
      const Vec3 &a = position_[static_cast<size_t>(c[0])], &b = position_[static_cast<size_t>(c[1])],
                 &e = position_[static_cast<size_t>(c[2])];
      const auto w = closestOnTriangle(p, a, b, e);
      const Vec3 q = w[0] * a + w[1] * b + w[2] * e;
      const double d = (q - p).squaredNorm();
      if (d < best.dist2) {
        best = {original_[static_cast<size_t>(ti)], w, q, d};
        bestDist = std::sqrt(d);
      }
    }
  return best;
}

SurfaceHit SurfaceIndex::alongNormal(const Vec3& p, const Vec3& normal, double reach, int side) const {
  const int excluded = oppositeSide(side);
  const unsigned excludedBit = excluded != NoSide ? 1u << excluded : 0u;
  // The line meets the surface within reach of p, so near p's nearest
  // vertices; 16 of them cover a fan or two around the foot.
  constexpr size_t K = 16;
  int ids[K];
  double d2[K];
  const size_t found = nearestAllowed(p, excluded, K, ids, d2);
  SurfaceHit best;
  double bestT = reach;
  for (size_t k = 0; k < found; ++k)
    for (int i = around_.start[static_cast<size_t>(ids[k])]; i < around_.start[static_cast<size_t>(ids[k]) + 1]; ++i) {
      const int ti = around_.tri[static_cast<size_t>(i)];
      if (triSides_[static_cast<size_t>(ti)] & excludedBit) continue;
      const TriangleGeometry& g = geometry_[static_cast<size_t>(ti)];
      if (!(g.normalLength > 0) || g.normal.dot(normal) <= 0) continue;
      const auto& c = corner_[static_cast<size_t>(ti)];
      const Vec3 &a = position_[static_cast<size_t>(c[0])], &b = position_[static_cast<size_t>(c[1])],
                 &e = position_[static_cast<size_t>(c[2])];
      // Moeller-Trumbore: p + t n = a + u (b - a) + v (e - a).
      const Vec3 e1 = b - a, e2 = e - a, pv = normal.cross(e2);
      const double det = e1.dot(pv);
      if (det == 0) continue;
      const Vec3 tv = p - a;
      const double u = tv.dot(pv) / det;
      if (u < 0 || u > 1) continue;
      const Vec3 qv = tv.cross(e1);
      const double v = normal.dot(qv) / det;
      if (v < 0 || u + v > 1) continue;
      const double t = e2.dot(qv) / det;
      if (std::abs(t) >= bestT) continue;
      bestT = std::abs(t);
      best = {original_[static_cast<size_t>(ti)], {1 - u - v, u, v}, p + t * normal, t * t};
    }
  return best;
}

bool SurfaceIndex::onBoundary(const SurfaceHit& h) const {
  if (h.tri < 0) return false;
  const auto& t = (*tris_)[static_cast<size_t>(h.tri)];
  for (int k = 0; k < 3; ++k)
    if (h.bary[k] > 1e-9 && !boundary_[static_cast<size_t>(t[k])]) return false;
  return true;
}

}  // namespace ft
