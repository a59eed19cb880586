// facetransfer_accuracy: E_rel of each method on the ICT cases
// (../shared/data/ict/targets), per expression group, and on harder variants
// of each case made here: the target stretched along one axis (its truth
// stretched with it), and every target landmark moved ~3 mm along the
// surface; optionally ("refined") the target subdivided to 4x its vertices
// ("smooth": by the butterfly scheme, so the new vertices round off the
// surface), or ("coarse") decimated to --coarse-vertices; ("warp",
// "warp-sym") reshaped as another identity would be.
// Prints one row per case, variant and method. Not part of ctest.
//
//   build/bin/facetransfer_accuracy --help   lists the variants and every tuning flag
#include "facetransfer/base_model.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/transfer.h"
#include "coarsen.h"
#include "refine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <string>

using namespace ft;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, ',');)
    if (!x.empty()) out.push_back(x);
  return out;
}

const char* groupOf(const std::string& e) {
  if (e.rfind("brow", 0) == 0) return "brows";
  if (e.rfind("eye", 0) == 0) return "eyes";
  if (e.rfind("mouth", 0) == 0) return "mouth";
  if (e.rfind("jaw", 0) == 0) return "jaw";
  return "cheek/nose";
}

struct Case {
  std::string name;
  Mesh target;
  Landmarks lms;
  std::vector<char> mask;
  std::map<std::string, Points> truth;
};

Case loadCase(const std::string& dir) {
  Case c;
  c.name = fs::path(dir).filename().string();
  c.target = readMesh(dir + "/neutral.obj");
  c.lms = readLandmarks(dir + "/landmarks.json", c.target);
  const EvalCase e = loadEvalCase(dir);
  c.mask = e.mask;
  for (const auto& x : e.expressions) c.truth[x] = e.truth(x);
  return c;
}

// x -> centre + S (x - centre) on the neutral and on every truth shape, so the
// truth motion is stretched exactly as the face is.
Case stretched(const Case& in, const Vec3& factors, const std::string& tag) {
  Case c = in;
  c.name += "+" + tag;
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : in.target.positions) centre += p;
  centre /= static_cast<double>(in.target.positions.size());
  const Eigen::Matrix3d S = factors.asDiagonal();
  auto f = [&](Points& pts) {
    for (Vec3& p : pts) p = centre + S * (p - centre);
  };
  f(c.target.positions);
  for (auto& [name, t] : c.truth) f(t);
  return c;
}

// "scale=AxBxC": any stretch along the case's axes (scale=1x0.85x1: 15% shorter).
Vec3 scaleFactors(const std::string& step) {
  Vec3 f;
  if (std::sscanf(step.c_str(), "scale=%lfx%lfx%lf", &f.x(), &f.y(), &f.z()) != 3 || !(f.minCoeff() > 0))
    throw std::runtime_error("variant '" + step + "' is not scale=AxBxC with positive factors");
  return f;
}

// x -> s R x + t on the neutral and on every truth shape: another DCC's
// frame and units. "zup": Blender's Z-up in metres (the face's +y becomes
// +z, x 0.01) and turned 180 degrees about the new up (facing -y), and moved
// off the origin by half a metre.
Case reframed(const Case& in, const Eigen::Matrix3d& R, double s, const Vec3& t, const std::string& tag) {
  Case c = in;
  c.name += "+" + tag;
  auto f = [&](Points& pts) {
    for (Vec3& p : pts) p = s * (R * p) + t;
  };
  f(c.target.positions);
  for (auto& [name, x] : c.truth) f(x);
  return c;
}

Case zUp(const Case& in) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(M_PI, Vec3::UnitZ()) * Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX())).toRotationMatrix();
  return reframed(in, R, 0.01, Vec3(0.3, -0.5, 0.1), "zup");
}

// "turned": a head turned 35 degrees and tipped 10 degrees in its scene, so
// that its face's axes are none of the file's (same units).
Case turned(const Case& in) {
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(35 * M_PI / 180, Vec3::UnitY()) * Eigen::AngleAxisd(10 * M_PI / 180, Vec3::UnitX()))
          .toRotationMatrix();
  return reframed(in, R, 1.0, Vec3::Zero(), "turned");
}

