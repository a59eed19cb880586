// The registration method (issue 7): seams, the motion sizing rule, and the
// dense correspondence on a synthetic pair whose true correspondence is known.
#include "facetransfer/registration.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <cmath>

using namespace ft;

namespace {

Eigen::Matrix3d rotation(double yawDeg, double pitchDeg) {
  return (Eigen::AngleAxisd(yawDeg * M_PI / 180, Vec3::UnitY()) *
          Eigen::AngleAxisd(pitchDeg * M_PI / 180, Vec3::UnitX()))
      .toRotationMatrix();
}

// A smooth, non-affine change of shape, small enough for one identity to
// another: the "target" is the base surface pushed through it.
Vec3 warp(const Vec3& p) {
  return p + Vec3(0.03 * std::sin(M_PI * p.y()), 0.04 * p.x() * p.x(), 0.03 * std::cos(2 * p.x()));
}

struct SlitPair {
  SlitPair() = default;
  SlitPair(int targetX, int targetY) : tx(targetX), ty(targetY) {}
  int nx = 30, ny = 36, tx = 23, ty = 27;
  Landmarks bl, tl;
  Mesh base = test::slitFace(nx, ny, &bl);
  Mesh flatTarget = test::slitFace(tx, ty, &tl);  // before the warp: the true correspondence
  Mesh target = [this] {
    Mesh t = flatTarget;
    for (Vec3& p : t.positions) p = warp(p);
    return t;
  }();
  // Vertices of the lip rows, by side: the slit's upper copies come first in
  // the grid, the lower copies are appended after it.
  static std::vector<char> lowerLip(const Mesh& m, int nx, int ny) {
    std::vector<char> s(m.vertexCount(), 0);
    for (size_t v = static_cast<size_t>((nx + 1) * (ny + 1)); v < s.size(); ++v) s[v] = 1;
    return s;
  }
  static std::vector<char> upperLip(const Mesh& m, int nx, int ny) {
    std::vector<char> s(m.vertexCount(), 0);
    const int row = static_cast<int>(std::lround(0.4 / 1.2 * ny));
    for (int i = 0; i <= nx; ++i) {
      const double x = double(i) / nx;
      if (x > 0.3 && x < 0.7) s[static_cast<size_t>(row * (nx + 1) + i)] = 1;
    }
    return s;
  }
};

Settings registration() {
  Settings s;
  s.method = Method::Registration;
  return s;
}

}  // namespace

using test::identity;
using test::keyPoints;

TEST(OpeningSides, TheMouthsRimsGetOppositeSidesUpToTheReach) {
  const int nx = 30, ny = 36;
  Landmarks l;
  const Mesh m = test::slitFace(nx, ny, &l);
  const Triangulation t = triangulate(m);
  const double reach = 0.05;  // a grid step is 0.033 across and 0.033 up
  const auto s = openingSides(m.positions, t.tris, identity(m.vertexCount()), keyPoints(l), reach);
  const int row = static_cast<int>(std::lround(0.4 / 1.2 * ny)), mid = nx / 2;
  auto at = [&](int i, int j) { return static_cast<size_t>(j * (nx + 1) + i); };
  EXPECT_EQ(s[at(mid, row)], UpperLipSide);
  EXPECT_EQ(s[at(mid, row + 1)], UpperLipSide);
  EXPECT_EQ(s[at(mid, row - 1)], LowerLipSide);
  EXPECT_EQ(s[at(mid, row + 3)], NoSide);
  EXPECT_EQ(s[at(mid, row - 3)], NoSide);
  EXPECT_EQ(s[at(2, 2)], NoSide);
  // Every lower copy of the slit (appended after the grid) is on the lower lip.
  for (size_t v = static_cast<size_t>((nx + 1) * (ny + 1)); v < m.vertexCount(); ++v) EXPECT_EQ(s[v], LowerLipSide) << v;
  // The sheet has no eye openings: its outer border is too far from the lids.
  EXPECT_EQ(std::count(s.begin(), s.end(), UpperRightLidSide) + std::count(s.begin(), s.end(), LowerLeftLidSide), 0);
}

