#include "facetransfer/error.h"
#include "facetransfer/sequence.h"
#include "facetransfer/timeline.h"

#include <gtest/gtest.h>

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

TEST(Sequence, FrameIsNeutralPlusWeightedPoses) {
  const Points neutral{Vec3(0, 0, 0), Vec3(1, 0, 0)};
  const std::vector<Points> poses{{Vec3(0, 1, 0), Vec3(0, 0, 0)}, {Vec3(0, 0, 2), Vec3(1, 1, 1)}};
  Points out;
  evaluateFrame(neutral, poses, {0.5, 0.25}, out);
  EXPECT_EQ(out[0], Vec3(0, 0.5, 0.5));
  EXPECT_EQ(out[1], Vec3(1.25, 0.25, 0.25));
}
