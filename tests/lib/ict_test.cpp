// E_rel on the real ICT-FaceKit cases in ../shared/data/ict (skipped with a
// message where that folder is absent). Thresholds are issue 2's.
#include "facetransfer/base_model.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"
#include "facetransfer/transfer.h"
#include "coarsen.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>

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

using test::jittered;

EvalResult runCase(const std::string& name, const Settings& s, unsigned jitterSeed = 0) {
  const std::string dir = test::ictDir() + "/targets/" + name;
  const Mesh target = readMesh(dir + "/neutral.obj");
  Landmarks tl = readLandmarks(dir + "/landmarks.json", target);
  if (jitterSeed) tl = jittered(target, tl, jitterSeed);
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

double eRelOf(const EvalResult& r, const std::string& expression) {
  for (const auto& row : r.rows)
    if (row.expression == expression) return row.eRel;
  ADD_FAILURE() << "no " << expression << " in the case";
  return 1.0;
}

Settings registrationSettings() {
  Settings s;
  s.method = Method::Registration;
  return s;
}

class IctCases : public ::testing::TestWithParam<Threshold> {
protected:
  void SetUp() override {
    if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  }
};

}  // namespace

TEST_P(IctCases, VertexMethodMeetsTheIssueThreshold) {
  const auto& t = GetParam();
  const EvalResult r = runCase(t.name, test::vertexMethod());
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

// Issue 7's bar for the registration method on the shared cases.
TEST_P(IctCases, RegistrationMeetsIssue7OnPooledBlinksAndJaw) {
  const EvalResult r = runCase(GetParam().name, registrationSettings());
  std::printf("%s registration: pooled E_rel %.3f, eyeBlink_L %.3f, eyeBlink_R %.3f, jawOpen %.3f\n",
              GetParam().name, r.pooled.eRel, eRelOf(r, "eyeBlink_L"), eRelOf(r, "eyeBlink_R"), eRelOf(r, "jawOpen"));
  EXPECT_LE(r.pooled.eRel, 0.06);
  EXPECT_LE(eRelOf(r, "eyeBlink_L"), 0.15);
  EXPECT_LE(eRelOf(r, "eyeBlink_R"), 0.15);
  EXPECT_LE(eRelOf(r, "jawOpen"), 0.08);
}

// Draws 5 and 8 are the ones that moved dev_dense_id most (+0.012 each
// before the fit's vertex goals and key-point turn), 7 an average one.
TEST_P(IctCases, RegistrationBarelyMovesWhenEveryLandmarkIsOff3mm) {
  const double clean = runCase(GetParam().name, registrationSettings()).pooled.eRel;
  for (const unsigned seed : {5u, 7u, 8u}) {
    const double noisy = runCase(GetParam().name, registrationSettings(), seed).pooled.eRel;
    std::printf("%s registration: pooled E_rel %.3f, with landmarks moved ~3 mm (draw %u) %.3f\n", GetParam().name,
                clean, seed, noisy);
    EXPECT_LT(std::abs(noisy - clean), 0.01) << "draw " << seed;
  }
}

// A coarse target: each case decimated to 3000 vertices with about even
// edges (bench/coarsen.h), so an eye opening keeps ~10 vertices and its
// lid ~3 rows. Kept vertices are original ones, so their truth is exact.
// Before the rims were matched as rims (target rim -> closest point of the
// base's rim, and the base's rim pulled onto the target's rim edges rather
// than its few vertices) the blinks here were 0.14 to 0.26.
// A shared case decimated by even edges (bench/coarsen.h), its truth and
// mask on the kept vertices, and the registration set up onto it.
struct CoarseCase {
  bench::Coarse k;
  EvalCase full, c;
  std::unique_ptr<TransferSetup> setup;

  size_t scored = 0;  // the kept vertices; any after them close an opening

  // `closeEyes`: then each eye opening fanned closed (the bench's
  // coarse-even+closed-eyes), as a low-poly head closed over comes.
  CoarseCase(const std::string& name, size_t vertices, bool keepLandmarks, bool closeEyes = false,
             unsigned jitterSeed = 0) {
    const std::string dir = test::ictDir() + "/targets/" + name;
    const Mesh m = readMesh(dir + "/neutral.obj");
    k = bench::decimate(m, vertices, readLandmarks(dir + "/landmarks.json", m), true, keepLandmarks);
    scored = k.mesh.vertexCount();
    if (closeEyes) {
      const auto at = [&](int l) { return k.mesh.positions[static_cast<size_t>(k.landmarks.vertex[static_cast<size_t>(l)])]; };
      const double faceLength = (k.mesh.positions[static_cast<size_t>(k.landmarks.forehead)] -
                                 k.mesh.positions[static_cast<size_t>(k.landmarks.chin)])
                                    .norm();
      for (const auto& o : {std::array<int, 2>{lm::UpperRightEyelid, lm::LowerRightEyelid},
                            std::array<int, 2>{lm::UpperLeftEyelid, lm::LowerLeftEyelid}})
        EXPECT_TRUE(bench::closeOpening(k.mesh, 0.5 * (at(o[0]) + at(o[1])), 0.12 * faceLength));
    }
    if (jitterSeed) k.landmarks = jittered(k.mesh, k.landmarks, jitterSeed);
    full = loadEvalCase(dir);
    c = full;
    c.neutral = k.mesh.positions;
    c.mask = k.kept(full.mask);
    c.mask.resize(k.mesh.vertexCount(), 0);
    const IctBase& b = ictBase();
    setup = std::make_unique<TransferSetup>(b.base.neutral, b.lms, k.mesh, k.landmarks, registrationSettings());
  }
  EvalRow score(const std::string& e) const {
    const IctBase& b = ictBase();
    Points pred = setup->transferDisplacement(b.base.poses[static_cast<size_t>(b.base.poseIndex(e))].displacement);
    for (size_t v = 0; v < pred.size(); ++v) pred[v] += k.mesh.positions[v];
    Points truth = k.kept(full.truth(e));
    for (size_t v = scored; v < k.mesh.vertexCount(); ++v) truth.push_back(k.mesh.positions[v]);
    return scoreExpression(c, e, truth, pred);
  }
};

// The lips' rims correspond by their length from corner to corner
// (lipArcShare): the closest point on a rim left the fit free to slide along
// the lips wherever the landmarks dragged it. dev_moved with its landmarks
// 3 mm off (draw 3) scored pooled E_rel 0.0344 by closest points alone, and
// 0.0304 by length (0.0294 without noise).
TEST(IctLips, TheLipsHoldByTheirLengthWhenTheLandmarksAreOff) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  const double noisy = runCase("dev_moved", registrationSettings(), 3).pooled.eRel;
  std::printf("dev_moved, landmarks off by 3 mm (draw 3): pooled E_rel %.4f\n", noisy);
  EXPECT_LT(noisy, 0.032);
}

