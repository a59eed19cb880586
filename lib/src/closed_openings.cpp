// Closed-over openings reopened for the fit (issue 7: blinks and landmark
// noise on every target).
//
// A head whose eye openings are closed over by triangles (scanned heads,
// some game heads, the bench's closed-eyes) has no rim to hold its lids, so
// only the lid landmarks place them, and landmarks 3 mm off took the blink
// with them: closed-eyes + landmark noise on dev_remesh_id, seed 9,
// eyeBlink_R 0.480 (0.080 with the eyes open). The closing is still in the
// surface: the lid turns in at its margin, and the patch across the
// opening faces another way than the lid around it. On the ICT heads closed
// over, every closing triangle lies within 43 degrees of the patch's mean
// normal and every lid triangle next to it 66 degrees or more away. So
// patches are grown from near the eye's middle over triangles that face the
// way they do; of those that stay small and interior, are about as wide as
// the base's eye and span about as much, the largest is taken out of the
// fit: its outline is then the eye's opening, as on an open head. Where the
// closing continues the lids without a fold (the demo head's, flush with its
// lids) or a coarse mesh's triangles straddle the fold (the bench's
// closed-eyes + coarse-even), no patch qualifies and the eye stays closed.
//
// A closed mouth the same: its closing (ICT: within 63 degrees of its mean,
// the lips around it 111 or more away; the mouth wraps further round the
// face than an eye) is taken out too. Without it, stage 1 had no rims to
// hold the fit and landmark noise slid it as before they did: closed-mouth
// + noise, seeds 1 to 10, dev_remesh_id 0.0279 clean to 0.0584 (seed 9).
#include "facetransfer/registration.h"

#include "facetransfer/landmarks.h"
#include "pieces.h"

#include <algorithm>
#include <cmath>
#include <queue>