// Key points moved by the noise variant (0-13 landmarks, 14 forehead, 15
// chin); empty for all.
std::vector<int> gNoiseOnly;

// Every landmark and scale point moved to a vertex about 3 mm away (3 mm on
// the ICT base's 146 mm face length, scaled to the target).
Case noisy(const Case& in, unsigned seed) {
  Case c = in;
  c.name += "+noise";
  const auto& P = in.target.positions;
  const double r = 3.0 / 146.0 * (P[in.lms.forehead] - P[in.lms.chin]).norm();
  std::mt19937 rng(seed);
  auto move = [&](int v) {
    std::vector<int> ring;
    for (size_t u = 0; u < P.size(); ++u) {
      const double d = (P[u] - P[v]).norm();
      if (d > 0.75 * r && d < 1.25 * r) ring.push_back(static_cast<int>(u));
    }
    if (!ring.empty()) return ring[std::uniform_int_distribution<size_t>(0, ring.size() - 1)(rng)];
    // A coarse target may have no vertex that far: the vertex nearest a
    // point 3 mm off in a random direction, as a click that far off snaps.
    std::normal_distribution<double> g;
    const Vec3 off = Vec3(g(rng), g(rng), g(rng)).normalized() * r;
    int best = v;
    for (size_t u = 0; u < P.size(); ++u)
      if ((P[u] - P[v] - off).squaredNorm() < (P[static_cast<size_t>(best)] - P[v] - off).squaredNorm()) best = static_cast<int>(u);
    return best;
  };
  // Every point draws, so that --noise-only leaves the others' draws as they are.
  auto maybe = [&](int v, size_t k) {
    const int moved = move(v);
    return gNoiseOnly.empty() || std::count(gNoiseOnly.begin(), gNoiseOnly.end(), static_cast<int>(k)) ? moved : v;
  };
  for (size_t k = 0; k < c.lms.vertex.size(); ++k) c.lms.vertex[k] = maybe(c.lms.vertex[k], k);
  c.lms.forehead = maybe(c.lms.forehead, 14);
  c.lms.chin = maybe(c.lms.chin, 15);
  return c;
}

// The target midpoint-subdivided (x4 vertices, bench/refine.h), as a
// production head is denser than the ICT cases: the original vertices keep
// their indices, landmarks and truth, and only they are scored.
Case refined(const Case& in) {
  Case c = in;
  c.name += "+refined";
  const bench::Refined r = bench::midpointSplit(in.target);
  c.target = r.mesh;
  c.mask.resize(c.target.vertexCount(), 0);
  for (auto& [name, t] : c.truth) t = bench::refineField(t, r);
  return c;
}

// The target decimated to about gCoarseVertices vertices (bench/coarsen.h),
// as a game or crowd head is coarser than the ICT cases. The landmarks and
// scale points are kept, or with `snapped` moved to the kept vertex nearest
// them; every kept vertex keeps its truth and mask bit.
size_t gCoarseVertices = 2500;

Case coarse(const Case& in, bool uniform, bool snapped = false) {
  Case c = in;
  c.name += std::string(uniform ? "+coarse-even" : "+coarse") + (snapped ? "-snap" : "");
  const bench::Coarse k = bench::decimate(in.target, gCoarseVertices, in.lms, uniform, !snapped);
  c.target = k.mesh;
  c.lms = k.landmarks;
  c.mask = k.kept(in.mask);
  for (auto& [name, t] : c.truth) t = k.kept(t);
  return c;
}

// The target with its eye openings ("closed-eyes"), its mouth
// ("closed-mouth") or both ("closed") closed over, as many game and scan
// heads come: each opening's boundary loop is fanned to a new vertex at its
// centre. The new vertices have no truth (they stay put) and are not scored.
Case closed(const Case& in, bool eyes, bool mouth) {
  Case c = in;
  c.name += eyes && mouth ? "+closed" : eyes ? "+closed-eyes" : "+closed-mouth";
  const auto at = [&](int k) { return in.target.positions[static_cast<size_t>(in.lms.vertex[static_cast<size_t>(k)])]; };
  const double faceLength =
      (in.target.positions[static_cast<size_t>(in.lms.forehead)] - in.target.positions[static_cast<size_t>(in.lms.chin)]).norm();
  std::vector<std::array<int, 2>> openings;
  if (mouth) openings.push_back({lm::UpperLip, lm::LowerLip});
  if (eyes) openings.push_back({lm::UpperRightEyelid, lm::LowerRightEyelid}), openings.push_back({lm::UpperLeftEyelid, lm::LowerLeftEyelid});
  for (const auto& o : openings) {
    // Within 12% of the face length, as the registration finds the openings.
    if (!bench::closeOpening(c.target, 0.5 * (at(o[0]) + at(o[1])), 0.12 * faceLength))
      throw std::runtime_error(c.name + ": no opening near landmarks " + std::to_string(o[0]) + " and " + std::to_string(o[1]));
    const Vec3 centre = c.target.positions.back();
    c.mask.push_back(0);
    for (auto& [name, t] : c.truth) t.push_back(centre);
  }
  return c;
}

