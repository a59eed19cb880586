#include "facetransfer/base_model.h"
#include "facetransfer/error.h"
#include "facetransfer/sequence.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

using namespace ft;

namespace {

// A smooth "expression": a bump that lifts the upper lip and drops the jaw.
Points expression(const Mesh& m, const Landmarks& l) {
  const double slitY = m.positions[l.vertex[lm::UpperLip]].y();
  Points d(m.vertexCount());
  for (size_t v = 0; v < d.size(); ++v) {
    const Vec3& p = m.positions[v];
    const double below = p.y() < slitY - 1e-3 || (std::abs(p.y() - (slitY - 0.002)) < 1e-9) ? 1.0 : 0.0;
    d[v] = Vec3(0.01 * std::sin(3 * p.x()), 0.02 * std::cos(2 * p.y()) - 0.05 * below * (slitY - p.y() + 0.1),
                0.015 * p.x() * p.y());
  }
  return d;
}

class BothMatchModes : public ::testing::TestWithParam<MatchMode> {};

}  // namespace

TEST_P(BothMatchModes, BaseEqualsTargetMatchesEveryVertexToItself) {
  Landmarks l;
  const Mesh m = test::slitFace(30, 36, &l);
  Settings s = test::vertexMethod();
  s.match = GetParam();
  const TransferSetup setup(m, l, m, l, s);
  const auto& c = setup.correspondence();
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    // The matched point is the vertex itself (all weight on it).
    double w = 0;
    for (int k = 0; k < 3; ++k)
      if (c.vertex[v][k] == static_cast<int>(v)) w += c.weight[v][k];
    EXPECT_NEAR(w, 1.0, 1e-9) << v;
  }
  const Points d = expression(m, l);
  const Points out = setup.transferDisplacement(d);
  for (size_t v = 0; v < m.vertexCount(); ++v) EXPECT_LT((out[v] - d[v]).norm(), 1e-12) << v;
}

INSTANTIATE_TEST_SUITE_P(Modes, BothMatchModes, ::testing::Values(MatchMode::Vertex, MatchMode::Surface),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(Transfer, PermutedTargetGivesThePermutedResult) {
  Landmarks bl;
  const Mesh base = test::slitFace(30, 36, &bl);
  Landmarks tl;
  const Mesh target0 = test::slitFace(23, 29, &tl);  // another resolution
  const auto perm = test::permutation(target0.vertexCount(), 7);
  const Mesh target1 = test::permuted(target0, perm);
  const Landmarks tl1 = test::permuted(tl, perm);
  const Points d = expression(base, bl);
  const Points a = TransferSetup(base, bl, target0, tl, test::vertexMethod()).transferDisplacement(d);
  const Points b = TransferSetup(base, bl, target1, tl1, test::vertexMethod()).transferDisplacement(d);
  for (size_t v = 0; v < a.size(); ++v) EXPECT_LT((a[v] - b[perm[v]]).norm(), 1e-12) << v;
}

TEST(Transfer, RotatedScaledTranslatedTargetGivesTheSameResultInItsOwnFrame) {
  Landmarks bl;
  const Mesh base = test::slitFace(30, 36, &bl);
  Landmarks tl;
  const Mesh target = test::slitFace(23, 29, &tl);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.44, Vec3(0.1, 1, 0.3).normalized()).toRotationMatrix();
  Mesh moved = target;
  for (auto& p : moved.positions) p = 10.0 * (R * p) + Vec3(40, -120, 15);
  const Points d = expression(base, bl);
  for (Method method : {Method::Registration, Method::Vertex, Method::Cluster}) {
    Settings s;
    s.method = method;
    const Points a = TransferSetup(base, bl, target, tl, s).transferDisplacement(d);
    const Points b = TransferSetup(base, bl, moved, tl, s).transferDisplacement(d);
    double maxMotion = 0;
    for (size_t v = 0; v < a.size(); ++v) {
      EXPECT_LT((10.0 * (R * a[v]) - b[v]).norm(), 1e-8) << v;
      maxMotion = std::max(maxMotion, a[v].norm());
    }
    EXPECT_GT(maxMotion, 1e-3);  // something did move
  }
}

