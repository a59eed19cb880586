// Non-rigid registration of the base onto the target (issue 7, step 1).
//
// Stage 1 fits one affine map A (12 unknowns) minimising
//   sum_base   |n_c . (A B_i - c_i)|^2                  (base -> closest target point, point to plane)
// + sum_target |n_j . (A b_j - T_j)|^2                  (target -> closest base point, point to plane)
// + sum_landmarks (A B_l - T_l)^T W (A B_l - T_l)       (W: strong across the face, decaying in depth)
// + sum_rims  (A B_r - t_r)^T P (A B_r - t_r)           (t_r: closest point of the target's rim on
//                                                         r's side; P: across the face only)
// Stage 1b runs it again with one more term, w |(A_prev u) . (A d)|^2 for
// the face's depth axis d and two axes u across it: the map does not shear
// depth into the face's plane.
// Stage 2 then solves for a displacement U_i per base vertex, minimising
//   alpha * sum_i |U_i - mean of its neighbours' U|^2   (bending stiffness)
// + sum_base   w_i |B_i + U_i - c_i|^2                  (base -> target: closest point,
//                                                         then nearest vertex by position and normal,
//                                                         blended with the target vertices whose
//                                                         closest fitted point lies on i's triangles)
// + beta  * sum_landmarks |B_l + U_l - T_l|^2
// + gamma * sum_base boundary |B_i + U_i - b_i|^2       (openings onto openings)
// with closest points from the previous iteration, as in Amberg et al.'s
// optimal-step ICP. Matches that cross a seam, land on a boundary from the
// inside, or face the wrong way are dropped. Alpha goes from stiff to loose;
// beta decays with it, so the landmarks only start the fit. Each target
// vertex then takes the fit's closest point, or on a target much coarser
// than the base the fit's point along the vertex's normal.
// Stage 3 reads the target's stretch: stage 1's map again, from where the
// fit lies, with the landmarks all but left out (stretchReadIterations).
#include "facetransfer/registration.h"

#include "facetransfer/error.h"
#include "facetransfer/landmarks.h"
#include "kdtree.h"
#include "parallel.h"
#include "surface_index.h"

#include <Eigen/Sparse>
#include <Eigen/CholmodSupport>
#include <algorithm>
#include <array>
#include <cmath>
#include <future>

namespace ft {

namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Trip = Eigen::Triplet<double>;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Matches beyond four times their median distance are dropped.
double rejectionDistance(std::vector<double> distances) { return std::max(4.0 * median(std::move(distances)), 1e-3); }

bool normalsAgree(const Vec3& a, const Vec3& b, double cosMax) { return a.dot(b) >= cosMax; }

Vec3 hitNormal(const Points& normals, const std::array<int, 3>& t, const std::array<double, 3>& w) {
  const Vec3 n = w[0] * normals[t[0]] + w[1] * normals[t[1]] + w[2] * normals[t[2]];
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : n;
}

double meanEdgeLength(const Points& x, const std::array<int, 3>& t) {
  return ((x[t[0]] - x[t[1]]).norm() + (x[t[1]] - x[t[2]]).norm() + (x[t[2]] - x[t[0]]).norm()) / 3.0;
}

// Per vertex, the mean length of the edges at it (each edge counted once
// per triangle that has it).
std::vector<double> meanEdgeLengths(const Points& x, const std::vector<std::array<int, 3>>& tris) {
  std::vector<double> sum(x.size(), 0.0), count(x.size(), 0.0);
  for (const auto& t : tris)
    for (size_t k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const double l = (x[a] - x[b]).norm();
      sum[a] += l, sum[b] += l, count[a] += 1, count[b] += 1;
    }
  for (size_t v = 0; v < x.size(); ++v) sum[v] = count[v] > 0 ? sum[v] / count[v] : 0.0;
  return sum;
}

// The target's vertex normals (vertexNormals) from only the triangles the
// fit covers: the fit's point closest to a triangle's centre lies inside the
// fit, not on its boundary, and within `reach`. A face with its eyes closed
// over has triangles across each opening that the base has no surface for;
// they tilt the normals of the lid vertices around them. A vertex with no
// covered triangle gets a zero normal.
Points coveredNormals(const Points& x, const std::vector<std::array<int, 3>>& tris, const SurfaceIndex& fit,
                      const std::vector<signed char>& sides, double reach) {
  std::vector<char> covered(tris.size());
  parallelFor(tris.size(), [&](size_t f) {
    const auto& t = tris[f];
    const SurfaceHit h = fit.closest((x[t[0]] + x[t[1]] + x[t[2]]) / 3.0, sides[static_cast<size_t>(t[0])]);
    covered[f] = h.tri >= 0 && !fit.onBoundary(h) && h.dist2 <= reach * reach;
  }, 512);
  std::vector<std::array<int, 3>> kept;
  std::vector<char> touched(x.size(), 0);
  for (size_t f = 0; f < tris.size(); ++f)
    if (covered[f]) {
      const auto& t = tris[f];
      kept.push_back(t);
      if ((x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]).squaredNorm() > 0)  // a degenerate one gives no direction
        for (int v : t) touched[static_cast<size_t>(v)] = 1;
    }
  Points n = vertexNormals(x, kept);
  for (size_t v = 0; v < x.size(); ++v)
    if (!touched[v]) n[v] = Vec3::Zero();
  return n;
}

// A shot along the normal may land up to this many times as far as the
// closest point: past that it has left the patch under the vertex.
constexpr double kNormalShotReach = 1.5;