TEST_P(IctCases, RegistrationKeepsTheBlinksOnACoarseTarget) {
  const CoarseCase cc(GetParam().name, 3000, true);
  ASSERT_LE(cc.k.mesh.vertexCount(), 3010u);
  double err = 0, motion = 0;
  for (const std::string e : {"eyeBlink_L", "eyeBlink_R", "jawOpen", "mouthSmile_L"}) {
    const EvalRow r = cc.score(e);
    std::printf("%s coarse (%zu vertices): %s E_rel %.3f\n", GetParam().name, cc.k.mesh.vertexCount(), e.c_str(), r.eRel);
    err += r.sumErr;
    motion += r.sumMotion;
    if (e.rfind("eyeBlink", 0) == 0) {
      EXPECT_LE(r.eRel, 0.15) << e;
    }
    if (e == "jawOpen") {
      EXPECT_LE(r.eRel, 0.08);
    }
  }
  EXPECT_LE(err / motion, 0.06);
}

// The same coarse targets, but made as the ICT cases' landmarks were: each
// landmark on the target vertex nearest the base's, so on a 2500-vertex
// head up to half an edge off (dev_dense_id's upper lid landmarks land on
// the eye openings' rims). The base's upper rims were then left 2-3 mm from
// the target's, beyond the matches' rejection distance, and never pulled
// onto them (eyeBlink 0.32 to 0.38); the rims now reach twice as far as
// other matches. dev_moved's left lid then still slid towards its fold
// (eyeBlink_L 0.166) until its vertices took the fit's point along their
// normals (normalShotRatio): 0.125.
TEST_P(IctCases, RegistrationKeepsTheBlinksOnACoarseTargetWithSnappedLandmarks) {
  const CoarseCase cc(GetParam().name, 2500, false);
  for (const std::string e : {"eyeBlink_L", "eyeBlink_R"}) {
    const EvalRow r = cc.score(e);
    std::printf("%s coarse, snapped landmarks: %s E_rel %.3f\n", GetParam().name, e.c_str(), r.eRel);
    EXPECT_LE(r.eRel, 0.15) << e;
  }
}

