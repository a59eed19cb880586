// Live Link Face CSV import: channel names matched across the CSV, Apple and
// ICT spellings, onto the real ICT-FaceKit pose list and the demo's, user
// maps, and CSVs broken in the ways that must be refused with file and line.
#include "facetransfer/error.h"
#include "facetransfer/livelink.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

using namespace ft;

namespace {

std::string fixture() { return test::sourceDir() + "/tests/data/livelink_take.csv"; }

std::vector<std::string> arkitNames() { return {kArkitShapeNames.begin(), kArkitShapeNames.end()}; }

// Pose names = file stems of a shapes folder, sorted as the base loader sorts them.
std::vector<std::string> stems(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".obj") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// channel -> the names of the poses it drives
std::map<std::string, std::vector<std::string>> driven(const ChannelMapping& m, const std::vector<std::string>& poses) {
  std::map<std::string, std::vector<std::string>> out;
  for (size_t c = 0; c < m.channels.size(); ++c)
    for (int p : m.poses[c]) out[m.channels[c]].push_back(poses[p]);
  return out;
}

const char* kSmallHeader = "Timecode,BlendShapeCount,JawOpen,EyeBlinkLeft\n";

}  // namespace

TEST(LiveLink, NormalizerMakesTheThreeSpellingsOneKey) {
  EXPECT_EQ(normalizeShapeName("EyeBlinkLeft"), "eyeBlink_L");
  EXPECT_EQ(normalizeShapeName("eyeBlinkLeft"), "eyeBlink_L");
  EXPECT_EQ(normalizeShapeName("eyeBlink_L"), "eyeBlink_L");
  EXPECT_EQ(normalizeShapeName("eyeBlink.R"), "eyeBlink_R");
  EXPECT_EQ(normalizeShapeName("EyeBlink_Right"), "eyeBlink_R");
  EXPECT_EQ(normalizeShapeName("MouthLeft"), "mouth_L");
  EXPECT_EQ(normalizeShapeName("mouthLeft"), "mouth_L");
  EXPECT_EQ(normalizeShapeName("JawRight"), "jaw_R");
  EXPECT_EQ(normalizeShapeName("CheekPuff"), "cheekPuff");
  EXPECT_EQ(normalizeShapeName(" TongueOut "), "tongueOut");
  EXPECT_EQ(normalizeShapeName("Left"), "left");  // a side needs a stem
}

TEST(LiveLink, ArkitChannelsDriveEveryIctPoseAndOnlyTongueOutIsLeft) {
  const std::string ict = test::ictDir();
  if (ict.empty()) GTEST_SKIP() << "../shared/data/ict is absent: ICT-FaceKit name mapping not checked";
  const auto poses = stems(ict + "/base/shapes");
  ASSERT_EQ(poses.size(), 53u);
  const ChannelMapping m = mapChannels(arkitNames(), poses);
  const auto d = driven(m, poses);
  // ICT has no tongue: TongueOut is the one channel without a pose.
  EXPECT_EQ(m.unmapped, std::vector<std::string>{"TongueOut"});
  EXPECT_EQ(m.mappedCount(), 51u);
  // ICT splits these two into halves; the one ARKit channel drives both.
  EXPECT_EQ(d.at("BrowInnerUp"), (std::vector<std::string>{"browInnerUp_L", "browInnerUp_R"}));
  EXPECT_EQ(d.at("CheekPuff"), (std::vector<std::string>{"cheekPuff_L", "cheekPuff_R"}));
  // Directions stay directions: ICT's mouthLeft is not mouth_L, nor mouthRight.
  EXPECT_EQ(d.at("MouthLeft"), std::vector<std::string>{"mouthLeft"});
  EXPECT_EQ(d.at("MouthRight"), std::vector<std::string>{"mouthRight"});
  EXPECT_EQ(d.at("JawLeft"), std::vector<std::string>{"jawLeft"});
  EXPECT_EQ(d.at("EyeBlinkLeft"), std::vector<std::string>{"eyeBlink_L"});
  EXPECT_EQ(d.at("MouthLowerDownRight"), std::vector<std::string>{"mouthLowerDown_R"});
  // Every other channel finds exactly one pose whose normalised name is its own.
  for (const auto& [ch, ps] : d)
    if (ch != "BrowInnerUp" && ch != "CheekPuff") {
      ASSERT_EQ(ps.size(), 1u) << ch;
      EXPECT_EQ(normalizeShapeName(ps[0]), normalizeShapeName(ch)) << ch;
    }
  // And every one of the 53 ICT poses is driven by exactly one channel.
  std::map<std::string, int> uses;
  for (const auto& [ch, ps] : d)
    for (const auto& p : ps) ++uses[p];
  EXPECT_EQ(uses.size(), 53u);
  for (const auto& [p, n] : uses) EXPECT_EQ(n, 1) << p;
}

