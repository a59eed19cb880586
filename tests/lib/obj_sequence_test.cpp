// OBJ frame folders as a base animation, and the key blending that samples
// any animation at a uniform frame rate for frame outputs.
#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "facetransfer/obj_sequence.h"
#include "facetransfer/sequence.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace ft;

namespace {

// frame k of the grid: vertex 0 raised by k/10.
Points gridFrame(const Mesh& m, int k) {
  Points p = m.positions;
  p[0].z() += 0.1 * k;
  return p;
}

}  // namespace

TEST(KeyBlend, InterpolatesBetweenKeysHoldsWithStepAndClampsAtTheEnds) {
  const std::vector<double> t{0.0, 1.0, 3.0};
  KeyBlend b = keyBlendAt(t, 2.5, false);
  EXPECT_EQ(b.k0, 1u);
  EXPECT_EQ(b.k1, 2u);
  EXPECT_DOUBLE_EQ(b.alpha, 0.75);
  b = keyBlendAt(t, 2.5, true);
  EXPECT_EQ(b.k0, 1u);
  EXPECT_EQ(b.alpha, 0.0);
  b = keyBlendAt(t, 1.0, false);  // exactly on a key: that key alone
  EXPECT_EQ(b.k0, 1u);
  EXPECT_EQ(b.alpha, 0.0);
  EXPECT_EQ(keyBlendAt(t, -1.0, false).k0, 0u);
  b = keyBlendAt(t, 7.0, false);
  EXPECT_EQ(b.k0, 2u);
  EXPECT_EQ(b.alpha, 0.0);

  WeightTrack track;
  track.times = t;
  track.weights = {{0, 1}, {1, 0}, {0, 0}};
  const auto w = weightsAt(track, 0.25);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_DOUBLE_EQ(w[0], 0.25);
  EXPECT_DOUBLE_EQ(w[1], 0.75);
  track.step = true;
  EXPECT_EQ(weightsAt(track, 0.9), (std::vector<double>{0, 1}));
}

TEST(KeyBlend, FrameTimesRunFromZeroToTheRoundedDuration) {
  const auto t = frameTimes(0.1, 60);
  ASSERT_EQ(t.size(), 7u);
  EXPECT_EQ(t[0], 0.0);
  EXPECT_DOUBLE_EQ(t[6], 0.1);
  EXPECT_EQ(frameTimes(0, 24).size(), 1u);
}

TEST(ObjSequence, FramesAreOrderedByNumberAndGapsAreCounted) {
  const std::string dir = test::tempDir("objseq_scan");
  const Mesh m = test::gridMesh(2, 2, 1, 1);
  for (int k : {1, 2, 9, 10, 12}) writeObj(dir + "/take_" + std::to_string(k) + ".obj", m, gridFrame(m, k));
  writeObj(dir + "/neutral.obj", m, m.positions);  // not a frame: no _<number>
  std::ofstream(dir + "/notes.txt") << "x";
  const ObjSequenceFolder f = scanObjSequence(dir);
  EXPECT_EQ(f.name, "take");
  EXPECT_EQ(f.frames, (std::vector<long long>{1, 2, 9, 10, 12}));  // not text order (10 before 2)
  EXPECT_EQ(std::filesystem::path(f.files[2]).filename(), "take_9.obj");
  EXPECT_EQ(f.padding, 0);  // 1 and 2 digits
  EXPECT_EQ(f.missingCount, 7u);
  EXPECT_EQ(f.missing, (std::vector<long long>{3, 4, 5, 6, 7, 8, 11}));
  EXPECT_TRUE(f.manifest.empty());

  const Sequence s = readObjSequence(f, m.positions, 24);
  ASSERT_EQ(s.positions.size(), 5u);
  EXPECT_FALSE(s.weightDriven());
  EXPECT_EQ(s.rest, m.positions);
  EXPECT_DOUBLE_EQ(s.times[2], 8.0 / 24);  // frame 9 is 8 frames after frame 1
  EXPECT_DOUBLE_EQ(s.positions[3][0].z(), 1.0);
}