TEST(Transfer, EyelidCorrectionScalesLidRegionsByTheGapRatio) {
  Landmarks bl;
  const Mesh base = test::slitFace(30, 36, &bl);
  Landmarks tl = bl;
  Mesh target = base;
  // Open the target's right eye: move the lower lid landmark further down.
  const Vec3 up = base.positions[bl.vertex[lm::UpperRightEyelid]];
  int lower = -1;
  double best = 1e9;
  for (size_t v = 0; v < base.vertexCount(); ++v) {
    const Vec3& p = base.positions[v];
    const double d = std::abs(p.x() - up.x()) + std::abs(p.y() - (up.y() - 0.2));
    if (d < best) best = d, lower = static_cast<int>(v);
  }
  tl.vertex[lm::LowerRightEyelid] = lower;
  const TransferSetup setup(base, bl, target, tl, test::vertexMethod());
  const double gapB = (base.positions[bl.vertex[4]] - base.positions[bl.vertex[5]]).norm();
  const double gapT = (target.positions[tl.vertex[4]] - target.positions[tl.vertex[5]]).norm();
  // The common frame rescales the target a little; the ratio is taken there.
  const auto& f = setup.eyelidFactor();
  const double expected = (setup.targetFrame().scale * gapT) / (setup.baseFrame().scale * gapB);
  EXPECT_NEAR(f[tl.vertex[lm::UpperRightEyelid]], expected, 1e-9);
  EXPECT_GT(expected, 1.5);
  EXPECT_DOUBLE_EQ(f[tl.vertex[lm::UpperLeftEyelid]], setup.eyelidFactor()[tl.vertex[lm::UpperLeftEyelid]]);
  EXPECT_DOUBLE_EQ(f[tl.vertex[lm::NoseTip]], 1.0);
}

TEST(Transfer, ClusterWeightsFollowTheMethodFormula) {
  ClusterParams p;
  p.radius = 0.3;
  EXPECT_DOUBLE_EQ(clusterWeight(0, p), 0.75);
  EXPECT_NEAR(clusterWeight(0.15, p), 0.75 * std::exp(-10 * std::pow(0.5, 6)), 1e-15);
  EXPECT_DOUBLE_EQ(clusterWeight(0.31, p), 0.0);
}

TEST(Transfer, ClusterMovesOnlyNearLandmarksAndNotAcrossTheMouth) {
  Landmarks l;
  const Mesh m = test::slitFace(30, 36, &l);
  Settings s;
  s.method = Method::Cluster;
  s.cluster.radius = 0.12;
  const TransferSetup setup(m, l, m, l, s);
  // Only the upper lip landmark moves in this pose.
  Points d(m.vertexCount(), Vec3::Zero());
  d[l.vertex[lm::UpperLip]] = Vec3(0, 0.1, 0);
  const Points out = setup.transferDisplacement(d);
  EXPECT_NEAR(out[l.vertex[lm::UpperLip]].y(), 0.075, 1e-12);  // b * Δ at d = 0
  EXPECT_NEAR(out[l.vertex[lm::LowerLip]].norm(), 0.0, 1e-15);  // 0.002 away in space, far on the surface
}

TEST(Transfer, SmoothingAveragesDisplacementOverRings) {
  Landmarks l;
  const Mesh m = test::slitFace(30, 36, &l);
  Settings s = test::vertexMethod();
  s.smoothDepth = 1;
  const TransferSetup setup(m, l, m, l, s);
  Points d(m.vertexCount(), Vec3::Zero());
  const int v = l.vertex[lm::NoseTip];
  d[v] = Vec3(0, 0, 1);
  const Points out = setup.transferDisplacement(d);
  // Vertex v on a quad grid has 6 triangle neighbours + itself after the fan split.
  const auto adj = vertexAdjacency(m.vertexCount(), triangulate(m).tris);
  EXPECT_NEAR(out[v].z(), 1.0 / (adj.degree(v) + 1), 1e-12);
  EXPECT_NEAR(out[adj.nbr[adj.start[v]]].z(), 1.0 / (adj.degree(adj.nbr[adj.start[v]]) + 1), 1e-12);
}

TEST(Transfer, BadInputIsRefusedWithTheFileNamed) {
  Landmarks l;
  Mesh m = test::slitFace(20, 24, &l);
  m.name = "target.obj";
  Landmarks bad = l;
  bad.vertex[3] = 123456;
  try {
    TransferSetup(m, l, m, bad, test::vertexMethod());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("target.obj"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("landmark 4"), std::string::npos);
  }
  Points wrong(3);
  EXPECT_THROW(TransferSetup(m, l, m, l, test::vertexMethod()).transferDisplacement(wrong), InputError);
}