TEST(OpeningSides, EachRimRunsAlongTheBoundaryFromTheFacesRightCorner) {
  Landmarks l;
  const Mesh m = test::slitFace(30, 36, &l);
  const Triangulation t = triangulate(m);
  const OpeningRims mouth = openingRims(m.positions, t.tris, identity(m.vertexCount()), keyPoints(l))[0];
  ASSERT_FALSE(mouth.upper.empty());
  ASSERT_FALSE(mouth.lower.empty());
  ASSERT_GE(mouth.corners[0], 0);
  ASSERT_GE(mouth.corners[1], 0);
  std::set<std::pair<int, int>> edges;
  for (const auto& tri : t.tris)
    for (int k = 0; k < 3; ++k) {
      const int a = tri[static_cast<size_t>(k)], b = tri[static_cast<size_t>((k + 1) % 3)];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  for (const std::vector<int>& rim : {mouth.upper, mouth.lower}) {
    std::vector<int> path{mouth.corners[0]};
    path.insert(path.end(), rim.begin(), rim.end());
    path.push_back(mouth.corners[1]);
    for (size_t k = 1; k < path.size(); ++k)
      EXPECT_TRUE(edges.count({std::min(path[k - 1], path[k]), std::max(path[k - 1], path[k])}))
          << "no edge between the rim's " << k - 1 << "th and " << k << "th vertex";
  }
  const auto at = [&](int v) { return m.positions[static_cast<size_t>(v)]; };
  const auto lm = [&](int k) { return at(l.vertex[static_cast<size_t>(k)]); };
  const Vec3 rightToLeft = lm(lm::UpperLeftEyelid) - lm(lm::UpperRightEyelid);
  EXPECT_GT((at(mouth.corners[1]) - at(mouth.corners[0])).dot(rightToLeft), 0);
}

// A lash or a strip glued to a lid by one corner shares a vertex with the
// opening's boundary. The two loops then touch at that vertex, and taken as
// one loop they split into no upper and lower rim: the opening was lost.
TEST(OpeningSides, ATriangleGluedToARimByOneCornerLeavesTheOpeningItsRims) {
  Landmarks l;
  Mesh m = test::slitFace(30, 36, &l);
  const OpeningRims plain = openingRims(m.positions, triangulate(m).tris, identity(m.vertexCount()), keyPoints(l))[0];
  ASSERT_GT(plain.upper.size(), 2u);
  const int root = plain.upper[plain.upper.size() / 2];
  const Vec3 r = m.positions[static_cast<size_t>(root)];
  const int first = static_cast<int>(m.positions.size());
  m.positions.push_back(r + Vec3(0.01, 0, 0.01));
  m.positions.push_back(r + Vec3(0.005, 0.05, 0.02));
  m.addPolygon({root, first, first + 1});
  const OpeningRims glued = openingRims(m.positions, triangulate(m).tris, identity(m.vertexCount()), keyPoints(l))[0];
  EXPECT_EQ(glued.upper, plain.upper);
  EXPECT_EQ(glued.lower, plain.lower);
  EXPECT_EQ(glued.corners, plain.corners);
}

TEST(OpeningSides, MovingTheLandmarksChangesNothing) {
  const int nx = 30, ny = 36;
  Landmarks l;
  const Mesh m = test::slitFace(nx, ny, &l);
  const Triangulation t = triangulate(m);
  const auto rep = identity(m.vertexCount());
  const auto before = openingSides(m.positions, t.tris, rep, keyPoints(l), 0.05);
  // The lips' landmarks two grid steps off the slit, the chin and forehead
  // moved too (as 3 mm would be on a real face).
  const int row = static_cast<int>(std::lround(0.4 / 1.2 * ny)), mid = nx / 2;
  Landmarks moved = l;
  moved.vertex[lm::UpperLip] = (row + 2) * (nx + 1) + mid + 2;
  moved.vertex[lm::LowerLip] = (row - 2) * (nx + 1) + mid - 1;
  moved.forehead += 1;
  moved.chin += (nx + 1);
  EXPECT_EQ(openingSides(m.positions, t.tris, rep, keyPoints(moved), 0.05), before);
  // Chin and forehead swapped: the face is upside down, and so are the lips.
  std::swap(moved.forehead, moved.chin);
  const auto flipped = openingSides(m.positions, t.tris, rep, keyPoints(moved), 0.05);
  for (size_t v = 0; v < before.size(); ++v)
    if (before[v] == UpperLipSide) {
      EXPECT_EQ(flipped[v], LowerLipSide) << v;
    }
}

TEST(OpeningSides, AnOpeningOnlyOneFaceHasIsNoSeamOnEither) {
  Landmarks l;
  const Mesh m = test::slitFace(30, 36, &l);
  const Triangulation t = triangulate(m);
  const auto open = openingSides(m.positions, t.tris, identity(m.vertexCount()), keyPoints(l), 0.05);
  ASSERT_GT(std::count(open.begin(), open.end(), UpperLipSide), 0);
  // Both faces have a right eye (set by hand); only the first has the mouth.
  std::vector<signed char> a = open, b(50, NoSide);
  a[0] = b[0] = UpperRightLidSide;
  a[1] = b[1] = LowerRightLidSide;
  dropOneSidedSeams(a, b);
  for (size_t v = 2; v < a.size(); ++v) EXPECT_EQ(a[v], NoSide) << v;
  EXPECT_EQ(a[0], UpperRightLidSide);
  EXPECT_EQ(a[1], LowerRightLidSide);
  EXPECT_EQ(b[0], UpperRightLidSide);
  EXPECT_EQ(b[1], LowerRightLidSide);
  // Openings both faces have stay as they are.
  std::vector<signed char> c = open, d = open;
  dropOneSidedSeams(c, d);
  EXPECT_EQ(c, open);
  EXPECT_EQ(d, open);
}

TEST(ShapeAwareMotion, SameSizeFacesKeepTheBaseMotionInTheirUnits) {
  // 10x (cm -> mm), rotated, and 3% wider / 2% shorter than the base: an
  // identity difference, not a stretch, so the motion is just rotated and x10.
  const Eigen::Matrix3d R = rotation(25, 10);
  const Eigen::Matrix3d M = 10 * R * Eigen::Vector3d(1.03, 0.98, 1.01).asDiagonal();
  EXPECT_TRUE(shapeAwareMotion(M).isApprox(10 * R, 1e-9)) << shapeAwareMotion(M);
}

TEST(ShapeAwareMotion, ClearStretchesAreCarriedOverWhole) {
  const Eigen::Matrix3d R = rotation(-30, 5);
  const Eigen::Matrix3d S = R * Eigen::Vector3d(1.0, 1.25, 1.0).asDiagonal() * R.transpose();
  EXPECT_TRUE(shapeAwareMotion(S).isApprox(S, 1e-9)) << shapeAwareMotion(S);
  // Between the dead zone and full carry-over the stretch is ramped.
  const Eigen::Matrix3d half = Eigen::Vector3d(1.0, 1.09, 1.0).asDiagonal();
  EXPECT_NEAR(shapeAwareMotion(half)(1, 1), 1.045, 1e-9);
}

TEST(ShapeAwareMotion, OneLongAxisDoesNotMakeTheWholeFaceLarger) {
  // dev_remesh_id stretched 1.2x in y: the fit sees 1.29 along y and a few
  // percent of identity on the others. The face is still "the same size":
  // only y is carried over (a size from all three axes, 1.11, scaled x and z
  // by 8-10% as well).
  const Eigen::Matrix3d R = rotation(15, -20);
  const Eigen::Matrix3d M = R * Eigen::Vector3d(1.037, 1.287, 1.022).asDiagonal() * R.transpose();
  const Eigen::Matrix3d want = R * Eigen::Vector3d(1.0, 1.287, 1.0).asDiagonal() * R.transpose();
  EXPECT_TRUE(shapeAwareMotion(M).isApprox(want, 1e-9)) << shapeAwareMotion(M);
}

TEST(ShapeAwareMotion, AScaleThatIsNoUnitRatioIsKept) {
  const Eigen::Matrix3d M = 7.3 * Eigen::Matrix3d::Identity();
  EXPECT_TRUE(shapeAwareMotion(M).isApprox(M, 1e-9));
}

namespace {
Eigen::Matrix3d stretchAlong(const Vec3& axis, double factor) {
  const Vec3 a = axis.normalized();
  return Eigen::Matrix3d::Identity() + (factor - 1) * a * a.transpose();
}
Eigen::Matrix3d turnedAbout(const Vec3& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).toRotationMatrix();
}
}  // namespace

