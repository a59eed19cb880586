// E_rel, exactly as ../shared/data/ict/README.md defines it (and as
// shared/tools/eval_transfer.py computes it), so numbers can be cross-checked.
#include "facetransfer/eval.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace ft {

Points EvalCase::truth(const std::string& expression) const {
  Points t = readObjPositions(dir + "/truth/" + expression + ".obj");
  if (t.size() != neutral.size())
    throw InputError(dir + "/truth/" + expression + ".obj",
                     "has " + std::to_string(t.size()) + " vertices, the neutral has " + std::to_string(neutral.size()));
  return t;
}

namespace {

std::vector<std::string> truthNames(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir + "/truth", ec))
    if (e.path().extension() == ".obj") names.push_back(e.path().stem().string());
  if (names.empty()) throw InputError(dir + "/truth", "no truth/*.obj files");
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<char> readMask(const std::string& file, size_t vertexCount) {
  std::ifstream mf(file);
  if (!mf) throw InputError(file, "cannot open the face mask");
  std::vector<char> mask;
  for (int x; mf >> x;) mask.push_back(x ? 1 : 0);
  if (mask.size() != vertexCount)
    throw InputError(file, "has " + std::to_string(mask.size()) + " entries but neutral.obj has " +
                               std::to_string(vertexCount));
  return mask;
}

// Only for labels (a colour bar's "mm"): a broken meta.json must not stop an evaluation.
std::string readUnits(const std::string& dir) {
  std::ifstream in(dir + "/meta.json");
  if (!in) return {};
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object() || !j.contains("units") || !j["units"].is_string()) return {};
  return j["units"].get<std::string>();
}

}  // namespace

EvalCase loadEvalCase(const std::string& dir) {
  EvalCase c;
  c.dir = dir;
  c.neutral = readObjPositions(dir + "/neutral.obj");
  c.mask = readMask(dir + "/face_mask.txt", c.neutral.size());
  c.expressions = truthNames(dir);
  c.units = readUnits(dir);
  return c;
}

EvalCase loadTruthFolder(const std::string& dir, const Points& neutral) {
  namespace fs = std::filesystem;
  EvalCase c;
  c.dir = dir;
  c.neutral = neutral;
  std::error_code ec;
  if (fs::exists(dir + "/neutral.obj", ec)) {
    // Truth from another mesh with the same vertex count would give
    // plausible-looking nonsense, so the folder's own neutral must agree.
    const Points n = readObjPositions(dir + "/neutral.obj");
    if (n.size() != neutral.size())
      throw InputError(dir + "/neutral.obj", "has " + std::to_string(n.size()) + " vertices, the target has " +
                                                 std::to_string(neutral.size()));
    double worst = 0;
    for (size_t i = 0; i < n.size(); ++i) worst = std::max(worst, (n[i] - neutral[i]).norm());
    // OBJ files round coordinates; 1e-4 of the size passes 4-decimal files.
    if (worst > 1e-4 * std::max(boundingDiagonal(neutral), 1e-12))
      throw InputError(dir + "/neutral.obj", "is not the target's neutral (a vertex differs by " +
                                                 std::to_string(worst) + ")");
  }
  if (fs::exists(dir + "/face_mask.txt", ec)) c.mask = readMask(dir + "/face_mask.txt", neutral.size());
  else c.mask.assign(neutral.size(), 1);
  c.expressions = truthNames(dir);
  c.units = readUnits(dir);
  return c;
}

std::vector<double> vertexErrors(const EvalCase& c, const Points& truth, const Points& pred) {
  std::vector<double> e(c.neutral.size(), 0.0);
  for (size_t i = 0; i < e.size(); ++i)
    if (c.mask[i]) e[i] = (pred[i] - truth[i]).norm();
  return e;
}

double percentile95(std::vector<double> v) {
  if (v.empty()) return 0;
  // numpy's default (linear interpolation between closest ranks).
  std::sort(v.begin(), v.end());
  const double pos = 0.95 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

EvalRow scoreExpression(const EvalCase& c, const std::string& name, const Points& truth, const Points& pred,
                        std::vector<double>* maskErrors) {
  if (pred.size() != c.neutral.size())
    throw InputError(name, "prediction has " + std::to_string(pred.size()) + " vertices, the target has " +
                               std::to_string(c.neutral.size()));
  if (truth.size() != c.neutral.size())
    throw InputError(name, "truth has " + std::to_string(truth.size()) + " vertices, the target has " +
                               std::to_string(c.neutral.size()));
  EvalRow row;
  row.expression = name;
  std::vector<double> errs;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (!c.mask[i]) continue;
    if (!pred[i].allFinite()) throw InputError(name, "prediction has NaN or infinite coordinates");
    const double e = (pred[i] - truth[i]).norm();
    errs.push_back(e);
    row.sumErr += e;
    row.sumMotion += (truth[i] - c.neutral[i]).norm();
    row.maxAbs = std::max(row.maxAbs, e);
  }
  row.eRel = row.sumMotion > 0 ? row.sumErr / row.sumMotion : NAN;
  row.meanAbs = errs.empty() ? 0 : row.sumErr / static_cast<double>(errs.size());
  row.p95Abs = percentile95(errs);
  if (maskErrors) *maskErrors = std::move(errs);
  return row;
}

EvalResult evaluate(const EvalCase& c, const std::map<std::string, Points>& predictions) {
  EvalResult r;
  std::vector<double> all;
  double sumErr = 0, sumMot = 0, maxAll = 0;
  for (const auto& name : c.expressions) {
    auto it = predictions.find(name);
    if (it == predictions.end()) throw InputError(name, "no prediction for this expression");
    std::vector<double> errs;
    const EvalRow row = scoreExpression(c, name, c.truth(name), it->second, &errs);
    sumErr += row.sumErr;
    sumMot += row.sumMotion;
    maxAll = std::max(maxAll, row.maxAbs);
    all.insert(all.end(), errs.begin(), errs.end());
    r.rows.push_back(row);
  }
  r.pooled.expression = "pooled";
  r.pooled.sumErr = sumErr;
  r.pooled.sumMotion = sumMot;
  r.pooled.eRel = sumMot > 0 ? sumErr / sumMot : NAN;
  r.pooled.meanAbs = all.empty() ? 0 : sumErr / static_cast<double>(all.size());
  r.pooled.p95Abs = percentile95(all);
  r.pooled.maxAbs = maxAll;
  return r;
}

std::map<std::string, Points> readPredictions(const EvalCase& c, const std::string& predDir) {
  std::map<std::string, Points> preds;
  for (const auto& name : c.expressions) {
    const std::string file = predDir + "/" + name + ".obj";
    preds[name] = readObjPositions(file);
    if (preds[name].size() != c.neutral.size())
      throw InputError(file, "has " + std::to_string(preds[name].size()) + " vertices, the target neutral has " +
                                 std::to_string(c.neutral.size()));
  }
  return preds;
}

EvalResult evaluateDir(const EvalCase& c, const std::string& predDir) {
  return evaluate(c, readPredictions(c, predDir));
}

}  // namespace ft
