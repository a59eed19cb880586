// Seams stay seams (issue 7, step 2): the sides of the mouth and eye
// openings, taken from the openings' own boundary loops.
//
// The first version took the sides from the landmarks' geodesic regions. A
// lid landmark placed 3 mm off then bent its region around the eye corner,
// and the fit was forbidden the right matches there (blinks with such
// landmarks reached E_rel 0.17; with no sides at all, 0.16). The rims of an
// opening are a property of the mesh: the loop's two corners, its two points
// farthest apart, cut it into an upper and a lower rim, and the landmarks only
// say which loop is the mouth and which an eye.
#include "facetransfer/registration.h"

#include "facetransfer/landmarks.h"
#include "pieces.h"

#include <algorithm>
#include <map>
#include <set>

namespace ft {
namespace {

// Key points: the 14 landmarks, then the forehead and chin scale points.
constexpr size_t kForehead = 14, kChin = 15;

// The vertices of each boundary loop, with the boundary edges between them.
struct BoundaryLoops {
  std::vector<std::vector<int>> loops;
  std::vector<std::vector<int>> next;  ///< per vertex: its boundary neighbours (empty off the boundary)
};

BoundaryLoops boundaryLoops(size_t n, const std::vector<std::array<int, 3>>& tris) {
  // Every edge once per triangle, sorted: an edge that appears once is on the boundary.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * tris.size());
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<size_t>(k)], b = t[static_cast<size_t>((k + 1) % 3)];
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  BoundaryLoops out;
  out.next.resize(n);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) {
      out.next[static_cast<size_t>(edges[i].first)].push_back(edges[i].second);
      out.next[static_cast<size_t>(edges[i].second)].push_back(edges[i].first);
    }
    i = j;
  }
  // The boundary edges split into simple cycles: where two loops share a
  // vertex (a lash glued to a lid rim by one corner), each is a loop of its
  // own rather than one loop that touches itself, which has no rims. Each
  // walk follows unused edges and cuts out a cycle whenever it comes back
  // to a vertex on its path.
  std::vector<std::vector<char>> used(n);
  for (size_t v = 0; v < n; ++v) used[v].assign(out.next[v].size(), 0);
  auto useEdge = [&](int a, int b) {
    for (size_t k = 0; k < out.next[static_cast<size_t>(a)].size(); ++k)
      if (out.next[static_cast<size_t>(a)][k] == b && !used[static_cast<size_t>(a)][k]) {
        used[static_cast<size_t>(a)][k] = 1;
        return;
      }
  };
  std::vector<int> onPath(n, -1);
  for (size_t v = 0; v < n; ++v) {
    if (std::find(used[v].begin(), used[v].end(), 0) == used[v].end()) continue;  // no boundary edge left here
    std::vector<int> path{static_cast<int>(v)};
    onPath[v] = 0;
    for (;;) {
      const auto at = static_cast<size_t>(path.back());
      int w = -1;
      for (size_t k = 0; k < out.next[at].size() && w < 0; ++k)
        if (!used[at][k]) used[at][k] = 1, w = out.next[at][k];
      if (w < 0) break;
      useEdge(w, static_cast<int>(at));
      const auto wi = static_cast<size_t>(w);
      if (onPath[wi] < 0) {
        onPath[wi] = static_cast<int>(path.size());
        path.push_back(w);
        continue;
      }
      // Back on the path: the part from w on is a cycle; w stays on the path.
      std::vector<int> loop(path.begin() + onPath[wi], path.end());
      for (size_t k = static_cast<size_t>(onPath[wi]) + 1; k < path.size(); ++k) onPath[static_cast<size_t>(path[k])] = -1;
      path.resize(static_cast<size_t>(onPath[wi]) + 1);
      out.loops.push_back(std::move(loop));
    }
    // An open chain (a non-manifold boundary) is kept as a loop as well.
    if (path.size() > 1) out.loops.push_back(path);
    for (int u : path) onPath[static_cast<size_t>(u)] = -1;
  }
  return out;
}

// The loop nearest to `p`, or -1 when none comes within `limit`.
int nearestLoop(const BoundaryLoops& b, const Points& x, const Vec3& p, double limit, const std::vector<char>& taken) {
  int best = -1;
  double bestD = limit;
  for (size_t l = 0; l < b.loops.size(); ++l) {
    if (taken[l]) continue;
    for (int v : b.loops[l]) {
      const double d = (x[static_cast<size_t>(v)] - p).norm();
      if (d < bestD) bestD = d, best = static_cast<int>(l);
    }
  }
  return best;
}