TEST(SnapStretchAxes, AStretchTiltedByTheIdentitiesSnapsOntoTheFilesAxis) {
  // 1.2x along y, read 10 degrees off towards z: the lengths stay, the axis is y.
  const Vec3 tilted = turnedAbout(Vec3::UnitX(), 10) * Vec3::UnitY();
  const Eigen::Matrix3d S = stretchAlong(tilted, 1.2);
  const Eigen::Matrix3d snapped = snapStretchAxes(S, {Eigen::Matrix3d::Identity()}, 0.06, 15);
  EXPECT_TRUE(snapped.isApprox(stretchAlong(Vec3::UnitY(), 1.2), 1e-9)) << snapped;
  // 25 degrees off is a stretch of its own: kept.
  const Eigen::Matrix3d far = stretchAlong(turnedAbout(Vec3::UnitX(), 25) * Vec3::UnitY(), 1.2);
  EXPECT_TRUE(snapStretchAxes(far, {Eigen::Matrix3d::Identity()}, 0.06, 15).isApprox(far, 1e-9));
  // Within the dead zone nothing is a stretch: kept as it is.
  const Eigen::Matrix3d small = stretchAlong(tilted, 1.04);
  EXPECT_TRUE(snapStretchAxes(small, {Eigen::Matrix3d::Identity()}, 0.06, 15).isApprox(small, 1e-9));
}

