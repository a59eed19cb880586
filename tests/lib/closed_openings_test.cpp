// Closed-over openings reopened for the fit (closed_openings.cpp): the patch
// that closes an eye is found from the surface, whatever the landmarks say,
// and a closing that does not show in the surface is left alone. (The
// demo's mouth is a slit with its lips together, which no fan closes well;
// the closed mouth is tested on the ICT heads, ict_test.cpp.)
#include "facetransfer/base_model.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"
#include "facetransfer/registration.h"
#include "facetransfer/transfer.h"
#include "coarsen.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

using namespace ft;

namespace {

Vec3 rightEyeMiddle(const Mesh& m, const Landmarks& l) {
  return 0.5 * (m.positions[static_cast<size_t>(l.vertex[lm::UpperRightEyelid])] +
                m.positions[static_cast<size_t>(l.vertex[lm::LowerRightEyelid])]);
}

// The demo head with its right eye's rim fanned to a new last vertex at its
// centre, as the bench's closed-eyes does. The demo's lids end flush with
// the opening, so this closing continues them without a fold.
Mesh flushClosedRightEye() {
  Mesh m = test::demoBase().neutral;
  if (!bench::closeOpening(m, rightEyeMiddle(m, test::demoLandmarks()), 1.5))
    throw std::runtime_error("the demo's right eye has no opening to close");
  return m;
}

// An opening's rim (its boundary edges within `radius` of `middle`) given
// a margin first, as real lids have: each rim vertex gets a copy 3 mm back
// into the head, a strip of quads joins the two rings (the margin turns in
// by 90 degrees), and the inner ring is fanned over. The demo's meshes are
// in cm. `rimCopies`: the first inner ring vertex. `upperOnly`: only the
// rim above the middle turns in, the rest stays flush with the closing.
Mesh insetClosed(Mesh m, const Vec3& middle, double radius, size_t* rimCopies = nullptr, bool upperOnly = false) {
  // The opening's boundary edges, directed as their triangle has them.
  std::set<std::pair<int, int>> directed;
  for (const auto& t : triangulate(m).tris)
    for (int k = 0; k < 3; ++k) directed.insert({t[static_cast<size_t>(k)], t[static_cast<size_t>((k + 1) % 3)]});
  std::vector<std::pair<int, int>> rim;
  for (const auto& [a, b] : directed)
    if (!directed.count({b, a}) && (m.positions[static_cast<size_t>(a)] - middle).norm() < radius) rim.emplace_back(a, b);
  if (rim.size() < 8) throw std::runtime_error("the demo has no opening to inset there");
  // Out of the head: the way a cover over the opening would face.
  Vec3 out = Vec3::Zero();
  for (const auto& [a, b] : rim)
    out += (m.positions[static_cast<size_t>(a)] - m.positions[static_cast<size_t>(b)]).cross(middle - m.positions[static_cast<size_t>(b)]);
  out.normalize();
  // The demo faces +z: "back into the head" must be -z.
  if (!(out.z() > 0)) throw std::runtime_error("the opening's cover should face the front");
  std::map<int, int> copy;
  if (rimCopies) *rimCopies = m.vertexCount();
  for (const auto& [a, b] : rim) {
    for (int v : {a, b})
      if (!copy.count(v)) {
        if (upperOnly && m.positions[static_cast<size_t>(v)].y() < middle.y()) {
          copy[v] = v;
          continue;
        }
        copy[v] = static_cast<int>(m.vertexCount());
        m.positions.push_back(m.positions[static_cast<size_t>(v)] - 0.3 * out);
      }
    // Where the margin ends, its strip ends in a triangle.
    if (copy[a] == a && copy[b] == b) continue;
    if (copy[a] == a) m.addPolygon({b, a, copy[b]});
    else if (copy[b] == b) m.addPolygon({b, a, copy[a]});
    else m.addPolygon({b, a, copy[a], copy[b]});
  }
  if (!bench::closeOpening(m, middle - 0.3 * out, radius)) throw std::runtime_error("the inset opening did not close");
  return m;
}

// The right eye so: its margin turns in by 90 degrees (ICT's: 66 or more).
Mesh insetClosedRightEye(const Mesh& m, const Landmarks& l, size_t* rimCopies = nullptr) {
  return insetClosed(m, rightEyeMiddle(m, l), 2.0, rimCopies);
}

std::array<OpeningSize, 3> baseOpenings() {
  const Mesh& m = test::demoBase().neutral;
  const auto keys = test::keyPoints(test::demoLandmarks());
  return openingSizes(m.positions, keys, openingRims(m.positions, triangulate(m).tris, test::identity(m.vertexCount()), keys));
}

std::vector<std::array<int, 3>> reopened(const Mesh& m, const Landmarks& l) {
  const auto tris = triangulate(m).tris;
  const auto rep = test::identity(m.vertexCount());
  const auto keys = test::keyPoints(l);
  return reopenClosedOpenings(m.positions, tris, rep, keys, openingRims(m.positions, tris, rep, keys), baseOpenings());
}

// The right lid landmarks moved to the vertices nearest 3 mm above them (the
// demo is in cm): the eye's middle moves by as much.
Landmarks lidsRaised(const Mesh& m, Landmarks l) {
  const Vec3 up = (m.positions[static_cast<size_t>(l.forehead)] - m.positions[static_cast<size_t>(l.chin)]).normalized();
  for (int k : {lm::UpperRightEyelid, lm::LowerRightEyelid})
    l.vertex[static_cast<size_t>(k)] = test::nearestVertex(m, m.positions[static_cast<size_t>(l.vertex[static_cast<size_t>(k)])] + 0.3 * up);
  return l;
}

}  // namespace