// The same coarse targets (2500 even vertices, landmarks kept) with each
// eye then fanned closed, as a low-poly head closed over comes. The closing
// folds away from the lids along part of its outline only (dev_remesh_id's
// left eye: its upper lid; the lower runs on flush, within 15 degrees), so
// no patch grown over facing triangles stopped there, and with no rims the
// blinks were 0.25 to 0.38. Cut out along its fold and the base's outline
// (closed_openings.cpp), it scores as the open eye: 0.056 to 0.140.
TEST_P(IctCases, ACoarseHeadClosedOverBlinksAsTheOpenOne) {
  const CoarseCase cc(GetParam().name, 2500, true, true);
  ASSERT_EQ(cc.k.mesh.vertexCount(), cc.scored + 2);
  for (const std::string e : {"eyeBlink_L", "eyeBlink_R"}) {
    const EvalRow r = cc.score(e);
    std::printf("%s coarse, eyes then closed over: %s E_rel %.3f\n", GetParam().name, e.c_str(), r.eRel);
    EXPECT_LE(r.eRel, 0.15) << e;
  }
}

// dev_dense_id's left eye there folds along 35% of its closing only, so
// the base's outline, set on the landmarks, places the rest of the cut; with
// the landmarks 3 mm off it was cut in half and left closed (the bench's
// noise: eyeBlink_L 0.236 to 0.260 on all ten draws; jittered() here,
// seeds 1 and 2: 0.255). The cut is now also tried round the landmarks'
// middle: 0.122.
TEST(IctCoarse, ACoarseHeadClosedOverWithItsLandmarksOffStillBlinks) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  for (unsigned seed : {1u, 2u}) {
    const CoarseCase cc("dev_dense_id", 2500, true, true, seed);
    const EvalRow r = cc.score("eyeBlink_L");
    std::printf("dev_dense_id coarse, eyes then closed over, jitter seed %u: eyeBlink_L E_rel %.3f\n", seed, r.eRel);
    EXPECT_LE(r.eRel, 0.15) << seed;
  }
}

// At 1500 vertices an eye's upper rim is one or two vertices, and the fit,
// running along the chords between them, stays off them by about the
// rejection distance. dev_dense_id's upper rim vertex (landmarks snapped)
// was just beyond it, took a point 3.9 mm up the lid and gave eyeBlink_R
// 0.263; a rim vertex now takes the base's rim from as far as the fit
// pulled the rims (0.160; 0.126 once the corners below took the base's).
TEST(IctCoarse, AVeryCoarseRimVertexTakesTheBasesRim) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  const CoarseCase cc("dev_dense_id", 1500, false);
  const EvalRow r = cc.score("eyeBlink_R");
  std::printf("dev_dense_id at %zu vertices, snapped landmarks: eyeBlink_R E_rel %.3f\n", cc.k.mesh.vertexCount(), r.eRel);
  EXPECT_LE(r.eRel, 0.2);
}

// The same target's eye corners: their rims' edges are longer than the
// sides' reach, so they have no side and took their closest point, on the
// base's lid about a millimetre in front of its corner, where a blink moves
// the skin twice as far (eyeBlink_L / _R 0.168 / 0.160). An opening's
// corner now takes the base's opening, as a rim vertex takes its rim.
TEST(IctCoarse, AVeryCoarseEyeCornerTakesTheBasesOpening) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  const CoarseCase cc("dev_dense_id", 1500, false);
  for (const std::string e : {"eyeBlink_L", "eyeBlink_R"}) {
    const EvalRow r = cc.score(e);
    std::printf("dev_dense_id at %zu vertices, snapped landmarks: %s E_rel %.3f\n", cc.k.mesh.vertexCount(), e.c_str(), r.eRel);
    EXPECT_LE(r.eRel, 0.14) << e;
  }
}

// A shared case with some of its openings closed over, each rim fanned to
// a new vertex at its centre (the bench's closed-eyes, closed-mouth): the
// new vertices have no truth and are not scored. With a jitter seed, its
// landmarks are then moved as the bench's +noise does.
struct ClosedCase {
  Mesh target;
  EvalCase full, c;
  size_t scored = 0;
  std::unique_ptr<TransferSetup> setup;

