// Registration's eyelid step (eyelid_closure.cpp): a blink closes the
// target's eye as far as it closes the base's, whatever the target's lid gap,
// and an eye like the base's is left alone.
#include "facetransfer/base_model.h"
#include "facetransfer/io.h"
#include "facetransfer/transfer.h"
#include "coarsen.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

using namespace ft;

namespace {

// How far a pose brings a lid landmark pair together, as a share of their gap.
double closedShare(const Points& x, const Points& d, int upper, int lower) {
  const Vec3 gap = x[static_cast<size_t>(upper)] - x[static_cast<size_t>(lower)];
  return -(d[static_cast<size_t>(upper)] - d[static_cast<size_t>(lower)]).dot(gap.normalized()) / gap.norm();
}

// The demo base with its right eye's opening squeezed to `factor` of its
// height around the lids' middle, fading out over 1.5 cm: a character with
// narrower eyes.
Mesh narrowRightEye(double factor) {
  Mesh m = test::demoBase().neutral;
  const Landmarks& l = test::demoLandmarks();
  const Vec3 centre = 0.5 * (m.positions[static_cast<size_t>(l.vertex[lm::UpperRightEyelid])] +
                             m.positions[static_cast<size_t>(l.vertex[lm::LowerRightEyelid])]);
  for (auto& p : m.positions) {
    const double d = (p - centre).norm();
    const double fade = d < 1.0 ? 1.0 : d < 2.5 ? 0.5 + 0.5 * std::cos(M_PI * (d - 1.0) / 1.5) : 0.0;
    p.y() = centre.y() + (p.y() - centre.y()) * (1 - (1 - factor) * fade);
  }
  m.name = "narrow-eyed demo";
  return m;
}

// The mesh with the right eye's opening closed over, as a scanned head's is.
Mesh closeRightEye(Mesh m) {
  const Landmarks& l = test::demoLandmarks();
  const Vec3 mid = 0.5 * (m.positions[static_cast<size_t>(l.vertex[lm::UpperRightEyelid])] +
                          m.positions[static_cast<size_t>(l.vertex[lm::LowerRightEyelid])]);
  if (!bench::closeOpening(m, mid, 1.5)) throw std::runtime_error("the demo's right eye has no opening to close");
  return m;
}

}  // namespace

TEST(EyelidClosure, ANarrowerEyeClosesAsFarAsTheBasesAndTheOtherIsLeftAlone) {
  const BaseModel& b = test::demoBase();
  const Landmarks& l = test::demoLandmarks();
  const Mesh target = narrowRightEye(0.55);
  const int up = l.vertex[lm::UpperRightEyelid], lo = l.vertex[lm::LowerRightEyelid];
  const Points& blink = b.poses[static_cast<size_t>(b.poseIndex("eyeBlink_R"))].displacement;
  const double baseShare = closedShare(b.neutral.positions, blink, up, lo);
  ASSERT_GT(baseShare, 0.8) << "the demo's blink should nearly close the base's eye";

  const TransferSetup corrected(b, l, target, l, Settings{});
  const double share = closedShare(target.positions, corrected.transferDisplacement(blink), up, lo);
  EXPECT_NEAR(share, baseShare, 0.05) << "the blink should close the narrow eye as far as the base's";
  EXPECT_LT(corrected.lidScales()[0], 0.8);
  EXPECT_EQ(corrected.lidScales()[1], 1.0) << "the left eye is the base's: its lids keep their motion";

  // Without the step (no poses given, or the setting off) the same blink
  // pushes the upper lid well through the lower one.
  Settings off;
  off.eyelidCorrection = false;
  const TransferSetup plain(b, l, target, l, off);
  EXPECT_GT(closedShare(target.positions, plain.transferDisplacement(blink), up, lo), 1.3);
  const TransferSetup noPoses(b.neutral, l, target, l, Settings{});
  EXPECT_EQ(noPoses.lidScales()[0], 1.0);
}

