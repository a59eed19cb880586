// The TransferSetup: METHOD.md's steps for one base/target pair, in order
// (normalize -> regions -> match -> eyelid correction -> smoothing), folded
// into one sparse linear map from base to target displacements. Each pose or
// animation frame is then one sparse product.
#include "facetransfer/transfer.h"

#include "facetransfer/base_model.h"
#include "facetransfer/error.h"
#include "facetransfer/sequence.h"
#include "parallel.h"
#include "pieces.h"

#include <algorithm>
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

TransferSetup::TransferSetup(const Mesh& base, const Landmarks& bl, const Mesh& target, const Landmarks& tl,
                             const Settings& settings, const ProgressFn& progress)
    : TransferSetup(base, bl, target, tl, settings, progress, nullptr) {}

TransferSetup::TransferSetup(const BaseModel& base, const Landmarks& bl, const Mesh& target, const Landmarks& tl,
                             const Settings& settings, const ProgressFn& progress)
    : TransferSetup(base.neutral, bl, target, tl, settings, progress, &base.poses) {}

TransferSetup::TransferSetup(const Mesh& base, const Landmarks& bl, const Mesh& target, const Landmarks& tl,
                             const Settings& settings, const ProgressFn& progress,
                             const std::vector<Pose>* basePoses)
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
    case Method::Registration:
      buildRegistrationMap(bt, tt, target.positions, progress);
      if (settings.eyelidCorrection && basePoses) closeEyelids(*basePoses, base.positions, target.positions);
      break;
  }
  if (settings.smoothDepth > 0) applySmoothing(tt);
  if (rigid_)
    for (size_t v = 0; v < rigidShare_.size(); ++v)
      if (rigidShare_[v] > 0) nonlinear_.push_back(static_cast<int>(v));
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

void TransferSetup::evaluateFrame(const Points& targetNeutral, const BaseModel& base,
                                  const std::vector<Points>& transferred, const std::vector<double>& weights,
                                  Points& out) const {
  if (targetNeutral.size() != targetCount_ || base.neutral.vertexCount() != baseCount_ ||
      transferred.size() != base.poses.size())
    throw InputError("", "evaluateFrame: the target neutral, base or transferred poses are not this setup's (" +
                             std::to_string(targetNeutral.size()) + " target vertices for " +
                             std::to_string(targetCount_) + ", " + std::to_string(transferred.size()) +
                             " transferred poses for " + std::to_string(base.poses.size()) + ")");
  std::vector<size_t> active;
  for (size_t i = 0; i < base.poses.size() && i < weights.size(); ++i)
    if (weights[i] != 0) active.push_back(i);
  for (size_t i : active)
    if (base.poses[i].displacement.size() != baseCount_ || transferred[i].size() != targetCount_)
      throw InputError("", "evaluateFrame: pose " + base.poses[i].name + " has the wrong vertex count");
  // Bytes each way moves (both are memory-bound): adding the transferred
  // poses reads k target-sized fields; the other way reads k base-sized ones,
  // the map and the neutral. A map entry counts 16 bytes, not its 12, for
  // the gather it makes (on the 105k bench target, 3 poses active is where
  // the base sum starts to win, and this puts the switch there).
  const double k = static_cast<double>(active.size()), n = static_cast<double>(targetCount_);
  const double nb = static_cast<double>(baseCount_), nl = static_cast<double>(nonlinear_.size());
  const double direct = (k + 2) * n * 24;
  const double viaBase = (k + 1) * nb * 24 + static_cast<double>(map_.nonZeros()) * 16 + n * 52 + nl * k * 24;
  if (direct <= viaBase) {
    ft::evaluateFrame(targetNeutral, transferred, weights, out);
    return;
  }
  // METHOD.md §4: the transfer is linear (map_, then baseToTarget_), so the
  // transferred sum is the transfer of the base sum. Blocks of 512 base
  // vertices stay in L1 while every active pose is added to them.
  constexpr size_t kBlock = 512;
  Points sum(baseCount_);
  const size_t blocks = (baseCount_ + kBlock - 1) / kBlock;
  parallelFor(blocks, [&](size_t b) {
    // Flat doubles, so that the loop is one vectorized multiply-add per pose.
    const size_t lo = 3 * b * kBlock, hi = 3 * std::min(baseCount_, (b + 1) * kBlock);
    double* __restrict s = sum.data()->data();
    std::fill(s + lo, s + hi, 0.0);
    for (size_t i : active) {
      const double w = weights[i];
      const double* __restrict d = base.poses[i].displacement.data()->data();
      for (size_t j = lo; j < hi; ++j) s[j] += w * d[j];
    }
  }, 4);
  out.resize(targetCount_);
  constexpr size_t kRows = 4096;
  parallelFor((targetCount_ + kRows - 1) / kRows, [&](size_t c) {
    // Locals the stores to `out` cannot alias, so that the matrix and the
    // pointers stay in registers over the rows.
    const Eigen::Matrix3d B = baseToTarget_;
    const int* start = map_.outerIndexPtr();
    const int* col = map_.innerIndexPtr();
    const double* value = map_.valuePtr();
    const Vec3* s = sum.data();
    const Vec3* neutral = targetNeutral.data();
    Vec3* o = out.data();
    for (size_t v = c * kRows, end = std::min(targetCount_, v + kRows); v < end; ++v) {
      Vec3 d = Vec3::Zero();
      for (int k = start[v]; k < start[v + 1]; ++k) d += value[k] * s[static_cast<size_t>(col[k])];
      o[v] = neutral[v] + B * d;
    }
  }, 1);
  for (int vi : nonlinear_) {
    const auto v = static_cast<size_t>(vi);
    Vec3 p = targetNeutral[v];
    for (size_t i : active) p += weights[i] * transferred[i][v];
    out[v] = p;
  }
}

}  // namespace ft
