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
  std::string units;                     ///< meta.json's "units" ("mm", "cm"), "" when unknown
  Points truth(const std::string& expression) const;
};

EvalCase loadEvalCase(const std::string& dir);

/// A ground-truth folder for a mesh already loaded (the app's target):
/// truth/<expr>.obj, an optional face_mask.txt (all vertices when absent)
/// and an optional neutral.obj, which must then be `neutral` itself.
EvalCase loadTruthFolder(const std::string& dir, const Points& neutral);

/// Scores predictions (one per expression of the case, target vertex order).
EvalResult evaluate(const EvalCase& c, const std::map<std::string, Points>& predictions);

/// Reads PRED_DIR/<expr>.obj for every expression of the case.
std::map<std::string, Points> readPredictions(const EvalCase& c, const std::string& predDir);

/// Reads PRED_DIR/<expr>.obj for every expression of the case and scores it.
EvalResult evaluateDir(const EvalCase& c, const std::string& predDir);

/// One expression's row; `maskErrors`, when given, receives the error of
/// every mask vertex (in vertex order). Throws on NaN/infinite predictions.
EvalRow scoreExpression(const EvalCase& c, const std::string& expression, const Points& truth, const Points& pred,
                        std::vector<double>* maskErrors = nullptr);

/// The 95th percentile with numpy's default (linear) interpolation; 0 when empty.
double percentile95(std::vector<double> v);

/// Per-vertex error of one prediction (0 outside the mask).
std::vector<double> vertexErrors(const EvalCase& c, const Points& truth, const Points& pred);

}  // namespace ft
