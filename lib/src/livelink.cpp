// Live Link Face CSV and ARKit channel names. The CSV is read strictly: a
// capture that silently loses a column or a row would still play, but wrong.
#include "facetransfer/livelink.h"

#include "facetransfer/error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ft {

const std::array<const char*, 52> kArkitShapeNames = {
    "EyeBlinkLeft",     "EyeLookDownLeft",   "EyeLookInLeft",     "EyeLookOutLeft",   "EyeLookUpLeft",
    "EyeSquintLeft",    "EyeWideLeft",       "EyeBlinkRight",     "EyeLookDownRight", "EyeLookInRight",
    "EyeLookOutRight",  "EyeLookUpRight",    "EyeSquintRight",    "EyeWideRight",     "JawForward",
    "JawRight",         "JawLeft",           "JawOpen",           "MouthClose",       "MouthFunnel",
    "MouthPucker",      "MouthRight",        "MouthLeft",         "MouthSmileLeft",   "MouthSmileRight",
    "MouthFrownLeft",   "MouthFrownRight",   "MouthDimpleLeft",   "MouthDimpleRight", "MouthStretchLeft",
    "MouthStretchRight", "MouthRollLower",   "MouthRollUpper",    "MouthShrugLower",  "MouthShrugUpper",
    "MouthPressLeft",   "MouthPressRight",   "MouthLowerDownLeft", "MouthLowerDownRight", "MouthUpperUpLeft",
    "MouthUpperUpRight", "BrowDownLeft",     "BrowDownRight",     "BrowInnerUp",      "BrowOuterUpLeft",
    "BrowOuterUpRight", "CheekPuff",         "CheekSquintLeft",   "CheekSquintRight", "NoseSneerLeft",
    "NoseSneerRight",   "TongueOut"};

const std::array<const char*, 9> kLiveLinkRotationNames = {"HeadYaw",      "HeadPitch",     "HeadRoll",
                                                          "LeftEyeYaw",   "LeftEyePitch",  "LeftEyeRoll",
                                                          "RightEyeYaw",  "RightEyePitch", "RightEyeRoll"};

namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string lowerFirst(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  std::string t = s.substr(b, e - b);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
  return t;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Stem and side ('L', 'R' or 0) of a shape name.
void splitSide(const std::string& name, std::string& stem, char& side) {
  struct Suffix {
    const char* text;
    char side;
  };
  // Longest first, so "_Left" is not read as "Left" with a stray underscore.
  static const Suffix suffixes[] = {{"_Left", 'L'}, {"_Right", 'R'}, {"_left", 'L'}, {"_right", 'R'},
                                    {".Left", 'L'}, {".Right", 'R'}, {"Left", 'L'},  {"Right", 'R'},
                                    {"_L", 'L'},    {"_R", 'R'},     {"_l", 'L'},    {"_r", 'R'},
                                    {".L", 'L'},    {".R", 'R'},     {".l", 'L'},    {".r", 'R'}};
  for (const auto& s : suffixes)
    if (endsWith(name, s.text)) {
      stem = name.substr(0, name.size() - std::char_traits<char>::length(s.text));
      side = s.side;
      return;
    }
  stem = name;
  side = 0;
}

std::string key(const std::string& name) { return lower(normalizeShapeName(name)); }

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::string normalizeShapeName(const std::string& name) {
  std::string stem;
  char side = 0;
  splitSide(trim(name), stem, side);
  stem = lowerFirst(stem);
  return side ? stem + "_" + side : stem;
}

size_t ChannelMapping::mappedCount() const {
  size_t n = 0;
  for (const auto& p : poses) n += !p.empty();
  return n;
}

ShapeMap readShapeMap(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "file not found");
  std::ifstream in(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object())
    throw InputError(path, "a channel map is a JSON object {\"CSVName\": \"poseName\", ...}");
  ShapeMap m;
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::vector<std::string> poses;
    auto bad = [&] {
      throw InputError(path, "entry '" + it.key() + "': want a pose name, a list of them, or \"\" to ignore");
    };
    if (it->is_string()) {
      if (!it->get<std::string>().empty()) poses.push_back(it->get<std::string>());
    } else if (it->is_array()) {
      for (const auto& p : *it) {
        if (!p.is_string() || p.get<std::string>().empty()) bad();
        poses.push_back(p.get<std::string>());
      }
    } else {
      bad();
    }
    m[it.key()] = poses;
  }
  return m;
}

