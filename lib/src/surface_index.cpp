#include "surface_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

namespace ft {

std::vector<char> boundaryVertices(size_t vertexCount, const std::vector<std::array<int, 3>>& tris) {
  // An edge used by exactly one triangle is a boundary edge.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(tris.size() * 3);
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  std::vector<char> out(vertexCount, 0);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) out[static_cast<size_t>(edges[i].first)] = out[static_cast<size_t>(edges[i].second)] = 1;
    i = j;
  }
  return out;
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
  // Triangles by undirected edge, to walk each piece across its edges.
  std::vector<std::tuple<int, int, int>> edges;  // (min, max, triangle)
  edges.reserve(t.size() * 3);
  for (size_t i = 0; i < t.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int a = t[i][k], b = t[i][(k + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b), static_cast<int>(i));
    }
  std::sort(edges.begin(), edges.end());
  std::vector<std::vector<int>> nbr(t.size());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && std::get<0>(edges[j]) == std::get<0>(edges[i]) &&
           std::get<1>(edges[j]) == std::get<1>(edges[i]))
      ++j;
    if (j - i == 2) {  // a manifold edge; non-manifold ones decide nothing
      nbr[static_cast<size_t>(std::get<2>(edges[i]))].push_back(std::get<2>(edges[i + 1]));
      nbr[static_cast<size_t>(std::get<2>(edges[i + 1]))].push_back(std::get<2>(edges[i]));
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
      for (int nb : nbr[cur]) {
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

SurfaceIndex::SurfaceIndex(const std::vector<std::array<int, 3>>& tris, std::vector<signed char> sides,
                           size_t vertexCount)
    : tris_(&tris), sides_(std::move(sides)), around_(vertexTriangles(vertexCount, tris)),
      boundary_(boundaryVertices(vertexCount, tris)) {
  if (sides_.size() != vertexCount) sides_.assign(vertexCount, NoSide);
  static_assert(kSeamSideCount <= 8, "side bits must fit a byte");
  triSides_.resize(tris.size());
  for (size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) triSides_[t] |= static_cast<unsigned char>(1u << sides_[static_cast<size_t>(tris[t][k])]);
}

void SurfaceIndex::build(const Points& positions) {
  positions_ = &positions;
  const auto& tris = *tris_;
  triNormal_.resize(tris.size());
  triNormalLength_.resize(tris.size());
  triCentre_.resize(tris.size());
  triRadius_.resize(tris.size());
  for (size_t t = 0; t < tris.size(); ++t) {
    const Vec3& a = positions[static_cast<size_t>(tris[t][0])];
    triNormal_[t] = (positions[static_cast<size_t>(tris[t][1])] - a).cross(positions[static_cast<size_t>(tris[t][2])] - a);
    triNormalLength_[t] = triNormal_[t].norm();
    Vec3 c = Vec3::Zero();
    for (int k = 0; k < 3; ++k) c += positions[static_cast<size_t>(tris[t][k])];
    triCentre_[t] = c / 3.0;
    double r2 = 0;
    for (int k = 0; k < 3; ++k) r2 = std::max(r2, (positions[static_cast<size_t>(tris[t][k])] - triCentre_[t]).squaredNorm());
    triRadius_[t] = std::sqrt(r2);
  }
  // One tree for every side: a query leaves out the excluded side's points
  // as it searches (PointTree::nearestWhere), which costs less than building
  // a tree per side (7 of them, rebuilt at each affine iteration for the base).
  Points pts;
  std::vector<int> ids;
  pts.reserve(positions.size());
  ids.reserve(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    if (around_.start[v] == around_.start[v + 1]) continue;  // not on any triangle
    pts.push_back(positions[v]);
    ids.push_back(static_cast<int>(v));
  }
  tree_ = std::make_unique<PointTree>(std::move(pts), std::move(ids));
}

SurfaceHit SurfaceIndex::closest(const Vec3& p, int side, const Vec3* normal, double cosMax) const {
  const int excluded = oppositeSide(side);
  const Points& x = *positions_;
  // On a face mesh the closest surface point lies on a triangle around one of
  // the few nearest vertices.
  constexpr size_t K = 8;
  int ids[K];
  double d2[K];
  const size_t found = excluded == NoSide
                           ? tree_->nearest(p, K, ids, d2)
                           : tree_->nearestWhere(p, K, ids, d2, [&](int v) { return sides_[static_cast<size_t>(v)] != excluded; });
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
    for (int i = around_.start[ids[k]]; i < around_.start[ids[k] + 1]; ++i) {
      const int ti = around_.tri[i];
      if (std::find(tested, tested + testedCount, ti) != tested + testedCount) continue;
      if (testedCount < kRoom) tested[testedCount++] = ti;
      if (triSides_[static_cast<size_t>(ti)] & excludedBit) continue;
      // No point of the triangle is nearer than its bounding sphere: one
      // that cannot beat the best so far is skipped (it could never have
      // replaced it), which leaves ~5 of the ~25 triangles to the full test.
      // The margin keeps rounding from skipping a tie.
      const double reach = triRadius_[static_cast<size_t>(ti)] + bestDist;
      if ((triCentre_[static_cast<size_t>(ti)] - p).squaredNorm() > reach * reach * (1 + 1e-9)) continue;
      const auto& t = (*tris_)[static_cast<size_t>(ti)];
      if (normal) {
        const double len = triNormalLength_[static_cast<size_t>(ti)];
        if (!(len > 0) || triNormal_[static_cast<size_t>(ti)].dot(*normal) < cosMax * len) continue;
      }
      const auto w = closestOnTriangle(p, x[t[0]], x[t[1]], x[t[2]]);
      const Vec3 q = w[0] * x[t[0]] + w[1] * x[t[1]] + w[2] * x[t[2]];
      const double d = (q - p).squaredNorm();
      if (d < best.dist2) {
        best = {ti, w, q, d};
        bestDist = std::sqrt(d);
      }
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
