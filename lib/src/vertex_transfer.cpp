// METHOD.md §4: vertex-based transfer. Regions on both models (§4.1), vertex
// matching (§4.2), the displacement copy with eyelid correction (§4.3).
#include "facetransfer/error.h"
#include "facetransfer/transfer.h"

namespace ft {
namespace {

// §4.3 eye correction: a base blink moves the upper lid by about the base's
// lid gap; scaling the lid regions by gap_target / gap_base makes the same
// blink close the target's eye, neither short of it nor through it.
double lidRatio(const Points& base, const std::vector<int>& bs, const Points& target,
                const std::vector<int>& ts, int upper, int lower) {
  const double gb = (base[bs[upper]] - base[bs[lower]]).norm();
  const double gt = (target[ts[upper]] - target[ts[lower]]).norm();
  if (!(gb > 0) || !(gt > 0)) return 1.0;
  return gt / gb;
}

}  // namespace

void TransferSetup::buildVertexMap(const Triangulation& bt, const Triangulation& tt, const ProgressFn& pf) {
  report(pf, "base regions", 0.0);
  baseRegions_ = geodesicRegions(baseCommon_, bt.tris, baseSources_, settings_.geodesic);
  report(pf, "target regions", 0.3);
  targetRegions_ = geodesicRegions(targetCommon_, tt.tris, targetSources_, settings_.geodesic);
  report(pf, "matching", 0.6);
  correspondence_ = matchVertices(baseCommon_, bt.tris, baseRegions_, baseSources_, targetCommon_,
                                  targetRegions_, targetSources_, settings_.match);

  eyelidFactor_.assign(targetCount_, 1.0);
  if (settings_.eyelidCorrection) {
    const double right = lidRatio(baseCommon_, baseSources_, targetCommon_, targetSources_,
                                  lm::UpperRightEyelid, lm::LowerRightEyelid);
    const double left = lidRatio(baseCommon_, baseSources_, targetCommon_, targetSources_,
                                 lm::UpperLeftEyelid, lm::LowerLeftEyelid);
    for (size_t v = 0; v < targetCount_; ++v) {
      const int r = targetRegions_.label[v];
      if (r == lm::UpperRightEyelid || r == lm::LowerRightEyelid) eyelidFactor_[v] = right;
      if (r == lm::UpperLeftEyelid || r == lm::LowerLeftEyelid) eyelidFactor_[v] = left;
    }
  }

  mapFromCorrespondence();
  report(pf, "matching", 1.0);
}

}  // namespace ft
