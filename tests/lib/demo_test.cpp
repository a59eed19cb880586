// The project's own synthetic head (data/demo, made by tools/make_demo) with
// its ground truth: the default suite's accuracy check, needing no ../shared.
#include "facetransfer/base_model.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"
#include "facetransfer/regions.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

using namespace ft;

namespace {

EvalResult run(const std::string& caseName, const Settings& s) {
  const BaseModel& b = test::demoBase();
  const Landmarks bl = readLandmarks(test::demoDir() + "/base/landmarks.json", b.neutral);
  const std::string dir = test::demoDir() + "/" + caseName;
  const Mesh target = readMesh(dir + "/neutral.obj");
  const Landmarks tl = readLandmarks(dir + "/landmarks.json", target);
  const TransferSetup setup(b.neutral, bl, target, tl, s);
  const EvalCase c = loadEvalCase(dir);
  std::map<std::string, Points> preds;
  for (const auto& e : c.expressions) {
    Points p = setup.transferDisplacement(b.poses.at(b.poseIndex(e)).displacement);
    for (size_t v = 0; v < p.size(); ++v) p[v] += target.positions[v];
    preds[e] = p;
  }
  return evaluate(c, preds);
}

}  // namespace

TEST(Demo, BaseHasEightPosesOnItsVertices) {
  const BaseModel& b = test::demoBase();
  ASSERT_EQ(b.poses.size(), 8u);
  EXPECT_EQ(b.poses[b.poseIndex("jawOpen")].displacement.size(), b.neutral.vertexCount());
}

TEST(Demo, VertexMethodIsAccurateOnBothTargets) {
  // Measured 0.075 (mm, rotated target) and 0.139 (coarse target).
  const EvalResult a = run("target", test::vertexMethod());
  const EvalResult b = run("target_coarse", test::vertexMethod());
  EXPECT_LT(a.pooled.eRel, 0.10);
  EXPECT_LT(b.pooled.eRel, 0.18);
}

TEST(Demo, RegistrationMethodBeatsTheVertexMethodOnBothTargets) {
  // Measured 0.031 and 0.043 (vertex method: 0.075 and 0.139).
  const EvalResult a = run("target", Settings{});
  const EvalResult b = run("target_coarse", Settings{});
  EXPECT_LT(a.pooled.eRel, 0.05);
  EXPECT_LT(b.pooled.eRel, 0.07);
  EXPECT_LT(a.pooled.eRel, run("target", test::vertexMethod()).pooled.eRel);
}

TEST(Demo, ClusterMethodMovesButLessAccurately) {
  Settings s;
  s.method = Method::Cluster;
  const EvalResult r = run("target", s);
  EXPECT_LT(r.pooled.eRel, 1.0);
  EXPECT_GT(r.pooled.eRel, run("target", test::vertexMethod()).pooled.eRel);
}

TEST(Demo, FastMarchingRegionsAgreeWithExactGeodesics) {
  const Mesh m = readMesh(test::demoDir() + "/target/neutral.obj");
  const Landmarks l = readLandmarks(test::demoDir() + "/target/landmarks.json", m);
  const Triangulation t = triangulate(m);
  const std::vector<int> src(l.vertex.begin(), l.vertex.end());
  const Regions exact = exactGeodesicRegions(m.positions, t.tris, src);
  const Regions fm = fastMarchingRegions(m.positions, t.tris, src);
  size_t same = 0;
  double maxRel = 0;
  for (size_t v = 0; v < m.vertexCount(); ++v) {
    same += exact.label[v] == fm.label[v];
    if (exact.distance[v] > 1) maxRel = std::max(maxRel, std::abs(fm.distance[v] / exact.distance[v] - 1));
  }
  EXPECT_GE(double(same) / m.vertexCount(), 0.99);
  EXPECT_LT(maxRel, 0.05);  // fast marching never strays far from the exact distance
}

