// Heads of several pieces (issue 6): teeth and eyeballs that no base surface
// carries move with the skull or the jaw, lashes glued to a lid follow it,
// and pieces the base has too take their motion. First on the demo target
// with pieces added in code, then on the full ICT head in ../shared.
#include "facetransfer/base_model.h"
#include "facetransfer/io.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace ft;

namespace {

struct Demo {
  BaseModel base;
  Landmarks bl;
  Mesh target;
  Landmarks tl;
};

const Demo& demo() {
  static const Demo d = [] {
    Demo x;
    const std::string dir = test::sourceDir() + "/data/demo";
    x.base = loadBaseObjFolder(dir + "/base/neutral.obj", dir + "/base/shapes");
    x.bl = readLandmarks(dir + "/base/landmarks.json", x.base.neutral);
    x.target = readMesh(dir + "/target_coarse/neutral.obj");
    x.tl = readLandmarks(dir + "/target_coarse/landmarks.json", x.target);
    return x;
  }();
  return d;
}

const Points& pose(const char* name) {
  const Demo& d = demo();
  return d.base.poses.at(static_cast<size_t>(d.base.poseIndex(name))).displacement;
}

Vec3 at(const Mesh& m, int v) { return m.positions[static_cast<size_t>(v)]; }

// A closed cube of side s centred at c: 8 vertices, 6 quads. Returns its first vertex.
int addCube(Mesh& m, const Vec3& c, double s) {
  const int first = static_cast<int>(m.positions.size());
  for (int i = 0; i < 8; ++i)
    m.positions.push_back(c + 0.5 * s * Vec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) m.addPolygon({first + f[0], first + f[1], first + f[2], first + f[3]});
  return first;
}

struct WithPieces {
  Mesh mesh;
  int lowerCube, upperCube, lashRoot, lashTip;
  size_t faceVertices;
};

// The coarse demo target with a "lower tooth" behind the chin, an "upper
// tooth" behind the upper lip, and a "lash": a thin strip whose root is a
// copy of the upper left lid landmark's vertex and whose tip reaches 6 mm up
// towards the brow, whose closest base points barely move in a blink.
WithPieces targetWithPieces() {
  const Demo& d = demo();
  WithPieces w{d.target, 0, 0, 0, 0, d.target.vertexCount()};
  Mesh& m = w.mesh;
  const Vec3 up = at(m, d.tl.vertex[lm::UpperLip]), low = at(m, d.tl.vertex[lm::LowerLip]);
  const Vec3 mouth = 0.5 * (up + low), chin = at(m, d.tl.chin);
  const Vec3 back(0, 0, -1.5);  // target_coarse is in the base frame: +z out of the face
  w.lowerCube = addCube(m, mouth + 0.4 * (chin - mouth) + back, 0.5);
  w.upperCube = addCube(m, up + Vec3(0, 0.4, 0) + back, 0.5);
  const Vec3 root = at(m, d.tl.vertex[lm::UpperLeftEyelid]);
  w.lashRoot = static_cast<int>(m.positions.size());
  m.positions.push_back(root);
  m.positions.push_back(root + Vec3(0.1, 0, 0));
  m.positions.push_back(root + Vec3(0.05, 0.6, 0.2));
  w.lashTip = w.lashRoot + 2;
  m.addPolygon({w.lashRoot, w.lashRoot + 1, w.lashTip});
  return w;
}

double cubeMeanMotion(const Points& d, int first) {
  double s = 0;
  for (int i = 0; i < 8; ++i) s += d[static_cast<size_t>(first + i)].norm();
  return s / 8;
}

// How far the cube's shape changed: the largest change of any edge or diagonal.
double cubeDistortion(const Mesh& m, const Points& d, int first) {
  double worst = 0;
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) {
      const auto a = static_cast<size_t>(first + i), b = static_cast<size_t>(first + j);
      const double before = (m.positions[a] - m.positions[b]).norm();
      const double after = (m.positions[a] + d[a] - m.positions[b] - d[b]).norm();
      worst = std::max(worst, std::abs(after - before));
    }
  return worst;
}

}  // namespace

