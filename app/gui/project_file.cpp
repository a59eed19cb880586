#include "project_file.h"

#include "facetransfer/error.h"
#include "facetransfer/json_guard.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace ftgui {

using nlohmann::json;

namespace {

std::string stringAt(const json& obj, const char* key, const std::string& where, const std::string& file) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return {};
  if (!it->is_string()) throw ft::InputError(file, where + "." + key + " must be a string");
  return it->get<std::string>();
}

double finiteAt(const json& obj, const char* key, double fallback, const std::string& file) {
  const auto it = obj.find(key);
  if (it == obj.end()) return fallback;
  if (!it->is_number() || !std::isfinite(it->get<double>()))
    throw ft::InputError(file, std::string("settings.") + key + " must be a finite number");
  return it->get<double>();
}

const json* objectAt(const json& j, const char* key, const std::string& file, bool required) {
  const auto it = j.find(key);
  if (it == j.end()) {
    if (required) throw ft::InputError(file, std::string("'") + key + "' is missing");
    return nullptr;
  }
  if (!it->is_object()) throw ft::InputError(file, std::string("'") + key + "' must be an object");
  return &*it;
}

ft::Settings parseSettings(const json& js, const std::string& file) {
  ft::Settings s;
  try {
    s.method = ft::methodFromString(js.value("method", std::string(ft::toString(s.method))));
    s.match = ft::matchModeFromString(js.value("match", std::string(ft::toString(s.match))));
    s.geodesic = ft::geodesicAlgorithmFromString(js.value("geodesic", std::string(ft::toString(s.geodesic))));
    s.eyelidCorrection = js.value("eyelid_correction", true);
  } catch (const ft::InputError& e) {
    throw ft::InputError(file, "settings: " + e.problem());
  } catch (const json::exception&) {
    throw ft::InputError(file, "settings: method, match and geodesic must be strings, eyelid_correction true or false");
  }
  s.cluster.radius = finiteAt(js, "radius", s.cluster.radius, file);
  s.cluster.a = finiteAt(js, "a", s.cluster.a, file);
  s.cluster.b = finiteAt(js, "b", s.cluster.b, file);
  s.cluster.p = finiteAt(js, "p", s.cluster.p, file);
  if (!(s.cluster.radius > 0)) throw ft::InputError(file, "settings.radius must be positive");
  // The same range as the CLI's --smooth-depth: each level is one more ring.
  const double depth = finiteAt(js, "smooth_depth", 0, file);
  if (!(depth >= 0 && depth <= 10) || depth != std::floor(depth))
    throw ft::InputError(file, "settings.smooth_depth must be a whole number in 0..10");
  s.smoothDepth = static_cast<int>(depth);
  return s;
}

}  // namespace

ProjectFile parseProjectFile(const std::string& text, const std::string& file) {
  const char* const kFormat = "facetransfer-project/1";
  ft::checkJsonNesting(text, file);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw ft::InputError(file, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
    throw ft::InputError(file, std::string("not a ") + kFormat + " file");
  ProjectFile p;
  const json& jb = *objectAt(j, "base", file, true);
  const json& jt = *objectAt(j, "target", file, true);
  p.baseMesh = stringAt(jb, "mesh", "base", file);
  p.baseShapes = stringAt(jb, "shapes", "base", file);
  p.targetMesh = stringAt(jt, "mesh", "target", file);
  p.targetTruth = stringAt(jt, "truth", "target", file);
  if (const json* l = objectAt(jb, "landmarks", file, false)) p.baseLandmarks = l->dump();
  if (const auto it = jb.find("animations"); it != jb.end()) {
    if (!it->is_array()) throw ft::InputError(file, "base.animations must be a list");
    for (const json& a : *it) {
      const std::string where = "base.animations[" + std::to_string(p.baseAnimations.size()) + "]";
      if (!a.is_object()) throw ft::InputError(file, where + " must be an object");
      AnimationSource s;
      for (const char* kind : {"livelink", "obj_sequence"})
        if (a.contains(kind)) {
          if (!s.kind.empty()) throw ft::InputError(file, where + " names both a Live Link take and an OBJ sequence");
          s.kind = kind;
          s.path = stringAt(a, kind, where, file);
        }
      if (s.kind.empty() || s.path.empty())
        throw ft::InputError(file, where + " needs \"livelink\": a CSV file or \"obj_sequence\": a folder");
      const auto fps = a.find("fps");
      if (fps != a.end()) {
        if (!fps->is_number() || !(fps->get<double>() >= 0 && fps->get<double>() <= 1000))
          throw ft::InputError(file, where + ".fps must be a number in 0..1000");
        s.fps = fps->get<double>();
      }
      p.baseAnimations.push_back(std::move(s));
    }
  }
  if (const json* l = objectAt(jt, "landmarks", file, false)) p.targetLandmarks = l->dump();
  if (const json* js = objectAt(j, "settings", file, false)) p.settings = parseSettings(*js, file);
  if (const json* jl = objectAt(j, "timeline", file, false)) p.timeline = ft::parseTimeline(jl->dump(), file);
  p.autosaveOf = stringAt(j, "autosave_of", "project", file);
  return p;
}

}  // namespace ftgui
