#include "facetransfer/normalize.h"

#include "facetransfer/error.h"

#include <Eigen/SVD>
#include <cmath>

namespace ft {
namespace {

// The 14 landmarks and 2 scale points: all the correspondence the user gave.
std::vector<Vec3> keyPoints(const Points& p, const Landmarks& l) {
  std::vector<Vec3> k;
  for (int v : l.vertex) k.push_back(p[v]);
  k.push_back(p[l.forehead]);
  k.push_back(p[l.chin]);
  return k;
}

Vec3 centroid(const std::vector<Vec3>& pts) {
  Vec3 c = Vec3::Zero();
  for (const auto& x : pts) c += x;
  return c / static_cast<double>(pts.size());
}

}  // namespace

double scaleFactor(const Points& positions, const Landmarks& lms) {
  const double d = (positions.at(lms.forehead) - positions.at(lms.chin)).norm();
  if (!(d > 0) || !std::isfinite(d))
    throw InputError("", "the forehead and chin scale points coincide: cannot normalize the scale");
  return std::sqrt(2.0) / d;  // METHOD.md §1.1: the face fits about a unit box
}

Points Frame::toCommon(const Points& p) const {
  Points out(p.size());
  for (size_t i = 0; i < p.size(); ++i) out[i] = toCommon(p[i]);
  return out;
}

Eigen::Matrix3d kabschRotation(const Eigen::Matrix3d& H) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
  fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * fix * svd.matrixV().transpose();
}

Eigen::Matrix3d kabschRotation(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  const Vec3 ca = centroid(a), cb = centroid(b);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) H += (b[i] - cb) * (a[i] - ca).transpose();
  return kabschRotation(H);
}

Frame baseFrame(const Points& base, const Landmarks& lms) {
  Frame f;
  f.scale = scaleFactor(base, lms);
  f.centre = centroid(keyPoints(base, lms));
  return f;
}

Frame targetFrame(const Points& target, const Landmarks& tl, const Points& base, const Landmarks& bl) {
  const Frame bf = baseFrame(base, bl);
  Frame f;
  f.scale = scaleFactor(target, tl);
  const auto tk = keyPoints(target, tl), bk = keyPoints(base, bl);
  f.centre = centroid(tk);
  f.R = kabschRotation(tk, bk);  // scaling either set turns nothing
  {
    double num = 0, den = 0;
    for (size_t i = 0; i < tk.size(); ++i) {
      const Vec3 a = f.R * (f.scale * (tk[i] - f.centre)), b = bf.scale * (bk[i] - bf.centre);
      num += a.dot(b);
      den += a.squaredNorm();
    }
    f.scale *= num / den;
  }
  return f;
}

}  // namespace ft