// L^T L with L the mean-value graph Laplacian (L x)_i = x_i - mean of its
// neighbours: it penalizes changes of the displacement's slope rather than
// the slope, so smooth differences of shape between two faces cost little and
// the fit does not slide along the surface to avoid them.
SpMat bendingMatrix(size_t n, const std::vector<std::array<int, 3>>& tris) {
  const Adjacency adj = vertexAdjacency(n, tris);
  std::vector<Trip> t;
  for (size_t i = 0; i < n; ++i) {
    const int deg = adj.start[i + 1] - adj.start[i];
    if (!deg) continue;
    t.emplace_back(static_cast<int>(i), static_cast<int>(i), 1.0);
    for (int k = adj.start[i]; k < adj.start[i + 1]; ++k) t.emplace_back(static_cast<int>(i), adj.nbr[k], -1.0 / deg);
  }
  SpMat L(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  L.setFromTriplets(t.begin(), t.end());
  SpMat K = SpMat(L.transpose()) * L;
  // Every diagonal entry stored, so adding the data weights keeps the pattern.
  SpMat I(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  I.setIdentity();
  return K + 0.0 * I;
}

// Up to `count` of the vertices with use[j], evenly spread: every k-th along
// a Z-curve through their positions (`order`, spatialOrder), which visits the
// surface patch by patch, so the sample keeps the mesh's own vertex density.
// It depends on the positions only, not on the vertex order. All of them
// (in index order) when there are no more than `count`.
std::vector<size_t> spreadSample(const std::vector<size_t>& order, const std::vector<char>& use, size_t count) {
  std::vector<size_t> all;
  for (size_t j : order)
    if (use[j]) all.push_back(j);
  std::vector<size_t> out;
  if (all.size() <= count) {
    out = std::move(all);
  } else {
    out.resize(count);
    for (size_t i = 0; i < count; ++i) out[i] = all[i * all.size() / count];
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The least-squares system of the affine stage, x' = A^T [x; 1] with A's
// columns (one per output axis) stacked into 12 unknowns. A point-to-plane
// term couples the columns, so the system is the full 12 x 12.
class AffineSystem {
public:
  /// w |n . (A^T h - goal)|^2
  void addPlane(const Eigen::Vector4d& h, const Vec3& goal, const Vec3& n, double w) {
    Eigen::Matrix<double, 12, 1> J;
    J << n.x() * h, n.y() * h, n.z() * h;
    N_ += w * J * J.transpose();
    r_ += w * n.dot(goal) * J;
  }
  /// (A^T h - goal)^T W (A^T h - goal)
  void addPoint(const Eigen::Vector4d& h, const Vec3& goal, const Eigen::Matrix3d& W) {
    const Eigen::Matrix4d hh = h * h.transpose();
    const Vec3 Wg = W * goal;
    for (int k = 0; k < 3; ++k) {
      for (int l = 0; l < 3; ++l) N_.block<4, 4>(4 * k, 4 * l) += W(k, l) * hh;
      r_.segment<4>(4 * k) += Wg[k] * h;
    }
  }
  /// w |J . a - value|^2 over the 12 unknowns a (a[4 k + c]: the linear
  /// map's entry (k, c), c = 3 its shift).
  void addLinear(const Eigen::Matrix<double, 12, 1>& J, double value, double w) {
    N_ += w * J * J.transpose();
    r_ += w * value * J;
  }
  Eigen::Matrix<double, 4, 3> solve() const {
    const Eigen::Matrix<double, 12, 1> a = N_.ldlt().solve(r_);
    Eigen::Matrix<double, 4, 3> A;
    for (int k = 0; k < 3; ++k) A.col(k) = a.segment<4>(4 * k);
    return A;
  }

private:
  Eigen::Matrix<double, 12, 12> N_ = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 12, 1> r_ = Eigen::Matrix<double, 12, 1>::Zero();
};

// The direction the key points span least (a face's depth: its landmarks lie
// near one plane). Found from the points, so the base may face any way.
Vec3 leastSpreadAxis(const Points& x, const std::vector<int>& keys) {
  Vec3 mean = Vec3::Zero();
  for (int k : keys) mean += x[static_cast<size_t>(k)];
  mean /= static_cast<double>(std::max<size_t>(keys.size(), 1));
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int k : keys) {
    const Vec3 d = x[static_cast<size_t>(k)] - mean;
    C += d * d.transpose();
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors().col(0);  // eigenvalues ascending
}

// The file axis nearest `depth` (as a face is modelled: y or z up), or
// `depth` itself where none is within `maxDeg`.
Vec3 snappedToAxes(const Vec3& depth, const Eigen::Matrix3d& axes, double maxDeg) {
  Eigen::Index k = 0;
  (axes.transpose() * depth).cwiseAbs().maxCoeff(&k);
  const Vec3 a = axes.col(k).normalized();
  return std::abs(a.dot(depth)) >= std::cos(maxDeg * M_PI / 180) ? a : depth;
}

// Two unit axes across `depth` (the face's plane), at right angles.
std::array<Vec3, 2> acrossAxes(const Vec3& depth) {
  const Vec3 u0 = depth.unitOrthogonal();
  return {u0, depth.cross(u0)};
}

// How far `linear` shears depth into the face plane: the largest |cosine|
// between the image of `depth` and the images of the axes across it.
double depthShear(const Eigen::Matrix3d& linear, const Vec3& depth) {
  const Vec3 d = linear * depth;
  double worst = 0;
  for (const Vec3& u : acrossAxes(depth)) {
    const Vec3 e = linear * u;
    worst = std::max(worst, std::abs(d.dot(e)) / (d.norm() * e.norm()));
  }
  return worst;
}

// A depth shear (depthShear) beyond what identities show: the ICT cases'
// affine fits shear up to 0.045 about the base's axes.
constexpr double kClearShear = 0.06;

// The key points' weight while stage 3 reads the stretch, against 1 per
// surface match (stage 1 ends at landmarkInPlaneWeight, 300 or 1000).
constexpr double kStretchReadKeyWeight = 1;

// A lip's rim from corner to corner, by its share of the rim's length: the
// lips correspond so, where the closest point on a rim says nothing about
// where along it a vertex belongs.
class RimByLength {
 public:
  RimByLength(const Points& x, const std::vector<int>& rim, const std::array<int, 2>& corners) {
    if (rim.empty() || corners[0] < 0 || corners[1] < 0) return;
    path_.push_back(corners[0]);
    path_.insert(path_.end(), rim.begin(), rim.end());
    path_.push_back(corners[1]);
    share_.push_back(0.0);
    for (size_t k = 1; k < path_.size(); ++k)
      share_.push_back(share_.back() + (x[static_cast<size_t>(path_[k])] - x[static_cast<size_t>(path_[k - 1])]).norm());
    if (!(share_.back() > 0)) {
      path_.clear(), share_.clear();
      return;
    }
    for (double& v : share_) v /= share_.back();
  }
  bool empty() const { return path_.empty(); }
  const std::vector<int>& path() const { return path_; }
  double shareAt(size_t k) const { return share_[k]; }
  // The point at that share of the length, at these positions.
  Vec3 point(const Points& x, double share) const {
    const size_t k = static_cast<size_t>(
        std::clamp<std::ptrdiff_t>(std::lower_bound(share_.begin(), share_.end(), share) - share_.begin(), 1,
                                   static_cast<std::ptrdiff_t>(share_.size()) - 1));
    const double u = std::clamp((share - share_[k - 1]) / std::max(share_[k] - share_[k - 1], 1e-12), 0.0, 1.0);
    return (1 - u) * x[static_cast<size_t>(path_[k - 1])] + u * x[static_cast<size_t>(path_[k])];
  }

 private:
  std::vector<int> path_;
  std::vector<double> share_;
};

}  // namespace

Registration registerBaseToTarget(const RegistrationInput& bIn, const RegistrationInput& tIn,
                                  const RegistrationParams& prm, const ProgressFn& progress) {
  const Points& B = *bIn.positions;
  const Points& T = *tIn.positions;
  const auto& btris = *bIn.tris;
  const size_t n = B.size(), m = T.size();
  // The target as the fit should see it: copies at UV seams welded (a seam is
  // no opening) and faces oriented alike (a flipped face is no fold). Copies
  // then sit on no triangle and take their representative's result.
  const std::vector<int> rep = coincidentRepresentatives(T);
  std::vector<std::array<int, 3>> ttris = weldedAndOriented(*tIn.tris, rep);
  {
    // Which way is out decides the normal checks: take the base's, judged at
    // the key points (a target exported inside out then works as well).
    const Points bn = vertexNormals(B, *bIn.tris), tn = vertexNormals(T, ttris);
    double agree = 0;
    for (size_t k = 0; k < bIn.keyPoints.size(); ++k)
      agree += bn[static_cast<size_t>(bIn.keyPoints[k])].dot(tn[static_cast<size_t>(rep[static_cast<size_t>(tIn.keyPoints[k])])]);
    if (agree < 0)
      for (auto& t : ttris) std::swap(t[1], t[2]);
  }
  if (bIn.keyPoints.size() != tIn.keyPoints.size())
    throw InputError("", "registration needs the same key points on both models");
  std::vector<double> share = bIn.keyPointShares;
  share.resize(bIn.keyPoints.size(), 1.0);

  std::vector<signed char> targetSides = tIn.sides;
  if (targetSides.size() == m)
    for (size_t j = 0; j < m; ++j) targetSides[j] = tIn.sides[static_cast<size_t>(rep[j])];
  SurfaceIndex targetIndex(ttris, targetSides, m);
  std::vector<char> targetOnSurface(m, 0);
  for (const auto& t : ttris) targetOnSurface[t[0]] = targetOnSurface[t[1]] = targetOnSurface[t[2]] = 1;
  // The target vertices that pull on the fit: on the surface, in the fit area.
  std::vector<char> targetPulls = targetOnSurface;
  if (tIn.fit.size() == m)
    for (size_t j = 0; j < m; ++j) targetPulls[j] = targetPulls[j] && tIn.fit[static_cast<size_t>(rep[j])];
  targetIndex.build(T);
  SurfaceIndex baseIndex(btris, bIn.sides, n);
  const Points targetNormals = vertexNormals(T, ttris);
  const std::vector<signed char>& bSide = baseIndex.sides();
  const std::vector<signed char>& tSide = targetIndex.sides();

  // The target's boundary, for pulling the base's openings onto the target's.
  const BoundaryCurve targetBoundary(ttris, tSide);

  Registration out;
  Points X = B;  // the fitted base
  const double cosMax = std::cos(prm.maxNormalAngleDeg * M_PI / 180.0);
  // The affine fit's target-to-base term: a spread sample of the target
  // stands in for all of it, each sample weighing for the vertices it skips.
  // Queries run in spatial order: consecutive ones then read the same part
  // of the index from cache (SurfaceIndex keeps its data in that order too).
  const std::vector<size_t> baseOrder = spatialOrder(B), targetOrder = spatialOrder(T);
  const std::vector<size_t> targetSample =
      spreadSample(targetOrder, targetPulls, std::max<size_t>(prm.affineTargetSamples, 1));
  std::vector<size_t> sampleOrder;
  {
    std::vector<char> inSample(m, 0);
    for (size_t j : targetSample) inSample[j] = 1;
    for (size_t j : targetOrder)
      if (inSample[j]) sampleOrder.push_back(j);
  }
  const double targetWeight =
      prm.targetTermWeight * static_cast<double>(n) / static_cast<double>(std::max<size_t>(targetSample.size(), 1));
  // Only base vertices on the given triangles take part (a base's teeth or
  // eyeballs are left out of the face's fit by passing the face's triangles).
  std::vector<char> baseOnSurface(n, 0);
  for (const auto& t : btris) baseOnSurface[t[0]] = baseOnSurface[t[1]] = baseOnSurface[t[2]] = 1;
  // The base vertices the target pulls on; the rest of the surface follows
  // them through the stiffness alone.
  std::vector<char> basePulled = baseOnSurface;
  if (bIn.fit.size() == n)
    for (size_t i = 0; i < n; ++i) basePulled[i] = basePulled[i] && bIn.fit[i];
  std::vector<SurfaceHit> bh(n), th(m);
  std::vector<char> bOk(n, 0), tOk(m, 0);
  double reject = 0;

  // Closest points both ways between the current fit X and the target, with
  // the matches that cross a seam, end on a boundary, face the wrong way or
  // lie far off (another part of the head) dropped.
  auto findMatches = [&](bool targetSide) {
    if (targetSide) baseIndex.build(X);
    const Points xNormals = vertexNormals(X, btris);
    parallelFor(n, [&](size_t k) {
      const size_t i = baseOrder[k];
      bh[i] = targetIndex.closest(X[i], bSide[i], &xNormals[i], cosMax);
    }, 512);
    if (targetSide)
      parallelFor(sampleOrder.size(), [&](size_t s) {
        const size_t j = sampleOrder[s];
        th[j] = baseIndex.closest(T[j], tSide[j], &targetNormals[j], cosMax);
      }, 512);
    std::vector<double> bd;
    for (size_t i = 0; i < n; ++i) {
      const SurfaceHit& h = bh[i];
      bOk[i] = basePulled[i] && h.tri >= 0 && !targetIndex.onBoundary(h) &&
               normalsAgree(xNormals[i], hitNormal(targetNormals, ttris[static_cast<size_t>(h.tri)], h.bary), cosMax);
      if (bOk[i]) bd.push_back(std::sqrt(h.dist2));
    }
    for (size_t s = 0; s < targetSample.size() && targetSide; ++s) {
      const size_t j = targetSample[s];
      const SurfaceHit& h = th[j];
      tOk[j] = targetPulls[j] && h.tri >= 0 && !baseIndex.onBoundary(h) &&
               normalsAgree(targetNormals[j], hitNormal(xNormals, btris[static_cast<size_t>(h.tri)], h.bary), cosMax);
    }
    reject = rejectionDistance(std::move(bd));
    for (size_t i = 0; i < n; ++i)
      if (bOk[i] && bh[i].dist2 > reject * reject) bOk[i] = 0;
    for (size_t j : targetSample)
      if (tOk[j] && th[j].dist2 > reject * reject) tOk[j] = 0;
  };

  // Stage 2's systems. Every vertex has a data weight of 1 (its closest
  // target point, or where it is now when that match was dropped), so the
  // system matrix only changes with the stiffness and landmark weight: one
  // factorization per step, back-substitutions for the iterations within it.
  // A step's matrix does not depend on the fit, so each factorization runs on
  // another thread while the fit works (step 0's during the affine stage,
  // step s+1's during step s): it is the largest part that does not split
  // over cores. Two solvers take turns.
  const SpMat K = bendingMatrix(n, btris);
  const int steps = std::max(1, prm.stiffnessSteps);
  const int total = steps * prm.iterationsPerStep;
  const bool useBoundary = !targetBoundary.empty() && prm.boundaryWeight > 0;
  auto pullsBoundary = [&](size_t i) { return basePulled[i] && baseIndex.boundary()[i]; };
  // The point of the target's rim on base vertex i's side closest to where
  // the fit has it, within rimReach of the current matches' rejection
  // distance; tri < 0 when there is none that near. Stages 1 and 2 both
  // pull the base's rims so.
  auto nearRim = [&](size_t i) {
    SurfaceHit h = targetBoundary.closest(T, X[i], bSide[i]);
    const double reach = prm.rimReach * reject;
    if (h.dist2 > reach * reach) h.tri = -1;
    return h;
  };
  // Data weight 1 for the pulled vertices and for those off the surface
  // (nothing else holds them). The surface outside the fit area gets a
  // thousandth, holding it where it is: far too little to resist the
  // stiffness, so it bends along with its neighbours, and enough to keep
  // the system definite where a part of it is all outside (a full head's
  // skull cap as a piece of its own).
  std::vector<double> dataWeight(n, 1.0);
  for (size_t i = 0; i < n; ++i)
    if (baseOnSurface[i] && !basePulled[i]) dataWeight[i] = 1e-3;
  struct StepSystem {
    double alpha, beta;
  };
  auto stepSystem = [&](int step) {
    const double f = steps == 1 ? 1.0 : static_cast<double>(step) / (steps - 1);
    return StepSystem{prm.stiffnessStart * std::pow(prm.stiffnessEnd / prm.stiffnessStart, f),
                      prm.landmarkWeight * std::pow(prm.stiffnessEnd / prm.stiffnessStart, prm.landmarkDecay * f)};
  };
  auto matrixAt = [&](int step) {
    const StepSystem sys = stepSystem(step);
    std::vector<double> w = dataWeight;
    for (size_t k = 0; k < bIn.keyPoints.size(); ++k) w[static_cast<size_t>(bIn.keyPoints[k])] += sys.beta * share[k];
    if (useBoundary)
      for (size_t i = 0; i < n; ++i)
        if (pullsBoundary(i)) w[i] += prm.boundaryWeight;
    SpMat H = sys.alpha * K;
    for (size_t i = 0; i < n; ++i) H.coeffRef(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) += w[i];
    return H;
  };
  // CHOLMOD's supernodal factorization: the bending system has wide fill,
  // where it is several times faster than Eigen's simplicial one.
  std::array<Eigen::CholmodSupernodalLLT<SpMat>, 2> solvers;
  std::array<bool, 2> analyzed{false, false};
  // Each solver is analyzed on its first factorization, on that thread; every
  // step's matrix has the same pattern. Only one thread uses a solver at a
  // time: step s+1's factorization starts after step s-1's solves are done.
  auto factorize = [&](int step) {
    const auto k = static_cast<size_t>(step % 2);
    auto& solver = solvers[k];
    const SpMat H = matrixAt(step);
    if (!analyzed[k]) {
      // Nested dissection (METIS) orders the bending system of the 11k ICT
      // base with 1.36e8 flops per factorization against AMD's 2.17e8
      // (CHOLMOD's default pick). Without METIS in CHOLMOD the analysis
      // fails and CHOLMOD chooses.
      solver.cholmod().nmethods = 1;
      solver.cholmod().method[0].ordering = CHOLMOD_METIS;
      solver.analyzePattern(H);
      if (solver.cholmod().status != CHOLMOD_OK) {
        solver.cholmod().nmethods = 0;
        solver.analyzePattern(H);
      }
      analyzed[k] = true;
    }
    solver.factorize(H);
    return solver.info() == Eigen::Success;
  };
  // Deferred (run by get()) when the thread cap is 1.
  const auto launch = threadCount() > 1 ? std::launch::async : std::launch::deferred;
  std::future<bool> nextFactor = std::async(launch, factorize, 0);
  auto factorized = [&](int step) -> const Eigen::CholmodSupernodalLLT<SpMat>& {
    if (!nextFactor.get()) throw NumericalError("the registration system could not be factorized");
    if (step + 1 < steps) nextFactor = std::async(launch, factorize, step + 1);
    return solvers[static_cast<size_t>(step % 2)];
  };

  // Stage 1: one affine map for the whole base (12 unknowns), so that a face
  // stretched along one axis is met before any local bending is asked for.
  // The surfaces pull point to plane: a closest point says how far off the
  // surface a vertex is, not where along it it belongs, and as a point goal
  // it held the fit where it was, so a face 1.2x deeper crept towards its
  // depth by ~0.5% an iteration (~1.1x after the 8). Along the surface the
  // landmarks decide: they span the face's height and width well and its
  // depth poorly (~3 cm), so across the face their weight stays at
  // landmarkInPlaneWeight while in depth it hands over to the surfaces.
  // The openings' rims hold it across the face too, where the target has
  // all three (the seams of an opening one face lacks are dropped from both).
  const bool allOpen = [&] {
    std::array<bool, kSeamSideCount> seen{};
    for (signed char s : bSide) seen[static_cast<size_t>(s)] = true;
    return std::all_of(seen.begin() + 1, seen.end(), [](bool b) { return b; });
  }();
  const double rimAcross = allOpen ? prm.rimAffineWeight : 0.0;
  const double inPlaneWeight = allOpen ? prm.landmarkInPlaneWeight : prm.closedInPlaneWeight;
  const Vec3 depth = leastSpreadAxis(B, bIn.keyPoints);
  const Eigen::Matrix3d depthPart = depth * depth.transpose();
  const Eigen::Matrix3d acrossPart = Eigen::Matrix3d::Identity() - depthPart;
  // One step of the affine map from the current matches, with the key
  // points weighing `across` along the face and `inDepth` across it, and
  // each rim vertex `rims` along it; the fit X becomes the base under the
  // new map.
  // With `unsheared` (a weight > 0), the prior of stage 1b about that axis.
  AffineMap lastMap;
  struct ShearPrior {
    Vec3 depth = Vec3::UnitZ();
    double weight = 0;
  };
  auto affineStep = [&](double across, double inDepth, double rims, const ShearPrior& unsheared = {}) {
    findMatches(true);
    AffineSystem sys;
    if (unsheared.weight > 0) {
      // (L_prev u) . (L d) = 0 for u across the plane: linear in L's image
      // of the depth axis d, the plane's image taken from the step before.
      const Vec3& d = unsheared.depth;
      for (const Vec3& u : acrossAxes(d)) {
        const Vec3 image = lastMap.linear * u;
        Eigen::Matrix<double, 12, 1> J = Eigen::Matrix<double, 12, 1>::Zero();
        for (int k = 0; k < 3; ++k)
          for (int c = 0; c < 3; ++c) J[4 * k + c] = image[k] * d[c];
        sys.addLinear(J, 0.0, unsheared.weight);
      }
    }
    auto hom = [](const Vec3& p) { return Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0); };
    for (size_t i = 0; i < n; ++i)
      if (bOk[i])
        sys.addPlane(hom(B[i]), bh[i].point, hitNormal(targetNormals, ttris[static_cast<size_t>(bh[i].tri)], bh[i].bary), 1.0);
    for (size_t j : targetSample)
      if (tOk[j]) {
        const auto& t = btris[static_cast<size_t>(th[j].tri)];
        const auto& l = th[j].bary;
        sys.addPlane(hom(l[0] * B[t[0]] + l[1] * B[t[1]] + l[2] * B[t[2]]), T[j], targetNormals[j], targetWeight);
      }
    for (size_t k = 0; k < bIn.keyPoints.size(); ++k)
      sys.addPoint(hom(B[static_cast<size_t>(bIn.keyPoints[k])]), T[static_cast<size_t>(tIn.keyPoints[k])],
                   share[k] * (across * acrossPart + inDepth * depthPart));
    // A rim vertex's closest point on the target's rim says where across
    // the face the opening is, not how deep (the eye's hole is folded into
    // its socket), and stays near where the fit put it, as a surface match.
    // Each opening pulls through its centre: its size and shape are the
    // identity's, and the one map for the whole face met them at the cost
    // of the face's sides (rimAffineByCentre).
    if (rims > 0 && useBoundary) {
      std::array<Vec3, 3> from{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()}, to = from;
      std::array<double, 3> count{};
      for (size_t i = 0; i < n; ++i) {
        if (!pullsBoundary(i) || bSide[i] == NoSide) continue;
        const SurfaceHit h = nearRim(i);
        if (h.tri < 0) continue;
        if (!prm.rimAffineByCentre) {
          sys.addPoint(hom(B[i]), h.point, rims * acrossPart);
          continue;
        }
        const size_t o = static_cast<size_t>(bSide[i] - 1) / 2;  // the mouth, the right eye, the left eye
        from[o] += B[i], to[o] += h.point, count[o] += 1;
      }
      for (size_t o = 0; o < 3; ++o)
        if (count[o] > 0) sys.addPoint(hom(from[o] / count[o]), to[o] / count[o], rims * count[o] * acrossPart);
    }
    const Eigen::Matrix<double, 4, 3> A = sys.solve();  // x' = A^T [x; 1]
    AffineMap map{A.topRows<3>().transpose(), A.row(3).transpose()};
    for (size_t i = 0; i < n; ++i) X[i] = map.linear * B[i] + map.shift;
    lastMap = map;
    return map;
  };
  for (int it = 0; it < prm.affineIterations; ++it) {
    // The landmarks lead at first (their affine fit meets a stretched face
    // that closest points alone would slide past) and hand over to the surfaces.
    const double lead = prm.affineIterations > 1 ? 1.0 - double(it) / (prm.affineIterations - 1) : 0.0;
    const double landmarkWeight = prm.landmarkWeight * std::pow(100.0, lead);
    affineStep(std::max(landmarkWeight, inPlaneWeight), landmarkWeight, rimAcross);
    report(progress, "registration", 0.2 * (it + 1) / prm.affineIterations);
  }
  // Stage 1b: the map does not shear depth into the face's plane. How the
  // face's placement across it changes with depth (its sides lie ~6 cm
  // behind its front) rests on the landmarks, which span ~3 cm of depth:
  // moved 3 mm, they tilted the map's image of depth and slid the fit of
  // the face's sides 2 mm up or down. A face stretched along its axes, by
  // its identity or by hand, is not sheared so. Its axes are the base
  // file's, or the target file's where the fit says the target was
  // stretched along those instead (a turned head squashed in its own
  // file): the map shears far less about them.
  if (prm.depthShearWeight > 0 && prm.depthShearIterations > 0) {
    ShearPrior prior{snappedToAxes(depth, bIn.fileAxes, 25), prm.depthShearWeight};
    // A turned head's file axis may lie far from its face's depth (55
    // degrees at most); it is only taken where it explains the shear.
    const Vec3 targetDepth = snappedToAxes(depth, tIn.fileAxes, 90);
    const double onBase = depthShear(lastMap.linear, prior.depth), onTarget = depthShear(lastMap.linear, targetDepth);
    if (onBase > kClearShear && onTarget < 0.5 * onBase) prior.depth = targetDepth;
    for (int it = 0; it < prm.depthShearIterations; ++it)
      affineStep(std::max(prm.landmarkWeight, inPlaneWeight), prm.landmarkWeight, rimAcross, prior);
  }
  const Points B0 = X;  // the affinely aligned base: rest of the non-rigid stage

  // Stage 2's goals: the target vertices nearest in position and normal.
  // The base's normals are the affine fit's, fixed for the whole stage: the
  // bent fit's own would follow the target wherever it slid to.
  const bool vertexGoals = prm.goalNormalWeight >= 0;
  const Points restNormals = vertexGoals ? vertexNormals(B0, btris) : Points{};
  std::vector<int> goalIds;
  if (vertexGoals)
    for (size_t j = 0; j < m; ++j)
      if (targetPulls[j]) goalIds.push_back(static_cast<int>(j));
  const OrientedPointTree goalTree(T, targetNormals, goalIds, std::max(prm.goalNormalWeight, 0.0));
  // A goal replaces the closest point only on the same side of every seam
  // and as near as the matches kept.
  auto useVertexGoals = [&] {
    if (goalIds.empty()) return;
    parallelFor(n, [&](size_t i) {
      if (!bOk[i]) return;
      const int j = goalTree.nearest(X[i], restNormals[i]);
      if (j < 0 || tSide[static_cast<size_t>(j)] != bSide[i]) return;
      const Vec3& goal = T[static_cast<size_t>(j)];
      if ((goal - bh[i].point).squaredNorm() <= reject * reject) bh[i].point = goal;
    }, 512);
  };

  // The target-to-base matches: each target vertex pulls the fit's point
  // closest to it, through the base vertices of that point's triangle by
  // their barycentric shares. A base vertex's goal becomes the blend of its
  // own match and the mean of the pulls it gets (reverseWeight each), so
  // the system matrix stays as it is.
  std::vector<Vec3> pull(n);
  std::vector<double> pullWeight(n);
  // On a big target the affine fit's spread sample stands in for it here
  // too, each sample pulling for the vertices it skips.
  const double perSample =
      static_cast<double>(std::count(targetPulls.begin(), targetPulls.end(), 1)) /
      static_cast<double>(std::max<size_t>(targetSample.size(), 1));
  auto useTargetMatches = [&] {
    baseIndex.build(X);
    parallelFor(sampleOrder.size(), [&](size_t s) {
      const size_t j = sampleOrder[s];
      th[j] = baseIndex.closest(T[j], tSide[j], &targetNormals[j], cosMax);
    }, 512);
    // Far matches dropped as the base's are, but by their own median: the
    // base's matches close in on the target faster than the target's own
    // on the fit, and their rejection distance dropped the ones that still
    // said where the fit falls short (1.2x longer ICT cases, pooled 0.049 /
    // 0.041 / 0.036 against 0.046 / 0.037 / 0.034 with their own).
    std::vector<double> dist;
    for (size_t j : targetSample)
      if (th[j].tri >= 0 && !baseIndex.onBoundary(th[j])) dist.push_back(std::sqrt(th[j].dist2));
    const double far = rejectionDistance(std::move(dist));
    std::fill(pull.begin(), pull.end(), Vec3::Zero());
    std::fill(pullWeight.begin(), pullWeight.end(), 0.0);
    for (size_t j : targetSample) {
      const SurfaceHit& h = th[j];
      if (h.tri < 0 || baseIndex.onBoundary(h) || h.dist2 > far * far) continue;
      const Vec3 r = T[j] - h.point;
      const auto& t = btris[static_cast<size_t>(h.tri)];
      for (size_t k = 0; k < 3; ++k) {
        pull[static_cast<size_t>(t[k])] += h.bary[k] * r;
        pullWeight[static_cast<size_t>(t[k])] += h.bary[k];
      }
    }
    for (size_t i = 0; i < n; ++i) {
      if (!basePulled[i] || pullWeight[i] <= 0) continue;
      const double own = bOk[i] ? 1.0 : 0.0, other = prm.reverseWeight * perSample * pullWeight[i];
      const Vec3 theirs = X[i] + pull[i] / pullWeight[i];
      const Vec3 mine = bOk[i] ? Vec3(bh[i].point) : Vec3::Zero();
      bh[i].point = (own * mine + other * theirs) / (own + other);
      bOk[i] = 1;
    }
  };

  // The lips' rims by length (lipArcShare): each base lip rim vertex's point
  // of the target's lip at its own share of the base's. The target does not
  // move, so the points hold for the whole stage.
  std::vector<char> hasLipGoal(n, 0);
  Points lipGoal(n, Vec3::Zero());
  if (prm.lipArcShare > 0)
    for (size_t r = 0; r < 2; ++r) {
      const RimByLength base(B, r == 0 ? bIn.lips.upper : bIn.lips.lower, bIn.lips.corners);
      const RimByLength target(T, r == 0 ? tIn.lips.upper : tIn.lips.lower, tIn.lips.corners);
      if (base.empty() || target.empty()) continue;
      for (size_t k = 1; k + 1 < base.path().size(); ++k) {
        const auto v = static_cast<size_t>(base.path()[k]);
        hasLipGoal[v] = 1;
        lipGoal[v] = target.point(T, base.shareAt(k));
      }
    }

  // Stage 2: a displacement per vertex under a bending stiffness that
  // loosens step by step (the loop below).
  for (int step = 0; step < steps; ++step) {
    const double beta = stepSystem(step).beta;
    const Eigen::CholmodSupernodalLLT<SpMat>& solver = factorized(step);

    for (int it = 0; it < prm.iterationsPerStep; ++it) {
      report(progress, "registration", 0.2 + 0.8 * (step * prm.iterationsPerStep + it) / total);
      findMatches(false);
      useVertexGoals();
      if (prm.reverseWeight > 0) useTargetMatches();
      Eigen::MatrixXd rhs(static_cast<Eigen::Index>(n), 3);
      for (size_t i = 0; i < n; ++i)
        rhs.row(static_cast<Eigen::Index>(i)) = dataWeight[i] * ((bOk[i] ? bh[i].point : X[i]) - B0[i]).transpose();
      for (size_t k = 0; k < bIn.keyPoints.size(); ++k) {
        const auto i = static_cast<size_t>(bIn.keyPoints[k]);
        rhs.row(static_cast<Eigen::Index>(i)) += beta * share[k] * (T[static_cast<size_t>(tIn.keyPoints[k])] - B0[i]).transpose();
      }
      if (useBoundary)
        for (size_t i = 0; i < n; ++i) {
          if (!pullsBoundary(i)) continue;
          const SurfaceHit h = nearRim(i);  // reject follows this iteration's matches
          const bool near = h.tri >= 0;
          Vec3 goal = near ? h.point : X[i];
          if (near && hasLipGoal[i]) goal = (1 - prm.lipArcShare) * goal + prm.lipArcShare * lipGoal[i];
          rhs.row(static_cast<Eigen::Index>(i)) += prm.boundaryWeight * (goal - B0[i]).transpose();
        }
      const Eigen::MatrixXd U = solver.solve(rhs);
      for (size_t i = 0; i < n; ++i) X[i] = B0[i] + U.row(static_cast<Eigen::Index>(i)).transpose();
    }
  }

  // Each target vertex takes the base point the fit puts closest to it; one
  // on an opening's rim, the closest point of the base's rim: the rims
  // correspond, and on a coarse target the surface between a rim's few
  // vertices cuts across the base's fold there. The rim is taken from as
  // far as the fit pulled its rims (rimReach): on a coarse target the fit
  // runs along the chords between the rim's vertices and stays off them by
  // about the rejection distance, and a rim vertex just beyond it took a
  // point up the lid instead. An opening's corner takes the base's opening
  // too: it has no side where its rims' edges are longer than the sides'
  // reach (a coarse target), and its closest point then lay on the base's
  // lid a millimetre in front of the corner, which moves twice the
  // corner's motion (dev_dense_id at 1500 snapped vertices: eyeBlink_L / _R
  // 0.168 / 0.160 -> 0.114 / 0.126).
  baseIndex.build(X);
  const BoundaryCurve baseBoundary(btris, bSide);
  auto onOpening = [&](const SurfaceHit& hit) {
    const auto& tri = btris[static_cast<size_t>(hit.tri)];
    return std::any_of(tri.begin(), tri.end(), [&](int v) { return bSide[static_cast<size_t>(v)] != NoSide; });
  };
  // The closest point faces the way the target does, by the normals of the
  // triangles the fit covers: with those closing over an eye in them, the
  // lid vertices around it faced across the opening and took points off
  // their lids (eyes closed over, eyeBlink_L / _R: remesh 0.099 / 0.094 ->
  // 0.080 / 0.071, moved 0.146 / 0.149 -> 0.120 / 0.129). Where the target
  // is much coarser than the fit, its vertex takes the fit's point straight
  // along that normal instead (normalShotRatio); not on a boundary, where
  // the normal has only one side's triangles (and a rim takes the base's
  // rim below).
  const Points covered = coveredNormals(T, ttris, baseIndex, tSide, reject);
  const bool shoot = prm.normalShotRatio > 0;
  const std::vector<double> targetEdge = shoot ? meanEdgeLengths(T, ttris) : std::vector<double>{};
  const double rimReach = prm.rimReach * reject;
  out.targetToBase.vertex.resize(m);
  out.targetToBase.weight.resize(m);
  parallelFor(m, [&](size_t k) {
    const size_t j = targetOrder[k];
    const auto r = static_cast<size_t>(rep[j]);
    const bool isCovered = covered[r].squaredNorm() > 0;
    SurfaceHit h = baseIndex.closest(T[j], tSide[j], isCovered ? &covered[r] : &targetNormals[r], 0.0);
    if (h.tri < 0) h = baseIndex.closest(T[j], tSide[j]);
    if (shoot && h.tri >= 0 && !targetIndex.boundary()[r] && isCovered &&
        targetEdge[r] >= prm.normalShotRatio * meanEdgeLength(X, btris[static_cast<size_t>(h.tri)])) {
      const SurfaceHit shot =
          baseIndex.alongNormal(T[j], covered[r], kNormalShotReach * std::sqrt(h.dist2) + 1e-12, tSide[j]);
      if (shot.tri >= 0) h = shot;
    }
    if (targetIndex.boundary()[j]) {
      const SurfaceHit rim = baseBoundary.closest(X, T[j], tSide[j]);
      if (rim.tri >= 0 && rim.dist2 <= rimReach * rimReach && (tSide[j] != NoSide || onOpening(rim))) h = rim;
    }
    out.targetToBase.vertex[j] = btris[static_cast<size_t>(h.tri)];
    out.targetToBase.weight[j] = h.bary;
  }, 512);
  out.fittedBase = X;

  // Stage 3: the target's stretch, read by the surfaces. Stage 1 ends with
  // the landmarks leading along the face, so its map is as long and wide as
  // they are. On ICT faces stretched 1.2x in y, with the landmarks as given
  // and moved 3 mm in ten draws, the motion's y scale was 1.166 to 1.181
  // (dev_dense_id) and 1.277 to 1.289 (dev_remesh_id, whose proportions
  // the landmarks read as more stretch). Started from the map that best
  // lays the base onto its fit, the surfaces alone settle within a few
  // steps, and the landmarks barely move what they read: 1.166 to 1.168
  // and 1.229 to 1.232. The key points keep a token weight so that a
  // surface with too little relief to fix its own length still gets a map.
  AffineMap stretchMap = affineFit(B, X, bOk);
  if (prm.stretchReadIterations > 0) {
    for (size_t i = 0; i < n; ++i) X[i] = stretchMap.linear * B[i] + stretchMap.shift;
    // The rims stay out: the stretch is read by the surfaces alone, as the
    // figures above were measured.
    for (int it = 0; it < prm.stretchReadIterations; ++it)
      stretchMap = affineStep(kStretchReadKeyWeight, kStretchReadKeyWeight, 0.0);
  }
  out.linear = stretchMap.linear;
  report(progress, "registration", 1.0);
  return out;
}

}  // namespace ft