ChannelMapping mapChannels(const std::vector<std::string>& channels, const std::vector<std::string>& poseNames,
                           const ShapeMap& map, const std::string& mapFile) {
  ChannelMapping out;
  out.channels = channels;
  out.poses.assign(channels.size(), {});
  std::vector<char> decided(channels.size(), 0);

  auto posesWhere = [&](auto&& pred) {
    std::vector<int> found;
    for (size_t i = 0; i < poseNames.size(); ++i)
      if (pred(poseNames[i])) found.push_back(static_cast<int>(i));
    return found;
  };

  for (const auto& [name, targets] : map) {
    std::vector<size_t> hit;
    for (size_t c = 0; c < channels.size(); ++c)
      if (channels[c] == name) hit.push_back(c);
    if (hit.empty())
      for (size_t c = 0; c < channels.size(); ++c)
        if (key(channels[c]) == key(name)) hit.push_back(c);
    if (hit.empty()) {
      out.notes.push_back("map entry '" + name + "' matches no column");
      continue;
    }
    std::vector<int> idx;
    for (const auto& t : targets) {
      const auto found = posesWhere([&](const std::string& p) { return p == t; });
      if (found.empty()) throw InputError(mapFile, "entry '" + name + "': the base has no pose '" + t + "'");
      idx.push_back(found.front());
    }
    for (size_t c : hit) {
      out.poses[c] = idx;
      decided[c] = 1;
      if (idx.empty()) out.ignoredByMap.push_back(channels[c]);
    }
  }

  for (size_t c = 0; c < channels.size(); ++c) {
    if (decided[c]) continue;
    const std::string& ch = channels[c];
    if (std::any_of(kLiveLinkRotationNames.begin(), kLiveLinkRotationNames.end(),
                    [&](const char* r) { return lower(r) == lower(ch); })) {
      out.rotations.push_back(ch);
      continue;
    }
    std::vector<int> found = posesWhere([&](const std::string& p) { return p == ch; });
    if (found.empty()) found = posesWhere([&](const std::string& p) { return lowerFirst(p) == lowerFirst(ch); });
    if (found.empty()) found = posesWhere([&](const std::string& p) { return key(p) == key(ch); });
    if (found.size() > 1) {
      std::vector<std::string> names;
      for (int i : found) names.push_back(poseNames[i]);
      out.notes.push_back(ch + " is ambiguous (" + joined(names) + "): left unmapped; say which in a map file");
      out.unmapped.push_back(ch);
      continue;
    }
    if (found.empty()) {
      std::string stem;
      char side = 0;
      splitSide(normalizeShapeName(ch), stem, side);
      if (!side) {
        // ICT-style halves of a one-sided ARKit shape (browInnerUp_L/_R).
        std::vector<std::string> names, missing;
        for (const char* s : {"_L", "_R"}) {
          const auto half = posesWhere([&](const std::string& p) { return key(p) == lower(stem + s); });
          if (half.size() == 1) {
            found.push_back(half.front());
            names.push_back(poseNames[half.front()]);
          } else {
            missing.push_back(stem + s);
          }
        }
        if (!found.empty())
          out.notes.push_back(ch + " drives " + joined(names) +
                              (missing.empty() ? "" : " only (the base has no " + joined(missing) + ")"));
      }
    }
    if (found.empty()) {
      out.unmapped.push_back(ch);
      continue;
    }
    out.poses[c] = found;
  }

  // Several channels on one pose add up; worth a word, as it is rarely meant.
  std::vector<std::vector<std::string>> drivers(poseNames.size());
  for (size_t c = 0; c < channels.size(); ++c)
    for (int p : out.poses[c]) drivers[p].push_back(channels[c]);
  for (size_t p = 0; p < poseNames.size(); ++p)
    if (drivers[p].size() > 1) out.notes.push_back(poseNames[p] + " is the sum of " + joined(drivers[p]));
  return out;
}

namespace {

[[noreturn]] void fail(const std::string& file, size_t line, const std::string& what) {
  throw InputError(file, "line " + std::to_string(line) + ": " + what);
}

std::vector<std::string> splitFields(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string item; std::getline(ss, item, ',');) f.push_back(trim(item));
  if (!line.empty() && line.back() == ',') f.emplace_back();  // getline drops a trailing empty field
  return f;
}

bool parseDouble(const std::string& s, double& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b < e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

// Digits at s[i..], at least one; advances i.
bool digits(const std::string& s, size_t& i, long long& v, size_t maxDigits = 9) {
  const size_t b = i;
  v = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9' && i - b < maxDigits) v = v * 10 + (s[i++] - '0');
  return i > b;
}

// Seconds since midnight of HH:MM:SS:FF[.fff].
double parseTimecode(const std::string& tc, double fps, const std::string& file, size_t line) {
  auto bad = [&](const std::string& why) {
    fail(file, line, "bad timecode '" + tc + "' (" + why + "; want HH:MM:SS:FF or HH:MM:SS:FF.mmm)");
  };
  size_t i = 0;
  long long h, m, s, f;
  if (!digits(tc, i, h, 3) || i >= tc.size() || tc[i++] != ':') bad("hours");
  if (!digits(tc, i, m, 2) || i >= tc.size() || tc[i++] != ':' || m >= 60) bad("minutes");
  if (!digits(tc, i, s, 2) || i >= tc.size() || (tc[i] != ':' && tc[i] != ';') || s >= 60) bad("seconds");
  ++i;
  if (!digits(tc, i, f, 4)) bad("frames");
  double sub = 0;
  if (i < tc.size()) {
    if (tc[i] != '.') bad("frames");
    const size_t b = ++i;
    long long frac;
    if (!digits(tc, i, frac, 9) || i != tc.size()) bad("subframe");
    sub = static_cast<double>(frac) / std::pow(10.0, static_cast<double>(i - b));
  }
  if (static_cast<double>(f) >= std::ceil(fps))
    fail(file, line, "timecode '" + tc + "' has frame " + std::to_string(f) + ", not below the frame rate " +
                         std::to_string(static_cast<long long>(std::ceil(fps))) + " (give the take's rate with --fps)");
  return static_cast<double>(h * 3600 + m * 60 + s) + (static_cast<double>(f) + sub) / fps;
}

}  // namespace