// Each landmark and scale point of `l` moved to the vertex of `m` nearest
// where `move` takes it: landmarks placed off in one consistent way.
Landmarks landmarksMoved(const Mesh& m, const Landmarks& l, const std::function<Vec3(const Vec3&)>& move) {
  auto nearest = [&](int v) { return test::nearestVertex(m, move(m.positions[static_cast<size_t>(v)]), v); };
  Landmarks out = l;
  for (int& v : out.vertex) v = nearest(v);
  out.forehead = nearest(out.forehead);
  out.chin = nearest(out.chin);
  return out;
}

// The median of one component of a uniform base motion carried onto the
// target, per unit of the motion.
double carried(const TransferSetup& setup, size_t baseVertices, const Vec3& motion, int component) {
  const Points moved = setup.transferDisplacement(Points(baseVertices, motion));
  std::vector<double> c;
  for (const Vec3& d : moved) c.push_back(d[component] / motion.norm());
  std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(c.size() / 2), c.end());
  return c[c.size() / 2];
}

// The demo head stretched 1.2x along y, with its landmarks drawn in
// towards the face's middle as a hurried artist might place them (their
// heights 8% too close together): the motion must still stretch by 1.2.
// The landmarks lead the affine stage along the face, so the fit's own map
// is only as long as they are; the stretch is read by the surfaces instead.
// Measured x1.188 so, x1.131 by the fit's map.
TEST(Demo, AStretchedHeadWithItsLandmarksDrawnInGetsTheWholeStretch) {
  const BaseModel& b = test::demoBase();
  const Landmarks bl = readLandmarks(test::demoDir() + "/base/landmarks.json", b.neutral);
  Mesh target = b.neutral;
  for (Vec3& p : target.positions) p.y() *= 1.2;
  double middle = 0;
  for (int k : bl.vertex) middle += target.positions[static_cast<size_t>(k)].y() / static_cast<double>(bl.vertex.size());
  const Landmarks tl =
      landmarksMoved(target, bl, [&](const Vec3& p) { return Vec3(p.x(), middle + 0.92 * (p.y() - middle), p.z()); });
  auto upward = [&](int readIterations) {
    Settings s;
    s.registration.stretchReadIterations = readIterations;
    return carried(TransferSetup(b.neutral, bl, target, tl, s), b.neutral.vertexCount(), Vec3(0, 0.01, 0), 1);
  };
  const double surfaces = upward(6), fitsMap = upward(0);
  std::printf("upward motion x%.3f read by the surfaces, x%.3f by the fit's map\n", surfaces, fitsMap);
  EXPECT_NEAR(surfaces, 1.2, 0.03);
  EXPECT_LT(std::abs(surfaces - 1.2), 0.5 * std::abs(fitsMap - 1.2));
}

// The demo head as its own target, its landmarks each moved to the vertex
// nearest their spot turned 3 degrees about `axis` (through their centre),
// as a tilted reference picture might place them. How far a base motion
// then tips into `component`, per unit, with the registration parameter
// `share` at 0 and at its default.
struct Tips {
  double without, with;
};
Tips tipsWithLandmarksTurned(const Vec3& axis, const Vec3& motion, int component, double RegistrationParams::*share) {
  const BaseModel& b = test::demoBase();
  const Landmarks bl = readLandmarks(test::demoDir() + "/base/landmarks.json", b.neutral);
  Vec3 centre = Vec3::Zero();
  for (int k : bl.vertex) centre += b.neutral.positions[static_cast<size_t>(k)] / static_cast<double>(bl.vertex.size());
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(3 * M_PI / 180, axis).toRotationMatrix();
  const Landmarks tl = landmarksMoved(b.neutral, bl, [&](const Vec3& p) { return Vec3(centre + turn * (p - centre)); });
  const auto tip = [&](double value) {
    Settings s;
    s.registration.*share = value;
    return std::abs(carried(TransferSetup(b.neutral, bl, b.neutral, tl, s), b.neutral.vertexCount(), motion, component));
  };
  return {tip(0), tip(RegistrationParams{}.*share)};
}

