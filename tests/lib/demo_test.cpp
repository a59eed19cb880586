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

using namespace ft;

namespace {

std::string demo() { return test::sourceDir() + "/data/demo"; }

const BaseModel& demoBase() {
  static BaseModel b = loadBaseObjFolder(demo() + "/base/neutral.obj", demo() + "/base/shapes");
  return b;
}

EvalResult run(const std::string& caseName, const Settings& s) {
  const BaseModel& b = demoBase();
  const Landmarks bl = readLandmarks(demo() + "/base/landmarks.json", b.neutral);
  const std::string dir = demo() + "/" + caseName;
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
  const BaseModel& b = demoBase();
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
  const Mesh m = readMesh(demo() + "/target/neutral.obj");
  const Landmarks l = readLandmarks(demo() + "/target/landmarks.json", m);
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

// The demo head stretched 1.2x along y, with its landmarks drawn in
// towards the face's middle as a hurried artist might place them (their
// heights 8% too close together): the motion must still stretch by 1.2.
// The landmarks lead the affine stage along the face, so the fit's own map
// is only as long as they are; the stretch is read by the surfaces instead.
// Measured x1.187 so, x1.127 by the fit's map.
TEST(Demo, AStretchedHeadWithItsLandmarksDrawnInGetsTheWholeStretch) {
  const BaseModel& b = demoBase();
  const Landmarks bl = readLandmarks(demo() + "/base/landmarks.json", b.neutral);
  Mesh target = b.neutral;
  for (Vec3& p : target.positions) p.y() *= 1.2;
  std::vector<int> keys(bl.vertex.begin(), bl.vertex.end());
  keys.push_back(bl.forehead);
  keys.push_back(bl.chin);
  double middle = 0;
  for (int k : keys) middle += target.positions[static_cast<size_t>(k)].y() / static_cast<double>(keys.size());
  // Each key point to the vertex nearest its spot 8% nearer the middle, on
  // the near side of the head (the closest in x and z among those at its
  // new height).
  auto drawnIn = [&](int v) {
    const Vec3 p = target.positions[static_cast<size_t>(v)];
    const Vec3 goal(p.x(), middle + 0.92 * (p.y() - middle), p.z());
    int best = v;
    for (size_t u = 0; u < target.vertexCount(); ++u)
      if ((target.positions[u] - goal).squaredNorm() < (target.positions[static_cast<size_t>(best)] - goal).squaredNorm())
        best = static_cast<int>(u);
    return best;
  };
  Landmarks tl = bl;
  for (int& v : tl.vertex) v = drawnIn(v);
  tl.forehead = drawnIn(tl.forehead);
  tl.chin = drawnIn(tl.chin);

  auto upwardScale = [&](int readIterations) {
    Settings s;
    s.registration.stretchReadIterations = readIterations;
    const TransferSetup setup(b.neutral, bl, target, tl, s);
    const Points moved = setup.transferDisplacement(Points(b.neutral.vertexCount(), Vec3(0, 0.01, 0)));
    std::vector<double> y;
    for (const Vec3& d : moved) y.push_back(d.y() / 0.01);
    std::nth_element(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(y.size() / 2), y.end());
    return y[y.size() / 2];
  };
  const double surfaces = upwardScale(6), fitsMap = upwardScale(0);
  std::printf("upward motion x%.3f read by the surfaces, x%.3f by the fit's map\n", surfaces, fitsMap);
  EXPECT_NEAR(surfaces, 1.2, 0.03);
  EXPECT_LT(std::abs(surfaces - 1.2), 0.5 * std::abs(fitsMap - 1.2));
}
