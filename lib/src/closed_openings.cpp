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
//
// A coarse head closed over folds along part of its closing only: fanned at
// 2500 even vertices, dev_remesh_id's left eye turns in along its upper lid
// and runs on flush (within 15 degrees) into its lower one, so every patch
// grown over it runs away over the lower lid, and the blinks were 0.25 to
// 0.38. There the closing is cut out instead (cutClosing): along the fold
// where there is one, along the base's opening set on the landmarks where
// there is none, and taken if a fold runs along enough of the cut.
#include "facetransfer/registration.h"

#include "facetransfer/landmarks.h"
#include "min_cut.h"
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
// The cut (cutClosing): the triangles within kCutReach of the middle, in
// the base opening's half-widths. Cutting between two of them costs the
// edge's length where they turn less than kFoldDeg from each other and next
// to nothing past kFoldDeg + 2 kCutFoldDeg (a logistic step between); the
// base's outline pulls kCutPull per unit of area and of its half-height,
// times how far inside or outside it a triangle lies; and at least
// kCutFoldShare of the cut's length must run along a fold (ICT coarse heads
// fanned: 0.35 to 0.64 where the closing was taken; 0.21 or less on those
// whose decimation had left no fold). A cut closing spans at least
// kCutLeastArea of the base's opening (those taken: 0.69 to 0.98; a piece of
// a closing decimated with the head, 0.52, left dev_remesh_id's right eye
// blinking at 0.247 instead of 0.166).
constexpr double kCutReach = 2.0, kCutFoldDeg = 15, kCutPull = 4, kCutFoldShare = 0.3, kCutLeastArea = 0.6;
constexpr double kCutShift = 0.3;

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

namespace {

// The welded face, per triangle: unit normal, area, centre, and the
// triangle across each edge (-1 across a boundary or non-manifold edge).
struct Surface {
  std::vector<std::array<int, 3>> tris;
  std::vector<Vec3> normal, centre;
  std::vector<double> area;
  std::vector<std::array<int, 3>> across;
};

Surface surfaceOf(const Points& x, std::vector<std::array<int, 3>> wt) {
  Surface s;
  const size_t nt = wt.size();
  s.normal.resize(nt);
  s.centre.resize(nt);
  s.area.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    const Vec3 &a = x[static_cast<size_t>(wt[t][0])], &b = x[static_cast<size_t>(wt[t][1])],
               &c = x[static_cast<size_t>(wt[t][2])];
    const Vec3 n = (b - a).cross(c - a);
    s.area[t] = 0.5 * n.norm();
    s.normal[t] = s.area[t] > 0 ? Vec3(n.normalized()) : Vec3::Zero();
    s.centre[t] = (a + b + c) / 3.0;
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
  s.across.assign(nt, {-1, -1, -1});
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
      s.across[t0][static_cast<size_t>(slot(t0, edges[i].a, edges[i].b))] = edges[i + 1].tri;
      s.across[t1][static_cast<size_t>(slot(t1, edges[i].a, edges[i].b))] = edges[i].tri;
    }
    i = j;
  }
  s.tris = std::move(wt);
  return s;
}