TEST(SnapStretchAxes, TheFirstFrameWithAnAxisInReachWinsAndTwoAxesStayOrthogonal) {
  // The face turned 35 degrees in its file: a stretch 5 degrees off the
  // face's depth axis goes to the face's axis, and one 10 degrees off the
  // file's x to the file's, though a frame turned 12 degrees has one 2 off.
  const Eigen::Matrix3d file = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d face = turnedAbout(Vec3::UnitY(), 35);
  const Vec3 nearFaceZ = turnedAbout(Vec3::UnitX(), 5) * face.col(2);
  EXPECT_TRUE(snapStretchAxes(stretchAlong(nearFaceZ, 1.2), {file, face}, 0.06, 15)
                  .isApprox(stretchAlong(face.col(2), 1.2), 1e-9));
  const Eigen::Matrix3d close = turnedAbout(Vec3::UnitY(), 12);
  const Vec3 nearFileX = turnedAbout(Vec3::UnitY(), 10) * Vec3::UnitX();
  EXPECT_TRUE(snapStretchAxes(stretchAlong(nearFileX, 1.2), {file, close}, 0.06, 15)
                  .isApprox(stretchAlong(Vec3::UnitX(), 1.2), 1e-9));
  // Narrower and longer at once, both tilted: both snap, still orthogonal.
  const Eigen::Matrix3d R = turnedAbout(Vec3(1, 1, 0), 8);
  const Eigen::Matrix3d S = R * Eigen::Vector3d(0.9, 1.2, 1.0).asDiagonal() * R.transpose();
  EXPECT_TRUE(snapStretchAxes(S, {file}, 0.06, 15).isApprox(Eigen::Vector3d(0.9, 1.2, 1.0).asDiagonal().toDenseMatrix(), 1e-9));
}

// Mean distance from each target vertex's base point to the true one.
double correspondenceError(const SlitPair& p, const Correspondence& c) {
  double sum = 0;
  for (size_t v = 0; v < c.size(); ++v) sum += (test::basePoint(c, p.base.positions, v) - p.flatTarget.positions[v]).norm();
  return sum / static_cast<double>(c.size());
}

TEST(Registration, RecoversTheTrueCorrespondenceBetterThanRegionMatching) {
  const SlitPair p;
  const TransferSetup reg(p.base, p.bl, p.target, p.tl, registration());
  const TransferSetup vertex(p.base, p.bl, p.target, p.tl, test::vertexMethod());
  ASSERT_EQ(reg.correspondence().size(), p.target.vertexCount());
  const double r = correspondenceError(p, reg.correspondence());
  const double v = correspondenceError(p, vertex.correspondence());
  // The sheet is 1.2 tall and flat enough that only its border and the
  // landmarks pin it along the surface; the warp moves points by up to 0.05.
  EXPECT_LT(r, 0.03);
  EXPECT_LT(r, 0.8 * v) << "registration " << r << ", region matching " << v;
}

