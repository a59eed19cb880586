#include "facetransfer/timeline.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "facetransfer/json_guard.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace ft {

std::vector<double> ClipKeys::valuesAt(double s) const {
  std::vector<double> v(poses.size(), 0.0);
  if (times.empty() || weights.size() != times.size()) return v;
  // As sequence.h's keyBlendAt: hold the ends, blend (or step) in between.
  const auto hi = std::upper_bound(times.begin(), times.end(), s);
  if (hi == times.begin() || hi == times.end()) {
    const auto& row = hi == times.begin() ? weights.front() : weights.back();
    for (size_t c = 0; c < v.size() && c < row.size(); ++c) v[c] = row[c];
    return v;
  }
  const size_t k1 = static_cast<size_t>(hi - times.begin()), k0 = k1 - 1;
  const double alpha = step ? 0.0 : (s - times[k0]) / (times[k1] - times[k0]);
  const size_t n = std::min({v.size(), weights[k0].size(), weights[k1].size()});
  for (size_t c = 0; c < n; ++c) v[c] = (1 - alpha) * weights[k0][c] + alpha * weights[k1][c];
  return v;
}

double Clip::easeInSeconds() const {
  const double len = std::max(0.0, end - start);
  // An animation has its own curves: no ramp unless one is asked for.
  const double automatic = isAnimation() ? 0.0 : 0.25 * len;
  return std::clamp(easeIn < 0 ? automatic : easeIn, 0.0, len);
}

double Clip::easeOutSeconds() const {
  const double len = std::max(0.0, end - start);
  const double automatic = isAnimation() ? 0.0 : 0.25 * len;
  return std::clamp(easeOut < 0 ? automatic : easeOut, 0.0, len - easeInSeconds());
}

double Clip::weightAt(double t) const {
  if (!(t >= start && t <= end) || end <= start) return 0.0;
  if (step) return weight;
  const double in = easeInSeconds(), out = easeOutSeconds();
  // Smoothstep ramps: a pose eases in and out instead of starting with a jolt.
  auto smooth = [](double x) { return x * x * (3 - 2 * x); };
  if (in > 0 && t < start + in) return weight * smooth((t - start) / in);
  if (out > 0 && t > end - out) return weight * smooth((end - t) / out);
  return weight;
}

double Timeline::duration() const {
  double d = 0;
  for (const auto& c : clips) d = std::max(d, c.end);
  return d;
}

void Clip::addWeightsAt(double t, const std::vector<std::string>& poseNames, std::vector<double>& w) const {
  const double envelope = weightAt(t);
  if (envelope == 0) return;
  if (!isAnimation()) {
    for (size_t i = 0; i < poseNames.size(); ++i)
      if (poseNames[i] == pose) w[i] += envelope;  // METHOD.md §5: overlapping poses add
    return;
  }
  const std::vector<double> v = keys.valuesAt(offset + (t - start));
  for (size_t c = 0; c < keys.poses.size(); ++c) {
    if (v[c] == 0) continue;
    for (size_t i = 0; i < poseNames.size(); ++i)
      if (poseNames[i] == keys.poses[c]) w[i] += envelope * v[c];
  }
}

std::vector<double> Timeline::weightsAt(double t, const std::vector<std::string>& poseNames) const {
  std::vector<double> w(poseNames.size(), 0.0);
  for (const auto& c : clips) c.addWeightsAt(t, poseNames, w);
  return w;
}

Clip animationClip(const std::string& name, ClipKeys keys, double start) {
  Clip c;
  c.pose = name;
  c.start = start;
  // A one-key animation still needs a clip one can see and grab.
  c.end = start + std::max(keys.duration(), 1.0 / 30);
  c.keys = std::move(keys);
  return c;
}

std::vector<double> Timeline::keyTimes() const {
  std::vector<double> k;
  for (const auto& c : clips) {
    k.push_back(c.start);
    k.push_back(c.start + c.easeInSeconds());
    k.push_back(c.end - c.easeOutSeconds());
    k.push_back(c.end);
    for (double s : c.keys.times)
      if (c.timeOfKey(s) > c.start && c.timeOfKey(s) < c.end) k.push_back(c.timeOfKey(s));
  }
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  return k;
}

namespace {

// An animation clip's "keys": {"poses": [...], "times": [...], "weights": [[...], ...], "step": false}.
ClipKeys parseClipKeys(const nlohmann::json& j, const std::string& file, const std::string& where) {
  using nlohmann::json;
  auto fail = [&](const std::string& problem) { throw InputError(file, where + ": keys: " + problem); };
  if (!j.is_object()) fail("must be an object");
  const auto poses = j.find("poses"), times = j.find("times"), weights = j.find("weights");
  if (poses == j.end() || !poses->is_array() || poses->empty()) fail("'poses' must be a list of pose names");
  if (times == j.end() || !times->is_array() || times->empty()) fail("'times' must be a list of seconds");
  if (weights == j.end() || !weights->is_array()) fail("'weights' must be a list of rows");
  if (static_cast<double>(times->size()) * static_cast<double>(poses->size()) > kMaxClipKeyValues)
    fail("more than " + std::to_string(static_cast<long>(kMaxClipKeyValues)) + " weights");
  if (weights->size() != times->size())
    fail(std::to_string(weights->size()) + " rows of weights for " + std::to_string(times->size()) + " times");
  ClipKeys k;
  for (const json& p : *poses) {
    if (!p.is_string()) fail("'poses' must be a list of pose names");
    k.poses.push_back(p.get<std::string>());
    if (std::find(k.poses.begin(), k.poses.end() - 1, k.poses.back()) != k.poses.end() - 1)
      fail("pose '" + k.poses.back() + "' is listed twice");
  }
  for (const json& t : *times) {
    if (!t.is_number()) fail("'times' must be a list of seconds");
    const double x = t.get<double>();
    if (!(x >= 0 && x <= kMaxTimelineSeconds)) fail("times must be within 0.." + std::to_string(static_cast<int>(kMaxTimelineSeconds)) + " seconds");
    if (!k.times.empty() && !(x > k.times.back())) fail("times must increase (key " + std::to_string(k.times.size() + 1) + ")");
    k.times.push_back(x);
  }
  for (const json& row : *weights) {
    const std::string key = "key " + std::to_string(k.weights.size() + 1);
    if (!row.is_array() || row.size() != k.poses.size())
      fail(key + " needs " + std::to_string(k.poses.size()) + " weights, one per pose");
    std::vector<double> r;
    r.reserve(row.size());
    for (const json& w : row) {
      if (!w.is_number() || !(std::abs(w.get<double>()) <= kMaxClipWeight)) fail(key + ": weights must be numbers within -100..100");
      r.push_back(w.get<double>());
    }
    k.weights.push_back(std::move(r));
  }
  k.step = j.value("step", false);
  return k;
}

}  // namespace