LiveLinkTake parseLiveLinkCsv(const std::string& textIn, const std::string& file, double fps) {
  if (!(fps > 0)) throw InputError(file, "the frame rate must be positive");
  std::string text = textIn;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // a UTF-8 BOM from spreadsheet tools
  LiveLinkTake take;
  take.file = file;
  std::istringstream in(text);
  std::string line;
  size_t lineNo = 0;
  std::vector<std::string> header;
  size_t headerLine = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!trim(line).empty()) {
      header = splitFields(line);
      headerLine = lineNo;
      break;
    }
  }
  if (header.empty()) throw InputError(file, "the file is empty");
  int tcCol = -1, countCol = -1;
  std::vector<int> channelCol;
  for (size_t c = 0; c < header.size(); ++c) {
    if (header[c].empty()) fail(file, headerLine, "column " + std::to_string(c + 1) + " has no name");
    for (size_t d = 0; d < c; ++d)
      if (header[d] == header[c]) fail(file, headerLine, "column '" + header[c] + "' appears twice");
    const std::string l = lower(header[c]);
    if (l == "timecode") {
      tcCol = static_cast<int>(c);
    } else if (l == "blendshapecount") {
      countCol = static_cast<int>(c);
    } else {
      channelCol.push_back(static_cast<int>(c));
      take.channels.push_back(header[c]);
    }
  }
  if (tcCol < 0) fail(file, headerLine, "no Timecode column (is this a Live Link Face CSV?)");
  if (take.channels.empty()) fail(file, headerLine, "no channel columns besides Timecode");

  double first = 0, prev = 0, dayOffset = 0;
  std::string prevTc;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const auto f = splitFields(line);
    if (f.size() != header.size())
      fail(file, lineNo, std::to_string(f.size()) + " values, but the header has " + std::to_string(header.size()) +
                             " columns");
    double t = parseTimecode(f[static_cast<size_t>(tcCol)], fps, file, lineNo) + dayOffset;
    if (!take.times.empty() && t < prev && prev - t > 12 * 3600) {
      // A take that runs past midnight: the timecode starts again at 00.
      dayOffset += 24 * 3600;
      t += 24 * 3600;
    }
    if (!take.times.empty() && !(t > prev))
      fail(file, lineNo, "timecode " + f[static_cast<size_t>(tcCol)] + " is not after the previous row's " + prevTc);
    if (take.times.empty()) {
      first = t;
      take.firstTimecode = f[static_cast<size_t>(tcCol)];
    }
    prev = t;
    prevTc = f[static_cast<size_t>(tcCol)];
    take.times.push_back(t - first);
    std::vector<double> row(channelCol.size());
    for (size_t k = 0; k < channelCol.size(); ++k) {
      const std::string& s = f[static_cast<size_t>(channelCol[k])];
      if (s.empty()) fail(file, lineNo, "column '" + take.channels[k] + "' is empty");
      if (!parseDouble(s, row[k]))
        fail(file, lineNo, "column '" + take.channels[k] + "': '" + s + "' is not a number");
    }
    take.values.push_back(std::move(row));
  }
  (void)countCol;  // the count is informational: the header already says which columns there are
  if (take.times.empty()) throw InputError(file, "no data rows after the header");
  return take;
}

LiveLinkTake readLiveLinkCsv(const std::string& path, double fps) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, std::filesystem::exists(path, ec) ? "not a regular file" : "file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseLiveLinkCsv(ss.str(), path, fps);
}

Sequence liveLinkSequence(const LiveLinkTake& take, const ChannelMapping& mapping, size_t poseCount) {
  if (mapping.poses.size() != take.channels.size())
    throw InputError(take.file, "internal: a mapping of " + std::to_string(mapping.poses.size()) + " channels for " +
                                    std::to_string(take.channels.size()));
  Sequence seq;
  seq.name = std::filesystem::path(take.file).stem().string();
  seq.times = take.times;
  seq.weights.assign(take.values.size(), std::vector<double>(poseCount, 0.0));
  for (size_t r = 0; r < take.values.size(); ++r)
    for (size_t c = 0; c < take.channels.size(); ++c)
      for (int p : mapping.poses[c]) {
        if (p < 0 || static_cast<size_t>(p) >= poseCount)
          throw InputError(take.file, "internal: channel " + take.channels[c] + " maps to pose " + std::to_string(p));
        seq.weights[r][static_cast<size_t>(p)] += take.values[r][c];
      }
  return seq;
}

}  // namespace ft
