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

double Clip::easeInSeconds() const {
  const double len = std::max(0.0, end - start);
  return std::clamp(easeIn < 0 ? 0.25 * len : easeIn, 0.0, len);
}

double Clip::easeOutSeconds() const {
  const double len = std::max(0.0, end - start);
  return std::clamp(easeOut < 0 ? 0.25 * len : easeOut, 0.0, len - easeInSeconds());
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

std::vector<double> Timeline::weightsAt(double t, const std::vector<std::string>& poseNames) const {
  std::vector<double> w(poseNames.size(), 0.0);
  for (const auto& c : clips) {
    const double cw = c.weightAt(t);
    if (cw == 0) continue;
    for (size_t i = 0; i < poseNames.size(); ++i)
      if (poseNames[i] == c.pose) w[i] += cw;  // METHOD.md §5: overlapping poses add
  }
  return w;
}

std::vector<double> Timeline::keyTimes() const {
  std::vector<double> k;
  for (const auto& c : clips) {
    k.push_back(c.start);
    k.push_back(c.start + c.easeInSeconds());
    k.push_back(c.end - c.easeOutSeconds());
    k.push_back(c.end);
  }
  std::sort(k.begin(), k.end());
  k.erase(std::unique(k.begin(), k.end()), k.end());
  return k;
}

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
    j["clips"].push_back(e);
  }
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

void writeTimeline(const std::string& path, const Timeline& t) {
  const std::string text = timelineToJson(t);
  writeFileAtomic(path, [&](std::ostream& out) { out << text; });
}

}  // namespace ft