Timeline parseTimeline(const std::string& text, const std::string& file) {
  using nlohmann::json;
  checkJsonNesting(text, file);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(file, std::string("not valid JSON: ") + e.what());
  }
  // value() would throw a type_error of its own for a "format" that is no string.
  if (!j.is_object() || !j.contains("format") || j["format"] != "facetransfer-timeline/1")
    throw InputError(file, "format must be \"facetransfer-timeline/1\"");
  Timeline t;
  try {
    t.fps = j.value("fps", 30.0);
    if (!(t.fps > 0 && t.fps <= 1000)) throw InputError(file, "fps must be in (0, 1000]");
    if (j.contains("clips")) {
      if (!j["clips"].is_array()) throw InputError(file, "'clips' must be a list");
      size_t i = 0;
      for (const json& c : j["clips"]) {
        ++i;
        const std::string where = "clip " + std::to_string(i);
        if (!c.is_object() || !c.contains("pose") || !c["pose"].is_string())
          throw InputError(file, where + " needs a 'pose' name");
        Clip clip;
        clip.pose = c["pose"].get<std::string>();
        clip.start = c.value("start", 0.0);
        clip.end = c.value("end", clip.start + 1.0);
        clip.weight = c.value("weight", 1.0);
        clip.easeIn = c.value("ease_in", -1.0);
        clip.easeOut = c.value("ease_out", -1.0);
        clip.step = c.value("step", false);
        if (c.contains("keys")) {
          clip.keys = parseClipKeys(c["keys"], file, where + " (" + clip.pose + ")");
          clip.offset = c.value("offset", 0.0);
          if (!(clip.offset >= 0 && clip.offset <= kMaxTimelineSeconds))
            throw InputError(file, where + " (" + clip.pose + "): 'offset' must be within 0.." +
                                       std::to_string(static_cast<int>(kMaxTimelineSeconds)) + " seconds");
        }
        if (!std::isfinite(clip.start) || !std::isfinite(clip.end) || !(clip.end > clip.start))
          throw InputError(file, where + " (" + clip.pose + "): 'end' must be after 'start'");
        // Sampling goes from 0 to the last end at every frame, and glTF keys
        // cannot be negative: bound the times so a typo cannot ask for 1e300 frames.
        if (clip.start < 0 || clip.end > kMaxTimelineSeconds)
          throw InputError(file, where + " (" + clip.pose + "): times must be within 0.." +
                                     std::to_string(static_cast<int>(kMaxTimelineSeconds)) + " seconds");
        if (!(std::abs(clip.weight) <= kMaxClipWeight))
          throw InputError(file, where + " (" + clip.pose + "): weight must be within -100..100");
        if (clip.end * t.fps > kMaxTimelineFrames)
          throw InputError(file, where + " (" + clip.pose + "): the timeline would be longer than " +
                                     std::to_string(static_cast<long>(kMaxTimelineFrames)) + " frames");
        t.clips.push_back(clip);
      }
    }
  } catch (const json::exception& e) {
    throw InputError(file, std::string("wrong value type: ") + e.what());
  }
  return t;
}

Timeline readTimeline(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the timeline file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseTimeline(ss.str(), path);
}

std::string timelineToJson(const Timeline& t) {
  nlohmann::json j;
  j["format"] = "facetransfer-timeline/1";
  j["fps"] = t.fps;
  j["clips"] = nlohmann::json::array();
  for (const auto& c : t.clips) {
    nlohmann::json e{{"pose", c.pose}, {"start", c.start}, {"end", c.end}, {"weight", c.weight}};
    if (c.easeIn >= 0) e["ease_in"] = c.easeIn;
    if (c.easeOut >= 0) e["ease_out"] = c.easeOut;
    if (c.step) e["step"] = true;
    if (c.isAnimation()) {
      e["offset"] = c.offset;
      e["keys"] = {{"poses", c.keys.poses}, {"times", c.keys.times}, {"weights", c.keys.weights}, {"step", c.keys.step}};
    }
    j["clips"].push_back(e);
  }
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void writeTimeline(const std::string& path, const Timeline& t) {
  const std::string text = timelineToJson(t);
  writeFileAtomic(path, [&](std::ostream& out) { out << text; });
}

}  // namespace ft