// "warp": another identity. ICT adds an expression's offsets to any
// identity unchanged, so a face reshaped by a smooth field keeps its truth
// offsets: six Gaussian bumps (radius 15% of the face length, each moving up
// to ~4% of it in a random direction, drawn from --noise-seed) centred on
// face vertices, so nose, cheeks, brows or lids grow, shrink or shift by a
// few millimetres as between two people. The bumps' slopes stay under 0.3,
// so no triangle flips.
// "warp-sym" mirrors every bump across the face's middle (the plane through
// the nose tip square to the line between the eyes), as ICT's own
// identities are symmetric.
Case warped(const Case& in, unsigned seed, bool symmetric) {
  Case c = in;
  c.name += symmetric ? "+warp-sym" : "+warp";
  const auto& P = in.target.positions;
  const double L = (P[static_cast<size_t>(in.lms.forehead)] - P[static_cast<size_t>(in.lms.chin)]).norm();
  std::vector<size_t> face;
  for (size_t v = 0; v < P.size(); ++v)
    if (in.mask[v]) face.push_back(v);
  std::mt19937 rng(seed * 7919u + 17u);
  std::normal_distribution<double> g;
  std::vector<std::pair<Vec3, Vec3>> bumps;  // centre, offset at the centre
  for (int k = 0; k < 6; ++k) {
    const Vec3 centre = P[face[std::uniform_int_distribution<size_t>(0, face.size() - 1)(rng)]];
    bumps.emplace_back(centre, 0.025 * L * Vec3(g(rng), g(rng), g(rng)).cwiseMax(-1.6).cwiseMin(1.6));
  }
  if (symmetric) {
    const auto at = [&](int k) { return P[static_cast<size_t>(in.lms.vertex[static_cast<size_t>(k)])]; };
    const Vec3 n = (at(lm::UpperLeftEyelid) + at(lm::LowerLeftEyelid) - at(lm::UpperRightEyelid) - at(lm::LowerRightEyelid)).normalized();
    const Vec3 mid = at(lm::NoseTip);
    // Twice the bumps: each at 3/4 its size, so the mirrored pair near the
    // middle does not double the nose.
    for (size_t k = 0, count = bumps.size(); k < count; ++k) {
      bumps[k].second *= 0.75;
      const auto [centre, offset] = bumps[k];
      bumps.emplace_back(centre - 2 * (centre - mid).dot(n) * n, offset - 2 * offset.dot(n) * n);
    }
  }
  const double sigma = 0.15 * L;
  for (size_t v = 0; v < P.size(); ++v) {
    Vec3 d = Vec3::Zero();
    for (const auto& [centre, offset] : bumps)
      d += offset * std::exp(-(P[v] - centre).squaredNorm() / (2 * sigma * sigma));
    c.target.positions[v] += d;
    for (auto& [name, t] : c.truth) t[v] += d;
  }
  return c;
}

// The target refined by the butterfly scheme, as a production head that was
// subdivided once: a smooth surface through the original vertices, which
// alone are scored (the new ones have no truth; they do not move in it).
Case smooth(const Case& in) {
  Case c = in;
  c.name += "+smooth";
  c.target = bench::butterflyRefine(in.target);
  c.mask.resize(c.target.vertexCount(), 0);
  for (auto& [name, t] : c.truth) {
    const size_t n = t.size();
    t.resize(c.target.vertexCount());
    for (size_t v = n; v < t.size(); ++v) t[v] = c.target.positions[v];
  }
  return c;
}

