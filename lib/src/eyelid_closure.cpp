// Registration's eyelid step: METHOD.md §4.3's eye correction, made to close
// exactly and measured across the openings rather than between two landmarks.
//
// The registration carries each lid's motion over unchanged, so a target
// whose eyes are narrower than the base's gets a blink that pushes the upper
// lid through the lower one (the MediaPipe canonical face's lids are 0.65 of
// the base's gap in the common frame, and crossed by 1.8 mm), and a
// wider one a blink that stops short. §4.3 scales the lid regions by the
// ratio of the lid gaps; with lid landmarks a few mm off that ratio is off by
// as much, so here the gaps come from the openings' rims where a face has
// them, and the scale from what the transfer does: the base pose that closes
// an eye most (its blink) is transferred, and the lids' motion is sized so
// that it closes the target's gap by the share it closes the base's.
#include "facetransfer/base_model.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/transfer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ft {

std::array<LidMiddle, 2> lidsAcross(const Points& x, const std::array<OpeningRims, 3>& rims) {
  std::array<LidMiddle, 2> out{};
  for (size_t e = 0; e < 2; ++e) {
    const OpeningRims& r = rims[e + 1];
    if (r.upper.empty() || r.lower.empty()) continue;
    // Each rim where it crosses the plane halfway between the corners (the
    // two rim vertices farthest apart stand in for them), between its
    // nearest vertex on either side. The nearest vertex alone sits up to half
    // an edge off the middle, and a coarse opening's edges are long: at 2500
    // vertices that alone read as an eye 15% narrower or wider.
    std::vector<int> all = r.upper;
    all.insert(all.end(), r.lower.begin(), r.lower.end());
    Vec3 c0 = Vec3::Zero(), c1 = Vec3::Zero();
    double far = -1;
    for (size_t i = 0; i < all.size(); ++i)
      for (size_t j = i + 1; j < all.size(); ++j) {
        const Vec3 &p = x[static_cast<size_t>(all[i])], &q = x[static_cast<size_t>(all[j])];
        if ((p - q).squaredNorm() > far) far = (p - q).squaredNorm(), c0 = p, c1 = q;
      }
    const Vec3 mid = 0.5 * (c0 + c1), axis = (c1 - c0).normalized();
    auto crossing = [&](const std::vector<int>& rim) {
      int below = -1, above = -1;
      double db = -INFINITY, da = INFINITY;
      for (int v : rim) {
        const double d = (x[static_cast<size_t>(v)] - mid).dot(axis);
        if (d <= 0 && d > db) db = d, below = v;
        if (d > 0 && d < da) da = d, above = v;
      }
      if (below < 0) return RimPoint{above, above, 0};
      if (above < 0) return RimPoint{below, below, 0};
      return RimPoint{below, above, -db / (da - db)};
    };
    out[e] = {crossing(r.upper), crossing(r.lower), std::min(r.upper.size(), r.lower.size())};
  }
  return out;
}

