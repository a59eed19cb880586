#include "facetransfer/error.h"
#include "facetransfer/sequence.h"
#include "facetransfer/timeline.h"

#include <gtest/gtest.h>

#include <algorithm>

using namespace ft;

TEST(Timeline, ClipRisesHoldsAndFallsAndOverlapsAdd) {
  Timeline t;
  t.fps = 10;
  Clip a;
  a.pose = "jawOpen";
  a.start = 0;
  a.end = 2;
  a.easeIn = 0.5;
  a.easeOut = 0.5;
  Clip b = a;
  b.pose = "jawOpen";
  b.start = 1;
  b.end = 3;
  b.weight = 0.5;
  t.clips = {a, b};
  EXPECT_DOUBLE_EQ(a.weightAt(0), 0.0);
  EXPECT_DOUBLE_EQ(a.weightAt(0.25), 0.5);  // smoothstep midpoint
  EXPECT_DOUBLE_EQ(a.weightAt(1.0), 1.0);
  EXPECT_DOUBLE_EQ(a.weightAt(2.5), 0.0);
  const auto w = t.weightsAt(1.25, {"mouthSmile_L", "jawOpen"});
  EXPECT_DOUBLE_EQ(w[0], 0.0);
  EXPECT_DOUBLE_EQ(w[1], 1.0 + 0.5 * 0.5);  // a holds at 1, b is halfway up its ease
  EXPECT_DOUBLE_EQ(t.duration(), 3.0);
  const WeightTrack track = sampleTimeline(t, {"jawOpen"});
  ASSERT_EQ(track.times.size(), 31u);  // 0..3 s at 10 fps, inclusive
  EXPECT_DOUBLE_EQ(track.weights[10][0], 1.0);
}