struct Score {
  double err = 0, motion = 0;
  void add(double e, double m) { err += e, motion += m; }
  double eRel() const { return motion > 0 ? err / motion : 0; }
};

// --dump DIR: each variant case written as a case folder (neutral.obj,
// landmarks.json, face_mask.txt, truth/), so the CLI's transfer and eval
// (and its heatmap) can look at it.
std::string gDump;

void dump(const Case& c) {
  const fs::path dir = fs::path(gDump) / c.name;
  fs::create_directories(dir / "truth");
  writeObj((dir / "neutral.obj").string(), c.target, c.target.positions);
  writeLandmarks((dir / "landmarks.json").string(), c.lms);
  writeFileAtomic((dir / "face_mask.txt").string(), [&](std::ostream& o) {
    for (char m : c.mask) o << (m ? 1 : 0) << '\n';
  });
  for (const auto& [name, t] : c.truth) writeObj((dir / "truth" / (name + ".obj")).string(), c.target, t);
}

Settings gTuning;
bool gRawMap = false;  // registration parameters from the command line
unsigned gNoiseSeed = 7;

void run(const BaseModel& base, const Landmarks& bl, const Case& c, const std::string& methodName) {
  Settings s = gTuning;
  s.method = methodFromString(methodName);
  const auto t0 = std::chrono::steady_clock::now();
  const TransferSetup setup(base, bl, c.target, c.lms, s);
  const double setupS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Score pooled;
  std::map<std::string, Score> groups, named;
  double poseMs = 0;
  for (const auto& [expr, truth] : c.truth) {
    const int i = base.poseIndex(expr);
    if (i < 0) continue;
    const auto p0 = std::chrono::steady_clock::now();
    Points d = setup.transferDisplacement(base.poses[static_cast<size_t>(i)].displacement);
    if (gRawMap) {  // diagnostic: the correspondence alone, displacements copied unscaled
      const auto& bd = base.poses[static_cast<size_t>(i)].displacement;
      for (size_t v = 0; v < d.size(); ++v) {
        d[v] = Vec3::Zero();
        for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(setup.map(), static_cast<Eigen::Index>(v)); it; ++it)
          d[v] += it.value() * bd[static_cast<size_t>(it.col())];
      }
    }
    poseMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - p0).count();
    Score one;
    for (size_t v = 0; v < d.size(); ++v) {
      if (!c.mask[v]) continue;
      const Vec3& n = c.target.positions[v];
      one.add((n + d[v] - truth[v]).norm(), (truth[v] - n).norm());
    }
    pooled.add(one.err, one.motion);
    groups[groupOf(expr)].add(one.err, one.motion);
    named[expr] = one;
  }
  auto g = [&](const char* k) { return groups.count(k) ? groups[k].eRel() : NAN; };
  auto e = [&](const char* k) { return named.count(k) ? named[k].eRel() : NAN; };
  std::printf("%-24s %-12s %7.4f | %5.3f %5.3f %5.3f %5.3f %5.3f | %5.3f %5.3f %5.3f | %6.2f %6.2f\n",
              c.name.c_str(), methodName.c_str(), pooled.eRel(), g("brows"), g("eyes"), g("mouth"),
              g("jaw"), g("cheek/nose"), e("eyeBlink_L"), e("eyeBlink_R"), e("jawOpen"), setupS,
              poseMs / static_cast<double>(std::max<size_t>(1, c.truth.size())));
  std::fflush(stdout);
}

}  // namespace