// The slit's lips are its mouth's rims. On a 20 x 24 target grid the slit's
// corners fall where the base's do (x 0.3 and 0.7, y 0.4); the warp bends
// and lengthens the target's lips, and each lip point keeps its share of
// the length between the corners.
TEST(Registration, TheLipsCorrespondByTheirLength) {
  const SlitPair p(20, 24);
  auto lipError = [&](double arcShare) {
    Settings s = registration();
    s.registration.lipArcShare = arcShare;
    const TransferSetup setup(p.base, p.bl, p.target, p.tl, s);
    const Correspondence& c = setup.correspondence();
    const auto up = SlitPair::upperLip(p.target, p.tx, p.ty), low = SlitPair::lowerLip(p.target, p.tx, p.ty);
    double sum = 0;
    int count = 0;
    for (size_t v = 0; v < c.size(); ++v) {
      if (!up[v] && !low[v]) continue;
      sum += (test::basePoint(c, p.base.positions, v) - p.flatTarget.positions[v]).norm(), ++count;
    }
    return sum / count;
  };
  const double byLength = lipError(1.0), byClosest = lipError(0.0);
  std::printf("lip vertices' mean correspondence error: by length %.5f, by closest point %.5f\n", byLength, byClosest);
  EXPECT_LT(byLength, 0.5 * byClosest);
}

TEST(Registration, NeverMatchesALipToTheOtherLip) {
  const SlitPair p;
  const TransferSetup setup(p.base, p.bl, p.target, p.tl, registration());
  const auto tUpper = SlitPair::upperLip(p.target, p.tx, p.ty), tLower = SlitPair::lowerLip(p.target, p.tx, p.ty);
  const auto bUpper = SlitPair::upperLip(p.base, p.nx, p.ny), bLower = SlitPair::lowerLip(p.base, p.nx, p.ny);
  const Correspondence& c = setup.correspondence();
  int checked = 0;
  for (size_t v = 0; v < c.size(); ++v) {
    if (!tUpper[v] && !tLower[v]) continue;
    ++checked;
    for (int k = 0; k < 3; ++k) {
      if (c.weight[v][k] <= 0) continue;
      const auto b = static_cast<size_t>(c.vertex[v][k]);
      if (tUpper[v]) {
        EXPECT_FALSE(bLower[b]) << "upper-lip target vertex " << v << " on the lower lip";
      } else {
        EXPECT_FALSE(bUpper[b]) << "lower-lip target vertex " << v << " on the upper lip";
      }
    }
  }
  EXPECT_GT(checked, 10);
}

TEST(Registration, CarriesASmoothMotionOntoTheTargetBetterThanRegionMatching) {
  const SlitPair p;
  auto motion = [](const Vec3& q) { return Vec3(0.02 * q.y(), 0.05 * std::sin(3 * q.x()), 0.01); };
  Points d(p.base.vertexCount());
  for (size_t v = 0; v < d.size(); ++v) d[v] = motion(p.base.positions[v]);
  auto relError = [&](const Settings& s) {
    const Points out = TransferSetup(p.base, p.bl, p.target, p.tl, s).transferDisplacement(d);
    double err = 0, mag = 0;
    for (size_t v = 0; v < out.size(); ++v) {
      const Vec3 truth = motion(p.flatTarget.positions[v]);
      err += (out[v] - truth).norm();
      mag += truth.norm();
    }
    return err / mag;
  };
  const double reg = relError(registration()), vertex = relError(test::vertexMethod());
  EXPECT_LT(reg, 0.1);
  EXPECT_LT(reg, vertex) << "registration " << reg << ", region matching " << vertex;
}

TEST(Registration, ResultDoesNotDependOnTheTargetsVertexOrder) {
  const SlitPair p;
  const auto perm = test::permutation(p.target.vertexCount(), 11);
  const Mesh shuffled = test::permuted(p.target, perm);
  const Landmarks sl = test::permuted(p.tl, perm);
  Points d(p.base.vertexCount());
  for (size_t v = 0; v < d.size(); ++v) d[v] = Vec3(0, 0.03 * p.base.positions[v].x(), 0);
  const Points a = TransferSetup(p.base, p.bl, p.target, p.tl, registration()).transferDisplacement(d);
  const Points b = TransferSetup(p.base, p.bl, shuffled, sl, registration()).transferDisplacement(d);
  double worst = 0;
  for (size_t v = 0; v < a.size(); ++v) worst = std::max(worst, (a[v] - b[static_cast<size_t>(perm[v])]).norm());
  EXPECT_LT(worst, 1e-3);
}