TEST(LiveLink, ArkitChannelsFindTheDemoPoses) {
  const auto poses = stems(test::sourceDir() + "/data/demo/base/shapes");
  const ChannelMapping m = mapChannels(arkitNames(), poses);
  const auto d = driven(m, poses);
  const std::map<std::string, std::vector<std::string>> want = {
      {"BrowInnerUp", {"browInnerUp_L"}},  {"CheekPuff", {"cheekPuff"}},          {"EyeBlinkLeft", {"eyeBlink_L"}},
      {"EyeBlinkRight", {"eyeBlink_R"}},   {"JawOpen", {"jawOpen"}},              {"MouthLeft", {"mouthLeft"}},
      {"MouthSmileLeft", {"mouthSmile_L"}}, {"MouthSmileRight", {"mouthSmile_R"}}};
  EXPECT_EQ(d, want);
  EXPECT_EQ(m.unmapped.size(), 52u - 8u);
  // The demo has only the left half of browInnerUp: said so, not hidden.
  ASSERT_EQ(m.notes.size(), 1u);
  EXPECT_EQ(m.notes[0], "BrowInnerUp drives browInnerUp_L only (the base has no browInnerUp_R)");
}

TEST(LiveLink, AppleSpellingOnEitherSideMatchesToo) {
  const std::vector<std::string> poses{"eyeBlinkLeft", "mouthLeft", "mouthRight", "jawOpen", "cheekPuff"};
  const ChannelMapping m = mapChannels({"EyeBlinkLeft", "MouthRight", "eyeBlink_L", "CheekPuff", "HeadYaw"}, poses);
  EXPECT_EQ(m.poses[0], std::vector<int>{0});
  EXPECT_EQ(m.poses[1], std::vector<int>{2});
  EXPECT_EQ(m.poses[2], std::vector<int>{0});  // ICT spelling onto Apple's
  EXPECT_EQ(m.poses[3], std::vector<int>{4});
  EXPECT_EQ(m.rotations, std::vector<std::string>{"HeadYaw"});
  EXPECT_TRUE(m.unmapped.empty());
  ASSERT_EQ(m.notes.size(), 1u);  // two channels on eyeBlinkLeft add up
  EXPECT_EQ(m.notes[0], "eyeBlinkLeft is the sum of EyeBlinkLeft, eyeBlink_L");
  // Two poses with one normalised name: no guess.
  const ChannelMapping a = mapChannels({"EyeBlinkLeft"}, {"eyeBlink_L", "eyeBlink.L"});
  EXPECT_EQ(a.unmapped, std::vector<std::string>{"EyeBlinkLeft"});
  EXPECT_NE(a.notes.at(0).find("ambiguous (eyeBlink_L, eyeBlink.L)"), std::string::npos);
}

TEST(LiveLink, UserMapOverridesIgnoresAndIsChecked) {
  const std::string dir = test::tempDir("livelink_map");
  const std::string map = dir + "/map.json";
  std::ofstream(map) << R"({"JawOpen": "mouthLeft", "eyeBlinkLeft": "", "TongueOut": ["jawOpen", "cheekPuff"],
                            "NotAColumn": "jawOpen"})";
  const std::vector<std::string> poses{"cheekPuff", "eyeBlink_L", "jawOpen", "mouthLeft"};
  const ShapeMap sm = readShapeMap(map);
  const ChannelMapping m = mapChannels({"JawOpen", "EyeBlinkLeft", "TongueOut", "CheekPuff"}, poses, sm, map);
  EXPECT_EQ(m.poses[0], std::vector<int>{3});     // overrides the automatic jawOpen
  EXPECT_TRUE(m.poses[1].empty());                 // "" ignores; matched by the Apple spelling
  EXPECT_EQ(m.ignoredByMap, std::vector<std::string>{"EyeBlinkLeft"});
  EXPECT_EQ(m.poses[2], (std::vector<int>{2, 0}));  // one channel, two poses
  EXPECT_EQ(m.poses[3], std::vector<int>{0});     // untouched by the map: automatic
  EXPECT_NE(std::find(m.notes.begin(), m.notes.end(), "map entry 'NotAColumn' matches no column"), m.notes.end());

  std::ofstream(map) << R"({"JawOpen": "smirk"})";
  test::expectInputError([&] { mapChannels({"JawOpen"}, poses, readShapeMap(map), map); }, map,
                   "entry 'JawOpen': the base has no pose 'smirk'");
  std::ofstream(map) << R"({"JawOpen": 3})";
  test::expectInputError([&] { readShapeMap(map); }, map, "entry 'JawOpen': want a pose name");
  std::ofstream(map) << R"(["JawOpen"])";
  test::expectInputError([&] { readShapeMap(map); }, map, "a channel map is a JSON object");
  std::ofstream(map) << "{";
  test::expectInputError([&] { readShapeMap(map); }, map, "not valid JSON");
}