// A patch's area if it can be the closing of an opening of the base's size
// `base`, else 0. Its outline must close (every outline vertex on two
// outline edges), and it must be about as wide as the base's opening and
// span at least `leastArea` of it: a strip of lid between two folds can be
// as wide, but on the ICT heads spans a quarter of the closing or less. And
// it must fold away: of its outline's length, at least `foldShare` must lie
// against a triangle that faces more than kFoldDeg from the patch's mean (a
// patch stuck part way across a closing, or one a decimation has cut
// across, meets triangles that face its way).
double closingArea(const Surface& s, const Points& x, const std::vector<int>& p, const std::vector<char>& in,
                   double cosFold, double foldShare, double leastArea, const OpeningSize& base, double faceLength) {
  if (p.size() < 3) return 0;
  Vec3 mean = Vec3::Zero();
  double a = 0;
  for (int t : p) mean += s.normal[static_cast<size_t>(t)] * s.area[static_cast<size_t>(t)], a += s.area[static_cast<size_t>(t)];
  mean.normalize();
  std::vector<int> ends;
  double length = 0, folded = 0;
  for (int t : p)
    for (int k = 0; k < 3; ++k) {
      const int u = s.across[static_cast<size_t>(t)][static_cast<size_t>(k)];
      if (u >= 0 && in[static_cast<size_t>(u)]) continue;
      if (u < 0) return 0;  // a closing is interior: it meets no edge of the mesh
      const int e0 = s.tris[static_cast<size_t>(t)][static_cast<size_t>(k)],
                e1 = s.tris[static_cast<size_t>(t)][static_cast<size_t>((k + 1) % 3)];
      ends.push_back(e0), ends.push_back(e1);
      const double l = (x[static_cast<size_t>(e0)] - x[static_cast<size_t>(e1)]).norm();
      length += l;
      if (s.normal[static_cast<size_t>(u)].dot(mean) <= cosFold) folded += l;
    }
  std::sort(ends.begin(), ends.end());
  for (size_t i = 0; i < ends.size(); i += 2)
    if (i + 1 >= ends.size() || ends[i] != ends[i + 1] || (i + 2 < ends.size() && ends[i + 2] == ends[i])) return 0;
  if (!(length > 0) || folded < foldShare * length) return 0;
  double width = 0;
  for (size_t i = 0; i < ends.size(); i += 2)
    for (size_t j = i + 2; j < ends.size(); j += 2)
      width = std::max(width, (x[static_cast<size_t>(ends[i])] - x[static_cast<size_t>(ends[j])]).norm());
  const double share = width / faceLength;
  if (share < 0.5 * base.width || share > 2.0 * base.width) return 0;
  if (a < leastArea * base.area * faceLength * faceLength) return 0;
  return a;
}

// The first way: patches grown from seeds near the opening's middle over
// triangles that face the way they do; the largest that qualifies with a
// fold all round.
std::vector<int> grownClosing(const Surface& s, const Points& x, size_t o, const Vec3& middle, double faceLength,
                              const OpeningSize& base, const std::vector<char>& removed) {
  const size_t nt = s.tris.size();
  const double cosFacing = std::cos(kFacingDeg[o] * M_PI / 180.0), cosFold = std::cos(kFoldDeg[o] * M_PI / 180.0);
  const double reach = kPatchReach * base.width * faceLength;
  // Seeds: the triangles nearest the opening's middle. The landmarks may be
  // a few mm off it, and a seed on the lid grows a patch that runs away or a
  // strip of lid between two folds, so every seed within reach that no
  // patch holds yet is tried (up to kMaxSeeds).
  std::vector<std::pair<double, int>> seeds;
  for (size_t t = 0; t < nt; ++t) {
    const double d = (s.centre[t] - middle).norm();
    if (d < kSeedReach[o] * faceLength && !removed[t]) seeds.emplace_back(d, static_cast<int>(t));
  }
  std::sort(seeds.begin(), seeds.end());
  std::vector<char> tried(nt, 0);
  std::vector<int> found;
  double foundArea = 0;
  for (size_t i = 0, n = 0; i < seeds.size() && n < static_cast<size_t>(kMaxSeeds); ++i) {
    const int seed = seeds[i].second;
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
      const double facing = p.empty() ? 1.0 : s.normal[ti].dot(sum.normalized());
      if (!front.empty() && facing < front.top().first) {  // stale: the mean has moved
        front.emplace(facing, t);
        continue;
      }
      if (facing < cosFacing) continue;  // faces away; another neighbour may offer it again
      in[ti] = 1;
      tried[ti] = 1;
      p.push_back(t);
      sum += s.normal[ti] * s.area[ti];
      if ((s.centre[ti] - middle).norm() > reach) escaped = true;
      for (int u : s.across[ti]) {
        if (u < 0) escaped = true;
        else if (!in[static_cast<size_t>(u)] && !removed[static_cast<size_t>(u)])
          front.emplace(s.normal[static_cast<size_t>(u)].dot(sum.normalized()), u);
      }
    }
    if (escaped) continue;
    const double a = closingArea(s, x, p, in, cosFold, 1.0, kLeastArea, base, faceLength);
    if (a > foundArea) foundArea = a, found = std::move(p);
  }
  return found;
}