// The two rims of a loop between its corners, upper first, each in order
// from the corner further along -across to the other; empty when the loop
// does not split into exactly two rims (a loop that touches itself).
OpeningRims rims(const BoundaryLoops& b, const std::vector<int>& loop, const Points& x, const Vec3& up,
                 const Vec3& across) {
  size_t ca = 0, cb = 0;
  double far = -1;
  for (size_t i = 0; i < loop.size(); ++i)
    for (size_t j = i + 1; j < loop.size(); ++j) {
      const double d = (x[static_cast<size_t>(loop[i])] - x[static_cast<size_t>(loop[j])]).squaredNorm();
      if (d > far) far = d, ca = i, cb = j;
    }
  int cornerA = loop[ca], cornerB = loop[cb];
  if ((x[static_cast<size_t>(cornerB)] - x[static_cast<size_t>(cornerA)]).dot(across) < 0) std::swap(cornerA, cornerB);
  std::vector<std::vector<int>> parts;
  std::map<int, char> seen;
  for (int v : loop) seen[v] = (v == cornerA || v == cornerB);
  for (int v : loop) {
    if (seen[v]) continue;
    std::vector<int> part, stack{v};
    seen[v] = 1;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      part.push_back(u);
      for (int w : b.next[static_cast<size_t>(u)]) {
        auto it = seen.find(w);
        if (it != seen.end() && !it->second) it->second = 1, stack.push_back(w);
      }
    }
    parts.push_back(std::move(part));
  }
  if (parts.size() != 2) return {};
  // Each rim walked from the vertex next to corner A; a rim that does not
  // walk through (a loop that touches itself) leaves the opening without.
  for (auto& part : parts) {
    std::set<int> left(part.begin(), part.end());  // not walked yet
    std::vector<int> path;
    int at = -1;
    for (int w : b.next[static_cast<size_t>(cornerA)])
      if (left.count(w) && (at < 0 || w < at)) at = w;
    while (at >= 0) {
      path.push_back(at);
      left.erase(at);
      const int from = at;
      at = -1;
      for (int w : b.next[static_cast<size_t>(from)])
        if (left.count(w)) at = w;
    }
    if (!left.empty()) return {};
    part = std::move(path);
  }
  auto height = [&](const std::vector<int>& part) {
    double h = 0;
    for (int v : part) h += x[static_cast<size_t>(v)].dot(up);
    return h / static_cast<double>(part.size());
  };
  if (height(parts[0]) < height(parts[1])) std::swap(parts[0], parts[1]);
  OpeningRims out;
  out.upper = std::move(parts[0]);
  out.lower = std::move(parts[1]);
  out.corners = {cornerA, cornerB};
  return out;
}

// The rims of the mouth and eye openings on the welded triangles `wt`.
std::array<OpeningRims, 3> rimsOf(const Points& x, const std::vector<std::array<int, 3>>& wt,
                                  const std::vector<int>& keyPoints) {
  std::array<OpeningRims, 3> out;
  if (keyPoints.size() <= kChin) return out;
  const BoundaryLoops b = boundaryLoops(x.size(), wt);
  const auto at = [&](int k) { return x[static_cast<size_t>(keyPoints[static_cast<size_t>(k)])]; };
  const Vec3 upVec = at(kForehead) - at(kChin);
  const double faceLength = upVec.norm();
  if (!(faceLength > 0)) return out;
  const Vec3 up = upVec / faceLength;
  // From the face's right to its left, by the eyes' landmarks.
  const Vec3 across = at(lm::UpperLeftEyelid) + at(lm::LowerLeftEyelid) - at(lm::UpperRightEyelid) -
                      at(lm::LowerRightEyelid);

  // Each opening by the midpoint of its two landmarks: the lips' centres, or
  // one eye's upper and lower lid. It must be within 12% of the face length
  // of the loop (a face whose eyes are closed, without holes, has no eye
  // loop); on the ICT faces the mouth's is 7%, the eyes' 4 to 5% away.
  const std::array<int, 2> openings[] = {{lm::UpperLip, lm::LowerLip},
                                         {lm::UpperRightEyelid, lm::LowerRightEyelid},
                                         {lm::UpperLeftEyelid, lm::LowerLeftEyelid}};
  std::vector<char> taken(b.loops.size(), 0);
  for (size_t o = 0; o < 3; ++o) {
    const int l = nearestLoop(b, x, 0.5 * (at(openings[o][0]) + at(openings[o][1])), 0.12 * faceLength, taken);
    if (l < 0) continue;
    taken[static_cast<size_t>(l)] = 1;
    out[o] = rims(b, b.loops[static_cast<size_t>(l)], x, up, across);
  }
  return out;
}

