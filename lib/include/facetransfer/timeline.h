// METHOD.md §5: poses placed on a timeline as clips with a start and an end
// time. Overlapping clips add. A clip rises from 0 at its start to its weight
// over `easeIn`, holds, and falls back to 0 over `easeOut` before its end.
//
// An animation clip carries a whole base animation instead of one pose
// (issue 3): weight keys of several poses, read from its `offset` on, so it
// moves and trims like a pose clip while its keys stay data one can edit.
#pragma once
#include <string>
#include <vector>

namespace ft {

/// Weight keys of some poses: a base animation (a glTF weights animation, a
/// Live Link take, the frames of an OBJ sequence) as an animation clip holds it.
struct ClipKeys {
  std::vector<std::string> poses;            ///< the poses driven, one column each
  std::vector<double> times;                 ///< seconds from the animation's start, increasing
  std::vector<std::vector<double>> weights;  ///< [key][column]
  bool step = false;                         ///< each key holds until the next (else linear)

  double duration() const { return times.empty() ? 0.0 : times.back(); }
  /// Each column's weight at animation time s: linear between keys (or
  /// held with `step`), the first key before it, the last after it.
  std::vector<double> valuesAt(double s) const;
};

struct Clip {
  std::string pose;           ///< the pose; for an animation clip, the animation's name
  double start = 0, end = 1;  ///< seconds
  double weight = 1;          ///< for an animation clip, a gain on every key
  double easeIn = -1, easeOut = -1;  ///< seconds; < 0 means a quarter of a pose clip, none for an animation
  bool step = false;                 ///< jump to full weight (STEP keys in glTF)
  /// Animation clips only: the animation time at `start`. Trimming the
  /// front moves start and offset together, so the keys stay where they were.
  double offset = 0;
  ClipKeys keys;  ///< empty for a pose clip

  bool isAnimation() const { return !keys.times.empty(); }
  double easeInSeconds() const;
  double easeOutSeconds() const;
  /// The clip's weight at time t (0 outside [start, end]): for an animation
  /// clip, the envelope its keys are multiplied by.
  double weightAt(double t) const;
  /// Adds the clip's weight of each pose at t to w (w[i] is poseNames[i]).
  void addWeightsAt(double t, const std::vector<std::string>& poseNames, std::vector<double>& w) const;
  /// Where animation time s falls on the timeline: start + s - offset.
  double timeOfKey(double s) const { return start + s - offset; }
};

struct Timeline {
  double fps = 30;
  std::vector<Clip> clips;

  double duration() const;  ///< the latest clip end, 0 if empty
  /// Summed weight of every pose at t, in the order of `poseNames`.
  std::vector<double> weightsAt(double t, const std::vector<std::string>& poseNames) const;
  /// Key times where the curves bend (clip starts, ease ends, ends, and
  /// the keys of animation clips within them), sorted.
  std::vector<double> keyTimes() const;
};

/// An animation clip that plays `keys` whole from `start`, at weight 1.
Clip animationClip(const std::string& name, ClipKeys keys, double start);

/// Bounds that parseTimeline enforces: clip times in [0, kMaxTimelineSeconds],
/// |weight| <= kMaxClipWeight, and at most kMaxTimelineFrames frames (duration x fps).
/// Animation clips: key times and offset in [0, kMaxTimelineSeconds], key
/// weights within kMaxClipWeight, at most kMaxClipKeyValues keys x columns.
constexpr double kMaxTimelineSeconds = 86400, kMaxClipWeight = 100, kMaxTimelineFrames = 1e6;
constexpr double kMaxClipKeyValues = 2e7;

/// `facetransfer-timeline/1` JSON. \throw InputError with the file and problem.
Timeline readTimeline(const std::string& path);
Timeline parseTimeline(const std::string& text, const std::string& file);
std::string timelineToJson(const Timeline& t);
void writeTimeline(const std::string& path, const Timeline& t);

}  // namespace ft