// The second way, for a closing that folds away from the lids along part of
// its outline only (a coarse head closed over: dev_remesh_id at 2500 even
// vertices, its left eye fanned, folds along its upper lid and runs on
// flush, within 15 degrees, into its lower one, so no patch grown over
// facing triangles stops there). The opening is cut out as a minimum cut
// on the triangles round its middle: cutting between two triangles costs
// the edge's length, almost nothing across a fold, and each triangle is
// pulled into the closing or out of it by where it lies against the base's
// opening set on the middle (an ellipse as wide as the base's opening and
// of its area, along the eyes' line). So the cut follows the fold where
// there is one and the base's outline where there is none.
// The base's opening as the cut sees it: half-axes ax along the eyes' line
// e1 and ay along the face's up e2 (as wide as the opening, of its area).
struct Outline {
  Vec3 e1, e2;
  double ax, ay;
};

std::vector<int> cutAt(const Surface& s, const Points& x, size_t o, const Vec3& middle, const Outline& outline,
                       double faceLength, const OpeningSize& base, const std::vector<char>& removed) {
  const size_t nt = s.tris.size();
  // (Named, not bound: clang's C++17 lambdas cannot capture a structured binding.)
  const Vec3 &e1 = outline.e1, &e2 = outline.e2;
  const double ax = outline.ax, ay = outline.ay;
  const Vec3 e3 = e1.cross(e2);
  const auto rho = [&](size_t t) {
    const Vec3 d = s.centre[t] - middle;
    return std::hypot(d.dot(e1) / ax, d.dot(e2) / ay);
  };
  // The triangles round the middle, over the surface from the one nearest it.
  int seed = -1;
  for (size_t t = 0; t < nt; ++t)
    if (!removed[t] && (seed < 0 || (s.centre[t] - middle).squaredNorm() <
                                        (s.centre[static_cast<size_t>(seed)] - middle).squaredNorm()))
      seed = static_cast<int>(t);
  if (seed < 0) return {};
  std::vector<int> node(nt, -1), region{seed};
  node[static_cast<size_t>(seed)] = 0;
  for (size_t i = 0; i < region.size(); ++i)
    for (int u : s.across[static_cast<size_t>(region[i])]) {
      if (u < 0 || node[static_cast<size_t>(u)] >= 0 || removed[static_cast<size_t>(u)]) continue;
      if (rho(static_cast<size_t>(u)) > kCutReach || std::abs((s.centre[static_cast<size_t>(u)] - middle).dot(e3)) > ax)
        continue;
      node[static_cast<size_t>(u)] = static_cast<int>(region.size());
      region.push_back(u);
    }

  // A cut across a flush edge costs its length, across a fold next to nothing.
  const double pull = kCutPull / ay, cosFold = std::cos(kFoldDeg[o] * M_PI / 180.0);
  const double never = 1e3 * faceLength;
  // The way the closing faces: the triangles round the middle's. One that
  // faces away from it is lid (a margin turning in), never closing.
  Vec3 facing = s.normal[static_cast<size_t>(seed)] * s.area[static_cast<size_t>(seed)];
  for (int t : region)
    if (t != seed && rho(static_cast<size_t>(t)) < 0.5)
      facing += s.normal[static_cast<size_t>(t)] * s.area[static_cast<size_t>(t)];
  if (!(facing.norm() > 0)) return {};
  facing.normalize();
  const double cosFacing = std::cos(kFacingDeg[o] * M_PI / 180.0);
  const size_t n = region.size();
  CutGraph g;
  g.source.assign(n, 0);
  g.sink.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const auto t = static_cast<size_t>(region[i]);
    const double r = rho(t);
    bool out = s.normal[t].dot(facing) < cosFacing;  // facing away, or on the region's edge
    for (int k = 0; k < 3; ++k) {
      const int u = s.across[t][static_cast<size_t>(k)];
      if (u < 0 || node[static_cast<size_t>(u)] < 0) {
        out = true;
        continue;
      }
      const auto j = static_cast<size_t>(node[static_cast<size_t>(u)]);
      if (j < i) continue;
      const double len = (x[static_cast<size_t>(s.tris[t][static_cast<size_t>(k)])] -
                          x[static_cast<size_t>(s.tris[t][static_cast<size_t>((k + 1) % 3)])])
                             .norm();
      const double turn = std::acos(std::clamp(s.normal[t].dot(s.normal[static_cast<size_t>(u)]), -1.0, 1.0));
      g.links.push_back({i, j, len / (1 + std::exp((turn * 180.0 / M_PI - kFoldDeg[o] - kCutFoldDeg) / 5.0))});
    }
    if (out) g.sink[i] = never;
    else if (r < 1) g.source[i] = pull * s.area[t] * (1 - r);
    else g.sink[i] = pull * s.area[t] * (r - 1);
  }
  const std::vector<char> side = sourceSide(g);
  std::vector<int> p;
  std::vector<char> in(nt, 0);
  for (size_t i = 0; i < n; ++i)
    if (side[i]) p.push_back(region[i]), in[static_cast<size_t>(region[i])] = 1;
  return closingArea(s, x, p, in, cosFold, kCutFoldShare, kCutLeastArea, base, faceLength) > 0 ? p : std::vector<int>{};
}

