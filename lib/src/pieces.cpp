// Several pieces (issue 6): see pieces.h for the rules.
#include "pieces.h"

#include "facetransfer/normalize.h"
#include "surface_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

namespace ft {

std::vector<std::array<int, 3>> welded(const std::vector<std::array<int, 3>>& tris, const std::vector<int>& rep) {
  std::vector<std::array<int, 3>> w(tris.size());
  for (size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) w[t][static_cast<size_t>(k)] = rep[static_cast<size_t>(tris[t][static_cast<size_t>(k)])];
  return w;
}

namespace {

int findRoot(std::vector<int>& parent, int v) {
  while (parent[static_cast<size_t>(v)] != v) {
    parent[static_cast<size_t>(v)] = parent[static_cast<size_t>(parent[static_cast<size_t>(v)])];
    v = parent[static_cast<size_t>(v)];
  }
  return v;
}


// A rigid motion x -> R (x - from) + to.
struct Rigid {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vec3 from = Vec3::Zero(), to = Vec3::Zero();
  Vec3 displacement(const Vec3& x) const { return R * (x - from) + to - x; }
};

// Weighted Kabsch: the rotation and shift best taking p onto p + d.
Rigid kabsch(const Points& p, const std::vector<int>& ids, const Points& d, const std::vector<double>& w) {
  Rigid r;
  double sum = 0;
  for (size_t i = 0; i < ids.size(); ++i) {
    const auto v = static_cast<size_t>(ids[i]);
    r.from += w[i] * p[v];
    r.to += w[i] * (p[v] + d[v]);
    sum += w[i];
  }
  if (!(sum > 0)) return {};
  r.from /= sum;
  r.to /= sum;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < ids.size(); ++i) {
    const auto v = static_cast<size_t>(ids[i]);
    H += w[i] * (p[v] + d[v] - r.to) * (p[v] - r.from).transpose();
  }
  r.R = kabschRotation(H);
  return r;
}

// The rigid motion most of the anchors agree on: a pose that lifts the brows
// or pulls the lip corners moves some of the skull's anchors, but not the
// skull. Iteratively reweighted (Cauchy weights of scale sigma), once from
// "no motion" and once from the plain least-squares fit; the lower robust
// cost wins. A small sigma (0.2% of the face length) picks the agreeing
// anchors sharply: on the full ICT head, 0.5% left the lower teeth moving
// 1.4 mm in a smile and the eyeballs 0.1 mm, against 1.2 and 0.05 mm.
Rigid robustRigid(const Points& p, const std::vector<int>& ids, const Points& d, double sigma) {
  if (ids.size() < 3) return {};
  std::vector<double> w(ids.size(), 1.0);
  auto cost = [&](const Rigid& r) {
    double c = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
      const auto v = static_cast<size_t>(ids[i]);
      c += std::log1p((r.displacement(p[v]) - d[v]).squaredNorm() / (sigma * sigma));
    }
    return c;
  };
  Rigid best;
  double bestCost = cost(best);
  for (int start = 0; start < 2; ++start) {
    Rigid r = start == 0 ? Rigid{} : kabsch(p, ids, d, w);
    for (int it = 0; it < 10; ++it) {
      for (size_t i = 0; i < ids.size(); ++i) {
        const auto v = static_cast<size_t>(ids[i]);
        w[i] = 1.0 / (1.0 + (r.displacement(p[v]) - d[v]).squaredNorm() / (sigma * sigma));
      }
      r = kabsch(p, ids, d, w);
    }
    const double c = cost(r);
    if (c < bestCost) best = r, bestCost = c;
    std::fill(w.begin(), w.end(), 1.0);
  }
  return best;
}

}  // namespace

size_t PieceSplit::faceVertexCount() const {
  size_t n = 0;
  for (size_t v = 0; v < piece.size(); ++v) n += onFace(v);
  return n;
}

PieceSplit splitPieces(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                       const std::vector<int>& keyPoints, bool weldCopies) {
  const size_t n = positions.size();
  std::vector<int> rep(n);
  if (weldCopies) rep = coincidentRepresentatives(positions);
  else std::iota(rep.begin(), rep.end(), 0);
  const auto wt = welded(tris, rep);
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> used(n, 0);
  for (const auto& t : wt) {
    for (int v : t) used[static_cast<size_t>(v)] = 1;
    const int a = findRoot(parent, t[0]);
    for (int k = 1; k < 3; ++k) {
      const int b = findRoot(parent, t[static_cast<size_t>(k)]);
      if (a != b) parent[static_cast<size_t>(b)] = a;
    }
  }
  PieceSplit s;
  s.piece.assign(n, -1);
  s.representative = rep;
  std::vector<int> idOfRoot(n, -1);
  for (size_t v = 0; v < n; ++v) {
    const auto r = static_cast<size_t>(rep[v]);
    if (!used[r]) continue;
    const auto root = static_cast<size_t>(findRoot(parent, static_cast<int>(r)));
    if (idOfRoot[root] < 0) idOfRoot[root] = s.count++;
    s.piece[v] = idOfRoot[root];
  }
  s.face.assign(static_cast<size_t>(s.count), 0);
  for (int k : keyPoints)
    if (s.piece[static_cast<size_t>(k)] >= 0) s.face[static_cast<size_t>(s.piece[static_cast<size_t>(k)])] = 1;
  // Closed: every welded edge shared by two triangles or more.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * wt.size());
  for (const auto& t : wt)
    for (int k = 0; k < 3; ++k) {
      int a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
      if (a > b) std::swap(a, b);
      if (a != b) edges.emplace_back(a, b);
    }
  std::sort(edges.begin(), edges.end());
  s.closed.assign(static_cast<size_t>(s.count), 1);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) s.closed[static_cast<size_t>(s.piece[static_cast<size_t>(edges[i].first)])] = 0;
    i = j;
  }
  return s;
}