TEST(Pieces, LowerToothOpensWithTheJawRigidlyAndUpperToothStays) {
  const Demo& d = demo();
  const WithPieces w = targetWithPieces();
  const TransferSetup s(d.base.neutral, d.bl, w.mesh, d.tl, Settings{});
  const Points out = s.transferDisplacement(pose("jawOpen"));
  const double chinMotion = out[static_cast<size_t>(d.tl.chin)].norm();
  ASSERT_GT(chinMotion, 0.3);  // cm: the demo's jawOpen moves the chin
  EXPECT_GT(cubeMeanMotion(out, w.lowerCube), 0.5 * chinMotion);
  EXPECT_LT(cubeDistortion(w.mesh, out, w.lowerCube), 0.01 * chinMotion);
  EXPECT_LT(cubeMeanMotion(out, w.upperCube), 0.1 * chinMotion);
}

TEST(Pieces, LashFollowsTheLidItIsGluedTo) {
  const Demo& d = demo();
  const WithPieces w = targetWithPieces();
  const TransferSetup s(d.base.neutral, d.bl, w.mesh, d.tl, Settings{});
  const Points out = s.transferDisplacement(pose("eyeBlink_L"));
  const Vec3 lid = out[static_cast<size_t>(d.tl.vertex[lm::UpperLeftEyelid])];
  ASSERT_GT(lid.norm(), 0.1);
  // The tip is off any base surface: without the rule
  // it would take whatever base point is closest to it.
  EXPECT_LT((out[static_cast<size_t>(w.lashTip)] - lid).norm(), 0.25 * lid.norm());
  EXPECT_LT((out[static_cast<size_t>(w.lashRoot)] - lid).norm(), 0.25 * lid.norm());
  // Blinking leaves both teeth alone.
  EXPECT_LT(cubeMeanMotion(out, w.lowerCube), 0.05 * lid.norm());
  EXPECT_LT(cubeMeanMotion(out, w.upperCube), 0.05 * lid.norm());
}

TEST(Pieces, ExtraPiecesLeaveTheFaceTransferAlone) {
  const Demo& d = demo();
  const WithPieces w = targetWithPieces();
  const Points& jaw = pose("jawOpen");
  const Points plain = TransferSetup(d.base.neutral, d.bl, d.target, d.tl, Settings{}).transferDisplacement(jaw);
  const TransferSetup s(d.base.neutral, d.bl, w.mesh, d.tl, Settings{});
  const Points with = s.transferDisplacement(jaw);
  double worst = 0, largest = 0;
  for (size_t v = 0; v < w.faceVertices; ++v) {
    worst = std::max(worst, (with[v] - plain[v]).norm());
    largest = std::max(largest, plain[v].norm());
  }
  EXPECT_LT(worst, 0.01 * largest);
  bool noted = false;
  for (const auto& n : s.notes()) noted |= n.find("piece(s) besides the face") != std::string::npos;
  EXPECT_TRUE(noted) << "the setup tells the user how the pieces were handled";
}

// ---- the full ICT head (../shared/data/ict/full: face, sockets, gums and
// tongue, 32 teeth, eyeballs, lacrimal fluid, eye blend and occlusion, lashes)

namespace {

struct Full {
  BaseModel faceBase, fullBase;
  Landmarks faceLms, fullLms;
  Mesh target;
  std::map<std::string, Points> truth;  // displacement per expression
};

const Full& full() {
  static const Full f = [] {
    Full x;
    const std::string ict = test::ictDir();
    x.faceBase = loadBaseObjFolder(ict + "/base/neutral.obj", ict + "/base/shapes");
    x.faceLms = readLandmarks(ict + "/base/landmarks.json", x.faceBase.neutral);
    x.fullBase = loadBaseObjFolder(ict + "/full/neutral.obj", ict + "/full/shapes");
    x.fullLms = readLandmarks(ict + "/full/landmarks.json", x.fullBase.neutral);
    x.target = x.fullBase.neutral;
    for (const auto& p : x.fullBase.poses) x.truth[p.name] = p.displacement;
    return x;
  }();
  return f;
}

// ICT full/ vertex ranges (its README).
struct Range {
  size_t first, last;
};
constexpr Range kTeeth{17039, 21450}, kEyeballs{21451, 24590}, kLashL{25351, 26034}, kFace{0, 6705};

double eRel(const Points& pred, const Points& truth, Range r, const std::vector<char>* only = nullptr) {
  double num = 0, den = 0;
  for (size_t v = r.first; v <= r.last; ++v) {
    if (only && !(*only)[v]) continue;
    num += (pred[v] - truth[v]).norm();
    den += truth[v].norm();
  }
  return num / den;
}

double meanMotion(const Points& d, Range r, const std::vector<char>* only = nullptr) {
  double s = 0, n = 0;
  for (size_t v = r.first; v <= r.last; ++v)
    if (!only || (*only)[v]) s += d[v].norm(), n += 1;
  return s / n;
}

}  // namespace