TEST(LiveLink, FixtureTakeBecomesAWeightDrivenSequence) {
  const LiveLinkTake take = readLiveLinkCsv(fixture());
  ASSERT_EQ(take.channels.size(), 61u);  // 52 shapes + 9 rotations
  EXPECT_EQ(take.channels.front(), "EyeBlinkLeft");
  EXPECT_EQ(take.channels.back(), "RightEyeRoll");
  ASSERT_EQ(take.times.size(), 6u);
  EXPECT_EQ(take.firstTimecode, "10:20:30:58.500");
  // 58.5 frames past 10:20:30, then one frame (1/60 s) a row across the second.
  for (size_t k = 0; k < 6; ++k) EXPECT_NEAR(take.times[k], k / 60.0, 1e-9) << k;
  EXPECT_EQ(take.values[2][0], 1.0);  // EyeBlinkLeft, row 3

  const std::vector<std::string> poses{"browInnerUp_L", "browInnerUp_R", "jawOpen", "mouthLeft", "tongueOut"};
  const ChannelMapping m = mapChannels(take.channels, poses);
  const Sequence s = liveLinkSequence(take, m, poses.size());
  EXPECT_TRUE(s.weightDriven());
  EXPECT_EQ(s.name, "livelink_take");
  ASSERT_EQ(s.weights.size(), 6u);
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_DOUBLE_EQ(s.weights[k][0], 0.3);
    EXPECT_DOUBLE_EQ(s.weights[k][1], 0.3);
    EXPECT_NEAR(s.weights[k][2], 0.2 * k, 1e-12);
    EXPECT_DOUBLE_EQ(s.weights[k][3], k == 3 ? 0.25 : 0.0);
    EXPECT_DOUBLE_EQ(s.weights[k][4], 0.7);
  }
  EXPECT_EQ(m.rotations.size(), 9u);
}

TEST(LiveLink, TimecodesWithoutSubframesCrlfBomAndMidnight) {
  const LiveLinkTake t = parseLiveLinkCsv(
      "\xEF\xBB\xBFTimecode,BlendShapeCount,JawOpen\r\n23:59:59:29,1,0\r\n00:00:00:00,1,0.5\r\n\r\n00:00:00:01,1,1\r\n",
      "t.csv", 30);
  ASSERT_EQ(t.times.size(), 3u);
  EXPECT_NEAR(t.times[1], 1.0 / 30, 1e-9);
  EXPECT_NEAR(t.times[2], 2.0 / 30, 1e-9);
  EXPECT_EQ(t.values[2][0], 1.0);
  EXPECT_EQ(t.channels, std::vector<std::string>{"JawOpen"});
}

TEST(LiveLink, BrokenCsvIsAnInputErrorNamingFileAndLine) {
  auto bad = [](const std::string& text, const std::string& part, double fps = 60) {
    test::expectInputError([&] { parseLiveLinkCsv(text, "take.csv", fps); }, "take.csv", part);
  };
  bad("Time,JawOpen\n0,1\n", "line 1: no Timecode column");
  bad(std::string(kSmallHeader) + "00:00:00:01,2,0.5,0.1\n00:00:00:02,2,0.5\n", "line 3: 3 values, but the header has 4 columns");
  bad(std::string(kSmallHeader) + "00:00:00:01,2,0.5,high\n", "line 2: column 'EyeBlinkLeft': 'high' is not a number");
  bad(std::string(kSmallHeader) + "00:00:00:01,2,,0\n", "line 2: column 'JawOpen' is empty");
  bad(std::string(kSmallHeader) + "00:00:00:01,2,nan,0\n", "'nan' is not a number");
  bad(std::string(kSmallHeader) + "00:00:00:05,2,0,0\n00:00:00:04,2,0,0\n",
      "line 3: timecode 00:00:00:04 is not after the previous row's 00:00:00:05");
  bad(std::string(kSmallHeader) + "00:00:00:05.5,2,0,0\n00:00:00:05.5,2,0,0\n", "line 3: timecode 00:00:00:05.5 is not after");
  bad(std::string(kSmallHeader) + "00:00:00:75,2,0,0\n", "line 2: timecode '00:00:00:75' has frame 75, not below the frame rate 60");
  bad(std::string(kSmallHeader) + "00:00:00:45,2,0,0\n", "not below the frame rate 30 (give the take's rate with --fps)", 30);
  bad(std::string(kSmallHeader) + "0:0:61:00,2,0,0\n", "line 2: bad timecode '0:0:61:00' (seconds");
  bad(std::string(kSmallHeader) + "12.5,2,0,0\n", "bad timecode '12.5'");
  bad(std::string(kSmallHeader) + "00:00:01:02.x,2,0,0\n", "(subframe");
  bad(std::string(kSmallHeader), "no data rows");
  bad("", "the file is empty");
  bad("Timecode,JawOpen,JawOpen\n", "line 1: column 'JawOpen' appears twice");
  bad("Timecode,BlendShapeCount\n00:00:00:00,0\n", "no channel columns");
  test::expectInputError([] { readLiveLinkCsv("/nonexistent/take.csv"); }, "/nonexistent/take.csv", "file not found");
}
