#include "facetransfer/normalize.h"
#include "test_support.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>

using namespace ft;

TEST(Normalize, ScaleFactorIsSqrt2OverScalePointDistance) {
  Landmarks l;
  Mesh m = test::slitFace(20, 24, &l);
  const double d = (m.positions[l.forehead] - m.positions[l.chin]).norm();
  EXPECT_NEAR(scaleFactor(m.positions, l), std::sqrt(2.0) / d, 1e-15);
  for (auto& p : m.positions) p *= 10;  // millimetres instead of centimetres
  EXPECT_NEAR(scaleFactor(m.positions, l), std::sqrt(2.0) / (10 * d), 1e-15);
  // After normalization the scale points are sqrt(2) apart.
  const Frame f = baseFrame(m.positions, l);
  EXPECT_NEAR((f.toCommon(m.positions[l.forehead]) - f.toCommon(m.positions[l.chin])).norm(), std::sqrt(2.0), 1e-12);
}

TEST(Normalize, TargetFrameUndoesASimilarityTransform) {
  Landmarks l;
  const Mesh base = test::slitFace(20, 24, &l);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Vec3(0.2, 1, 0.1).normalized())).toRotationMatrix();
  Points moved;
  for (const auto& p : base.positions) moved.push_back(25.0 * (R * p) + Vec3(40, -120, 15));
  const Frame bf = baseFrame(base.positions, l);
  const Frame tf = targetFrame(moved, l, base.positions, l);
  for (size_t i = 0; i < base.vertexCount(); i += 37)
    EXPECT_LT((tf.toCommon(moved[i]) - bf.toCommon(base.positions[i])).norm(), 1e-9) << i;
  // A unit displacement in the common frame comes back rotated and in the
  // target's units.
  const Vec3 d(0, 0.01, 0);
  EXPECT_LT((tf.displacementFromCommon(d) - 25.0 * (R * d) / bf.scale).norm(), 1e-9);
}