TEST(PiecesIct, FaceOnlyBaseOntoTheFullHead) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: full-head test skipped";
  const Full& f = full();
  const TransferSetup s(f.faceBase.neutral, f.faceLms, f.target, f.fullLms, Settings{});
  const Points jaw = s.transferDisplacement(f.faceBase.poses.at(static_cast<size_t>(f.faceBase.poseIndex("jawOpen"))).displacement);
  const Points& jawTruth = f.truth.at("jawOpen");
  std::vector<char> lower(f.target.vertexCount(), 0), upper(lower.size(), 0);
  for (size_t v = kTeeth.first; v <= kTeeth.last; ++v) (jawTruth[v].norm() > 0.5 ? lower : upper)[v] = 1;
  EXPECT_LT(eRel(jaw, jawTruth, kFace), 0.01);
  // Lower teeth open with the chin (E_rel 0.66 when they took the closest
  // lip's motion); upper teeth and eyeballs stay (cm).
  EXPECT_LT(eRel(jaw, jawTruth, kTeeth, &lower), 0.2);
  EXPECT_LT(meanMotion(jaw, kTeeth, &upper), 0.05);
  EXPECT_LT(meanMotion(jaw, kEyeballs), 0.05);

  const Points blink = s.transferDisplacement(f.faceBase.poses.at(static_cast<size_t>(f.faceBase.poseIndex("eyeBlink_L"))).displacement);
  const Points& blinkTruth = f.truth.at("eyeBlink_L");
  // The left lashes follow the closing lid (0.39; 0.46 by closest point) ...
  EXPECT_LT(eRel(blink, blinkTruth, kLashL), 0.42);
  // ... and the eyeballs do not (they moved with the lids before).
  EXPECT_LT(meanMotion(blink, kEyeballs), 0.01);
}

// With the base's poses, as the CLI and the app set up, the eyelid step
// measures each eye. The full head's face runs on into its eye sockets, so
// its openings' rims are the sockets', not the lids': across them its eyes
// read 0.64 of the base's and every blink was halved (E_rel 0.40 on the
// face). Its lids must keep the base's motion.
TEST(PiecesIct, TheEyeSocketsRimsDoNotMeasureTheFullHeadsEyes) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: full-head test skipped";
  const Full& f = full();
  const TransferSetup s(f.faceBase, f.faceLms, f.target, f.fullLms, Settings{});
  EXPECT_DOUBLE_EQ(s.lidScales()[0], 1.0);
  EXPECT_DOUBLE_EQ(s.lidScales()[1], 1.0);
  for (const char* e : {"eyeBlink_L", "eyeBlink_R"}) {
    const Points out = s.transferDisplacement(f.faceBase.poses.at(static_cast<size_t>(f.faceBase.poseIndex(e))).displacement);
    EXPECT_LT(eRel(out, f.truth.at(e), kFace), 0.02) << e;
  }
}

TEST(PiecesIct, FullBaseCarriesEveryPieceOntoAMovedFullHead) {
  if (test::ictDir().empty()) GTEST_SKIP() << "../shared/data/ict is absent: full-head test skipped";
  const Full& f = full();
  // The full head in another frame: millimetres, turned 30 degrees, moved.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 6, Vec3(0.2, 1, 0.1).normalized()).toRotationMatrix();
  Mesh moved = f.target;
  for (auto& p : moved.positions) p = 10.0 * (R * p) + Vec3(40, -25, 300);
  const TransferSetup s(f.fullBase.neutral, f.fullLms, moved, f.fullLms, Settings{});
  for (const char* e : {"jawOpen", "eyeBlink_L"}) {
    const Points out = s.transferDisplacement(f.fullBase.poses.at(static_cast<size_t>(f.fullBase.poseIndex(e))).displacement);
    Points truth = f.truth.at(e);
    for (auto& d : truth) d = 10.0 * (R * d);
    EXPECT_LT(eRel(out, truth, kFace), 0.02) << e;
    if (std::string(e) == "jawOpen") EXPECT_LT(eRel(out, truth, kTeeth), 0.02) << e;
    else EXPECT_LT(eRel(out, truth, kLashL), 0.05) << e;
  }
}
