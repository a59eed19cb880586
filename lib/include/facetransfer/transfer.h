// The setup for one base/target pair: everything expensive (frames, regions,
// correspondence, weights) is computed once, after which any number of poses
// or animation frames are carried over cheaply. The CLI, the app's timeline
// and the benchmark all use this object.
#pragma once
#include "facetransfer/landmarks.h"
#include "facetransfer/matching.h"
#include "facetransfer/mesh.h"
#include "facetransfer/normalize.h"
#include "facetransfer/progress.h"
#include "facetransfer/regions.h"
#include "facetransfer/registration.h"
#include <Eigen/Sparse>
#include <array>
#include <memory>
#include <string>

namespace ft {

class RigidFollow;
struct PieceSplit;
struct BaseModel;
struct Pose;

enum class Method {
  Vertex,   ///< METHOD.md §4, vertex-based transfer (the main method)
  Cluster,  ///< METHOD.md §3, weighted clusters
  Registration,  ///< issue 7: dense correspondence by non-rigid registration
};
const char* toString(Method m);
Method methodFromString(const std::string& s);

/// METHOD.md §3 weight w = b * exp(-a * (d / r)^p); r in normalized units.
struct ClusterParams {
  double radius = 0.35, a = 10, b = 0.75, p = 6;  // r: best of 0.15..1.0 on dev_remesh_id
};

struct Settings {
  Method method = Method::Registration;  // the most accurate (facetransfer_accuracy)
  ClusterParams cluster;
  MatchMode match = MatchMode::Surface;
  // Fast marching agrees with CGAL's exact regions on >99.5% of vertices and gives
  // the same E_rel on the ICT cases at ~1/1000 of the time (bench/).
  GeodesicAlgorithm geodesic = GeodesicAlgorithm::FastMarching;
  bool eyelidCorrection = true;
  int smoothDepth = 0;  ///< k-ring displacement smoothing, 0 = off (METHOD.md §4.4)
  RegistrationParams registration;
  /// Registration only: how displacements are sized (see shapeAwareMotion).
  MotionScale motionScale = MotionScale::Auto;
};

/// Weight of a target vertex at geodesic distance d from a landmark (§3).
double clusterWeight(double d, const ClusterParams& p);

class TransferSetup {
public:
  /// Builds the setup. Landmarks are validated first.
  /// \throw InputError for unusable landmarks or meshes; Cancelled on request.
  TransferSetup(const Mesh& base, const Landmarks& baseLandmarks, const Mesh& target,
                const Landmarks& targetLandmarks, const Settings& settings,
                const ProgressFn& progress = {});
  /// The same with the base's poses, which the registration method's eyelid
  /// step needs: it finds the pose that closes each eye (a blink) and sizes
  /// the lids' motion so that it closes the target's eye as far. Without
  /// them the registration moves the lids as the base's.
  TransferSetup(const BaseModel& base, const Landmarks& baseLandmarks, const Mesh& target,
                const Landmarks& targetLandmarks, const Settings& settings,
                const ProgressFn& progress = {});

  /// A base displacement field (base units) as a target one (target units).
  Points transferDisplacement(const Points& baseDisplacement) const;

  /// One animation frame, `targetNeutral` + sum_i weights[i] * transferred[i],
  /// with `transferred` = transferPoses(*this, base): the frame evaluateFrame
  /// gives, to rounding. With many poses active it is made the cheaper way:
  /// the base displacements (far fewer vertices than a dense target's) are
  /// summed first and the sum goes through the sparse map once. Vertices
  /// that follow the skull or jaw rigidly take the transferred poses' sum,
  /// as that part of the transfer is not linear. Weights past the last pose
  /// are ignored, as in evaluateFrame.
  /// \throw InputError when the sizes do not belong to this setup.
  void evaluateFrame(const Points& targetNeutral, const BaseModel& base, const std::vector<Points>& transferred,
                     const std::vector<double>& weights, Points& out) const;

  /// The sparse map from base to target displacements in the common frame:
  /// target_disp_common = M * base_disp_common (rows: target vertices).
  const Eigen::SparseMatrix<double, Eigen::RowMajor>& map() const { return map_; }