TEST(Registration, ATargetExportedInsideOutGivesTheSameResult) {
  const SlitPair p;
  Mesh inverted = p.target;
  for (size_t f = 0; f < inverted.polygonCount(); ++f)
    std::reverse(inverted.polyVerts.begin() + inverted.polyStart[f] + 1,
                 inverted.polyVerts.begin() + inverted.polyStart[f + 1]);
  Points d(p.base.vertexCount());
  for (size_t v = 0; v < d.size(); ++v) d[v] = Vec3(0.01, 0.03 * p.base.positions[v].x(), 0);
  const Points a = TransferSetup(p.base, p.bl, p.target, p.tl, registration()).transferDisplacement(d);
  const Points b = TransferSetup(p.base, p.bl, inverted, p.tl, registration()).transferDisplacement(d);
  double worst = 0;
  for (size_t v = 0; v < a.size(); ++v) worst = std::max(worst, (a[v] - b[v]).norm());
  EXPECT_LT(worst, 1e-9);
}

TEST(Registration, AffineFitOnASpreadSampleOfTheTargetStillRecoversTheCorrespondence) {
  // 150 of the target's ~700 vertices give the affine fit's target term, as
  // 20k of a 100k head's do by default. The sample is picked by position, so
  // the result does not depend on the vertex order.
  const SlitPair p;
  Settings s = registration();
  s.registration.affineTargetSamples = 150;
  const TransferSetup sampled(p.base, p.bl, p.target, p.tl, s);
  EXPECT_LT(correspondenceError(p, sampled.correspondence()), 0.03);

  const auto perm = test::permutation(p.target.vertexCount(), 5);
  const Mesh shuffled = test::permuted(p.target, perm);
  const Landmarks sl = test::permuted(p.tl, perm);
  Points d(p.base.vertexCount());
  for (size_t v = 0; v < d.size(); ++v) d[v] = Vec3(0, 0.03 * p.base.positions[v].x(), 0);
  const Points a = sampled.transferDisplacement(d);
  const Points b = TransferSetup(p.base, p.bl, shuffled, sl, s).transferDisplacement(d);
  double worst = 0;
  for (size_t v = 0; v < a.size(); ++v) worst = std::max(worst, (a[v] - b[static_cast<size_t>(perm[v])]).norm());
  // The same sample whatever the order (a sample by index would differ by ~2e-4).
  EXPECT_LT(worst, 1e-9) << worst;
}

TEST(Registration, AKeyPointsShareScalesItsPull) {
  // The nose-tip landmark put 0.15 (an eighth of the face) off, with a
  // landmark weight that does not decay: at full share the fit follows it
  // there, at no share the surfaces alone place it.
  const SlitPair p;
  const Triangulation bt = triangulate(p.base), tt = triangulate(p.target);
  Landmarks off = p.tl;
  const Vec3 goal = p.target.positions[static_cast<size_t>(p.tl.vertex[lm::NoseTip])] + Vec3(0.15, 0, 0);
  int nearest = 0;
  for (size_t v = 0; v < p.target.vertexCount(); ++v)
    if ((p.target.positions[v] - goal).norm() < (p.target.positions[static_cast<size_t>(nearest)] - goal).norm())
      nearest = static_cast<int>(v);
  off.vertex[lm::NoseTip] = nearest;
  RegistrationInput b, t;
  b.positions = &p.base.positions;
  b.tris = &bt.tris;
  b.keyPoints = keyPoints(p.bl);
  t.positions = &p.target.positions;
  t.tris = &tt.tris;
  t.keyPoints = keyPoints(off);
  auto distanceToTheMovedLandmark = [&](double share) {
    b.keyPointShares.assign(b.keyPoints.size(), 1.0);
    b.keyPointShares[lm::NoseTip] = share;
    RegistrationParams prm;
    prm.landmarkDecay = 0;
    const Registration r = registerBaseToTarget(b, t, prm);
    return (r.fittedBase[static_cast<size_t>(p.bl.vertex[lm::NoseTip])] -
            p.target.positions[static_cast<size_t>(nearest)]).norm();
  };
  const double full = distanceToTheMovedLandmark(1.0), none = distanceToTheMovedLandmark(0.0);
  EXPECT_LT(full, 0.5 * none) << "full share " << full << ", no share " << none;
  EXPECT_GT(none, 0.08);
}

