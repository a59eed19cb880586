// A nanoflann kd-tree over a subset of 3D points (internal).
#pragma once
#include "facetransfer/mesh.h"

#include <nanoflann.hpp>
#include <cstdint>
#include <memory>

namespace ft {

// nanoflann's view of a vector of fixed-size Eigen points.
template <class Vec>
struct KdCloud {
  std::vector<Vec> pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

class PointTree {
public:
  /// Indexes the given points (copied), remembering each one's id.
  PointTree(Points pts, std::vector<int> ids) : cloud_{std::move(pts)}, ids_(std::move(ids)) {
    if (!cloud_.pts.empty())
      tree_ = std::make_unique<Tree>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  PointTree(const PointTree&) = delete;  // the tree keeps a reference to cloud_
  PointTree& operator=(const PointTree&) = delete;
  bool empty() const { return cloud_.pts.empty(); }

  /// Up to k nearest: ids and squared distances, nearest first.
  size_t nearest(const Vec3& q, size_t k, int* ids, double* d2) const {
    if (!tree_) return 0;
    // No heap allocation for the usual few neighbours: matching asks once
    // per target vertex, a million times on a big mesh.
    uint32_t small[16];
    std::vector<uint32_t> large(k > 16 ? k : 0);
    uint32_t* idx = k > 16 ? large.data() : small;
    const size_t found = tree_->knnSearch(q.data(), k, idx, d2);
    for (size_t i = 0; i < found; ++i) ids[i] = ids_[idx[i]];
    return found;
  }
  /// As nearest, over the points whose id `keep(id)` accepts: the same as
  /// a tree built on those points alone (up to the order of equal distances),
  /// so one tree serves queries that each leave out a different subset.
  template <class Keep>
  size_t nearestWhere(const Vec3& q, size_t k, int* ids, double* d2, Keep keep) const {
    if (!tree_ || k == 0) return 0;
    uint32_t small[16];
    std::vector<uint32_t> large(k > 16 ? k : 0);
    uint32_t* idx = k > 16 ? large.data() : small;
    nanoflann::KNNResultSet<double, uint32_t> inner(k);
    inner.init(idx, d2);
    Filtered<Keep> result{inner, ids_, keep};
    tree_->findNeighbors(result, q.data(), nanoflann::SearchParams());
    const size_t found = inner.size();
    for (size_t i = 0; i < found; ++i) ids[i] = ids_[idx[i]];
    return found;
  }
  int nearest(const Vec3& q) const {
    int id = -1;
    double d2;
    nearest(q, 1, &id, &d2);
    return id;
  }

private:
  // nanoflann's k-nearest result set, passed only the points to keep.
  template <class Keep>
  struct Filtered {
    nanoflann::KNNResultSet<double, uint32_t>& inner;
    const std::vector<int>& ids;
    Keep& keep;
    double worstDist() const { return inner.worstDist(); }
    bool full() const { return inner.full(); }
    size_t size() const { return inner.size(); }
    bool addPoint(double dist, uint32_t index) { return !keep(ids[index]) || inner.addPoint(dist, index); }
  };
  using Cloud = KdCloud<Vec3>;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3>;
  Cloud cloud_;
  std::vector<int> ids_;
  std::unique_ptr<Tree> tree_;
};

/// A kd-tree over points with normals, searched by
/// |p - q|^2 + w^2 |n - m|^2: the nearest point that also faces the same way.
class OrientedPointTree {
public:
  OrientedPointTree(const Points& pts, const Points& normals, const std::vector<int>& ids, double w)
      : w_(w), ids_(ids) {
    cloud_.pts.reserve(ids.size());
    for (int id : ids) {
      Vec6 x;
      x << pts[static_cast<size_t>(id)], w * normals[static_cast<size_t>(id)];
      cloud_.pts.push_back(x);
    }
    if (!cloud_.pts.empty())
      tree_ = std::make_unique<Tree>(6, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
  OrientedPointTree(const OrientedPointTree&) = delete;  // the tree keeps a reference to cloud_
  OrientedPointTree& operator=(const OrientedPointTree&) = delete;

  /// The nearest point's id, or -1 when the tree is empty.
  int nearest(const Vec3& p, const Vec3& n) const {
    if (!tree_) return -1;
    Vec6 q;
    q << p, w_ * n;
    uint32_t idx = 0;
    double d2 = 0;
    return tree_->knnSearch(q.data(), 1, &idx, &d2) == 1 ? ids_[idx] : -1;
  }

private:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Cloud = KdCloud<Vec6>;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 6>;
  double w_;
  std::vector<int> ids_;
  Cloud cloud_;
  std::unique_ptr<Tree> tree_;
};

/// Closest point on triangle abc to p, as barycentric weights (Ericson,
/// Real-Time Collision Detection §5.1.5).
std::array<double, 3> closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace ft