TEST(ClosedEyes, AnEyeClosedBehindItsLidMarginIsReopenedThere) {
  const Landmarks& l = test::demoLandmarks();
  const auto keys = test::keyPoints(l);
  size_t firstCopy = 0;
  const Mesh closed = insetClosedRightEye(test::demoBase().neutral, l, &firstCopy);
  const auto tris = triangulate(closed).tris;
  const int centre = static_cast<int>(closed.vertexCount()) - 1;
  const auto fan = static_cast<size_t>(std::count_if(tris.begin(), tris.end(), [&](const auto& t) {
    return std::find(t.begin(), t.end(), centre) != t.end();
  }));
  const auto rep = test::identity(closed.vertexCount());
  const auto before = openingRims(closed.positions, tris, rep, keys);
  ASSERT_TRUE(before[1].upper.empty()) << "closed over, the eye has no loop";
  ASSERT_FALSE(before[2].upper.empty());

  const auto fit = reopened(closed, l);
  EXPECT_EQ(fit.size(), tris.size() - fan) << "exactly the closing triangles go";
  for (const auto& t : fit) EXPECT_EQ(std::find(t.begin(), t.end(), centre), t.end());
  // The eye's loop is the inner ring, split at its corners as an opening's.
  const auto after = openingRims(closed.positions, fit, rep, keys);
  ASSERT_FALSE(after[1].upper.empty());
  ASSERT_FALSE(after[1].lower.empty());
  for (const auto& side : {after[1].upper, after[1].lower})
    for (int v : side) EXPECT_GE(static_cast<size_t>(v), firstCopy) << "rim vertex " << v << " is not on the inner ring";
  EXPECT_EQ(after[2].upper, before[2].upper) << "the open eye is as it was";
  EXPECT_EQ(after[2].lower, before[2].lower);
}

// A closing that folds away from the lids along the upper lid only and runs
// on flush into the lower one, as on a coarse head fanned closed (ICT at
// 2500 even vertices): no patch grown over facing triangles stops at the
// lower lid, but the cut along the fold and the base's outline finds it.
TEST(ClosedEyes, AClosingThatFoldsAlongOneLidOnlyIsCutOutThere) {
  const Landmarks& l = test::demoLandmarks();
  const Mesh closed = insetClosed(test::demoBase().neutral, rightEyeMiddle(test::demoBase().neutral, l), 2.0, nullptr, true);
  const auto tris = triangulate(closed).tris;
  const int centre = static_cast<int>(closed.vertexCount()) - 1;
  const auto fan = static_cast<size_t>(std::count_if(tris.begin(), tris.end(), [&](const auto& t) {
    return std::find(t.begin(), t.end(), centre) != t.end();
  }));
  const auto fit = reopened(closed, l);
  EXPECT_EQ(fit.size(), tris.size() - fan) << "exactly the closing triangles go";
  for (const auto& t : fit) EXPECT_EQ(std::find(t.begin(), t.end(), centre), t.end());
  const auto rep = test::identity(closed.vertexCount());
  const auto keys = test::keyPoints(l);
  const auto after = openingRims(closed.positions, fit, rep, keys);
  EXPECT_FALSE(after[1].upper.empty());
  EXPECT_FALSE(after[1].lower.empty());
}