const char* const kUsage =
    "usage: %s [--shared DIR] [--methods registration,vertex,cluster] [--cases c,..] [--variants v,..]\n"
    "  variants: plain stretch stretch-xy stretch-x stretch-z scale=AxBxC noise refined smooth coarse\n"
    "            coarse-even coarse-snap coarse-even-snap closed closed-eyes closed-mouth warp warp-sym\n"
    "            zup turned, or several joined by + (applied left to right)\n"
    "  variant settings: --noise-seed N  --noise-only k,.. (0-13 landmarks, 14 forehead, 15 chin)\n"
    "            --coarse-vertices N  --dump DIR (each variant case written as a case folder)\n"
    "  registration (RegistrationParams, registration.h):\n"
    "    stage 1: --affine-iterations N --landmark-in-plane W --closed-in-plane W --rim-affine W\n"
    "             --rim-centres on|off --depth-shear W --depth-shear-iterations N --target-term W\n"
    "    stage 2: --stiffness-start A --stiffness-end A --steps N --iterations N --landmark-weight W\n"
    "             --landmark-decay D --boundary-weight W --rim-reach R --reverse-weight W\n"
    "             --goal-normal-weight W --lip-arc-share S --lid-share S --closed-lid-share S\n"
    "             --fit-reach R --target-reach R --normal-shot-ratio R\n"
    "    motion:  --stretch-read N --stretch-snap-deg D --eye-line-share S --mouth-pitch-share S\n"
    "             --fit-rotation-share S --dead-zone D --full-at F --raw-map on|off\n"
    "             --motion-scale similarity|affine|auto --eyelid on|off\n";

