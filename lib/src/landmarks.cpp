#include "facetransfer/landmarks.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "facetransfer/json_guard.h"

#include <nlohmann/json.hpp>

#include <climits>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace ft {

const std::array<const char*, kLandmarkCount> kLandmarkNames = {
    "outer_right_eyebrow", "inner_right_eyebrow", "outer_left_eyebrow", "inner_left_eyebrow",
    "upper_right_eyelid",  "lower_right_eyelid",  "upper_left_eyelid",  "lower_left_eyelid",
    "right_cheek",         "left_cheek",          "nose_tip",           "upper_lip",
    "lower_lip",           "chin"};

namespace {

using nlohmann::json;

int nearestVertex(const Mesh& mesh, const Vec3& p) {
  int best = -1;
  double bestD = INFINITY;
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const double d = (mesh.positions[i] - p).squaredNorm();
    if (d < bestD) bestD = d, best = static_cast<int>(i);
  }
  return best;
}

// get<int>() would wrap 4294967301 around to vertex 5, which looks valid.
bool toInt(const json& j, int& out) {
  if (j.is_number_unsigned()) {
    const auto u = j.get<uint64_t>();
    if (u > static_cast<uint64_t>(INT_MAX)) return false;
    out = static_cast<int>(u);
    return true;
  }
  if (j.is_number_integer()) {
    const auto v = j.get<int64_t>();
    if (v < INT_MIN || v > INT_MAX) return false;
    out = static_cast<int>(v);
    return true;
  }
  return false;
}

int readIndex(const json& j, const std::string& what, const Mesh& mesh, std::vector<std::string>& problems) {
  int v = -1;
  if (!toInt(j, v)) {
    problems.push_back(what + " vertex " + j.dump() + " is out of range (the mesh has " +
                       std::to_string(mesh.vertexCount()) + " vertices)");
    return -1;
  }
  return v;
}

// A point given either as a vertex index or as a position snapped to the
// nearest vertex. Problems are collected, not thrown, so the user sees all.
int readPoint(const json& j, const std::string& what, const Mesh& mesh,
              std::vector<std::string>& problems) {
  if (j.is_number_integer()) return readIndex(j, what, mesh, problems);
  if (j.is_object() && j.contains("vertex")) {
    if (!j["vertex"].is_number_integer()) {
      problems.push_back(what + ": 'vertex' must be an integer");
      return -1;
    }
    return readIndex(j["vertex"], what, mesh, problems);
  }
  const json* pos = nullptr;
  if (j.is_object() && j.contains("position")) pos = &j["position"];
  else if (j.is_array()) pos = &j;
  if (pos) {
    if (!pos->is_array() || pos->size() != 3 || !(*pos)[0].is_number() || !(*pos)[1].is_number() ||
        !(*pos)[2].is_number()) {
      problems.push_back(what + ": 'position' must be three numbers");
      return -1;
    }
    const Vec3 p((*pos)[0].get<double>(), (*pos)[1].get<double>(), (*pos)[2].get<double>());
    if (!p.allFinite()) {
      problems.push_back(what + ": position is NaN or infinite");
      return -1;
    }
    return nearestVertex(mesh, p);
  }
  problems.push_back(what + ": needs a 'vertex' index or a 'position'");
  return -1;
}

std::string joinProblems(const std::vector<std::string>& problems) {
  std::string s;
  for (size_t i = 0; i < problems.size(); ++i) s += (i ? "; " : "") + problems[i];
  return s;
}

}  // namespace