// The sides on the welded triangles `wt`, from the openings' rims.
std::vector<signed char> sidesOf(const Points& x, const std::vector<std::array<int, 3>>& wt,
                                 const std::vector<int>& representative, const std::array<OpeningRims, 3>& rim,
                                 double reach) {
  const size_t n = x.size();
  std::vector<signed char> side(n, NoSide);
  const signed char sideOf[3][2] = {{UpperLipSide, LowerLipSide},
                                    {UpperRightLidSide, LowerRightLidSide},
                                    {UpperLeftLidSide, LowerLeftLidSide}};
  std::vector<int> sources;
  for (size_t o = 0; o < 3; ++o)
    for (int r = 0; r < 2; ++r)
      for (int v : r == 0 ? rim[o].upper : rim[o].lower) {
        side[static_cast<size_t>(v)] = sideOf[o][r];
        sources.push_back(v);
      }

  // Every vertex within `reach` of a rim along the surface takes the side of
  // the nearest one. Distances along edges never cross an opening, so the
  // upper lip is reached from the upper rim first however close the lower is.
  const std::vector<int> nearest = nearestAlongEdges(x, vertexAdjacency(n, wt), sources, reach);
  for (size_t v = 0; v < n; ++v)
    if (nearest[v] >= 0) side[v] = side[static_cast<size_t>(sources[static_cast<size_t>(nearest[v])])];
  // Copies at seams are the same point of the surface.
  for (size_t v = 0; v < n; ++v) side[v] = side[static_cast<size_t>(representative[v])];
  return side;
}

}  // namespace

std::array<OpeningRims, 3> openingRims(const Points& x, const std::vector<std::array<int, 3>>& tris,
                                       const std::vector<int>& representative, const std::vector<int>& keyPoints) {
  return rimsOf(x, welded(tris, representative), keyPoints);
}

std::optional<Vec3> openingCentre(const Points& x, const OpeningRims& o) {
  if (o.upper.empty() || o.lower.empty() || o.corners[0] < 0 || o.corners[1] < 0) return std::nullopt;
  std::vector<int> loop{o.corners[0]};
  loop.insert(loop.end(), o.upper.begin(), o.upper.end());
  loop.push_back(o.corners[1]);
  loop.insert(loop.end(), o.lower.rbegin(), o.lower.rend());
  Vec3 sum = Vec3::Zero();
  double length = 0;
  for (size_t k = 0; k < loop.size(); ++k) {
    const Vec3& a = x[static_cast<size_t>(loop[k])];
    const Vec3& b = x[static_cast<size_t>(loop[(k + 1) % loop.size()])];
    const double l = (b - a).norm();
    sum += 0.5 * l * (a + b);
    length += l;
  }
  if (!(length > 0)) return std::nullopt;
  return sum / length;
}

std::vector<signed char> openingSides(const Points& x, const std::vector<std::array<int, 3>>& tris,
                                      const std::vector<int>& representative, const std::array<OpeningRims, 3>& rims,
                                      double reach) {
  return sidesOf(x, welded(tris, representative), representative, rims, reach);
}

std::vector<signed char> openingSides(const Points& x, const std::vector<std::array<int, 3>>& tris,
                                      const std::vector<int>& representative, const std::vector<int>& keyPoints,
                                      double reach) {
  const std::vector<std::array<int, 3>> wt = welded(tris, representative);
  return sidesOf(x, wt, representative, rimsOf(x, wt, keyPoints), reach);
}

void dropOneSidedSeams(std::vector<signed char>& a, std::vector<signed char>& b) {
  auto has = [](const std::vector<signed char>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); };
  for (int upper : {UpperLipSide, UpperRightLidSide, UpperLeftLidSide}) {
    if (has(a, upper) == has(b, upper)) continue;
    for (auto* sides : {&a, &b})
      for (auto& x : *sides)
        if (x == upper || x == upper + 1) x = NoSide;
  }
}

}  // namespace ft