TEST(ClosedEyes, LidLandmarksOffTheEyesMiddleFindTheSameClosing) {
  const Mesh closed = insetClosedRightEye(test::demoBase().neutral, test::demoLandmarks());
  const auto fit = reopened(closed, test::demoLandmarks());
  ASSERT_LT(fit.size(), triangulate(closed).tris.size());
  EXPECT_EQ(reopened(closed, lidsRaised(closed, test::demoLandmarks())), fit);
}

TEST(ClosedEyes, AnOpenHeadAndAClosingThatContinuesTheLidsAreLeftAlone) {
  const Mesh& open = test::demoBase().neutral;
  EXPECT_EQ(reopened(open, test::demoLandmarks()).size(), triangulate(open).tris.size());
  // Flush with the lids (within 9 degrees of them), the closing shows
  // nowhere in the surface, and nothing may be cut out on a guess.
  const Mesh flush = flushClosedRightEye();
  EXPECT_EQ(reopened(flush, test::demoLandmarks()).size(), triangulate(flush).tris.size());
}

namespace {

// The demo's right blink carried onto the coarse demo target (1.6k vertices,
// cm, its own truth), maybe with its right eye inset and closed over, and
// its right lid landmarks maybe 3 mm up: eyeBlink_R's E_rel, scored on the
// target's own vertices.
double coarseTargetBlink(bool closeOver, unsigned jitterSeed) {
  const std::string dir = test::demoDir() + "/target_coarse";
  Mesh target = readMesh(dir + "/neutral.obj");
  Landmarks tl = readLandmarks(dir + "/landmarks.json", target);
  EvalCase c = loadEvalCase(dir);
  Points truth = c.truth("eyeBlink_R");
  const size_t scored = target.vertexCount();
  if (closeOver) target = insetClosedRightEye(target, tl);
  if (jitterSeed) tl = test::jittered(target, tl, jitterSeed);
  c.neutral = target.positions;
  c.mask.resize(target.vertexCount(), 0);
  const BaseModel& b = test::demoBase();
  const TransferSetup setup(b, test::demoLandmarks(), target, tl, Settings{});
  for (size_t v = scored; v < target.vertexCount(); ++v) truth.push_back(target.positions[v]);
  Points pred = setup.transferDisplacement(b.poses[static_cast<size_t>(b.poseIndex("eyeBlink_R"))].displacement);
  for (size_t v = 0; v < pred.size(); ++v) pred[v] += target.positions[v];
  return scoreExpression(c, "eyeBlink_R", truth, pred).eRel;
}

}  // namespace

// With no opening, only the lid landmarks placed the lids, and landmarks
// 3 mm off took the blink with them: on ICT heads closed over, seed 9 of
// the bench's landmark noise gave dev_remesh_id eyeBlink_R 0.480 (0.080
// open). On the coarse demo target inset and closed over, with every key
// point moved (seeds 1 to 10), eyeBlink_R left closed: 0.106 to 0.143 (seed
// 2), three over 0.12; reopened: 0.095 to 0.113. Open: 0.091.
TEST(ClosedEyes, AClosedHeadWithItsLandmarksOffBlinksNearlyAsTheOpenOne) {
  double worst = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) worst = std::max(worst, coarseTargetBlink(true, seed));
  std::printf("coarse demo target closed over, landmarks 3 mm off: worst eyeBlink_R E_rel %.3f\n", worst);
  EXPECT_LE(worst, 0.12);
}

// The setup says what it did with a closed-over eye, for the CLI's notes.
TEST(ClosedEyes, TheSetupNotesWhetherAClosedEyeWasReopened) {
  const BaseModel& b = test::demoBase();
  const Landmarks& l = test::demoLandmarks();
  auto notesOf = [&](const Mesh& target) {
    const TransferSetup setup(b.neutral, l, target, l, Settings{});
    std::string all;
    for (const auto& n : setup.notes()) all += n + "\n";
    return all;
  };
  const std::string inset = notesOf(insetClosedRightEye(b.neutral, l));
  EXPECT_NE(inset.find("the right eye is closed over; its closing shows in the surface"), std::string::npos) << inset;
  EXPECT_EQ(inset.find("the left eye is closed over"), std::string::npos) << inset;
  const std::string flush = notesOf(flushClosedRightEye());
  EXPECT_NE(flush.find("the right eye is closed over; no closing shows in its surface"), std::string::npos) << flush;
  EXPECT_EQ(notesOf(b.neutral).find("closed over"), std::string::npos);
}
