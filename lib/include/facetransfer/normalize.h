// METHOD.md §1.1 and engine step 3: scale by the scale points (sqrt(2)/d) and
// remove rotation and translation between the two landmark sets, so that a
// target in other units or placement transfers as well as one in the base's.
#pragma once
#include "facetransfer/landmarks.h"
#include "facetransfer/mesh.h"
#include <Eigen/Dense>

namespace ft {

/// s = sqrt(2) / |forehead - chin|.  \throw InputError if the points coincide.
double scaleFactor(const Points& positions, const Landmarks& lms);

/// x_common = scale * R (x - centre). Maps a model into the common
/// normalized frame (the base's, unrotated).
struct Frame {
  double scale = 1;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Vec3 centre = Vec3::Zero();

  Vec3 toCommon(const Vec3& x) const { return scale * (R * (x - centre)); }
  /// A displacement in the common frame, back in this model's units and axes.
  Vec3 displacementFromCommon(const Vec3& d) const { return R.transpose() * d / scale; }
  Points toCommon(const Points& p) const;
};

/// Kabsch: the proper rotation R minimizing sum |R a_i - b_i|^2 over centred
/// pairs, from H = sum b_i a_i^T. The determinant is kept at +1, so a
/// mirrored set is not silently matched by a reflection.
Eigen::Matrix3d kabschRotation(const Eigen::Matrix3d& H);
/// The same for two point lists of equal length, each about its centroid.
Eigen::Matrix3d kabschRotation(const std::vector<Vec3>& a, const std::vector<Vec3>& b);

/// The base frame: scaled about the centroid of its landmarks, no rotation.
Frame baseFrame(const Points& base, const Landmarks& lms);

/// The target frame: its own scale, then the rotation that best aligns its
/// (scaled, centred) landmarks and scale points onto the base's (Kabsch).
Frame targetFrame(const Points& target, const Landmarks& tl, const Points& base,
                  const Landmarks& bl);

}  // namespace ft