namespace {

// The slit face with a neck below its chin: `rows` rows of quads down to
// y = -0.6, the neck leaning back (towards -z) by `lean` per unit of depth.
// With `apart`, the neck's top row is a copy of the chin's row: a piece of
// its own, welded to the face only by position (as a full head's parts are).
Mesh withNeck(Mesh face, int nx, int rows, double lean, bool apart = false) {
  const int copies = static_cast<int>(face.positions.size());
  if (apart)
    for (int i = 0; i <= nx; ++i) face.positions.push_back(face.positions[static_cast<size_t>(i)]);
  const int first = static_cast<int>(face.positions.size());
  for (int r = 1; r <= rows; ++r)
    for (int i = 0; i <= nx; ++i) {
      // Row 0 of the face grid is its first nx + 1 vertices (y = 0).
      const Vec3 top = face.positions[static_cast<size_t>(i)];
      const double depth = 0.6 * r / rows;
      face.positions.push_back(top + Vec3(0, -depth, -lean * depth));
    }
  auto at = [&](int r, int i) { return r == 0 ? (apart ? copies + i : i) : first + (r - 1) * (nx + 1) + i; };
  for (int r = 0; r < rows; ++r)
    for (int i = 0; i < nx; ++i) face.addPolygon({at(r + 1, i), at(r + 1, i + 1), at(r, i + 1), at(r, i)});
  return face;
}

}  // namespace

TEST(Registration, ANeckOutsideTheFitAreaFollowsTheFace) {
  // Both faces have a neck; the target's leans back by 0.15 at its foot.
  // With the fit area ending 0.3 face lengths from the landmarks (the chin
  // is 0.1 above the neck), the base's neck takes no part in the fit: the
  // face is still found, the neck is carried along in one piece (zero data
  // weight leaves it to the stiffness, which must still hold it), and the
  // target's neck still gets its correspondence on the base's neck. A neck
  // that is a piece of its own lies wholly outside: its system must still
  // be definite.
  for (const bool apart : {false, true}) {
  SCOPED_TRACE(apart ? "neck apart" : "neck joined");
  const SlitPair p;
  const Mesh base = withNeck(p.base, p.nx, 18, 0.0, apart);
  const Mesh target = withNeck(p.target, p.tx, 14, 0.25);
  Settings s = registration();
  s.registration.fitReach = 0.3;
  const TransferSetup setup(base, p.bl, target, p.tl, s);
  const Correspondence& c = setup.correspondence();
  auto basePoint = [&](size_t v) { return test::basePoint(c, base.positions, v); };
  double faceError = 0;
  for (size_t v = 0; v < p.flatTarget.vertexCount(); ++v) faceError += (basePoint(v) - p.flatTarget.positions[v]).norm();
  EXPECT_LT(faceError / static_cast<double>(p.flatTarget.vertexCount()), 0.03);
  size_t onNeck = 0;
  for (size_t v = p.flatTarget.vertexCount(); v < target.vertexCount(); ++v) onNeck += basePoint(v).y() < -0.05;
  EXPECT_GT(onNeck, 9 * (target.vertexCount() - p.flatTarget.vertexCount()) / 10);
  const Triangulation bt = triangulate(base);
  const Points& fitted = setup.fittedBase();
  double stretch = 0;
  for (const auto& tri : bt.tris)
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<size_t>(tri[k]), j = static_cast<size_t>(tri[(k + 1) % 3]);
      stretch = std::max(stretch, (fitted[i] - fitted[j]).norm() / (setup.baseFrame().toCommon(base.positions[i]) -
                                                                    setup.baseFrame().toCommon(base.positions[j])).norm());
    }
  EXPECT_LT(stretch, 1.5);
  }
}