  const Frame& baseFrame() const { return baseFrame_; }
  const Frame& targetFrame() const { return targetFrame_; }
  const Regions& baseRegions() const { return baseRegions_; }
  const Regions& targetRegions() const { return targetRegions_; }
  /// Empty for the cluster method.
  const Correspondence& correspondence() const { return correspondence_; }
  /// The base fitted onto the target (common frame); empty unless registration.
  const Points& fittedBase() const { return fittedBase_; }
  const Settings& settings() const { return settings_; }
  /// Per-target-vertex eyelid magnitude factor (1 outside the lid regions).
  const std::vector<double>& eyelidFactor() const { return eyelidFactor_; }
  /// Registration's eyelid step: per eye (subject's right, left), the scale
  /// its lids' motion took so that a blink closes it (1: left as transferred).
  const std::array<double, 2>& lidScales() const { return lidScales_; }
  /// Things the user should check (degenerate faces skipped, ...).
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// What the setup did that the user may want to know (how extra pieces
  /// such as teeth and eyeballs are moved).
  const std::vector<std::string>& notes() const { return notes_; }

private:
  TransferSetup(const Mesh& base, const Landmarks& bl, const Mesh& target, const Landmarks& tl,
                const Settings& settings, const ProgressFn& progress, const std::vector<Pose>* basePoses);
  void buildVertexMap(const Triangulation& bt, const Triangulation& tt, const ProgressFn& pf);
  void buildClusterMap(const Triangulation& tt, const ProgressFn& pf);
  void buildRegistrationMap(const Triangulation& bt, const Triangulation& tt, const Points& targetPositions,
                            const ProgressFn& pf);
  /// Target vertices off the face the base covers (issue 6, pieces.h).
  void carryPieces(const PieceSplit& basePieces, const PieceSplit& targetPieces, const Triangulation& bt,
                   const Triangulation& tt, const std::vector<std::array<int, 3>>& targetFace,
                   const Points& targetPositions);
  /// The rotation taking the base's key points, stretched, onto the
  /// target's, turned by `share` of the rest of the way onto the fitted
  /// base's (common frame).
  Eigen::Matrix3d keyPointTurn(const Eigen::Matrix3d& stretch, double share) const;
  /// The base face's axes in the common frame, as columns: eye to eye (its
  /// right to its left), chin to forehead, out of the face.
  Eigen::Matrix3d faceAxes() const;
  void applySmoothing(const Triangulation& tt);
  /// Registration's eyelid step (eyelid_closure.cpp): scales eyelidFactor_
  /// so that the base's blink closes the target's eyes as far as the base's.
  void closeEyelids(const std::vector<Pose>& basePoses, const Points& basePositions, const Points& targetPositions);
  /// map_ from correspondence_, each row scaled by eyelidFactor_.
  void mapFromCorrespondence();

  Settings settings_;
  size_t baseCount_ = 0, targetCount_ = 0;
  Frame baseFrame_, targetFrame_;
  Points baseCommon_, targetCommon_;
  std::vector<int> baseSources_, targetSources_;
  std::vector<int> baseKeyPoints_, targetKeyPoints_;  ///< sources + forehead, chin
  Regions baseRegions_, targetRegions_;
  Correspondence correspondence_;
  std::vector<double> eyelidFactor_;
  /// Registration only: the stretch the motion takes over (common frame).
  Eigen::Matrix3d motionStretch_ = Eigen::Matrix3d::Identity();
  /// Registration only: per eye (right, left), its opening's middle, and
  /// the scale the eyelid step gave its lids' motion.
  std::array<LidMiddle, 2> baseLids_{}, targetLids_{};
  std::array<double, 2> lidScales_{{1.0, 1.0}};
  Eigen::SparseMatrix<double, Eigen::RowMajor> map_;
  Points fittedBase_;
  Eigen::Matrix3d baseToTarget_;  ///< common-frame displacement -> target units
  std::vector<std::string> warnings_, notes_;
  std::string targetName_;
  /// Registration only: skull and jaw motion for the pieces no base surface
  /// carries (teeth, eyeballs...): each target vertex's share of it, the
  /// rest being its map_ row (scaled by 1 - share).
  std::shared_ptr<const RigidFollow> rigid_;
  std::vector<double> rigidShare_;
  /// The vertices whose transfer is not linear in the base displacement
  /// (rigidShare_ > 0 with a rigid_ motion): evaluateFrame sums their poses.
  std::vector<int> nonlinear_;
};

}  // namespace ft