std::vector<std::array<int, 3>> faceTriangles(const PieceSplit& s, const std::vector<std::array<int, 3>>& tris) {
  std::vector<std::array<int, 3>> out;
  out.reserve(tris.size());
  for (const auto& t : tris)
    if (s.onFace(static_cast<size_t>(t[0]))) out.push_back(t);
  return out;
}

std::vector<int> nearestAlongEdges(const Points& x, const Adjacency& adj, const std::vector<int>& sources, double reach) {
  const size_t n = x.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> nearest(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (size_t i = 0; i < sources.size(); ++i) {
    const auto v = static_cast<size_t>(sources[i]);
    if (nearest[v] >= 0) continue;
    dist[v] = 0, nearest[v] = static_cast<int>(i), queue.emplace(0.0, sources[i]);
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[static_cast<size_t>(v)]) continue;
    for (int k = adj.start[static_cast<size_t>(v)]; k < adj.start[static_cast<size_t>(v) + 1]; ++k) {
      const auto u = static_cast<size_t>(adj.nbr[static_cast<size_t>(k)]);
      const double du = d + (x[u] - x[static_cast<size_t>(v)]).norm();
      if (du > reach || du >= dist[u]) continue;
      dist[u] = du;
      nearest[u] = nearest[static_cast<size_t>(v)];
      queue.emplace(du, static_cast<int>(u));
    }
  }
  return nearest;
}

std::vector<int> nearestCoveredAlongSurface(const Points& x, const std::vector<std::array<int, 3>>& tris,
                                            const std::vector<int>& rep, const std::vector<char>& covered) {
  const size_t n = x.size();
  // Paths run on the welded surface; each source stands for its first covered copy.
  std::vector<int> sources, coveredVertex;
  for (size_t v = 0; v < n; ++v)
    if (covered[v]) sources.push_back(rep[v]), coveredVertex.push_back(static_cast<int>(v));
  const std::vector<int> nearest = nearestAlongEdges(x, vertexAdjacency(n, welded(tris, rep)), sources);
  std::vector<int> out(n, -1);
  for (size_t v = 0; v < n; ++v) {
    const int i = nearest[static_cast<size_t>(rep[v])];
    if (!covered[v] && i >= 0) out[v] = coveredVertex[static_cast<size_t>(i)];
  }
  return out;
}

RigidFollow::RigidFollow(const Points& neutral, const Vec3& up, const Vec3& mouth, const Vec3& chin, double scale,
                         const std::vector<char>& covered, const PieceSplit& pieces, const std::vector<double>& share)
    : neutral_(neutral), sigma_(0.002 * scale) {
  // Anchors: the face the base covers, away from the mouth (whose lips move
  // on their own). Below it only the chin and jaw line, not the neck.
  const double margin = 0.08 * scale, jawReach = 0.3 * scale, ramp = 0.05 * scale;
  auto height = [&](const Vec3& p) { return (p - mouth).dot(up); };
  for (size_t v = 0; v < neutral.size(); ++v) {
    if (!covered[v]) continue;
    const double h = height(neutral[v]);
    if (h > margin) skull_.push_back(static_cast<int>(v));
    else if (h < -margin && (neutral[v] - chin).norm() < jawReach) jaw_.push_back(static_cast<int>(v));
  }
  // A closed piece is rigid: it leans one way by its centre's height.
  std::vector<double> pieceHeight(static_cast<size_t>(pieces.count), 0.0), pieceCount(pieceHeight.size(), 0.0);
  for (size_t v = 0; v < neutral.size(); ++v)
    if (pieces.piece[v] >= 0) {
      pieceHeight[static_cast<size_t>(pieces.piece[v])] += height(neutral[v]);
      pieceCount[static_cast<size_t>(pieces.piece[v])] += 1;
    }
  for (size_t v = 0; v < neutral.size(); ++v) {
    if (!(share[v] > 0)) continue;
    const int p = pieces.piece[v];
    const double h = p >= 0 && pieces.closed[static_cast<size_t>(p)]
                         ? pieceHeight[static_cast<size_t>(p)] / pieceCount[static_cast<size_t>(p)]
                         : height(neutral[v]);
    vertices_.push_back(static_cast<int>(v));
    jawWeight_.push_back(std::clamp(0.5 - h / (2 * ramp), 0.0, 1.0));
    share_.push_back(share[v]);
  }
}

size_t RigidFollow::jawVertices() const {
  return static_cast<size_t>(std::count_if(jawWeight_.begin(), jawWeight_.end(), [](double w) { return w > 0.5; }));
}

void RigidFollow::apply(Points& disp) const {
  if (vertices_.empty()) return;
  const Rigid skull = robustRigid(neutral_, skull_, disp, sigma_);
  const Rigid jaw = jaw_.size() >= 3 ? robustRigid(neutral_, jaw_, disp, sigma_) : skull;
  for (size_t i = 0; i < vertices_.size(); ++i) {
    const auto v = static_cast<size_t>(vertices_[i]);
    const double w = jawWeight_[i];
    disp[v] += share_[i] * ((1 - w) * skull.displacement(neutral_[v]) + w * jaw.displacement(neutral_[v]));
  }
}

}  // namespace ft