// Turned about the face's depth axis, the landmarks read a roll the head
// does not have, and a sideways motion tips up or down. The line between
// the eye openings' centres does not depend on them and takes
// eyeLineShare of that roll back (tipped 0.0471 per unit without, 0.0214
// with).
TEST(Demo, TheEyesLineTakesBackARollTheLandmarksReadWrongly) {
  const auto [without, with] =
      tipsWithLandmarksTurned(Vec3::UnitZ(), Vec3(0.01, 0, 0), 1, &RegistrationParams::eyeLineShare);
  std::printf("a sideways motion tips by %.4f with the eyes' line, %.4f without\n", with, without);
  EXPECT_GT(without, 0.01);  // the landmarks' roll is there to take back
  EXPECT_LT(with, 0.7 * without);
}

// Turned about the eye line (pitch), which the eyes' line cannot see, an
// upward motion tips forward or back. The line from the eyes' midpoint to
// the mouth's centre does not depend on the landmarks and takes
// mouthPitchShare of that pitch back (tipped 0.0205 per unit without,
// 0.0155 with).
TEST(Demo, TheMouthTakesBackAPitchTheLandmarksReadWrongly) {
  const auto [without, with] =
      tipsWithLandmarksTurned(Vec3::UnitX(), Vec3(0, 0.01, 0), 2, &RegistrationParams::mouthPitchShare);
  std::printf("an upward motion tips by %.4f with the mouth's line, %.4f without\n", with, without);
  EXPECT_GT(without, 0.01);  // the landmarks' pitch is there to take back
  EXPECT_LT(with, 0.9 * without);
}

// The demo head as its own target, each landmark and scale point moved to
// the vertex nearest a spot 3 mm off in its own direction across the face.
// Its true correspondence is the identity: how far, on average, a target
// vertex's base point then lies from its own vertex, with the openings'
// rims holding the affine stage (the default) and with the landmarks
// leading it alone, as before (in-plane weight 1000, no rims).
TEST(Demo, TheOpeningsRimsHoldTheFitWhereTheLandmarksAreOff) {
  const BaseModel& b = test::demoBase();
  const Landmarks bl = readLandmarks(test::demoDir() + "/base/landmarks.json", b.neutral);
  const Points& x = b.neutral.positions;
  const double mm = (x[static_cast<size_t>(bl.forehead)] - x[static_cast<size_t>(bl.chin)]).norm() / 146.0;
  const Landmarks tl = landmarksMoved(b.neutral, bl, [&](const Vec3& p) {
    // A direction that differs from point to point but not from run to run.
    const double turn = std::fmod(97.0 * (p.x() + 3.0 * p.y()) / mm, 2 * M_PI);
    return Vec3(p + 3 * mm * Vec3(std::cos(turn), std::sin(turn), 0));
  });
  int moved = (tl.forehead != bl.forehead) + (tl.chin != bl.chin);
  for (size_t k = 0; k < bl.vertex.size(); ++k) moved += tl.vertex[k] != bl.vertex[k];
  ASSERT_GE(moved, 12) << "most key points are off";
  const auto slide = [&](double inPlane, double rims) {
    Settings s;
    s.registration.landmarkInPlaneWeight = inPlane;
    s.registration.rimAffineWeight = rims;
    const TransferSetup setup(b.neutral, bl, b.neutral, tl, s);
    const Correspondence& c = setup.correspondence();
    double sum = 0;
    for (size_t j = 0; j < c.size(); ++j) sum += (test::basePoint(c, x, j) - x[j]).norm();
    return sum / static_cast<double>(c.size()) / mm;
  };
  const RegistrationParams defaults;
  const double held = slide(defaults.landmarkInPlaneWeight, defaults.rimAffineWeight), led = slide(1000, 0);
  std::printf("mean slide %.2f mm with the rims, %.2f mm with the landmarks alone\n", held, led);
  EXPECT_LT(held, 0.8 * led);
}
