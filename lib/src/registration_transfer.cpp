// Issue 7's method: the regions only split the seams, the registration gives
// the correspondence, and its affine map makes the displacement shape-aware.
#include "facetransfer/transfer.h"

#include <Eigen/SVD>

namespace ft {

void TransferSetup::buildRegistrationMap(const Triangulation& bt, const Triangulation& tt,
                                         const ProgressFn& pf) {
  report(pf, "base regions", 0.0);
  baseRegions_ = geodesicRegions(baseCommon_, bt.tris, baseSources_, settings_.geodesic);
  report(pf, "target regions", 0.1);
  targetRegions_ = geodesicRegions(targetCommon_, tt.tris, targetSources_, settings_.geodesic);

  RegistrationInput b, t;
  b.positions = &baseCommon_;
  b.tris = &bt.tris;
  b.sides = seamSides(baseRegions_);
  b.keyPoints = baseKeyPoints_;
  t.positions = &targetCommon_;
  t.tris = &tt.tris;
  t.sides = seamSides(targetRegions_);
  t.keyPoints = targetKeyPoints_;
  const ProgressFn inner = [&](const std::string& stage, double f) {
    report(pf, stage, 0.2 + 0.8 * f);
    return true;
  };
  Registration r = registerBaseToTarget(b, t, settings_.registration, pf ? inner : ProgressFn{});

  correspondence_ = std::move(r.targetToBase);
  fittedBase_ = std::move(r.fittedBase);
  // The rotation stays the landmarks' (the whole-surface fit tilts it by a
  // degree or two where the identities differ, which costs more than it
  // gains); the registration contributes only its stretch, the symmetric
  // factor of its linear map.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r.linear, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d stretch = svd.matrixV() * svd.singularValues().asDiagonal() * svd.matrixV().transpose();
  switch (settings_.motionScale) {
    case MotionScale::Similarity: break;
    case MotionScale::Affine: baseToTarget_ = baseToTarget_ * stretch; break;
    case MotionScale::Auto:
      baseToTarget_ = shapeAwareMotion(baseToTarget_ * stretch, settings_.registration.motionDeadZone,
                                       settings_.registration.motionFullAt);
      break;
  }
  eyelidFactor_.assign(targetCount_, 1.0);

  mapFromCorrespondence();
}

}  // namespace ft