TEST(Timeline, JsonRoundTripAndErrors) {
  Timeline t;
  t.fps = 24;
  Clip c;
  c.pose = "eyeBlink_L";
  c.start = 0.5;
  c.end = 0.9;
  c.easeIn = 0.1;
  c.step = true;
  t.clips.push_back(c);
  const Timeline r = parseTimeline(timelineToJson(t), "t.json");
  ASSERT_EQ(r.clips.size(), 1u);
  EXPECT_EQ(r.clips[0].pose, "eyeBlink_L");
  EXPECT_DOUBLE_EQ(r.clips[0].easeIn, 0.1);
  EXPECT_LT(r.clips[0].easeOut, 0);
  EXPECT_TRUE(r.clips[0].step);
  EXPECT_DOUBLE_EQ(r.fps, 24);
  try {
    parseTimeline(R"({"format": "facetransfer-timeline/1", "clips": [{"pose": "a", "start": 2, "end": 1}]})", "t.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.json: clip 1 (a): 'end' must be after 'start'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseTimeline("[]", "t.json"), InputError);
  EXPECT_THROW(parseTimeline(R"({"format": "facetransfer-timeline/1", "fps": "fast"})", "t.json"), InputError);
}

namespace {
// Three keys a second apart: blink, then jaw, then half of each.
ClipKeys takeKeys() {
  ClipKeys k;
  k.poses = {"jawOpen", "eyeBlink_L"};
  k.times = {0, 1, 2};
  k.weights = {{0, 1}, {1, 0}, {0.5, 0.5}};
  return k;
}
}  // namespace

TEST(Timeline, AnimationClipPlaysItsKeysFromItsStart) {
  Timeline t;
  t.clips.push_back(animationClip("take", takeKeys(), 3.0));
  const Clip& c = t.clips[0];
  EXPECT_TRUE(c.isAnimation());
  EXPECT_DOUBLE_EQ(c.end, 5.0);  // the animation's length
  EXPECT_DOUBLE_EQ(c.easeInSeconds(), 0.0);  // no automatic ramp on an animation
  const std::vector<std::string> names{"eyeBlink_L", "jawOpen", "mouthLeft"};
  auto at = [&](double time) { return t.weightsAt(time, names); };
  EXPECT_EQ(at(2.9), (std::vector<double>{0, 0, 0}));  // before the clip
  EXPECT_EQ(at(3.0), (std::vector<double>{1, 0, 0}));
  EXPECT_EQ(at(3.5), (std::vector<double>{0.5, 0.5, 0}));  // linear between keys
  EXPECT_EQ(at(4.5), (std::vector<double>{0.25, 0.75, 0}));
  EXPECT_EQ(at(5.0), (std::vector<double>{0.5, 0.5, 0}));
  EXPECT_EQ(at(5.1), (std::vector<double>{0, 0, 0}));  // after it

  // Trimmed at the front: start and offset move together, the keys stay put.
  Timeline trimmed = t;
  trimmed.clips[0].start = 4.0;
  trimmed.clips[0].offset = 1.0;
  EXPECT_EQ(trimmed.weightsAt(3.5, names), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(trimmed.weightsAt(4.5, names), at(4.5));
  // Moved: the same curves two seconds later.
  Timeline moved = t;
  moved.clips[0].start += 2;
  moved.clips[0].end += 2;
  EXPECT_EQ(moved.weightsAt(6.5, names), at(4.5));

  // The clip's weight is a gain; step keys hold; an ease multiplies.
  Timeline gain = t;
  gain.clips[0].weight = 2;
  EXPECT_EQ(gain.weightsAt(4.5, names), (std::vector<double>{0.5, 1.5, 0}));
  Timeline step = t;
  step.clips[0].keys.step = true;
  EXPECT_EQ(step.weightsAt(4.5, names), (std::vector<double>{0, 1, 0}));
  Timeline eased = t;
  eased.clips[0].easeIn = 1.0;
  EXPECT_EQ(eased.weightsAt(3.5, names), (std::vector<double>{0.25, 0.25, 0}));  // smoothstep(0.5) = 0.5

  // With a pose clip over it the weights add.
  Clip jaw;
  jaw.pose = "jawOpen";
  jaw.start = 4.0;
  jaw.end = 5.0;
  jaw.easeIn = jaw.easeOut = 0;
  t.clips.push_back(jaw);
  EXPECT_EQ(at(4.5), (std::vector<double>{0.25, 1.75, 0}));
  // The keys are where the curves bend.
  const auto k = t.keyTimes();
  EXPECT_NE(std::find(k.begin(), k.end(), 4.0), k.end());
  const WeightTrack track = sampleTimeline(t, {"jawOpen"});
  ASSERT_EQ(track.times.size(), size_t(5 * 30 + 1));
  EXPECT_DOUBLE_EQ(track.weights[135][0], 1.75);  // 4.5 s
}

TEST(Timeline, AnimationClipJsonRoundTripAndErrors) {
  Timeline t;
  Clip c = animationClip("take", takeKeys(), 1.0);
  c.offset = 0.5;
  c.start = 1.5;
  c.weight = 0.8;
  c.keys.step = true;
  t.clips.push_back(c);
  const Timeline r = parseTimeline(timelineToJson(t), "t.json");
  ASSERT_EQ(r.clips.size(), 1u);
  const Clip& b = r.clips[0];
  EXPECT_TRUE(b.isAnimation());
  EXPECT_EQ(b.pose, "take");
  EXPECT_DOUBLE_EQ(b.offset, 0.5);
  EXPECT_DOUBLE_EQ(b.start, 1.5);
  EXPECT_DOUBLE_EQ(b.weight, 0.8);
  EXPECT_EQ(b.keys.poses, c.keys.poses);
  EXPECT_EQ(b.keys.times, c.keys.times);
  EXPECT_EQ(b.keys.weights, c.keys.weights);
  EXPECT_TRUE(b.keys.step);
  // A pose clip stays a pose clip (no keys, no offset written).
  Timeline p;
  p.clips.resize(1);
  p.clips[0].pose = "jawOpen";
  EXPECT_EQ(timelineToJson(p).find("keys"), std::string::npos);
  EXPECT_FALSE(parseTimeline(timelineToJson(p), "t.json").clips[0].isAnimation());

  auto message = [](const std::string& keys, const std::string& extra = "") {
    try {
      parseTimeline(R"({"format": "facetransfer-timeline/1", "clips": [{"pose": "take", "start": 0, "end": 2)" + extra +
                        R"(, "keys": )" + keys + "}]}",
                    "t.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string good = R"({"poses": ["a", "b"], "times": [0, 1], "weights": [[0, 1], [1, 0]]})";
  EXPECT_EQ(message(good), "accepted");
  EXPECT_NE(message(good, R"(, "offset": -1)").find("t.json: clip 1 (take): 'offset' must be within 0..86400"), std::string::npos);
  const std::pair<std::string, std::string> bad[] = {
      {R"({"poses": ["a", "b"], "times": [0, 1], "weights": [[0, 1], [1]]})", "key 2 needs 2 weights, one per pose"},
      {R"({"poses": ["a", "b"], "times": [0, 1, 0.5], "weights": [[0, 1], [1, 0], [1, 1]]})", "times must increase (key 3)"},
      {R"({"poses": ["a", "a"], "times": [0], "weights": [[0, 1]]})", "pose 'a' is listed twice"},
      {R"({"poses": ["a"], "times": [0], "weights": [[1000]]})", "key 1: weights must be numbers within -100..100"},
      {R"({"poses": ["a"], "times": [0, 1], "weights": [[1]]})", "1 rows of weights for 2 times"},
      {R"({"poses": [], "times": [0], "weights": [[]]})", "'poses' must be a list of pose names"},
      {R"({"poses": ["a"], "times": [-1], "weights": [[0]]})", "times must be within 0..86400 seconds"},
      {R"([1, 2])", "must be an object"},
  };
  for (const auto& [keys, want] : bad) {
    const std::string got = message(keys);
    EXPECT_NE(got.find("t.json: clip 1 (take): keys: " + want), std::string::npos) << keys << "\n" << got;
  }
}

TEST(Sequence, FrameIsNeutralPlusWeightedPoses) {
  const Points neutral{Vec3(0, 0, 0), Vec3(1, 0, 0)};
  const std::vector<Points> poses{{Vec3(0, 1, 0), Vec3(0, 0, 0)}, {Vec3(0, 0, 2), Vec3(1, 1, 1)}};
  Points out;
  evaluateFrame(neutral, poses, {0.5, 0.25}, out);
  EXPECT_EQ(out[0], Vec3(0, 0.5, 0.5));
  EXPECT_EQ(out[1], Vec3(1.25, 0.25, 0.25));
}