// On a closed-over eye the lid landmarks measure the gap, and misplaced ones
// misread it: the step only narrows such an eye, so that the lids do not
// cross, and leaves one that reads wider with the base's motion.
TEST(EyelidClosure, AClosedOverEyeIsNarrowedButNeverWidened) {
  const BaseModel& b = test::demoBase();
  const Landmarks& l = test::demoLandmarks();
  const Mesh narrow = closeRightEye(narrowRightEye(0.55));
  const TransferSetup narrowed(b, l, narrow, l, Settings{});
  EXPECT_LT(narrowed.lidScales()[0], 0.8) << "a narrower closed-over eye is still narrowed";
  const Mesh wide = closeRightEye(narrowRightEye(1.6));
  const TransferSetup widened(b, l, wide, l, Settings{});
  EXPECT_EQ(widened.lidScales()[0], 1.0) << "a closed-over eye that reads wider keeps the base's lid motion";
  EXPECT_EQ(widened.lidScales()[1], 1.0);
}

TEST(EyelidClosure, AnEyeLikeTheBasesKeepsTheBasesLidMotion) {
  // 10% narrower is within what identities differ by (ICT's: 0.93 to 1.04),
  // and their ground truth keeps the base's lid motion.
  const BaseModel& b = test::demoBase();
  const Landmarks& l = test::demoLandmarks();
  const TransferSetup setup(b, l, narrowRightEye(0.9), l, Settings{});
  EXPECT_EQ(setup.lidScales()[0], 1.0);
  EXPECT_EQ(setup.lidScales()[1], 1.0);
}

TEST(EyelidClosure, MediaPipeFaceWithClosedOverEyesBlinksShut) {
  // The MediaPipe canonical face (468 vertices, ../shared/data/other): its
  // eyes are closed over by triangles, so its lid landmarks measure them,
  // and its lids are 0.68 cm apart against the ICT base's 1.0 cm.
  namespace fs = std::filesystem;
  const std::string ict = test::ictDir();
  const std::string mp = ict.empty() ? "" : (fs::path(ict).parent_path() / "other" / "mediapipe_face").string();
  if (ict.empty() || !fs::exists(mp + "/canonical_face_model.obj"))
    GTEST_SKIP() << "../shared/data/ict or ../shared/data/other/mediapipe_face is absent: MediaPipe blink test skipped";
  const BaseModel base = loadBaseObjFolder(ict + "/base/neutral.obj", ict + "/base/shapes");
  const Landmarks bl = readLandmarks(ict + "/base/landmarks.json", base.neutral);
  const Mesh target = readMesh(mp + "/canonical_face_model.obj");
  const Landmarks tl = readLandmarks(mp + "/landmarks.json", target);
  Settings off;
  off.eyelidCorrection = false;
  const TransferSetup corrected(base, bl, target, tl, Settings{}), plain(base, bl, target, tl, off);
  const struct { const char* pose; int upper, lower; } eyes[] = {
      {"eyeBlink_R", lm::UpperRightEyelid, lm::LowerRightEyelid},
      {"eyeBlink_L", lm::UpperLeftEyelid, lm::LowerLeftEyelid}};
  for (const auto& e : eyes) {
    SCOPED_TRACE(e.pose);
    const Points& blink = base.poses[static_cast<size_t>(base.poseIndex(e.pose))].displacement;
    const double baseShare = closedShare(base.neutral.positions, blink, bl.vertex[e.upper], bl.vertex[e.lower]);
    const int up = tl.vertex[e.upper], lo = tl.vertex[e.lower];
    // Measured: 1.26 of the gap uncorrected (the lids cross by 1.8 mm); 0.94 corrected, as on the base.
    EXPECT_GT(closedShare(target.positions, plain.transferDisplacement(blink), up, lo), 1.15);
    EXPECT_NEAR(closedShare(target.positions, corrected.transferDisplacement(blink), up, lo), baseShare, 0.03);
  }
}
