// The project's own synthetic head (data/demo, made by tools/make_demo) with
// its ground truth: the default suite's accuracy check, needing no ../shared.
#include "facetransfer/base_model.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"
#include "facetransfer/regions.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <gtest/gtest.h>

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
