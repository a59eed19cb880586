// OBJ sequence folders as input. Frames are ordered by their number, not by
// file name: unpadded exports (frame_9, frame_10) sort wrong as text.
#include "facetransfer/obj_sequence.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "parallel.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

namespace ft {
namespace {

namespace fs = std::filesystem;

struct Frame {
  long long number;
  int digits;
  std::string path;
};

// "<name>_<digits>" -> name and number; false for any other stem.
bool splitFrameStem(const std::string& stem, std::string& name, long long& number, int& digits) {
  const size_t us = stem.rfind('_');
  if (us == std::string::npos || us == 0 || us + 1 == stem.size()) return false;
  const std::string num = stem.substr(us + 1);
  if (num.size() > 18 || !std::all_of(num.begin(), num.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  name = stem.substr(0, us);
  number = std::stoll(num);
  digits = static_cast<int>(num.size());
  return true;
}

// The frame rate of a facetransfer-objseq/1 manifest, or 0 if `path` is not one.
double manifestFps(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return 0;
  std::ifstream in(path);
  try {
    const auto m = nlohmann::json::parse(in);
    if (m.value("format", "") != "facetransfer-objseq/1") return 0;
    const double fps = m.value("fps", 0.0);
    return fps > 0 ? fps : 0;
  } catch (const std::exception&) {
    return 0;  // some other JSON next to the frames: not ours to judge
  }
}

}  // namespace

ObjSequenceFolder scanObjSequence(const std::string& dir, const std::string& name) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir, fs::exists(dir, ec) ? "not a folder" : "folder not found");
  std::map<std::string, std::vector<Frame>> groups;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file(ec) || extensionOf(e.path().string()) != "obj") continue;
    std::string n;
    long long num = 0;
    int digits = 0;
    if (splitFrameStem(e.path().stem().string(), n, num, digits)) groups[n].push_back({num, digits, e.path().string()});
  }
  if (groups.empty()) throw InputError(dir, "no <name>_<frame>.obj files in the folder");

  std::string chosen = name;
  if (chosen.empty()) {
    if (groups.size() == 1) {
      chosen = groups.begin()->first;
    } else {
      // Several names: the one our own manifest describes, if only one has one.
      std::vector<std::string> withManifest;
      for (const auto& g : groups)
        if (manifestFps(fs::path(dir) / (g.first + ".json")) > 0) withManifest.push_back(g.first);
      if (withManifest.size() == 1) {
        chosen = withManifest.front();
      } else {
        std::string names;
        for (const auto& g : groups) names += (names.empty() ? "" : ", ") + g.first;
        throw InputError(dir, "holds several OBJ sequences (" + names + "): give the name of one");
      }
    }
  }
  const auto it = groups.find(chosen);
  if (it == groups.end()) throw InputError(dir, "has no frames named " + chosen + "_<frame>.obj");

  std::vector<Frame> frames = it->second;
  std::sort(frames.begin(), frames.end(), [](const Frame& a, const Frame& b) {
    return a.number != b.number ? a.number < b.number : a.path < b.path;  // a stable message for duplicates
  });
  ObjSequenceFolder f;
  f.dir = dir;
  f.name = chosen;
  f.padding = frames.front().digits;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0 && frames[i].number == frames[i - 1].number)
      throw InputError(dir, "frame " + std::to_string(frames[i].number) + " is there twice: " +
                                fs::path(frames[i - 1].path).filename().string() + " and " +
                                fs::path(frames[i].path).filename().string());
    if (frames[i].digits != f.padding) f.padding = 0;
    if (i > 0)
      for (long long g = frames[i - 1].number + 1; g < frames[i].number; ++g, ++f.missingCount)
        if (f.missing.size() < 100) f.missing.push_back(g);
    f.files.push_back(frames[i].path);
    f.frames.push_back(frames[i].number);
  }
  const fs::path manifest = fs::path(dir) / (chosen + ".json");
  f.manifestFps = manifestFps(manifest);
  if (f.manifestFps > 0) f.manifest = manifest.string();
  return f;
}

Sequence readObjSequence(const ObjSequenceFolder& folder, const Points& rest, double fps,
                         const ProgressFn& progress) {
  if (!(fps > 0)) throw InputError(folder.dir, "the frame rate must be positive");
  if (folder.files.empty()) throw InputError(folder.dir, "no frames");
  Sequence seq;
  seq.name = folder.name;
  seq.rest = rest;
  seq.positions.resize(folder.files.size());
  for (size_t k = 0; k < folder.files.size(); ++k)
    seq.times.push_back(static_cast<double>(folder.frames[k] - folder.frames.front()) / fps);
  // Frames are independent files: read a batch on every core, then report,
  // so a long sequence can be cancelled between batches.
  const size_t batch = 64;
  for (size_t b = 0; b < folder.files.size(); b += batch) {
    report(progress, "read OBJ sequence", b / double(folder.files.size()));
    const size_t e = std::min(folder.files.size(), b + batch);
    parallelFor(e - b, [&](size_t i) {
      const std::string& path = folder.files[b + i];
      Points p = readObjPositions(path);
      if (p.size() != rest.size())
        throw InputError(path, "has " + std::to_string(p.size()) + " vertices but the base has " +
                                   std::to_string(rest.size()) + ": frames must have the base's vertices, in its order");
      seq.positions[b + i] = std::move(p);
    }, 1);
  }
  report(progress, "read OBJ sequence", 1.0);
  return seq;
}

}  // namespace ft
