// Frames of weight animations: the float bake against evaluateFrame.
#include "facetransfer/error.h"
#include "facetransfer/sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace ft;

namespace {

Points randomPoints(size_t n, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Points p(n);
  for (auto& v : p) v = Vec3(u(rng), u(rng), u(rng));
  return p;
}

// 1300 vertices: two whole blocks of the bake and a part of a third.
struct Animation {
  Points neutral;
  std::vector<Points> poses;
  std::vector<std::vector<double>> weights;
  Animation() {
    std::mt19937 rng(5);
    neutral = randomPoints(1300, rng, 10);
    for (int i = 0; i < 5; ++i) poses.push_back(randomPoints(neutral.size(), rng, 0.3));
    weights = {{0, 0, 0, 0, 0},           // the neutral alone
               {1, 0, 0, 0, 0},
               {0.25, -0.5, 0, 0.7, 1.3},
               {0, 0, 0.1},               // fewer weights than poses: the rest are 0
               {0.3, 0.3, 0.3, 0.3, 0.3, 9}};  // a weight past the last pose is ignored
  }
};

}  // namespace

TEST(Bake, EachFrameIsEvaluateFrameRoundedToFloat) {
  const Animation a;
  const size_t n = a.neutral.size();
  std::vector<float> out(3 * n * a.weights.size(), NAN);
  bakeFrames(a.neutral, a.poses, a.weights, out.data());
  Points expect;
  for (size_t f = 0; f < a.weights.size(); ++f) {
    evaluateFrame(a.neutral, a.poses, a.weights[f], expect);
    size_t differ = 0;
    for (size_t v = 0; v < n; ++v)
      for (int k = 0; k < 3; ++k) differ += out[3 * (n * f + v) + static_cast<size_t>(k)] != static_cast<float>(expect[v][k]);
    EXPECT_EQ(differ, 0u) << "frame " << f;
  }
  // Frame 0 is the neutral, frame 1 neutral + pose 0.
  EXPECT_EQ(out[3 * (n - 1) + 2], static_cast<float>(a.neutral[n - 1].z()));
  EXPECT_EQ(out[3 * n], static_cast<float>(a.neutral[0].x() + a.poses[0][0].x()));
}

TEST(Bake, SequenceHandsOverEveryFrameInOrderInBatches) {
  const Animation a;
  const size_t n = a.neutral.size(), count = 11;
  // Frame f uses the weights of row f % 5, so batches of 4 cut across the rows.
  auto weightsOf = [&](size_t f, std::vector<double>& w) { w = a.weights[f % a.weights.size()]; };
  std::vector<std::vector<double>> all(count);
  for (size_t f = 0; f < count; ++f) weightsOf(f, all[f]);
  std::vector<float> whole(3 * n * count);
  bakeFrames(a.neutral, a.poses, all, whole.data());

  std::vector<std::pair<size_t, size_t>> calls;
  std::vector<float> streamed;
  bakeSequence(a.neutral, a.poses, count, weightsOf, [&](size_t first, size_t frames, const float* xyz) {
    calls.emplace_back(first, frames);
    streamed.insert(streamed.end(), xyz, xyz + 3 * n * frames);
  }, 4);
  const std::vector<std::pair<size_t, size_t>> expectCalls{{0, 4}, {4, 4}, {8, 3}};
  EXPECT_EQ(calls, expectCalls);
  EXPECT_TRUE(streamed == whole);
}

TEST(Bake, PoseOfAnotherSizeIsAnInputError) {
  Animation a;
  a.poses[3].pop_back();
  std::vector<float> out(3 * a.neutral.size() * a.weights.size());
  try {
    bakeFrames(a.neutral, a.poses, a.weights, out.data());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pose 3 has 1299 vertices, the neutral 1300"), std::string::npos) << e.what();
  }
  // An empty animation asks for nothing.
  bool called = false;
  bakeSequence(a.neutral, {}, 0, [](size_t, std::vector<double>&) {}, [&](size_t, size_t, const float*) { called = true; });
  EXPECT_FALSE(called);
}