  ClosedCase(const std::string& name, std::initializer_list<std::array<int, 2>> openings, unsigned jitterSeed) {
    const std::string dir = test::ictDir() + "/targets/" + name;
    target = readMesh(dir + "/neutral.obj");
    Landmarks tl = readLandmarks(dir + "/landmarks.json", target);
    full = loadEvalCase(dir);
    c = full;
    const auto at = [&](int l) { return target.positions[static_cast<size_t>(tl.vertex[static_cast<size_t>(l)])]; };
    const double faceLength =
        (target.positions[static_cast<size_t>(tl.forehead)] - target.positions[static_cast<size_t>(tl.chin)]).norm();
    scored = target.vertexCount();
    for (const auto& o : openings)
      EXPECT_TRUE(bench::closeOpening(target, 0.5 * (at(o[0]) + at(o[1])), 0.12 * faceLength));
    if (jitterSeed) tl = jittered(target, tl, jitterSeed);
    c.neutral = target.positions;
    c.mask.resize(target.vertexCount(), 0);
    const IctBase& b = ictBase();
    setup = std::make_unique<TransferSetup>(b.base.neutral, b.lms, target, tl, registrationSettings());
  }
  EvalRow score(const std::string& e) const {
    const IctBase& b = ictBase();
    Points truth = full.truth(e);
    for (size_t v = scored; v < target.vertexCount(); ++v) truth.push_back(target.positions[v]);
    Points pred = setup->transferDisplacement(b.base.poses[static_cast<size_t>(b.base.poseIndex(e))].displacement);
    for (size_t v = 0; v < pred.size(); ++v) pred[v] += target.positions[v];
    return scoreExpression(c, e, truth, pred);
  }
};

// The case with both eyes closed over: eyeBlink_L, then _R.
std::array<double, 2> closedEyesBlinks(unsigned jitterSeed, const std::string& name = "dev_moved") {
  const ClosedCase cc(name, {{lm::UpperRightEyelid, lm::LowerRightEyelid}, {lm::UpperLeftEyelid, lm::LowerLeftEyelid}},
                      jitterSeed);
  std::array<double, 2> out{};
  size_t i = 0;
  for (const std::string e : {"eyeBlink_L", "eyeBlink_R"}) {
    out[i] = cc.score(e).eRel;
    std::printf("%s, eyes closed over, jitter seed %u: %s E_rel %.3f\n", name.c_str(), jitterSeed, e.c_str(), out[i]);
    ++i;
  }
  return out;
}

// The lid vertices around a closed-over eye have normals half made of the
// triangles closing it, which face across the opening; the final
// correspondence took the closest point facing that way and gave
// eyeBlink_L / _R 0.146 / 0.149. It now faces by the triangles the fit
// covers: 0.120 / 0.126 (0.086 / 0.099 since the closings are found and
// taken out of the fit).
TEST(IctClosedEyes, TheLidsAroundAClosedOverEyeFaceTheirOwnWay) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  for (double e : closedEyesBlinks(0)) EXPECT_LE(e, 0.135);
}

// Without a rim, nothing held the lid of a closed-over eye but its
// landmarks and the surface, so a lid landmark 3 mm off dragged it: at the
// open eyes' share (0.5) the worst of ten draws, seed 3, gave eyeBlink_L /
// _R 0.137 / 0.154, at closedLidLandmarkShare (0.25) 0.128 / 0.123. With
// the eyes reopened for the fit (closed_openings.cpp): 0.087 / 0.092.
TEST(IctClosedEyes, AClosedOverEyesLidLandmarksOffBy3mmDragItsLidLess) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  for (double e : closedEyesBlinks(3)) EXPECT_LE(e, 0.11);
}

// dev_remesh_id closed over, its key points jittered: over seeds 1 to 10
// of jittered() its blinks were 0.079 to 0.110 (seed 9's eyeBlink_L the
// worst) with no rims to hold the lids, and are 0.069 to 0.075 reopened, as
// with the eyes open (the bench's own draws, closed-eyes+noise, reached
// 0.480: seed 9, eyeBlink_R, 0.080 now).
TEST(IctClosedEyes, ClosedOverEyesAreReopenedAndTheWorstNoiseDrawBlinksAsOpen) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  for (double e : closedEyesBlinks(9, "dev_remesh_id")) EXPECT_LE(e, 0.10);
}