namespace ft {
namespace {

constexpr size_t kForehead = 14, kChin = 15;
// A closing triangle faces within this of the patch's mean normal: the
// mouth's, then the eyes' (ICT: 63 and 43 degrees at most; the lips next
// to it 111 or more, the lids 66 or more).
constexpr double kFacingDeg[3] = {85, 55, 55};
// Every triangle across a closing's outline faces at least this far from
// its mean (ICT: lips 107 degrees or more, lids 66 or more; a patch stuck
// part way across dev_dense_id's mouth, or one across its mouth decimated by
// quadric error, 87 and 91).
constexpr double kFoldDeg[3] = {100, 60, 60};
// How far from the opening's middle a patch may reach, as a share of the
// base opening's width (ICT: an eye is 0.168 of the face length wide), and
// where seeds are taken, as a share of the face length: the mouth's, then
// the eyes'. The lip landmarks sit on the lips' outer edges, in front of the
// mouth's closing (dev_dense_id: 1.2 cm, 0.08, from the nearest closing
// triangle's centre); the lid landmarks on the lid margins.
constexpr double kPatchReach = 0.9, kSeedReach[3] = {0.12, 0.08, 0.08};
constexpr int kMaxSeeds = 64;
// A closing spans at least this share of the base's opening (ICT: 0.84 to
// 1.02 of it; lid strips 0.27 or less).
constexpr double kLeastArea = 0.5;

}  // namespace

std::array<OpeningSize, 3> openingSizes(const Points& x, const std::vector<int>& keyPoints,
                                        const std::array<OpeningRims, 3>& rims) {
  std::array<OpeningSize, 3> out{};
  if (keyPoints.size() <= kChin) return out;
  const double faceLength =
      (x[static_cast<size_t>(keyPoints[kForehead])] - x[static_cast<size_t>(keyPoints[kChin])]).norm();
  for (size_t o = 0; o < 3; ++o) {
    const OpeningRims& r = rims[o];
    if (r.upper.empty() || r.lower.empty() || r.corners[0] < 0 || r.corners[1] < 0 || !(faceLength > 0)) continue;
    // The loop: one corner, the upper rim, the other corner, the lower rim back.
    std::vector<int> loop{r.corners[0]};
    loop.insert(loop.end(), r.upper.begin(), r.upper.end());
    loop.push_back(r.corners[1]);
    loop.insert(loop.end(), r.lower.rbegin(), r.lower.rend());
    Vec3 g = Vec3::Zero();
    for (int v : loop) g += x[static_cast<size_t>(v)];
    g /= static_cast<double>(loop.size());
    double area = 0;  // of the fan from its centre, as the bench closes an opening
    for (size_t i = 0; i < loop.size(); ++i)
      area += 0.5 * (x[static_cast<size_t>(loop[i])] - g).cross(x[static_cast<size_t>(loop[(i + 1) % loop.size()])] - g).norm();
    out[o].width = (x[static_cast<size_t>(r.corners[0])] - x[static_cast<size_t>(r.corners[1])]).norm() / faceLength;
    out[o].area = area / (faceLength * faceLength);
  }
  return out;
}

std::vector<std::array<int, 3>> reopenClosedOpenings(const Points& x, const std::vector<std::array<int, 3>>& tris,
                                                     const std::vector<int>& representative,
                                                     const std::vector<int>& keyPoints,
                                                     const std::array<OpeningRims, 3>& rims,
                                                     const std::array<OpeningSize, 3>& base) {
  const auto closed = [&](size_t o) { return rims[o].upper.empty() && rims[o].lower.empty() && base[o].width > 0; };
  if (keyPoints.size() <= kChin || (!closed(0) && !closed(1) && !closed(2))) return tris;
  const auto at = [&](int k) { return x[static_cast<size_t>(keyPoints[static_cast<size_t>(k)])]; };
  const double faceLength = (at(kForehead) - at(kChin)).norm();
  if (!(faceLength > 0)) return tris;
  const std::vector<std::array<int, 3>> wt = welded(tris, representative);
  const size_t nt = wt.size();

  // Per triangle: unit normal, area, centre; and its neighbours across edges.
  std::vector<Vec3> normal(nt), centre(nt);
  std::vector<double> area(nt);
  for (size_t t = 0; t < nt; ++t) {
    const Vec3 &a = x[static_cast<size_t>(wt[t][0])], &b = x[static_cast<size_t>(wt[t][1])],
               &c = x[static_cast<size_t>(wt[t][2])];
    const Vec3 n = (b - a).cross(c - a);
    area[t] = 0.5 * n.norm();
    normal[t] = area[t] > 0 ? Vec3(n.normalized()) : Vec3::Zero();
    centre[t] = (a + b + c) / 3.0;
  }
  struct Edge {
    int a, b, tri;
    bool operator<(const Edge& o) const { return a != o.a ? a < o.a : b < o.b; }
  };
  std::vector<Edge> edges;
  edges.reserve(3 * nt);
  for (size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = wt[t][static_cast<size_t>(k)], b = wt[t][static_cast<size_t>((k + 1) % 3)];
      edges.push_back({std::min(a, b), std::max(a, b), static_cast<int>(t)});
    }
  std::sort(edges.begin(), edges.end());
  // Neighbours per triangle; -1 across a boundary edge (or a non-manifold one).
  std::vector<std::array<int, 3>> across(nt, {-1, -1, -1});
  auto slot = [&](size_t t, int a, int b) {
    for (int k = 0; k < 3; ++k) {
      const int p = wt[t][static_cast<size_t>(k)], q = wt[t][static_cast<size_t>((k + 1) % 3)];
      if (std::min(p, q) == a && std::max(p, q) == b) return k;
    }
    return 0;
  };
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b) ++j;
    if (j - i == 2) {
      const auto t0 = static_cast<size_t>(edges[i].tri), t1 = static_cast<size_t>(edges[i + 1].tri);
      across[t0][static_cast<size_t>(slot(t0, edges[i].a, edges[i].b))] = edges[i + 1].tri;
      across[t1][static_cast<size_t>(slot(t1, edges[i].a, edges[i].b))] = edges[i].tri;
    }
    i = j;
  }

  std::vector<char> removed(nt, 0);
  const std::array<int, 2> sides[] = {{lm::UpperLip, lm::LowerLip},
                                      {lm::UpperRightEyelid, lm::LowerRightEyelid},
                                      {lm::UpperLeftEyelid, lm::LowerLeftEyelid}};
  for (size_t o = 0; o < 3; ++o) {
    if (!closed(o)) continue;  // open, or the base has none
    const double cosFacing = std::cos(kFacingDeg[o] * M_PI / 180.0), cosFold = std::cos(kFoldDeg[o] * M_PI / 180.0);
    const double reach = kPatchReach * base[o].width * faceLength;
    const Vec3 middle = 0.5 * (at(sides[o][0]) + at(sides[o][1]));
    // Seeds: the triangles nearest the opening's middle. The landmarks may be
    // a few mm off it, and a seed on the lid grows a patch that runs away or a
    // strip of lid between two folds, so every seed within reach that no
    // patch holds yet is tried (up to kMaxSeeds).
    std::vector<std::pair<double, int>> seeds;
    for (size_t t = 0; t < nt; ++t) {
      const double d = (centre[t] - middle).norm();
      if (d < kSeedReach[o] * faceLength && !removed[t]) seeds.emplace_back(d, static_cast<int>(t));
    }
    std::sort(seeds.begin(), seeds.end());
    std::vector<char> tried(nt, 0);
    std::vector<int> found;
    double foundArea = 0;
    for (size_t s = 0, n = 0; s < seeds.size() && n < static_cast<size_t>(kMaxSeeds); ++s) {
      const int seed = seeds[s].second;
      if (tried[static_cast<size_t>(seed)]) continue;
      ++n;
      // Grown best-facing first, against the mean normal of what it holds
      // so far: a closing triangle met early from the patch's edge may face
      // away from the seed but not from the patch.
      std::vector<int> p;
      std::vector<char> in(nt, 0);
      Vec3 sum = Vec3::Zero();
      std::priority_queue<std::pair<double, int>> front;
      front.emplace(1.0, seed);
      bool escaped = false;
      while (!front.empty() && !escaped) {
        const int t = front.top().second;
        front.pop();
        const auto ti = static_cast<size_t>(t);
        if (in[ti]) continue;
        const double facing = p.empty() ? 1.0 : normal[ti].dot(sum.normalized());
        if (!front.empty() && facing < front.top().first) {  // stale: the mean has moved
          front.emplace(facing, t);
          continue;
        }
        if (facing < cosFacing) continue;  // faces away; another neighbour may offer it again
        in[ti] = 1;
        tried[ti] = 1;
        p.push_back(t);
        sum += normal[ti] * area[ti];
        if ((centre[ti] - middle).norm() > reach) escaped = true;
        for (int u : across[ti]) {
          // A closing patch is interior: it meets no edge of the mesh.
          if (u < 0) escaped = true;
          else if (!in[static_cast<size_t>(u)] && !removed[static_cast<size_t>(u)])
            front.emplace(normal[static_cast<size_t>(u)].dot(sum.normalized()), u);
        }
      }
      if (escaped || p.size() < 3) continue;
      // Its outline must close (every outline vertex on two outline edges),
      // and it must be about as wide as the base's opening and span about as
      // much: a strip of lid between two folds can be as wide, but on the
      // ICT heads spans a quarter of the closing or less. The largest wins.
      std::vector<std::pair<int, int>> outline;
      for (int t : p)
        for (int k = 0; k < 3; ++k) {
          const int u = across[static_cast<size_t>(t)][static_cast<size_t>(k)];
          if (u >= 0 && in[static_cast<size_t>(u)]) continue;
          outline.emplace_back(wt[static_cast<size_t>(t)][static_cast<size_t>(k)],
                               wt[static_cast<size_t>(t)][static_cast<size_t>((k + 1) % 3)]);
        }
      std::vector<int> ends;
      for (const auto& [a, b] : outline) ends.push_back(a), ends.push_back(b);
      std::sort(ends.begin(), ends.end());
      bool simple = true;
      for (size_t i = 0; i < ends.size(); i += 2)
        if (i + 1 >= ends.size() || ends[i] != ends[i + 1] || (i + 2 < ends.size() && ends[i + 2] == ends[i]))
          simple = false;
      if (!simple) continue;
      // And a fold all round: every triangle across the outline faces at
      // least kFoldDeg away from the patch (a patch stuck part way across a
      // closing, or one a decimation has cut across, meets some triangle
      // that faces its way).
      Vec3 mean = Vec3::Zero();
      for (int t : p) mean += normal[static_cast<size_t>(t)] * area[static_cast<size_t>(t)];
      mean.normalize();
      bool folded = true;
      for (int t : p)
        for (int u : across[static_cast<size_t>(t)])
          if (u >= 0 && !in[static_cast<size_t>(u)] && normal[static_cast<size_t>(u)].dot(mean) > cosFold) folded = false;
      if (!folded) continue;
      double width = 0;
      for (size_t i = 0; i < ends.size(); i += 2)
        for (size_t j = i + 2; j < ends.size(); j += 2)
          width = std::max(width, (x[static_cast<size_t>(ends[i])] - x[static_cast<size_t>(ends[j])]).norm());
      const double share = width / faceLength;
      if (share < 0.5 * base[o].width || share > 2.0 * base[o].width) continue;
      double a = 0;
      for (int t : p) a += area[static_cast<size_t>(t)];
      if (a < kLeastArea * base[o].area * faceLength * faceLength || a <= foundArea) continue;
      foundArea = a;
      found = std::move(p);
    }
    for (int t : found) removed[static_cast<size_t>(t)] = 1;
  }

  std::vector<std::array<int, 3>> out;
  out.reserve(nt);
  for (size_t t = 0; t < nt; ++t)
    if (!removed[t]) out.push_back(tris[t]);
  return out;
}

}  // namespace ft