namespace {

// A base of six poses on a coarse slit face: the lip-and-jaw expression and
// smooth fields that differ pose to pose.
BaseModel coarseBase(Landmarks& bl) {
  BaseModel b;
  b.neutral = test::slitFace(12, 14, &bl);
  b.poses.push_back({"expression", expression(b.neutral, bl)});
  for (int k = 1; k < 6; ++k) {
    Points d(b.neutral.vertexCount());
    for (size_t v = 0; v < d.size(); ++v) {
      const Vec3& p = b.neutral.positions[v];
      d[v] = 0.01 * Vec3(std::sin(k + 3 * p.x()), std::cos(2 * k + 2 * p.y()), k * p.x() * p.y());
    }
    b.poses.push_back({"pose" + std::to_string(k), d});
  }
  return b;
}

// The largest distance between the setup's frame and the plain sum of the
// transferred poses, relative to the largest motion of that frame.
double frameDifference(const TransferSetup& setup, const Mesh& target, const BaseModel& base,
                       const std::vector<Points>& transferred, const std::vector<double>& w) {
  Points fast, plain;
  setup.evaluateFrame(target.positions, base, transferred, w, fast);
  evaluateFrame(target.positions, transferred, w, plain);
  EXPECT_EQ(fast.size(), plain.size());
  double diff = 0, motion = 0;
  for (size_t v = 0; v < plain.size(); ++v) {
    diff = std::max(diff, (fast[v] - plain[v]).norm());
    motion = std::max(motion, (plain[v] - target.positions[v]).norm());
  }
  EXPECT_GT(motion, 1e-3);
  return diff / motion;
}

// Frames with one pose active (the transferred poses are summed), with all
// of them (the base poses are summed and mapped: the target has 20x the
// base's vertices), with negative weights and with a weight past the last pose.
const std::vector<std::vector<double>> kFrameWeights{
    {0, 0.8}, {0.3, 0.5, 0.7, 0.2, 0.9, 1}, {-0.4, 0.5, 0, 1.5, -0.2, 0.1}, {1, 1, 1, 1, 1, 1, 7}};

}  // namespace

TEST(Transfer, SetupFrameIsTheSumOfTheTransferredPoses) {
  Landmarks bl, tl;
  const BaseModel base = coarseBase(bl);
  const Mesh target = test::slitFace(60, 72, &tl);
  const TransferSetup setup(base.neutral, bl, target, tl, test::vertexMethod());
  const std::vector<Points> transferred = transferPoses(setup, base);
  for (const auto& w : kFrameWeights) EXPECT_LT(frameDifference(setup, target, base, transferred, w), 1e-12);
  // All weights zero: the neutral itself.
  Points out;
  setup.evaluateFrame(target.positions, base, transferred, std::vector<double>(6, 0.0), out);
  EXPECT_TRUE(out == target.positions);
  // Sizes of another pair are refused, not read past.
  std::vector<Points> fewer = transferred;
  fewer.pop_back();
  EXPECT_THROW(setup.evaluateFrame(target.positions, base, fewer, kFrameWeights[1], out), InputError);
  EXPECT_THROW(setup.evaluateFrame(base.neutral.positions, base, transferred, kFrameWeights[1], out), InputError);
}

TEST(Transfer, SetupFrameKeepsTheRigidPiecesOfTheTransferredPoses) {
  // A closed "tooth" behind the mouth: the registration moves it rigidly
  // with the jaw, a motion fitted per pose and so not linear in the pose.
  Landmarks bl, tl;
  const BaseModel base = coarseBase(bl);
  Mesh target = test::slitFace(60, 72, &tl);
  const int first = static_cast<int>(target.vertexCount());
  for (int i = 0; i < 8; ++i)
    target.positions.push_back(Vec3(0.5, 0.3, -0.2) + 0.05 * Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) target.addPolygon({first + f[0], first + f[1], first + f[2], first + f[3]});
  const TransferSetup setup(base.neutral, bl, target, tl, Settings{});
  const std::vector<Points> transferred = transferPoses(setup, base);
  // The tooth's motion is not the map's: the map row of a rigid vertex is empty.
  const auto tooth = static_cast<Eigen::Index>(first);
  EXPECT_EQ(setup.map().row(tooth).nonZeros(), 0);
  EXPECT_GT(transferred[0][static_cast<size_t>(first)].norm(), 1e-4);
  for (const auto& w : kFrameWeights) EXPECT_LT(frameDifference(setup, target, base, transferred, w), 1e-12);
}
