// E_rel on the real ICT-FaceKit cases in ../shared/data/ict (skipped with a
// message where that folder is absent). Thresholds are issue 2's.
#include "facetransfer/base_model.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <gtest/gtest.h>

using namespace ft;

namespace {

struct IctBase {
  BaseModel base;
  Landmarks lms;
};

const IctBase& ictBase() {
  static IctBase b = [] {
    IctBase x;
    const std::string dir = test::ictDir() + "/base";
    x.base = loadBaseObjFolder(dir + "/neutral.obj", dir + "/shapes");
    x.lms = readLandmarks(dir + "/landmarks.json", x.base.neutral);
    return x;
  }();
  return b;
}

EvalResult runCase(const std::string& name, const Settings& s) {
  const std::string dir = test::ictDir() + "/targets/" + name;
  const Mesh target = readMesh(dir + "/neutral.obj");
  const Landmarks tl = readLandmarks(dir + "/landmarks.json", target);
  const IctBase& b = ictBase();
  const TransferSetup setup(b.base.neutral, b.lms, target, tl, s);
  const EvalCase c = loadEvalCase(dir);
  std::map<std::string, Points> preds;
  for (const auto& e : c.expressions) {
    const int i = b.base.poseIndex(e);
    EXPECT_GE(i, 0) << e;
    Points p = setup.transferDisplacement(b.base.poses[i].displacement);
    for (size_t v = 0; v < p.size(); ++v) p[v] += target.positions[v];
    preds[e] = std::move(p);
  }
  return evaluate(c, preds);
}

struct Threshold {
  const char* name;
  double vertexMax;
};

class IctCases : public ::testing::TestWithParam<Threshold> {
protected:
  void SetUp() override {
    if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  }
};

}  // namespace

TEST_P(IctCases, VertexMethodMeetsTheIssueThreshold) {
  const auto& t = GetParam();
  const EvalResult r = runCase(t.name, Settings{});
  std::printf("%s vertex: pooled E_rel %.3f over %zu shapes\n", t.name, r.pooled.eRel, r.rows.size());
  EXPECT_LE(r.pooled.eRel, t.vertexMax);
  EXPECT_GT(r.pooled.eRel, 0.0);
}

TEST_P(IctCases, ClusterMethodRunsWithDefaultsAndMovesTheFace) {
  Settings s;
  s.method = Method::Cluster;
  s.geodesic = GeodesicAlgorithm::Dijkstra;
  const EvalResult r = runCase(GetParam().name, s);
  std::printf("%s cluster: pooled E_rel %.3f\n", GetParam().name, r.pooled.eRel);
  EXPECT_LT(r.pooled.eRel, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Shared, IctCases,
                         ::testing::Values(Threshold{"dev_remesh_id", 0.16}, Threshold{"dev_dense_id", 0.08},
                                           Threshold{"dev_moved", 0.11}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(IctEval, MatchesTheReferenceZeroBaseline) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent";
  // Predicting the neutral must give exactly E_rel = 1 (the README's "zero").
  const EvalCase c = loadEvalCase(test::ictDir() + "/targets/dev_moved");
  std::map<std::string, Points> preds;
  for (const auto& e : c.expressions) preds[e] = c.neutral;
  const EvalResult r = evaluate(c, preds);
  EXPECT_NEAR(r.pooled.eRel, 1.0, 1e-12);
  EXPECT_EQ(r.rows.size(), 8u);
}
