// E_rel as ../shared/data/ict/README.md defines it: per expression
// sum ||pred - truth|| / sum ||truth - neutral|| over the face-mask vertices;
// "pooled" sums numerators and denominators over all expressions.
#pragma once
#include "facetransfer/mesh.h"
#include <map>
#include <string>
#include <vector>

namespace ft {

struct EvalRow {
  std::string expression;
  double eRel = 0, meanAbs = 0, p95Abs = 0, maxAbs = 0, sumErr = 0, sumMotion = 0;
};

struct EvalResult {
  std::vector<EvalRow> rows;
  EvalRow pooled;  ///< expression = "pooled"
};

/// An evaluation case: neutral.obj, face_mask.txt and truth/<expr>.obj.
struct EvalCase {
  std::string dir;
  Points neutral;
  std::vector<char> mask;
  std::vector<std::string> expressions;  ///< sorted names of truth/*.obj
  Points truth(const std::string& expression) const;
};

EvalCase loadEvalCase(const std::string& dir);

/// Scores predictions (one per expression of the case, target vertex order).
EvalResult evaluate(const EvalCase& c, const std::map<std::string, Points>& predictions);

/// Reads PRED_DIR/<expr>.obj for every expression of the case and scores it.
EvalResult evaluateDir(const EvalCase& c, const std::string& predDir);

/// Per-vertex error of one prediction (0 outside the mask).
std::vector<double> vertexErrors(const EvalCase& c, const Points& truth, const Points& pred);

}  // namespace ft
