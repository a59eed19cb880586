// The base model and what METHOD.md §2 extracts from it: a neutral mesh, its
// poses (one displacement field per blendshape at weight 1) and sequences.
#pragma once
#include "facetransfer/mesh.h"
#include "facetransfer/progress.h"
#include <string>
#include <vector>

namespace ft {

struct Pose {
  std::string name;
  Points displacement;  ///< expressed - neutral, per base vertex, base units
};

/// An animation of the base. Either weight-driven (one weight per pose per
/// key: the transfer is then exact per blendshape and only the curves move
/// over) or vertex-driven (all positions per key, first key = neutral).
struct Sequence {
  std::string name;
  std::vector<double> times;                ///< seconds, increasing
  std::vector<std::vector<double>> weights;  ///< [key][pose], if weight-driven
  std::vector<Points> positions;             ///< [key][vertex], if vertex-driven
  /// Vertex-driven only: the rest shape the keys move away from. Empty means
  /// key 0 (a glTF-style sequence); an OBJ sequence uses the base neutral, so
  /// that its first frame may already be an expression.
  Points rest;
  enum class Interpolation { Linear, Step, CubicSpline } interpolation = Interpolation::Linear;
  bool weightDriven() const { return !weights.empty(); }
};

struct BaseModel {
  Mesh neutral;
  std::vector<Pose> poses;
  std::vector<Sequence> sequences;

  int poseIndex(const std::string& name) const;  ///< -1 if absent
};

/// A neutral OBJ and a folder of same-topology OBJs, one pose per file
/// (pose name = file stem, sorted by name). Files load in parallel.
/// \throw InputError when a shape's vertex count differs from the neutral.
BaseModel loadBaseObjFolder(const std::string& neutral, const std::string& shapesDir,
                            const ProgressFn& progress = {});

/// Any base: a glTF/GLB with morph targets (and optional weight animations),
/// or a mesh plus a shapes folder. \throw InputError if it has no poses.
BaseModel loadBase(const std::string& path, const std::string& shapesDir = "",
                   const ProgressFn& progress = {});

}  // namespace ft
