// The TransferSetup: METHOD.md's steps for one base/target pair, in order
// (normalize -> regions -> match -> eyelid correction -> smoothing), folded
// into one sparse linear map from base to target displacements. Each pose or
// animation frame is then one sparse product.
#include "facetransfer/transfer.h"

#include "facetransfer/error.h"
#include "parallel.h"
#include "pieces.h"

#include <cmath>

namespace ft {

const char* toString(Method m) {
  switch (m) {
    case Method::Vertex: return "vertex";
    case Method::Cluster: return "cluster";
    case Method::Registration: return "registration";
  }
  return "?";
}

Method methodFromString(const std::string& s) {
  if (s == "vertex") return Method::Vertex;
  if (s == "cluster") return Method::Cluster;
  if (s == "registration") return Method::Registration;
  throw InputError("", "unknown method '" + s + "' (use registration, vertex or cluster)");
}

namespace {

std::vector<int> sourcesOf(const Landmarks& l) { return {l.vertex.begin(), l.vertex.end()}; }

void noteDegenerate(std::vector<std::string>& warnings, const Mesh& m, const Triangulation& t) {
  if (t.skippedDegenerate)
    warnings.push_back(m.name + ": skipped " + std::to_string(t.skippedDegenerate) +
                       " degenerate (zero-area) triangle(s)");
}

}  // namespace

TransferSetup::TransferSetup(const Mesh& base, const Landmarks& bl, const Mesh& target,
                             const Landmarks& tl, const Settings& settings, const ProgressFn& progress)
    : settings_(settings), baseCount_(base.vertexCount()), targetCount_(target.vertexCount()),
      targetName_(target.name) {
  validateLandmarks(bl, base, base.name);
  validateLandmarks(tl, target, target.name);
  report(progress, "normalize", 0.0);
  baseFrame_ = ft::baseFrame(base.positions, bl);
  targetFrame_ = ft::targetFrame(target.positions, tl, base.positions, bl);
  baseCommon_ = baseFrame_.toCommon(base.positions);
  targetCommon_ = targetFrame_.toCommon(target.positions);
  baseSources_ = sourcesOf(bl);
  targetSources_ = sourcesOf(tl);
  baseKeyPoints_ = baseSources_;
  baseKeyPoints_.insert(baseKeyPoints_.end(), {bl.forehead, bl.chin});
  targetKeyPoints_ = targetSources_;
  targetKeyPoints_.insert(targetKeyPoints_.end(), {tl.forehead, tl.chin});
  // A base displacement enters the common frame scaled by the base's factor
  // and leaves it rotated and scaled into the target's own axes and units.
  baseToTarget_ = targetFrame_.R.transpose() * (baseFrame_.scale / targetFrame_.scale);

  const Triangulation bt = triangulate(base), tt = triangulate(target);
  noteDegenerate(warnings_, base, bt);
  noteDegenerate(warnings_, target, tt);
  switch (settings.method) {
    case Method::Vertex: buildVertexMap(bt, tt, progress); break;
    case Method::Cluster: buildClusterMap(tt, progress); break;
    case Method::Registration: buildRegistrationMap(bt, tt, target.positions, progress); break;
  }
  if (settings.smoothDepth > 0) applySmoothing(tt);
  report(progress, "setup", 1.0);
}

void TransferSetup::mapFromCorrespondence() {
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(targetCount_ * 3);
  for (size_t v = 0; v < targetCount_; ++v)
    for (int k = 0; k < 3; ++k) {
      const double keep = eyelidFactor_[v] * (v < rigidShare_.size() ? 1.0 - rigidShare_[v] : 1.0);
      if (correspondence_.weight[v][k] != 0 && keep != 0)
        trip.emplace_back(static_cast<int>(v), correspondence_.vertex[v][k], correspondence_.weight[v][k] * keep);
    }
  map_.resize(static_cast<Eigen::Index>(targetCount_), static_cast<Eigen::Index>(baseCount_));
  map_.setFromTriplets(trip.begin(), trip.end());
}

Points TransferSetup::transferDisplacement(const Points& baseDisplacement) const {
  if (baseDisplacement.size() != baseCount_)
    throw InputError("", "a pose has " + std::to_string(baseDisplacement.size()) +
                             " vertices, the base has " + std::to_string(baseCount_));
  Points out(targetCount_);
  parallelFor(targetCount_, [&](size_t v) {
    Vec3 d = Vec3::Zero();
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(map_, static_cast<Eigen::Index>(v)); it; ++it)
      d += it.value() * baseDisplacement[static_cast<size_t>(it.col())];
    out[v] = baseToTarget_ * d;
  }, 4096);
  if (rigid_) rigid_->apply(out);
  return out;
}

}  // namespace ft
