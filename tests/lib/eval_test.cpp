// The scoring pieces the heatmaps build on: the truth folder the app loads,
// one expression's row, the percentile, and E_rel's independence of weight
// (the app previews a pose at any weight against truth scaled alike).
#include "facetransfer/error.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

using namespace ft;
namespace fs = std::filesystem;

namespace {

std::string demoTarget() { return test::sourceDir() + "/data/demo/target"; }

Points scaled(const Points& neutral, const Points& pose, double w) {
  Points out(neutral.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = neutral[i] + w * (pose[i] - neutral[i]);
  return out;
}

}  // namespace

TEST(Eval, Percentile95MatchesNumpy) {
  // numpy.percentile([5, 1, 4, 2, 3], 95) == 4.8
  EXPECT_DOUBLE_EQ(percentile95({5, 1, 4, 2, 3}), 4.8);
  EXPECT_DOUBLE_EQ(percentile95({7}), 7);
  EXPECT_EQ(percentile95({}), 0);
}

TEST(Eval, TruthFolderOnTheDemoTargetMatchesTheCase) {
  const EvalCase c = loadEvalCase(demoTarget());
  const EvalCase t = loadTruthFolder(demoTarget(), readObjPositions(demoTarget() + "/neutral.obj"));
  EXPECT_EQ(t.mask, c.mask);
  EXPECT_EQ(t.expressions, c.expressions);
  EXPECT_EQ(t.units, "mm");
  EXPECT_EQ(c.units, "mm");
  EXPECT_EQ(t.truth("jawOpen").size(), c.neutral.size());
}

TEST(Eval, TruthFolderWithoutMaskScoresEveryVertex) {
  const std::string dir = test::tempDir("truth_nomask");
  fs::create_directories(dir + "/truth");
  fs::copy_file(demoTarget() + "/truth/jawOpen.obj", dir + "/truth/jawOpen.obj");
  const Points neutral = readObjPositions(demoTarget() + "/neutral.obj");
  const EvalCase t = loadTruthFolder(dir, neutral);
  ASSERT_EQ(t.mask.size(), neutral.size());
  EXPECT_EQ(std::count(t.mask.begin(), t.mask.end(), 1), static_cast<long>(neutral.size()));
  EXPECT_EQ(t.expressions, std::vector<std::string>{"jawOpen"});
  EXPECT_EQ(t.units, "");
}

TEST(Eval, TruthFolderRefusesAnotherMeshsNeutral) {
  const std::string dir = test::tempDir("truth_other");
  fs::create_directories(dir + "/truth");
  fs::copy_file(demoTarget() + "/truth/jawOpen.obj", dir + "/truth/jawOpen.obj");
  // The same vertex count but another shape: jawOpen posing as a neutral.
  fs::copy_file(demoTarget() + "/truth/jawOpen.obj", dir + "/neutral.obj");
  const Points neutral = readObjPositions(demoTarget() + "/neutral.obj");
  try {
    loadTruthFolder(dir, neutral);
    FAIL() << "accepted a neutral.obj that is not the target";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("neutral.obj"), std::string::npos) << e.what();
  }
  // A mask of the wrong length is named too.
  fs::remove(dir + "/neutral.obj");
  std::ofstream(dir + "/face_mask.txt") << "1\n0\n1\n";
  EXPECT_THROW(loadTruthFolder(dir, neutral), InputError);
}

TEST(Eval, ScoreExpressionMatchesEvaluateAndIgnoresWeight) {
  const EvalCase c = loadEvalCase(demoTarget());
  // A deliberately poor prediction: half of the true motion.
  std::map<std::string, Points> preds;
  for (const auto& e : c.expressions) preds[e] = scaled(c.neutral, c.truth(e), 0.5);
  const EvalResult r = evaluate(c, preds);
  const Points truth = c.truth("jawOpen");
  std::vector<double> errs;
  const EvalRow row = scoreExpression(c, "jawOpen", truth, preds["jawOpen"], &errs);
  const auto it = std::find_if(r.rows.begin(), r.rows.end(), [](const EvalRow& x) { return x.expression == "jawOpen"; });
  ASSERT_NE(it, r.rows.end());
  EXPECT_DOUBLE_EQ(row.eRel, it->eRel);
  EXPECT_NEAR(row.eRel, 0.5, 1e-9);
  EXPECT_EQ(errs.size(), static_cast<size_t>(std::count(c.mask.begin(), c.mask.end(), 1)));
  // Errors follow vertexErrors on the mask.
  const std::vector<double> ve = vertexErrors(c, truth, preds["jawOpen"]);
  size_t k = 0;
  for (size_t i = 0; i < ve.size(); ++i)
    if (c.mask[i]) EXPECT_DOUBLE_EQ(ve[i], errs[k++]);
    else EXPECT_EQ(ve[i], 0.0);
  // Prediction and truth scaled by the same weight: errors scale, E_rel does not.
  const double w = 0.3;
  const EvalRow rw = scoreExpression(c, "jawOpen", scaled(c.neutral, truth, w), scaled(c.neutral, preds["jawOpen"], w));
  EXPECT_NEAR(rw.eRel, row.eRel, 1e-9);
  EXPECT_NEAR(rw.maxAbs, w * row.maxAbs, 1e-9 * row.maxAbs);
}