// The case with its mouth closed over: pooled E_rel over all its expressions.
double closedMouthPooled(const std::string& name, unsigned jitterSeed) {
  const ClosedCase cc(name, {{lm::UpperLip, lm::LowerLip}}, jitterSeed);
  double err = 0, motion = 0;
  for (const auto& e : cc.full.expressions) {
    const EvalRow r = cc.score(e);
    err += r.sumErr;
    motion += r.sumMotion;
  }
  std::printf("%s, mouth closed over, jitter seed %u: pooled E_rel %.4f\n", name.c_str(), jitterSeed, err / motion);
  return err / motion;
}

// With its mouth closed over, a face had no rims to hold stage 1 and
// landmark noise slid the whole fit, as before the rims held it: the bench's
// closed-mouth + noise on dev_remesh_id rose from 0.0279 to 0.0584 (seed 9),
// and jittered() here by up to 0.0069 (seed 4; seed 7 0.0064). The mouth's
// closing is now found and left out of the fit: clean 0.0266, seeds 4 and
// 7 within 0.0007 and 0.0015 of it.
TEST(IctClosedMouth, AClosedMouthsLandmarkNoiseBarelyMovesTheResult) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: real-face E_rel tests skipped";
  const double clean = closedMouthPooled("dev_remesh_id", 0);
  EXPECT_LT(clean, 0.0275);
  for (unsigned seed : {4u, 7u}) EXPECT_LT(closedMouthPooled("dev_remesh_id", seed) - clean, 0.003) << seed;
}

// A shared case stretched 1.2x along one of its file's axes, about its
// centroid; stretch() does the same to a truth shape.
struct StretchedCase {
  EvalCase c;
  Mesh target;
  Landmarks tl;
  Vec3 centre = Vec3::Zero();
  int axis;

  StretchedCase(const std::string& name, int along) : axis(along) {
    const std::string dir = test::ictDir() + "/targets/" + name;
    c = loadEvalCase(dir);
    target = readMesh(dir + "/neutral.obj");
    tl = readLandmarks(dir + "/landmarks.json", target);
    for (const Vec3& x : target.positions) centre += x / static_cast<double>(target.vertexCount());
    target.positions = stretch(target.positions);
    c.neutral = target.positions;
  }
  Points stretch(Points x) const {
    for (Vec3& p : x) p[axis] = centre[axis] + 1.2 * (p[axis] - centre[axis]);
    return x;
  }
};

// A face 1.2x deeper than the case (about its centroid, along its own z:
// for dev_moved an axis oblique to the face), its truth stretched alike. The
// landmarks span only ~3 cm in depth, so the surfaces must find the stretch;
// with closest points as point goals the affine stage crept towards it and
// read ~1.1x on dev_dense_id (pooled E_rel 0.093, jawOpen 0.098).
TEST_P(IctCases, RegistrationCarriesAFaceStretchedInDepth) {
  const StretchedCase sc(GetParam().name, 2);
  const IctBase& b = ictBase();
  const TransferSetup setup(b.base.neutral, b.lms, sc.target, sc.tl, registrationSettings());
  double err = 0, motion = 0;
  for (const std::string e : {"eyeBlink_L", "eyeBlink_R", "jawOpen", "mouthSmile_L"}) {
    Points pred = setup.transferDisplacement(b.base.poses[static_cast<size_t>(b.base.poseIndex(e))].displacement);
    for (size_t v = 0; v < pred.size(); ++v) pred[v] += sc.target.positions[v];
    const EvalRow r = scoreExpression(sc.c, e, sc.stretch(sc.c.truth(e)), pred);
    std::printf("%s 1.2x deeper: %s E_rel %.3f\n", GetParam().name, e.c_str(), r.eRel);
    err += r.sumErr;
    motion += r.sumMotion;
    EXPECT_LE(r.eRel, e == "jawOpen" ? 0.08 : 0.15) << e;
  }
  EXPECT_LE(err / motion, 0.08);
}

