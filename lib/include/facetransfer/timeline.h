// METHOD.md §5: poses placed on a timeline as clips with a start and an end
// time. Overlapping clips add. A clip rises from 0 at its start to its weight
// over `easeIn`, holds, and falls back to 0 over `easeOut` before its end.
#pragma once
#include <string>
#include <vector>

namespace ft {

struct Clip {
  std::string pose;
  double start = 0, end = 1;  ///< seconds
  double weight = 1;
  double easeIn = -1, easeOut = -1;  ///< seconds; < 0 means a quarter of the clip
  bool step = false;                 ///< jump to full weight (STEP keys in glTF)

  double easeInSeconds() const;
  double easeOutSeconds() const;
  /// The clip's weight at time t (0 outside [start, end]).
  double weightAt(double t) const;
};

struct Timeline {
  double fps = 30;
  std::vector<Clip> clips;

  double duration() const;  ///< the latest clip end, 0 if empty
  /// Summed weight of every pose at t, in the order of `poseNames`.
  std::vector<double> weightsAt(double t, const std::vector<std::string>& poseNames) const;
  /// Key times where the curves bend (clip starts, ease ends, ends), sorted.
  std::vector<double> keyTimes() const;
};

/// Bounds that parseTimeline enforces: clip times in [0, kMaxTimelineSeconds],
/// |weight| <= kMaxClipWeight, and at most kMaxTimelineFrames frames (duration x fps).
constexpr double kMaxTimelineSeconds = 86400, kMaxClipWeight = 100, kMaxTimelineFrames = 1e6;

/// `facetransfer-timeline/1` JSON. \throw InputError with the file and problem.
Timeline readTimeline(const std::string& path);
Timeline parseTimeline(const std::string& text, const std::string& file);
std::string timelineToJson(const Timeline& t);
void writeTimeline(const std::string& path, const Timeline& t);

}  // namespace ft
