// E_rel, exactly as ../shared/data/ict/README.md defines it (and as
// shared/tools/eval_transfer.py computes it), so numbers can be cross-checked.
#include "facetransfer/eval.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace ft {

Points EvalCase::truth(const std::string& expression) const {
  Points t = readObjPositions(dir + "/truth/" + expression + ".obj");
  if (t.size() != neutral.size())
    throw InputError(dir + "/truth/" + expression + ".obj",
                     "has " + std::to_string(t.size()) + " vertices, the neutral has " + std::to_string(neutral.size()));
  return t;
}

EvalCase loadEvalCase(const std::string& dir) {
  namespace fs = std::filesystem;
  EvalCase c;
  c.dir = dir;
  c.neutral = readObjPositions(dir + "/neutral.obj");
  std::ifstream mf(dir + "/face_mask.txt");
  if (!mf) throw InputError(dir + "/face_mask.txt", "cannot open the face mask");
  for (int x; mf >> x;) c.mask.push_back(x ? 1 : 0);
  if (c.mask.size() != c.neutral.size())
    throw InputError(dir + "/face_mask.txt", "has " + std::to_string(c.mask.size()) +
                                                 " entries but neutral.obj has " + std::to_string(c.neutral.size()));
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir + "/truth", ec))
    if (e.path().extension() == ".obj") c.expressions.push_back(e.path().stem().string());
  if (c.expressions.empty()) throw InputError(dir + "/truth", "no truth/*.obj files");
  std::sort(c.expressions.begin(), c.expressions.end());
  return c;
}

std::vector<double> vertexErrors(const EvalCase& c, const Points& truth, const Points& pred) {
  std::vector<double> e(c.neutral.size(), 0.0);
  for (size_t i = 0; i < e.size(); ++i)
    if (c.mask[i]) e[i] = (pred[i] - truth[i]).norm();
  return e;
}

namespace {

double percentile95(std::vector<double> v) {
  if (v.empty()) return 0;
  // numpy's default (linear interpolation between closest ranks).
  std::sort(v.begin(), v.end());
  const double pos = 0.95 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

EvalResult evaluate(const EvalCase& c, const std::map<std::string, Points>& predictions) {
  EvalResult r;
  std::vector<double> all;
  double sumErr = 0, sumMot = 0, maxAll = 0;
  for (const auto& name : c.expressions) {
    auto it = predictions.find(name);
    if (it == predictions.end()) throw InputError(name, "no prediction for this expression");
    const Points& pred = it->second;
    if (pred.size() != c.neutral.size())
      throw InputError(name, "prediction has " + std::to_string(pred.size()) + " vertices, the target has " +
                                 std::to_string(c.neutral.size()));
    const Points truth = c.truth(name);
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

EvalResult evaluateDir(const EvalCase& c, const std::string& predDir) {
  std::map<std::string, Points> preds;
  for (const auto& name : c.expressions) {
    const std::string file = predDir + "/" + name + ".obj";
    preds[name] = readObjPositions(file);
    if (preds[name].size() != c.neutral.size())
      throw InputError(file, "has " + std::to_string(preds[name].size()) + " vertices, the target neutral has " +
                                 std::to_string(c.neutral.size()));
  }
  return evaluate(c, preds);
}

}  // namespace ft