int main(int argc, char** argv) {
  std::string shared = (fs::path(FT_SOURCE_DIR) / ".." / "shared").string();
  std::vector<std::string> methods{"registration", "vertex", "cluster"};
  std::vector<std::string> cases{"dev_remesh_id", "dev_dense_id", "dev_moved"};
  std::vector<std::string> variants{"plain", "stretch", "noise"};
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h" || i + 1 == argc) {  // or a value left off
      std::fprintf(a == "--help" || a == "-h" ? stdout : stderr, kUsage, argv[0]);
      return a == "--help" || a == "-h" ? 0 : 2;
    }
    const std::string v = argv[i + 1];
    if (a == "--shared") shared = v;
    else if (a == "--methods") methods = split(v);
    else if (a == "--cases") cases = split(v);
    else if (a == "--variants") variants = split(v);
    else if (a == "--stiffness-start") gTuning.registration.stiffnessStart = std::stod(v);
    else if (a == "--stiffness-end") gTuning.registration.stiffnessEnd = std::stod(v);
    else if (a == "--steps") gTuning.registration.stiffnessSteps = std::stoi(v);
    else if (a == "--iterations") gTuning.registration.iterationsPerStep = std::stoi(v);
    else if (a == "--affine-iterations") gTuning.registration.affineIterations = std::stoi(v);
    else if (a == "--landmark-weight") gTuning.registration.landmarkWeight = std::stod(v);
    else if (a == "--boundary-weight") gTuning.registration.boundaryWeight = std::stod(v);
    else if (a == "--target-term") gTuning.registration.targetTermWeight = std::stod(v);
    else if (a == "--landmark-decay") gTuning.registration.landmarkDecay = std::stod(v);
    else if (a == "--landmark-in-plane") gTuning.registration.landmarkInPlaneWeight = std::stod(v);
    else if (a == "--closed-in-plane") gTuning.registration.closedInPlaneWeight = std::stod(v);
    else if (a == "--rim-affine") gTuning.registration.rimAffineWeight = std::stod(v);
    else if (a == "--rim-centres") gTuning.registration.rimAffineByCentre = v == "on";
    else if (a == "--depth-shear") gTuning.registration.depthShearWeight = std::stod(v);
    else if (a == "--depth-shear-iterations") gTuning.registration.depthShearIterations = std::stoi(v);
    else if (a == "--rim-reach") gTuning.registration.rimReach = std::stod(v);
    else if (a == "--stretch-snap-deg") gTuning.registration.stretchSnapDeg = std::stod(v);
    else if (a == "--stretch-read") gTuning.registration.stretchReadIterations = std::stoi(v);
    else if (a == "--eye-line-share") gTuning.registration.eyeLineShare = std::stod(v);
    else if (a == "--mouth-pitch-share") gTuning.registration.mouthPitchShare = std::stod(v);
    else if (a == "--lip-arc-share") gTuning.registration.lipArcShare = std::stod(v);
    else if (a == "--lid-share") gTuning.registration.lidLandmarkShare = std::stod(v);
    else if (a == "--closed-lid-share") gTuning.registration.closedLidLandmarkShare = std::stod(v);
    else if (a == "--fit-reach") gTuning.registration.fitReach = std::stod(v);
    else if (a == "--target-reach") gTuning.registration.targetReachRatio = std::stod(v);
    else if (a == "--goal-normal-weight") gTuning.registration.goalNormalWeight = std::stod(v);
    else if (a == "--fit-rotation-share") gTuning.registration.fitRotationShare = std::stod(v);
    else if (a == "--dead-zone") gTuning.registration.motionDeadZone = std::stod(v);
    else if (a == "--full-at") gTuning.registration.motionFullAt = std::stod(v);
    else if (a == "--raw-map") gRawMap = v == "on";
    else if (a == "--reverse-weight") gTuning.registration.reverseWeight = std::stod(v);
    else if (a == "--normal-shot-ratio") gTuning.registration.normalShotRatio = std::stod(v);
    else if (a == "--eyelid") gTuning.eyelidCorrection = v == "on";
    else if (a == "--noise-only")
      for (const auto& k : split(v)) gNoiseOnly.push_back(std::stoi(k));
    else if (a == "--dump") gDump = v;
    else if (a == "--coarse-vertices") gCoarseVertices = std::stoul(v);
    else if (a == "--noise-seed") gNoiseSeed = static_cast<unsigned>(std::stoul(v));
    else if (a == "--motion-scale")
      gTuning.motionScale = v == "similarity" ? MotionScale::Similarity : v == "affine" ? MotionScale::Affine : MotionScale::Auto;
    else {
      std::fprintf(stderr, kUsage, argv[0]);
      return 2;
    }
  }
  const std::string ict = shared + "/data/ict";
  if (!fs::exists(ict + "/base/neutral.obj")) {
    std::fprintf(stderr, "facetransfer_accuracy: %s is absent\n", ict.c_str());
    return 1;
  }
  try {
    const BaseModel base = loadBaseObjFolder(ict + "/base/neutral.obj", ict + "/base/shapes");
    const Landmarks bl = readLandmarks(ict + "/base/landmarks.json", base.neutral);
    std::printf("%-24s %-12s %7s | %5s %5s %5s %5s %5s | %5s %5s %5s | %6s %6s\n", "case", "method",
                "pooled", "brows", "eyes", "mouth", "jaw", "ch/no", "blnkL", "blnkR", "jawOp", "setupS",
                "poseMs");
    for (const auto& name : cases) {
      const Case c = loadCase(ict + "/targets/" + name);
      for (const auto& variant : variants) {
        // "stretch": longer, not wider (the example); "stretch-xy":
        // narrower and longer at once, where identity and stretch mix. A
        // variant may chain others with '+', applied left to right
        // ("coarse+noise": the coarse mesh's landmarks moved).
        Case v = c;
        std::stringstream chain(variant);
        for (std::string step; std::getline(chain, step, '+');) {
          if (step == "plain") continue;
          if (step == "stretch") v = stretched(v, Vec3(1.0, 1.2, 1.0), step);
          else if (step == "stretch-xy") v = stretched(v, Vec3(0.92, 1.18, 1.0), step);
          else if (step == "stretch-z") v = stretched(v, Vec3(1.0, 1.0, 1.2), step);
          else if (step == "stretch-x") v = stretched(v, Vec3(1.2, 1.0, 1.0), step);
          else if (step.rfind("scale=", 0) == 0) v = stretched(v, scaleFactors(step), step);
          else if (step == "noise") v = noisy(v, gNoiseSeed);
          else if (step == "refined") v = refined(v);
          else if (step == "smooth") v = smooth(v);
          else if (step == "warp") v = warped(v, gNoiseSeed, false);
          else if (step == "warp-sym") v = warped(v, gNoiseSeed, true);
          else if (step == "zup") v = zUp(v);
          else if (step == "turned") v = turned(v);
          else if (step == "closed") v = closed(v, true, true);
          else if (step == "closed-eyes") v = closed(v, true, false);
          else if (step == "closed-mouth") v = closed(v, false, true);
          else if (step == "coarse") v = coarse(v, false);
          else if (step == "coarse-even") v = coarse(v, true);
          else if (step == "coarse-snap") v = coarse(v, false, true);
          else if (step == "coarse-even-snap") v = coarse(v, true, true);
          else throw std::runtime_error("unknown variant '" + step + "'");
        }
        if (!gDump.empty()) dump(v);
        for (const auto& m : methods) run(base, bl, v, m);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "facetransfer_accuracy: %s\n", e.what());
    return 1;
  }
  return 0;
}