// A face 1.2x longer than the case (along the file's y about its centroid,
// the bench's "stretch"), its truth stretched alike: the fit bends most
// here, and the target's own vertices pulling the fit onto them
// (reverseWeight) took pooled E_rel from 0.052 / 0.044 / 0.038 to 0.046 /
// 0.037 / 0.034 (remesh / dense / moved). Since the stretch is read by the
// surfaces (stretchReadIterations), dev_remesh_id's gain is mostly gone:
// 0.031 / 0.045 / 0.032 without, 0.030 / 0.037 / 0.029 with.
TEST_P(IctCases, RegistrationFollowsALongerFaceBetterWithTheTargetsOwnMatches) {
  const StretchedCase sc(GetParam().name, 1);
  const EvalCase& c = sc.c;
  const IctBase& b = ictBase();
  auto pooled = [&](double reverseWeight) {
    Settings s = registrationSettings();
    s.registration.reverseWeight = reverseWeight;
    const TransferSetup setup(b.base.neutral, b.lms, sc.target, sc.tl, s);
    double err = 0, motion = 0;
    for (const auto& e : c.expressions) {
      Points pred = setup.transferDisplacement(b.base.poses[static_cast<size_t>(b.base.poseIndex(e))].displacement);
      for (size_t v = 0; v < pred.size(); ++v) pred[v] += sc.target.positions[v];
      const EvalRow r = scoreExpression(c, e, sc.stretch(c.truth(e)), pred);
      err += r.sumErr;
      motion += r.sumMotion;
    }
    return err / motion;
  };
  const double without = pooled(0), with = pooled(RegistrationParams{}.reverseWeight);
  std::printf("%s 1.2x longer: pooled E_rel %.3f, without the target's matches %.3f\n", GetParam().name, with, without);
  EXPECT_LT(with, without);
  EXPECT_LE(with, 0.06);
}

// A face whose right eye sits 4 mm (on ICT's 146 mm face) higher than its
// left: a smooth rise about the eye (radius 15% of the face length), so the
// brow, lids and cheek round it rise with it. Its truth offsets are kept, as
// ICT keeps them for every identity. The eyes' line then disagrees with the
// landmarks' turn by 2.3 to 2.9 degrees, and the mouth's corners do not tilt
// with it; that is the face, not a head roll, and the motion must not turn. Believed in full, the
// line turned it by half that: pooled E_rel rose by 0.018 / 0.013 / 0.020
// (remesh / dense / moved) over the level face's. The bar is the issue's
// for landmark noise.
TEST_P(IctCases, AFaceWithOneEyeHigherMovesAsALevelOne) {
  const std::string dir = test::ictDir() + "/targets/" + GetParam().name;
  EvalCase c = loadEvalCase(dir);
  Mesh target = readMesh(dir + "/neutral.obj");
  const Landmarks tl = readLandmarks(dir + "/landmarks.json", target);
  const auto at = [&](int v) { return target.positions[static_cast<size_t>(v)]; };
  const double L = (at(tl.forehead) - at(tl.chin)).norm();
  const Vec3 up = (at(tl.forehead) - at(tl.chin)) / L;
  const Vec3 eye = 0.5 * (at(tl.vertex[lm::UpperRightEyelid]) + at(tl.vertex[lm::LowerRightEyelid]));
  const double sigma = 0.15 * L;
  Points rise(target.vertexCount());
  for (size_t v = 0; v < rise.size(); ++v) {
    rise[v] = 4.0 / 146.0 * L * std::exp(-(target.positions[v] - eye).squaredNorm() / (2 * sigma * sigma)) * up;
    target.positions[v] += rise[v];
  }
  c.neutral = target.positions;
  const IctBase& b = ictBase();
  const TransferSetup setup(b.base.neutral, b.lms, target, tl, registrationSettings());
  double err = 0, motion = 0;
  for (const auto& e : c.expressions) {
    Points pred = setup.transferDisplacement(b.base.poses[static_cast<size_t>(b.base.poseIndex(e))].displacement);
    Points truth = c.truth(e);
    for (size_t v = 0; v < pred.size(); ++v) pred[v] += target.positions[v], truth[v] += rise[v];
    const EvalRow r = scoreExpression(c, e, truth, pred);
    err += r.sumErr;
    motion += r.sumMotion;
  }
  const double level = runCase(GetParam().name, registrationSettings()).pooled.eRel;
  std::printf("%s, right eye 4 mm higher: pooled E_rel %.4f (level %.4f)\n", GetParam().name, err / motion, level);
  EXPECT_LE(err / motion, level + 0.01);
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