TEST(ObjSequence, OurOwnOutputIsFoundWithItsManifestRate) {
  const std::string dir = test::tempDir("objseq_own");
  const Mesh m = test::gridMesh(2, 2, 1, 1);
  ObjSequenceOptions o;
  o.name = "my_face";  // an underscore inside the name
  o.fps = 25;
  o.startFrame = 0;
  writeObjSequence(dir, m, 3, [&](size_t i, Points& p) { p = gridFrame(m, static_cast<int>(i)); }, o);
  const ObjSequenceFolder f = scanObjSequence(dir);
  EXPECT_EQ(f.name, "my_face");
  EXPECT_EQ(f.padding, 4);
  EXPECT_EQ(f.manifestFps, 25.0);
  EXPECT_EQ(f.frames, (std::vector<long long>{0, 1, 2}));
  EXPECT_EQ(f.missingCount, 0u);
  // A second sequence in the folder without a manifest: ours is still chosen.
  writeObj(dir + "/other_0001.obj", m, m.positions);
  EXPECT_EQ(scanObjSequence(dir).name, "my_face");
  EXPECT_EQ(scanObjSequence(dir, "other").frames.size(), 1u);
}

TEST(ObjSequence, BadFoldersAreInputErrorsNamingTheFileOrFolder) {
  const std::string dir = test::tempDir("objseq_bad");
  const Mesh m = test::gridMesh(2, 2, 1, 1);
  test::expectInputError([&] { scanObjSequence(dir + "/none"); }, dir + "/none", "folder not found");
  test::expectInputError([&] { scanObjSequence(dir); }, dir, "no <name>_<frame>.obj files");
  writeObj(dir + "/a_1.obj", m, m.positions);
  writeObj(dir + "/b_1.obj", m, m.positions);
  test::expectInputError([&] { scanObjSequence(dir); }, dir, "several OBJ sequences (a, b)");
  test::expectInputError([&] { scanObjSequence(dir, "c"); }, dir, "has no frames named c_<frame>.obj");
  writeObj(dir + "/a_0001.obj", m, m.positions);
  test::expectInputError([&] { scanObjSequence(dir, "a"); }, dir, "frame 1 is there twice: a_0001.obj and a_1.obj");

  const std::string d2 = test::tempDir("objseq_count");
  writeObj(d2 + "/f_1.obj", m, m.positions);
  const Mesh bigger = test::gridMesh(3, 2, 1, 1);
  writeObj(d2 + "/f_2.obj", bigger, bigger.positions);
  const ObjSequenceFolder f = scanObjSequence(d2);
  test::expectInputError([&] { readObjSequence(f, m.positions, 30); }, d2 + "/f_2.obj",
                   "has 12 vertices but the base has 9");
}

TEST(ObjSequence, VertexKeysMoveAwayFromTheRestNotFromTheFirstFrame) {
  Landmarks l;
  const Mesh face = test::slitFace(20, 24, &l);
  const TransferSetup setup(face, l, face, l, test::vertexMethod());  // base = target: the transfer is the identity
  Sequence s;
  s.rest = face.positions;
  Points k0 = face.positions, k1 = face.positions;
  k0[7] += Vec3(0, 0, 0.01);  // the first frame is already an expression
  k1[7] += Vec3(0, 0, 0.03);
  s.positions = {k0, k1};
  s.times = {0, 1};
  const Points d0 = transferVertexKey(setup, s, 0);
  EXPECT_LT((d0[7] - Vec3(0, 0, 0.01)).norm(), 1e-12);
  const auto all = transferVertexSequence(setup, s);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_LT((all[1][7] - Vec3(0, 0, 0.03)).norm(), 1e-12);
  s.rest.clear();  // glTF-style: key 0 is the rest
  EXPECT_LT(transferVertexKey(setup, s, 0)[7].norm(), 1e-12);
  EXPECT_LT((transferVertexKey(setup, s, 1)[7] - Vec3(0, 0, 0.02)).norm(), 1e-12);
  EXPECT_THROW(transferVertexKey(setup, s, 2), InputError);
}