namespace {

// How far an eye's gap (relative to the face, after the motion's stretch)
// may differ from the base's before its lids are resized, and where they
// are resized in full.
constexpr double kLidDeadZone = 0.2, kLidFullAt = 0.35;
// The fewest vertices on each rim for the rims to measure an eye. ICT's
// base has 20 per rim, dev_remesh_id and dev_moved (10k vertices) 6 or 7,
// dev_dense_id (26k) 11 or 12, where the gaps read 0.93 to 1.04 of the base's.
constexpr size_t kFewestRimVertices = 6;
// The rims measure an eye only where they correspond: the fit puts the
// base's rim points within this share of the target's gap of the target's
// (their mean). On ICT's targets, plain, stretched, remeshed, coarse or
// with 3 mm landmark noise, they are at most 0.14 apart; on the full ICT
// head, whose face runs on into the eye sockets, its rims are the
// sockets', 0.42 away, and read its eyes as 0.64 of the base's, so every
// blink was halved (eyeBlink_L E_rel 0.40 on the face).
constexpr double kRimsMeet = 0.25;

// 0 below a, 1 above b, smooth between.
double smoothstep(double a, double b, double t) {
  const double s = std::clamp((t - a) / (b - a), 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

Vec3 at(const Points& x, const RimPoint& p) {
  return (1 - p.t) * x[static_cast<size_t>(p.a)] + p.t * x[static_cast<size_t>(p.b)];
}

// How much a displacement field closes the gap from `lower` to `upper`
// (positive: they come together), along the gap's direction.
double closing(const Points& x, const Points& d, const RimPoint& upper, const RimPoint& lower) {
  const Vec3 gap = at(x, upper) - at(x, lower);
  const double len = gap.norm();
  if (!(len > 0)) return 0;
  return -(at(d, upper) - at(d, lower)).dot(gap / len);
}

}  // namespace

void TransferSetup::closeEyelids(const std::vector<Pose>& poses, const Points& basePositions,
                                 const Points& targetPositions) {
  // Whether the fit puts the base's rim points on the target's (kRimsMeet);
  // only the registration sets the rims, and its fit with them.
  const auto rimsMeet = [&](const LidMiddle& b, const LidMiddle& t) {
    if (fittedBase_.size() != baseCount_) return false;
    const double gap = (at(targetCommon_, t.upper) - at(targetCommon_, t.lower)).norm();
    const double apart = 0.5 * ((at(fittedBase_, b.upper) - at(targetCommon_, t.upper)).norm() +
                                (at(fittedBase_, b.lower) - at(targetCommon_, t.lower)).norm());
    return gap > 0 && apart <= kRimsMeet * gap;
  };
  const char* eyeName[2] = {"right", "left"};
  const int landmarks[2][2] = {{lm::UpperRightEyelid, lm::LowerRightEyelid}, {lm::UpperLeftEyelid, lm::LowerLeftEyelid}};
  bool changed = false;
  for (size_t e = 0; e < 2; ++e) {
    // Across the openings' rims where both faces have the opening, or else
    // between the lid landmarks on both. (On ICT's faces the rims are the
    // lids' inner edges, 1.4 cm apart, which a blink closes by a third; the
    // landmarks sit on the lid margins, 1.0 cm apart, closed by 94%.)
    // A rim of a few vertices says too little about the opening's shape:
    // crossing it between two vertices 4 mm apart cuts off its curve, and at
    // 2500 vertices (2 to 5 per rim) ICT's eyes read as 0.65 to 1.26 of the
    // base's. Such an eye's lids keep the base's motion.
    const bool bothOpen = baseLids_[e].fewest > 0 && targetLids_[e].fewest > 0;
    if (bothOpen && targetLids_[e].fewest < kFewestRimVertices) continue;
    const bool rims = bothOpen && rimsMeet(baseLids_[e], targetLids_[e]);
    const auto key = [](const std::vector<int>& keys, int l) {
      const int v = keys[static_cast<size_t>(l)];
      return RimPoint{v, v, 0};
    };
    const RimPoint ub = rims ? baseLids_[e].upper : key(baseKeyPoints_, landmarks[e][0]);
    const RimPoint lb = rims ? baseLids_[e].lower : key(baseKeyPoints_, landmarks[e][1]);
    const RimPoint ut = rims ? targetLids_[e].upper : key(targetKeyPoints_, landmarks[e][0]);
    const RimPoint lt = rims ? targetLids_[e].lower : key(targetKeyPoints_, landmarks[e][1]);
    // How the target's eye differs from the base's, beyond the stretch the
    // motion already follows.
    const double shapeRatio =
        (at(targetCommon_, ut) - at(targetCommon_, lt)).norm() / (motionStretch_ * (at(baseCommon_, ub) - at(baseCommon_, lb))).norm();
    const double baseGap = (at(basePositions, ub) - at(basePositions, lb)).norm();
    const double targetGap = (at(targetPositions, ut) - at(targetPositions, lt)).norm();
    if (!(baseGap > 0) || !(targetGap > 0)) continue;
    // The base's blink for this eye: the pose that closes it most. A base
    // without one (it closes no eye by a quarter) leaves the lids alone.
    int blink = -1;
    double share = 0.25;
    for (size_t k = 0; k < poses.size(); ++k) {
      if (poses[k].displacement.size() != basePositions.size()) continue;
      const double s = closing(basePositions, poses[k].displacement, ub, lb) / baseGap;
      if (s > share) share = s, blink = static_cast<int>(k);
    }
    if (blink < 0) continue;
    // Only an eye that clearly differs from the base's is resized, as only
    // a clear stretch is carried over (shapeAwareMotion). ICT's identities,
    // whose gaps are 0.93 to 1.04 of the base's, keep the base's lid motion
    // in their ground truth, while the blink's closing share at their rims
    // strays by up to 13% with the correspondence, not the face. Resized in
    // full beyond 35%, from nothing at 20%.
    const double clear =
        std::clamp((std::abs(shapeRatio - 1) - kLidDeadZone) / (kLidFullAt - kLidDeadZone), 0.0, 1.0);
    if (clear == 0) continue;
    const Points moved = transferDisplacement(poses[static_cast<size_t>(blink)].displacement);
    const double closes = closing(targetPositions, moved, ut, lt);
    const double wanted = share * targetGap;
    if (!(closes > 0.25 * wanted)) {
      warnings_.push_back("the " + std::string(eyeName[e]) + " eye: " + poses[static_cast<size_t>(blink)].name +
                          " barely closes it on the target, so its lids were left as transferred (check the lid "
                          "landmarks)");
      continue;
    }
    // Lid landmarks are a weak measure of a closed-over eye: each 3 mm off
    // reads its gap 0.6 to 1.4 times the truth. Such an eye is only
    // narrowed, so that a blink does not push one lid through the other;
    // one that reads wider keeps the base's lid motion. Widened in full, a
    // closed-over dev_moved with 3 mm landmark noise blinked at E_rel 0.49
    // (its left eye read 1.39 of the base's and was scaled by 1.45).
    if (!rims && wanted > closes) continue;
    // Beyond a factor of two the measurement, not the face, is the likelier
    // culprit: capped there.
    const double scale = 1 + clear * (std::clamp(wanted / closes, 0.5, 2.0) - 1);
    // The lids are where the blink moves the skin: full scale where it moves
    // a quarter of the lid's motion or more, none below a twentieth.
    const double lidMotion = std::max(at(moved, ut).norm(), at(moved, lt).norm());
    for (size_t v = 0; v < targetCount_; ++v)
      eyelidFactor_[v] *= 1 + smoothstep(0.05, 0.25, moved[v].norm() / lidMotion) * (scale - 1);
    lidScales_[e] = scale;
    changed = true;
    char line[400];
    std::snprintf(line, sizeof line,
                  "the %s eye: %s closes %.0f%% of the base's lid gap and would close %.0f%% of the target's, "
                  "whose gap is %.2f of the base's (%s); its lid motion is scaled by %.2f",
                  eyeName[e], poses[static_cast<size_t>(blink)].name.c_str(), 100 * share, 100 * closes / targetGap,
                  shapeRatio, rims ? "across the openings" : "between the lid landmarks", scale);
    notes_.push_back(line);
  }
  if (changed) mapFromCorrespondence();
}

}  // namespace ft