Landmarks parseLandmarks(const std::string& text, const std::string& file, const Mesh& mesh) {
  checkJsonNesting(text, file);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(file, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(file, "expected a JSON object");
  const auto f = j.find("format");
  const std::string format = f != j.end() && f->is_string() ? f->get<std::string>() : std::string();
  if (format != "facetransfer-landmarks/1")
    throw InputError(file, "format must be \"facetransfer-landmarks/1\" (found " +
                               (f == j.end() ? std::string("none") : f->dump()) + ")");
  Landmarks lms;
  lms.mesh = j.contains("mesh") && j["mesh"].is_string() ? j["mesh"].get<std::string>() : "";
  std::vector<std::string> problems;
  if (!j.contains("scale_points") || !j["scale_points"].is_object()) {
    problems.push_back("'scale_points' with 'forehead' and 'chin' is missing");
  } else {
    const json& sp = j["scale_points"];
    for (const char* key : {"forehead", "chin"}) {
      if (!sp.contains(key)) {
        problems.push_back(std::string("scale point '") + key + "' is missing");
        continue;
      }
      const int v = readPoint(sp[key], std::string("scale point ") + key, mesh, problems);
      (std::string(key) == "forehead" ? lms.forehead : lms.chin) = v;
    }
  }
  if (!j.contains("landmarks") || !j["landmarks"].is_array()) {
    problems.push_back("'landmarks' list is missing");
  } else {
    std::set<int> seen;
    for (const json& e : j["landmarks"]) {
      if (!e.is_object() || !e.contains("id") || !e["id"].is_number_integer()) {
        problems.push_back("a landmark without an integer 'id'");
        continue;
      }
      int id = 0;
      if (!toInt(e["id"], id) || id < 1 || id > kLandmarkCount) {
        problems.push_back("landmark id " + e["id"].dump() + " is not in 1..14");
        continue;
      }
      const std::string expected = kLandmarkNames[id - 1];
      if (e.contains("name") && (!e["name"].is_string() || e["name"].get<std::string>() != expected))
        problems.push_back("landmark " + std::to_string(id) + " must be named '" + expected + "'");
      if (!seen.insert(id).second) {
        problems.push_back("landmark " + std::to_string(id) + " (" + expected + ") is given twice");
        continue;
      }
      lms.vertex[id - 1] = readPoint(e, "landmark " + std::to_string(id) + " (" + expected + ")", mesh, problems);
    }
    for (int i = 0; i < kLandmarkCount; ++i)
      if (!seen.count(i + 1))
        problems.push_back("landmark " + std::to_string(i + 1) + " (" + kLandmarkNames[i] + ") is missing");
  }
  if (!problems.empty()) throw InputError(file, joinProblems(problems));
  validateLandmarks(lms, mesh, file);
  return lms;
}

Landmarks readLandmarks(const std::string& path, const Mesh& mesh) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the landmark file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseLandmarks(ss.str(), path, mesh);
}

void validateLandmarks(const Landmarks& lms, const Mesh& mesh, const std::string& file) {
  std::vector<std::string> problems;
  const int n = static_cast<int>(mesh.vertexCount());
  auto inRange = [&](int v, const std::string& what) {
    if (v < 0 || v >= n) {
      problems.push_back(what + " vertex " + std::to_string(v) + " is out of range (the mesh has " +
                         std::to_string(n) + " vertices)");
      return false;
    }
    return true;
  };
  // Both checked, so both are reported.
  const bool foreheadIn = inRange(lms.forehead, "scale point forehead");
  const bool chinIn = inRange(lms.chin, "scale point chin");
  bool allIn = foreheadIn && chinIn;
  for (int i = 0; i < kLandmarkCount; ++i)
    allIn &= inRange(lms.vertex[i], "landmark " + std::to_string(i + 1) + " (" + kLandmarkNames[i] + ")");
  if (allIn) {
    if ((mesh.positions[lms.forehead] - mesh.positions[lms.chin]).norm() <= 0)
      problems.push_back("the two scale points are at the same place");
    for (int i = 0; i < kLandmarkCount; ++i)
      for (int k = i + 1; k < kLandmarkCount; ++k)
        if (lms.vertex[i] == lms.vertex[k])
          problems.push_back("landmarks " + std::to_string(i + 1) + " (" + kLandmarkNames[i] + ") and " +
                             std::to_string(k + 1) + " (" + kLandmarkNames[k] +
                             ") are on the same vertex " + std::to_string(lms.vertex[i]));
    // The regions grow along the surface from the landmarks: all of them must
    // be on one connected piece, or some regions could never meet.
    const Triangulation t = triangulate(mesh);
    const auto comp = connectedComponents(vertexAdjacency(mesh.vertexCount(), t.tris));
    const int c0 = comp[lms.vertex[0]];
    for (int i = 1; i < kLandmarkCount; ++i)
      if (comp[lms.vertex[i]] != c0)
        problems.push_back("landmark " + std::to_string(i + 1) + " (" + kLandmarkNames[i] +
                           ") is on another connected piece of the mesh than landmark 1");
  }
  if (!problems.empty()) throw InputError(file, joinProblems(problems));
}

std::string landmarksToJson(const Landmarks& lms) {
  json j;
  j["format"] = "facetransfer-landmarks/1";
  j["mesh"] = lms.mesh;
  j["scale_points"] = {{"forehead", lms.forehead}, {"chin", lms.chin}};
  j["landmarks"] = json::array();
  for (int i = 0; i < kLandmarkCount; ++i)
    j["landmarks"].push_back({{"id", i + 1}, {"name", kLandmarkNames[i]}, {"vertex", lms.vertex[i]}});
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";  // a mesh name from a non-UTF-8 path
}

void writeLandmarks(const std::string& path, const Landmarks& lms) {
  const std::string text = landmarksToJson(lms);
  writeFileAtomic(path, [&](std::ostream& out) { out << text; });
}

}  // namespace ft