// A target that is the base 1.3x deeper: the motion must be the stretch
// alone. The landmarks' rotation (Kabsch) reads a stretch of a landmark set
// whose depth varies with its height as a tilt, which the turn now measures
// from the stretched base instead.
TEST(Registration, AFaceStretchedInDepthGetsTheStretchWithoutATilt) {
  Landmarks bl;
  const Mesh base = test::slitFace(30, 36, &bl);
  Mesh target = base;
  for (Vec3& p : target.positions) p.z() *= 1.3;
  const TransferSetup setup(base, bl, target, bl, registration());
  Points up(base.vertexCount(), Vec3(0, 0.01, 0)), out(base.vertexCount(), Vec3(0, 0, 0.01));
  const Points a = setup.transferDisplacement(up), b = setup.transferDisplacement(out);
  double tilt = 0, depth = 0;
  for (size_t v = 0; v < a.size(); ++v) {
    tilt = std::max(tilt, std::abs(a[v].z()) / 0.01);
    depth += b[v].z() / 0.01 / static_cast<double>(b.size());
  }
  std::printf("tilt of an upward motion %.4f, depth motion x%.3f\n", tilt, depth);
  EXPECT_LT(tilt, 0.01);  // under 0.6 degrees
  EXPECT_NEAR(depth, 1.3, 0.03);
}

namespace {

// A target made from the base vertex by vertex (same count and order):
// the mean distance of each target vertex's base point, under stage 1b's
// prior at `shearWeight`, from the base vertex it was made from.
double madeFromTheBaseError(const Mesh& base, const Landmarks& bl, const Mesh& target, const Landmarks& tl,
                            double shearWeight) {
  Settings s = registration();
  s.registration.depthShearWeight = shearWeight;
  const TransferSetup setup(base, bl, target, tl, s);
  const Correspondence& c = setup.correspondence();
  double sum = 0;
  for (size_t v = 0; v < target.vertexCount(); ++v) sum += (test::basePoint(c, base.positions, v) - base.positions[v]).norm();
  return sum / static_cast<double>(target.vertexCount());
}

}  // namespace

// Landmarks misplaced up or down in proportion to their depth read as a map
// that shears depth into the face's plane, which slides the sheet's sides
// (z = 0) against its middle (z = 0.3) by up to k * 0.3. Stage 1b's prior
// (depthShearWeight) keeps the map from shearing so; the target is the base
// itself, so every vertex's true point is its own position.
TEST(Registration, LandmarksMisplacedWithDepthDoNotShearTheFit) {
  Landmarks bl;
  const Mesh base = test::slitFace(30, 36, &bl);
  const Mesh& target = base;
  const auto keys = keyPoints(bl);
  double meanDepth = 0;
  for (int k : keys) meanDepth += base.positions[static_cast<size_t>(k)].z() / static_cast<double>(keys.size());
  Landmarks tl = bl;
  const double k = 0.6;
  auto moved = [&](int v) {
    const Vec3& p = base.positions[static_cast<size_t>(v)];
    return test::nearestVertex(target, p + Vec3(0, k * (p.z() - meanDepth), 0));
  };
  for (int& v : tl.vertex) v = moved(v);
  tl.forehead = moved(tl.forehead);
  // The lips keep their own vertices (the slit's sides name the opening).
  tl.vertex[lm::UpperLip] = bl.vertex[lm::UpperLip];
  tl.vertex[lm::LowerLip] = bl.vertex[lm::LowerLip];
  tl.chin = tl.vertex[lm::Chin];
  const double on = madeFromTheBaseError(base, bl, target, tl, RegistrationParams{}.depthShearWeight);
  const double off = madeFromTheBaseError(base, bl, target, tl, 0.0);
  std::printf("mean correspondence error: prior on %.4f, off %.4f\n", on, off);
  EXPECT_GT(off, 0.02);  // the landmarks do shear the fit without the prior
  EXPECT_LT(on, 0.3 * off);
}

// A head turned 30 degrees in its file and then stretched 1.3x along the
// file's depth: about the face's own axes that is a shear, and the prior
// takes the target file's axes instead. The true point of each target
// vertex is the base vertex it was made from.
TEST(Registration, AHeadStretchedAlongItsFilesTurnedAxesKeepsItsShear) {
  Landmarks bl;
  const Mesh base = test::slitFace(30, 36, &bl);
  Mesh target = base;
  const Eigen::Matrix3d turn = rotation(0, 30);
  for (Vec3& p : target.positions) {
    p = turn * p;
    p.z() *= 1.3;
  }
  const double on = madeFromTheBaseError(base, bl, target, bl, RegistrationParams{}.depthShearWeight);
  const double off = madeFromTheBaseError(base, bl, target, bl, 0.0);
  std::printf("mean correspondence error: prior on %.4f, off %.4f\n", on, off);
  EXPECT_LT(on, 1.2 * off + 0.002);
}