// The cut on the landmarks' middle, and failing that on the eight points
// kCutShift of the base opening's half-axes round it (the largest cut that
// qualifies wins): where the fold runs along little of a closing, the
// base's outline places the rest, and landmarks 3 mm off set it off the
// closing. dev_dense_id at 2500 even vertices, fanned closed, with noise:
// its left eye (a fold along 35% of it) was cut in half and rejected on all
// ten draws (eyeBlink_L 0.236 to 0.260); from a point round it, 0.122 to
// 0.145.
std::vector<int> cutClosing(const Surface& s, const Points& x, size_t o, const Vec3& middle, const Vec3& sideways,
                            const Vec3& upwards, double faceLength, const OpeningSize& base,
                            const std::vector<char>& removed) {
  Outline outline;
  outline.e1 = sideways.normalized();
  outline.e2 = (upwards - upwards.dot(outline.e1) * outline.e1).normalized();
  outline.ax = 0.5 * base.width * faceLength;
  outline.ay = base.area * faceLength * faceLength / (M_PI * outline.ax);
  if (!(outline.ax > 0) || !(outline.ay > 0)) return {};
  std::vector<int> found = cutAt(s, x, o, middle, outline, faceLength, base, removed);
  if (!found.empty()) return found;
  const Vec3 &e1 = outline.e1, &e2 = outline.e2;
  const double ax = outline.ax, ay = outline.ay;
  double largest = 0;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j) {
      if (i == 0 && j == 0) continue;
      std::vector<int> p =
          cutAt(s, x, o, middle + kCutShift * (i * ax * e1 + j * ay * e2), outline, faceLength, base, removed);
      double a = 0;
      for (int t : p) a += s.area[static_cast<size_t>(t)];
      if (a > largest) largest = a, found = std::move(p);
    }
  return found;
}

}  // namespace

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
  const Surface s = surfaceOf(x, welded(tris, representative));
  const size_t nt = s.tris.size();
  const std::array<int, 2> sides[] = {{lm::UpperLip, lm::LowerLip},
                                      {lm::UpperRightEyelid, lm::LowerRightEyelid},
                                      {lm::UpperLeftEyelid, lm::LowerLeftEyelid}};
  const auto middleOf = [&](size_t o) -> Vec3 { return 0.5 * (at(sides[o][0]) + at(sides[o][1])); };
  const Vec3 sideways = middleOf(2) - middleOf(1), upwards = at(kForehead) - at(kChin);
  std::vector<char> removed(nt, 0);
  for (size_t o = 0; o < 3; ++o) {
    if (!closed(o)) continue;  // open, or the base has none
    std::vector<int> found = grownClosing(s, x, o, middleOf(o), faceLength, base[o], removed);
    // Only an eye is cut out: MediaPipe's closed lips, cut so, lost the
    // upper half of the lower lip (70 triangles, a fold along 48% of them).
    if (found.empty() && o > 0)
      found = cutClosing(s, x, o, middleOf(o), sideways, upwards, faceLength, base[o], removed);
    for (int t : found) removed[static_cast<size_t>(t)] = 1;
  }

  std::vector<std::array<int, 3>> out;
  out.reserve(nt);
  for (size_t t = 0; t < nt; ++t)
    if (!removed[t]) out.push_back(tris[t]);
  return out;
}

}  // namespace ft
