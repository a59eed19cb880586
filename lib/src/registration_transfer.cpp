// Issue 7's method: the openings split the seams, the registration gives the
// correspondence, and its affine map makes the displacement shape-aware.
#include "facetransfer/transfer.h"

#include "facetransfer/landmarks.h"
#include "facetransfer/normalize.h"
#include "facetransfer/threads.h"
#include "pieces.h"
#include "surface_index.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <future>
#include <optional>

namespace ft {
namespace {

// Key points are the 14 landmarks, then the forehead and chin scale points.
constexpr size_t kForehead = 14, kChin = 15;

// Forehead to chin: the unit of the reaches below.
double faceLength(const Points& x, const std::vector<int>& keys) {
  return (x[static_cast<size_t>(keys[kForehead])] - x[static_cast<size_t>(keys[kChin])]).norm();
}

// The openings' centres (openingCentre): mouth, right eye, left eye.
using OpeningCentres = std::array<std::optional<Vec3>, 3>;

OpeningCentres centresOf(const Points& x, const std::array<OpeningRims, 3>& rims) {
  return {openingCentre(x, rims[0]), openingCentre(x, rims[1]), openingCentre(x, rims[2])};
}

// A left-to-right line on each face: the base's (as the motion carries it)
// and the target's.
struct LinePair {
  Vec3 base, target;
};

// The line between the mouth's corners on both faces, the base's pointing
// the target's way once `motion` carries it; none where either face lacks
// the corners (a mouth closed over).
std::optional<LinePair> mouthCornerLine(const Points& base, const std::array<OpeningRims, 3>& baseRims,
                                        const Points& target, const std::array<OpeningRims, 3>& targetRims,
                                        const Eigen::Matrix3d& motion) {
  const auto& bc = baseRims[0].corners;
  const auto& tc = targetRims[0].corners;
  if (bc[0] < 0 || bc[1] < 0 || tc[0] < 0 || tc[1] < 0) return std::nullopt;
  LinePair l{base[static_cast<size_t>(bc[1])] - base[static_cast<size_t>(bc[0])],
             target[static_cast<size_t>(tc[1])] - target[static_cast<size_t>(tc[0])]};
  if ((motion * l.base).dot(l.target) < 0) l.base = -l.base;
  return l;
}

// `share` of the rotation that lays the base's line between its eye
// openings' centres, carried by `motion`, onto the target's; the identity
// where either face has an eye closed over. The line levels what the
// landmarks misread, on the claim that the eyes are level, but a face with
// one eye higher than the other tilts it by itself. So the line is believed
// where it is within what landmarks a few mm off explain (on all but one
// of the bench board's 207 rows it disagrees with their turn by at most 1.5
// degrees, on the 48 read out at most 1.4; an eye 4 mm higher: 2.3 to 2.9),
// or where the line between the mouth's corners, turned as it says, lands
// on the target's (landmarks all turned 3 degrees: 0.0 off; an eye 4 mm
// higher: 3.1 to 3.5; the board's uncoarsened rows read out: at most 1.0,
// at 1500 coarse vertices up to 2.2).
Eigen::Matrix3d eyeLineTurn(const OpeningCentres& base, const OpeningCentres& target, const Eigen::Matrix3d& motion,
                            const std::optional<LinePair>& mouth, double share) {
  if (share <= 0 || !base[1] || !base[2] || !target[1] || !target[2]) return Eigen::Matrix3d::Identity();
  const Eigen::AngleAxisd rest(
      Eigen::Quaterniond::FromTwoVectors(motion * (*base[2] - *base[1]), *target[2] - *target[1]));
  // Full belief up to the first angle, none from the second.
  const auto fade = [](double deg, double full, double none) { return std::clamp((none - deg) / (none - full), 0.0, 1.0); };
  double belief = fade(rest.angle() * 180 / M_PI, 1.5, 2.0);
  if (mouth) {
    const Vec3 from = rest.toRotationMatrix() * motion * mouth->base;
    const double off = std::atan2(from.cross(mouth->target).norm(), from.dot(mouth->target)) * 180 / M_PI;
    belief = std::max(belief, fade(off, 1.5, 2.5));
  }
  return Eigen::AngleAxisd(share * belief * rest.angle(), rest.axis()).toRotationMatrix();
}

// `share` of the turn about the target's eye line that lays the base's line
// from its eyes' midpoint to its mouth's centre, carried by `motion`, onto
// the target's; the identity where an opening is missing.
Eigen::Matrix3d mouthPitchTurn(const OpeningCentres& base, const OpeningCentres& target,
                               const Eigen::Matrix3d& motion, double share) {
  const auto all = [](const OpeningCentres& c) { return c[0] && c[1] && c[2]; };
  if (share <= 0 || !all(base) || !all(target)) return Eigen::Matrix3d::Identity();
  const Vec3 axis = (*target[2] - *target[1]).normalized();
  const auto flat = [&](const Vec3& v) { return Vec3(v - v.dot(axis) * axis); };
  const Vec3 from = flat(motion * (*base[0] - 0.5 * (*base[1] + *base[2])));
  const Vec3 to = flat(*target[0] - 0.5 * (*target[1] + *target[2]));
  if (!(from.norm() > 0) || !(to.norm() > 0)) return Eigen::Matrix3d::Identity();
  const double angle = std::atan2(from.cross(to).dot(axis), from.dot(to));
  return Eigen::AngleAxisd(share * angle, axis).toRotationMatrix();
}
}  // namespace

void TransferSetup::buildRegistrationMap(const Triangulation& bt, const Triangulation& tt,
                                         const Points& targetPositions, const ProgressFn& pf) {
  // The fit only sees the pieces that carry the landmarks. The regions no
  // longer steer it (the seams come from the openings) but are kept for the
  // app's overlay and its hover readout. The target's split (~0.3 s at 100k
  // vertices) does not depend on them, so it runs on another thread meanwhile.
  const auto launch = threadCount() > 1 ? std::launch::async : std::launch::deferred;
  auto targetSplit = std::async(launch, [&] { return splitPieces(targetCommon_, tt.tris, targetKeyPoints_); });
  report(pf, "base regions", 0.0);
  baseRegions_ = geodesicRegions(baseCommon_, bt.tris, baseSources_, settings_.geodesic);
  report(pf, "target regions", 0.1);
  targetRegions_ = geodesicRegions(targetCommon_, tt.tris, targetSources_, settings_.geodesic);
  const PieceSplit basePieces = splitPieces(baseCommon_, bt.tris, baseKeyPoints_);
  const PieceSplit targetPieces = targetSplit.get();
  const std::vector<std::array<int, 3>> baseFace = faceTriangles(basePieces, bt.tris);
  const std::vector<std::array<int, 3>> targetFace = faceTriangles(targetPieces, tt.tris);
  // The openings' rims, once per face: the sides and the eyelid step
  // (closeEyelids, which measures each eye across its lids) both use them.
  const auto baseRims = openingRims(baseCommon_, baseFace, basePieces.representative, baseKeyPoints_);
  // An opening the target has closed over is reopened for the fit where
  // the closing shows in its surface (closed_openings.cpp); the pieces
  // below still see the whole face.
  const auto closedRims = openingRims(targetCommon_, targetFace, targetPieces.representative, targetKeyPoints_);
  const std::vector<std::array<int, 3>> fitFace =
      reopenClosedOpenings(targetCommon_, targetFace, targetPieces.representative, targetKeyPoints_, closedRims,
                           openingSizes(baseCommon_, baseKeyPoints_, baseRims));
  // Nothing reopened (the usual open face): its rims are the ones just found.
  const auto targetRims = fitFace.size() == targetFace.size()
                              ? closedRims
                              : openingRims(targetCommon_, fitFace, targetPieces.representative, targetKeyPoints_);
  for (size_t o = 0; o < 3; ++o) {
    if (!closedRims[o].upper.empty() || baseRims[o].upper.empty()) continue;
    const char* name[3] = {"the mouth", "the right eye", "the left eye"};
    const std::string what = targetName_ + ": " + name[o] + " is closed over; ";
    if (!targetRims[o].upper.empty())
      notes_.push_back(what + "its closing shows in the surface and is left out of the fit, so that its rims hold " +
                       (o == 0 ? "the lips" : "the lids"));
    else
      notes_.push_back(what + "no closing shows in its surface, so its two landmarks alone place " +
                       (o == 0 ? "the lips" : "the lids") + ": place them with care");
  }
  // Seam sides within 2% of the face length of the openings (3 mm on ICT):
  // the lips and lids are close there, and only there.
  auto sides = [&](const Points& x, const std::vector<std::array<int, 3>>& face, const PieceSplit& pieces,
                   const std::array<OpeningRims, 3>& rims, const std::vector<int>& keys) {
    const double reach = 0.02 * faceLength(x, keys);
    return openingSides(x, face, pieces.representative, rims, reach);
  };
  baseLids_ = lidsAcross(baseCommon_, baseRims);
  targetLids_ = lidsAcross(targetCommon_, targetRims);
  RegistrationInput b, t;
  b.positions = &baseCommon_;
  b.tris = &baseFace;
  b.sides = sides(baseCommon_, baseFace, basePieces, baseRims, baseKeyPoints_);
  b.keyPoints = baseKeyPoints_;
  t.positions = &targetCommon_;
  t.tris = &fitFace;
  t.sides = sides(targetCommon_, fitFace, targetPieces, targetRims, targetKeyPoints_);
  t.keyPoints = targetKeyPoints_;
  dropOneSidedSeams(b.sides, t.sides);
  b.lips = baseRims[0];
  t.lips = targetRims[0];
  b.fileAxes = baseFrame_.R;
  t.fileAxes = targetFrame_.R;
  // The fit area, by the geodesic distance to the nearest landmark that the
  // regions already hold (the target's by targetReachRatio as far).
  auto fitArea = [&](const Points& x, const Regions& regions, const std::vector<int>& keys, double ratio) {
    std::vector<char> in;
    if (settings_.registration.fitReach <= 0) return in;
    const double reach = ratio * settings_.registration.fitReach * faceLength(x, keys);
    in.resize(x.size());
    for (size_t v = 0; v < x.size(); ++v) in[v] = regions.label[v] >= 0 && regions.distance[v] <= reach;
    return in;
  };
  b.fit = fitArea(baseCommon_, baseRegions_, baseKeyPoints_, 1.0);
  t.fit = fitArea(targetCommon_, targetRegions_, targetKeyPoints_, settings_.registration.targetReachRatio);
  // The lid landmarks weigh less (lidLandmarkShare): where both faces have
  // the eye's opening its rims carry the lids, and where one is closed over
  // a lid landmark a few mm off still drags the lid more than it places it.
  b.keyPointShares.assign(baseKeyPoints_.size(), 1.0);
  for (size_t eye : {size_t{1}, size_t{2}}) {
    const bool open = !targetRims[eye].upper.empty() && !targetRims[eye].lower.empty();
    const double lidShare =
        open ? settings_.registration.lidLandmarkShare : settings_.registration.closedLidLandmarkShare;
    for (int l : eye == 1 ? std::array<int, 2>{lm::UpperRightEyelid, lm::LowerRightEyelid}
                          : std::array<int, 2>{lm::UpperLeftEyelid, lm::LowerLeftEyelid})
      b.keyPointShares[static_cast<size_t>(l)] = lidShare;
  }
  const ProgressFn inner = [&](const std::string& stage, double f) {
    report(pf, stage, 0.2 + 0.8 * f);
    return true;
  };
  Registration r = registerBaseToTarget(b, t, settings_.registration, pf ? inner : ProgressFn{});

  correspondence_ = std::move(r.targetToBase);
  fittedBase_ = std::move(r.fittedBase);
  // The registration contributes the stretch, the symmetric factor of its
  // linear map, and a share of its key points' rotation. Its whole linear
  // map's rotation would tilt the motion by a degree or two where the
  // identities differ (shear read as rotation), which costs more than it gains.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r.linear, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d stretch = svd.matrixV() * svd.singularValues().asDiagonal() * svd.matrixV().transpose();
  // Auto sizing trusts only a clear stretch, along axes a stretch is made
  // along; --motion-scale affine keeps the fit's map as it is.
  if (settings_.motionScale == MotionScale::Auto && settings_.registration.stretchSnapDeg > 0)
    stretch = snapStretchAxes(stretch, {targetFrame_.R, faceAxes()}, settings_.registration.motionDeadZone,
                              settings_.registration.stretchSnapDeg);
  // The landmarks' rotation was taken before any stretch was known; under
  // a real stretch (beyond the identities' spread, so the dead zone's) it
  // reads as a tilt, so the turn measures from the stretched base.
  const Eigen::Matrix3d realStretch =
      shapeAwareMotion(stretch, settings_.registration.motionDeadZone, settings_.registration.motionFullAt);
  motionStretch_ = realStretch;
  const Eigen::Matrix3d keyTurn = keyPointTurn(realStretch, settings_.registration.fitRotationShare);
  const OpeningCentres baseCentres = centresOf(baseCommon_, baseRims), targetCentres = centresOf(targetCommon_, targetRims);
  const std::optional<LinePair> mouthLine =
      mouthCornerLine(baseCommon_, baseRims, targetCommon_, targetRims, keyTurn * stretch);
  const Eigen::Matrix3d levelled =
      eyeLineTurn(baseCentres, targetCentres, keyTurn * stretch, mouthLine, settings_.registration.eyeLineShare) * keyTurn;
  const Eigen::Matrix3d turn =
      mouthPitchTurn(baseCentres, targetCentres, levelled * stretch, settings_.registration.mouthPitchShare) * levelled;
  switch (settings_.motionScale) {
    case MotionScale::Similarity: break;
    case MotionScale::Affine: baseToTarget_ = baseToTarget_ * turn * stretch; break;
    case MotionScale::Auto:
      baseToTarget_ = shapeAwareMotion(baseToTarget_ * turn * stretch, settings_.registration.motionDeadZone,
                                       settings_.registration.motionFullAt);
      break;
  }
  eyelidFactor_.assign(targetCount_, 1.0);
  carryPieces(basePieces, targetPieces, bt, tt, targetFace, targetPositions);

  mapFromCorrespondence();
}

Eigen::Matrix3d TransferSetup::faceAxes() const {
  const auto key = [&](size_t k) { return baseCommon_[static_cast<size_t>(baseKeyPoints_[k])]; };
  const Vec3 right = 0.5 * (key(lm::UpperRightEyelid) + key(lm::LowerRightEyelid));
  const Vec3 left = 0.5 * (key(lm::UpperLeftEyelid) + key(lm::LowerLeftEyelid));
  const Vec3 x = (left - right).normalized();
  const Vec3 up = key(kForehead) - key(kChin);
  const Vec3 y = (up - up.dot(x) * x).normalized();
  Eigen::Matrix3d F;
  F << x, y, x.cross(y);
  return F;
}

Eigen::Matrix3d TransferSetup::keyPointTurn(const Eigen::Matrix3d& stretch, double share) const {
  std::vector<Vec3> base, target, fitted;
  for (size_t k = 0; k < baseKeyPoints_.size(); ++k) {
    base.push_back(stretch * baseCommon_[static_cast<size_t>(baseKeyPoints_[k])]);
    target.push_back(targetCommon_[static_cast<size_t>(targetKeyPoints_[k])]);
    fitted.push_back(fittedBase_[static_cast<size_t>(baseKeyPoints_[k])]);
  }
  const Eigen::Matrix3d landmarks = kabschRotation(base, target);
  const Eigen::AngleAxisd rest(landmarks.transpose() * kabschRotation(base, fitted));
  return landmarks * Eigen::AngleAxisd(share * rest.angle(), rest.axis()).toRotationMatrix();
}

void TransferSetup::carryPieces(const PieceSplit& basePieces, const PieceSplit& targetPieces, const Triangulation& bt,
                                const Triangulation& tt, const std::vector<std::array<int, 3>>& targetFace,
                                const Points& targetPositions) {
  const size_t m = targetCount_;
  if (targetPieces.faceVertexCount() == m && basePieces.faceVertexCount() == baseCount_) return;
  const double scale = faceLength(targetCommon_, targetKeyPoints_);
  // Covered: on the face and under the fitted base. Lashes glued to a lid and
  // a mouth socket the base lacks are on the face but not covered.
  std::vector<char> covered(m, 0);
  for (size_t v = 0; v < m; ++v) {
    if (!targetPieces.onFace(v)) continue;
    const auto& tri = correspondence_.vertex[v];
    const auto& w = correspondence_.weight[v];
    const Vec3 fitted = w[0] * fittedBase_[static_cast<size_t>(tri[0])] + w[1] * fittedBase_[static_cast<size_t>(tri[1])] +
                        w[2] * fittedBase_[static_cast<size_t>(tri[2])];
    covered[v] = (fitted - targetCommon_[v]).norm() < 0.01 * scale;
  }
  // Glued on: welded to the face only through copies of its vertices (a lash
  // strip on a lid). Where the base does not reach, such a piece follows the
  // covered vertex nearest along the surface, its root. (The face's own
  // uncovered parts keep their closest base point, which measures better.)
  const PieceSplit ownPieces = splitPieces(targetCommon_, tt.tris, targetKeyPoints_, false);
  const std::vector<int> anchor =
      nearestCoveredAlongSurface(targetCommon_, targetFace, targetPieces.representative, covered);
  std::vector<double> share(m, 0.0);
  size_t attached = 0;
  for (size_t v = 0; v < m; ++v)
    if (targetPieces.onFace(v) && !ownPieces.onFace(v) && !covered[v] && anchor[v] >= 0) {
      const auto a = static_cast<size_t>(anchor[v]);
      correspondence_.vertex[v] = correspondence_.vertex[a];
      correspondence_.weight[v] = correspondence_.weight[a];
      ++attached;
    }

  // Pieces the base has too take their motion by closest point, the base's
  // pieces placed by the affine map that fits its face onto the target's.
  std::vector<char> carried(m, 0);
  std::vector<std::array<int, 3>> baseOff;
  for (const auto& tri : bt.tris)
    if (basePieces.piece[static_cast<size_t>(tri[0])] >= 0 && !basePieces.onFace(static_cast<size_t>(tri[0])))
      baseOff.push_back(tri);
  size_t byBase = 0;
  if (!baseOff.empty()) {
    std::vector<char> use(baseCount_, 0);
    for (size_t i = 0; i < baseCount_; ++i) use[i] = basePieces.onFace(i);
    const AffineMap fit = affineFit(baseCommon_, fittedBase_, use);
    Points placed(baseCount_);
    for (size_t i = 0; i < baseCount_; ++i) placed[i] = fit.linear * baseCommon_[i] + fit.shift;
    SurfaceIndex index(baseOff, {}, baseCount_);
    index.build(placed);
    for (size_t v = 0; v < m; ++v) {
      if (targetPieces.piece[v] < 0 || targetPieces.onFace(v)) continue;
      const SurfaceHit h = index.closest(targetCommon_[v], NoSide);
      if (h.tri < 0 || h.dist2 > 0.02 * 0.02 * scale * scale) continue;
      correspondence_.vertex[v] = baseOff[static_cast<size_t>(h.tri)];
      correspondence_.weight[v] = h.bary;
      carried[v] = 1;
      ++byBase;
    }
  }
  for (size_t v = 0; v < m; ++v)
    if (targetPieces.piece[v] >= 0 && !targetPieces.onFace(v) && !carried[v]) share[v] = 1;

  // The rest moves with the skull or the jaw, in the target's own units.
  const auto at = [&](size_t k) { return targetPositions[static_cast<size_t>(targetKeyPoints_[k])]; };
  const Vec3 forehead = at(kForehead), chin = at(kChin);
  const double ownScale = (forehead - chin).norm();
  auto rig = std::make_shared<RigidFollow>(targetPositions, (forehead - chin) / ownScale,
                                           0.5 * (at(size_t{lm::UpperLip}) + at(size_t{lm::LowerLip})), chin, ownScale, covered,
                                           targetPieces, share);
  rigidShare_ = std::move(share);
  const size_t extraPieces = static_cast<size_t>(
      std::count(targetPieces.face.begin(), targetPieces.face.end(), 0));
  notes_.push_back(targetName_ + ": " + std::to_string(extraPieces) + " piece(s) besides the face; " +
                      std::to_string(attached) + " vertices of glued-on pieces follow their root on the face (lashes), " +
                      std::to_string(byBase) + " take a base piece's motion, " + std::to_string(rig->vertexCount()) +
                      " move rigidly (" + std::to_string(rig->jawVertices()) + " with the jaw, the rest with the skull)");
  if (!rig->empty()) rigid_ = std::move(rig);
}

}  // namespace ft
