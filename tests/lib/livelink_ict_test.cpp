// A Live Link Face take driving the real ICT-FaceKit base, carried to an ICT
// target and exported as a glb, then read back: the path of `facetransfer
// sequence --livelink ... --glb` through the library, checked on the file a
// user would get. Skipped with a message where ../shared/data/ict is absent.
#include "facetransfer/base_model.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/livelink.h"
#include "facetransfer/sequence.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

using namespace ft;

namespace {

constexpr int kFrames = 90;
constexpr double kFps = 60;

// Known curves: one blink (0 -> 1 -> 0) and a jaw opening linearly.
double blinkAt(int f) { return 0.5 - 0.5 * std::cos(2 * M_PI * f / (kFrames - 1)); }
double jawAt(int f) { return 0.8 * f / (kFrames - 1); }

/// A take starting at 12:34:56:30 (frame 30 of the second, so the frame
/// numbers wrap into the next seconds), with a channel ICT lacks.
std::string writeTake(const std::string& path) {
  std::ofstream out(path);
  out << "Timecode,BlendShapeCount,EyeBlinkLeft,JawOpen,TongueOut\n";
  const int start = (12 * 3600 + 34 * 60 + 56) * 60 + 30;
  for (int f = 0; f < kFrames; ++f) {
    const int t = start + f;
    char tc[32];
    std::snprintf(tc, sizeof tc, "%02d:%02d:%02d:%02d", t / 216000, t / 3600 % 60, t / 60 % 60, t % 60);
    out << tc << ",3," << blinkAt(f) << "," << jawAt(f) << ",0.25\n";
  }
  return path;
}

}  // namespace

TEST(LiveLinkIct, TakeOnTheIctBaseExportsItsCurvesToTheTargetGlb) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: Live Link on the ICT base not tested";
  const std::string ict = test::ictDir();
  const BaseModel base = loadBaseObjFolder(ict + "/base/neutral.obj", ict + "/base/shapes");
  const Landmarks bl = readLandmarks(ict + "/base/landmarks.json", base.neutral);
  const std::string tdir = ict + "/targets/dev_remesh_id";
  const Mesh target = readMesh(tdir + "/neutral.obj");
  const Landmarks tl = readLandmarks(tdir + "/landmarks.json", target);

  const std::string dir = test::tempDir("livelink_ict");
  const LiveLinkTake take = readLiveLinkCsv(writeTake(dir + "/take.csv"), kFps);
  ASSERT_EQ(take.times.size(), size_t(kFrames));
  std::vector<std::string> names;
  for (const auto& p : base.poses) names.push_back(p.name);
  const ChannelMapping mapping = mapChannels(take.channels, names);
  EXPECT_EQ(mapping.unmapped, std::vector<std::string>{"TongueOut"});  // ICT has no tongue
  const Sequence seq = liveLinkSequence(take, mapping, names.size());

  Settings s;
  s.method = Method::Vertex;  // the fast method: this test is about the data path
  const TransferSetup setup(base.neutral, bl, target, tl, s);
  const std::vector<Points> morphs = transferPoses(setup, base);
  WeightsAnimation w;
  w.name = "take";
  w.times = seq.times;
  w.weights = seq.weights;
  const std::string glb = dir + "/take.glb";
  writeGltf(glb, target, target.positions, names, morphs, &w);

  const BaseModel back = readGltfBase(glb);
  ASSERT_EQ(back.poses.size(), names.size());
  for (size_t k = 0; k < names.size(); ++k) EXPECT_EQ(back.poses[k].name, names[k]);
  EXPECT_EQ(back.neutral.vertexCount(), target.vertexCount());
  const int blink = back.poseIndex("eyeBlink_L"), jaw = back.poseIndex("jawOpen");
  ASSERT_GE(blink, 0);
  ASSERT_GE(jaw, 0);
  // The exported morph targets are the transferred poses, not the base's.
  EXPECT_LT((back.poses[static_cast<size_t>(jaw)].displacement[0] - morphs[static_cast<size_t>(jaw)][0]).norm(),
            1e-5);

  ASSERT_EQ(back.sequences.size(), 1u);
  const Sequence& a = back.sequences[0];
  EXPECT_EQ(a.name, "take");
  EXPECT_EQ(a.interpolation, Sequence::Interpolation::Linear);
  ASSERT_EQ(a.times.size(), size_t(kFrames));
  ASSERT_EQ(a.weights.size(), size_t(kFrames));
  EXPECT_NEAR(a.times.front(), 0.0, 1e-7);
  EXPECT_NEAR(a.times.back(), (kFrames - 1) / kFps, 1e-6);
  for (int f : {0, 1, 29, 30, 44, 45, 60, 89}) {
    SCOPED_TRACE("key " + std::to_string(f));
    EXPECT_NEAR(a.times[static_cast<size_t>(f)], f / kFps, 1e-6);
    ASSERT_EQ(a.weights[static_cast<size_t>(f)].size(), names.size());
    EXPECT_NEAR(a.weights[static_cast<size_t>(f)][static_cast<size_t>(blink)], blinkAt(f), 1e-5);
    EXPECT_NEAR(a.weights[static_cast<size_t>(f)][static_cast<size_t>(jaw)], jawAt(f), 1e-5);
    // The right eye was not in the take.
    EXPECT_EQ(a.weights[static_cast<size_t>(f)][static_cast<size_t>(back.poseIndex("eyeBlink_R"))], 0.0);
  }
  EXPECT_NEAR(a.weights[44][static_cast<size_t>(blink)], blinkAt(44), 1e-5);
  EXPECT_GT(a.weights[44][static_cast<size_t>(blink)], 0.99);  // the blink's peak made it through
}
