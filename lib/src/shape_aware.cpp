// Issue 7 step 3: how large the transferred motion is, along each axis.
#include "facetransfer/registration.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>

namespace ft {

namespace {

// The unit ratio a scale is closest to (in log terms), and how far off it is.
double nearestUnitRatio(double s) {
  static const double base[] = {1.0, 2.54, 1.0 / 2.54, 0.3048, 1.0 / 0.3048};
  double best = s, bestErr = INFINITY;
  for (double b : base)
    for (int k = -3; k <= 3; ++k) {
      const double u = b * std::pow(10.0, k);
      const double err = std::abs(std::log(s / u));
      if (err < bestErr) bestErr = err, best = u;
    }
  return bestErr < std::log(1.10) ? best : s;
}

}  // namespace

Eigen::Matrix3d shapeAwareMotion(const Eigen::Matrix3d& M, double deadZone, double fullAt) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv.minCoeff() > 0)) return M;
  // The face's size is its middle axis: a stretch along one axis (a longer
  // face) must not make the whole face count as a larger one. With the
  // geometric mean, 1.2x in y alone read as 1.06x everywhere plus a smaller
  // stretch, and a remeshed identity stretched so scored 0.097 for 0.069.
  const double scale = sv[1];
  const double unit = nearestUnitRatio(scale);
  Eigen::Vector3d kept;
  for (int k = 0; k < 3; ++k) {
    const double d = sv[k] / unit - 1;
    const double ramp = std::clamp((std::abs(d) - deadZone) / std::max(fullAt - deadZone, 1e-9), 0.0, 1.0);
    kept[k] = unit * (1 + d * ramp);
  }
  return svd.matrixU() * kept.asDiagonal() * svd.matrixV().transpose();
}

Eigen::Matrix3d snapStretchAxes(const Eigen::Matrix3d& S, const std::vector<Eigen::Matrix3d>& frames,
                                double minStretch, double maxAngleDeg) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (S + S.transpose()));
  const Eigen::Vector3d value = eig.eigenvalues();
  const Eigen::Matrix3d axis = eig.eigenvectors();
  const double mid = value[1];  // ascending: the middle axis is the face's size
  if (!(mid > 0)) return S;
  // The clearest stretch first: it is snapped as found, the next is snapped
  // and made orthogonal to it, the last completes the frame.
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(),
            [&](int i, int j) { return std::abs(value[i] / mid - 1) > std::abs(value[j] / mid - 1); });
  const double cosMax = std::cos(maxAngleDeg * M_PI / 180);
  std::vector<Vec3> kept;
  Eigen::Matrix3d out = Eigen::Matrix3d::Zero();
  for (int i : order) {
    Vec3 v = axis.col(i);
    if (kept.size() < 2 && std::abs(value[i] / mid - 1) > minStretch) {
      // The first frame with an axis within reach wins, its nearest axis.
      for (const Eigen::Matrix3d& F : frames) {
        double best = cosMax;
        int pick = -1;
        for (int k = 0; k < 3; ++k)
          if (std::abs(F.col(k).dot(v)) > best) best = std::abs(F.col(k).dot(v)), pick = k;
        if (pick >= 0) {
          v = F.col(pick);
          break;
        }
      }
    }
    for (const Vec3& u : kept) v -= v.dot(u) * u;
    v.normalize();
    kept.push_back(v);
    out += value[i] * v * v.transpose();
  }
  return out;
}

}  // namespace ft
