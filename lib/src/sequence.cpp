#include "facetransfer/sequence.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "parallel.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace ft {

WeightTrack sampleTimeline(const Timeline& t, const std::vector<std::string>& poseNames) {
  WeightTrack w;
  const double fps = t.fps > 0 ? t.fps : 30;
  const size_t frames = static_cast<size_t>(std::llround(t.duration() * fps)) + 1;
  for (size_t f = 0; f < frames; ++f) {
    const double time = static_cast<double>(f) / fps;
    w.times.push_back(time);
    w.weights.push_back(t.weightsAt(time, poseNames));
  }
  return w;
}

void evaluateFrame(const Points& neutral, const std::vector<Points>& poses,
                   const std::vector<double>& weights, Points& out) {
  std::vector<size_t> active;
  for (size_t i = 0; i < poses.size() && i < weights.size(); ++i)
    if (weights[i] != 0) active.push_back(i);
  out.resize(neutral.size());
  if (neutral.empty()) return;
  // Memory-bound: flat doubles let the compiler vectorize what Eigen's
  // 3-vectors leave scalar, and block by block every active pose is added
  // while the block's output is still in cache. Each coordinate still sums
  // in pose order (no FMA contraction without -mfma), so frames are unchanged.
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Points must be flat xyz");
  double* o = out.data()->data();
  const double* base = neutral.data()->data();
  constexpr size_t kBlock = 2048;
  const size_t n = neutral.size(), blocks = (n + kBlock - 1) / kBlock;
  parallelFor(blocks, [&](size_t b) {
    const size_t lo = 3 * b * kBlock, hi = 3 * std::min(n, (b + 1) * kBlock);
    std::copy(base + lo, base + hi, o + lo);
    for (size_t i : active) {
      const double w = weights[i];
      const double* d = poses[i].data()->data();
      for (size_t j = lo; j < hi; ++j) o[j] += w * d[j];
    }
  }, n * (active.size() + 1) >= 200000 ? 1 : blocks);  // small frames: not worth a thread
}

std::vector<Points> transferPoses(const TransferSetup& setup, const BaseModel& base,
                                  const ProgressFn& progress) {
  std::vector<Points> out;
  out.reserve(base.poses.size());
  for (size_t i = 0; i < base.poses.size(); ++i) {
    report(progress, "transfer " + base.poses[i].name, i / double(base.poses.size()));
    out.push_back(setup.transferDisplacement(base.poses[i].displacement));
  }
  return out;
}

KeyBlend keyBlendAt(const std::vector<double>& times, double t, bool step) {
  KeyBlend b;
  if (times.empty() || !(t > times.front())) return b;  // also NaN: the first key
  if (t >= times.back()) {
    b.k0 = b.k1 = times.size() - 1;
    return b;
  }
  // The last key at or before t.
  const size_t k = static_cast<size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  b.k0 = k;
  b.k1 = step ? k : k + 1;
  if (!step) b.alpha = (t - times[k]) / (times[k + 1] - times[k]);
  return b;
}

std::vector<double> weightsAt(const WeightTrack& track, double t) {
  if (track.weights.empty()) return {};
  const KeyBlend b = keyBlendAt(track.times, t, track.step);
  std::vector<double> w = track.weights[b.k0];
  if (b.alpha > 0)
    for (size_t j = 0; j < w.size(); ++j) w[j] += b.alpha * (track.weights[b.k1][j] - w[j]);
  return w;
}

std::vector<double> frameTimes(double duration, double fps) {
  if (!(fps > 0)) fps = 30;
  const size_t frames = static_cast<size_t>(std::llround(std::max(0.0, duration) * fps)) + 1;
  std::vector<double> t(frames);
  for (size_t f = 0; f < frames; ++f) t[f] = static_cast<double>(f) / fps;
  return t;
}

Points transferVertexKey(const TransferSetup& setup, const Sequence& seq, size_t k) {
  if (k >= seq.positions.size()) throw InputError(seq.name, "the sequence has no vertex key " + std::to_string(k));
  // METHOD.md §2: displacements from the neutral, which is the first frame
  // unless the sequence names its rest shape.
  const Points& rest = seq.rest.empty() ? seq.positions.front() : seq.rest;
  const Points& key = seq.positions[k];
  if (key.size() != rest.size())
    throw InputError(seq.name, "key " + std::to_string(k) + " has " + std::to_string(key.size()) +
                                   " vertices, the rest shape " + std::to_string(rest.size()));
  Points d(rest.size());
  for (size_t v = 0; v < d.size(); ++v) d[v] = key[v] - rest[v];
  return setup.transferDisplacement(d);
}

std::vector<Points> transferVertexSequence(const TransferSetup& setup, const Sequence& seq,
                                           const ProgressFn& progress) {
  if (seq.positions.empty()) throw InputError(seq.name, "the sequence has no vertex keys");
  std::vector<Points> out;
  out.reserve(seq.positions.size());
  for (size_t k = 0; k < seq.positions.size(); ++k) {
    report(progress, "transfer keys", k / double(seq.positions.size()));
    out.push_back(transferVertexKey(setup, seq, k));
  }
  return out;
}

std::string objSequenceFileName(const ObjSequenceOptions& o, size_t i) {
  char num[32];
  std::snprintf(num, sizeof num, "%0*lld", std::max(1, o.padding),
                static_cast<long long>(o.startFrame) + static_cast<long long>(i));
  return o.name + "_" + num + ".obj";
}

void writeObjSequence(const std::string& dir, const Mesh& mesh, size_t count,
                      const std::function<void(size_t, Points&)>& frame,
                      const ObjSequenceOptions& o, const ProgressFn& progress) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw InputError(dir, "cannot create the output folder");
  Points p;
  for (size_t i = 0; i < count; ++i) {
    report(progress, "write OBJ sequence", i / double(count));
    frame(i, p);
    writeObj((fs::path(dir) / objSequenceFileName(o, i)).string(), mesh, p,
             "FaceTransfer frame " + std::to_string(o.startFrame + static_cast<long long>(i)));
  }
  nlohmann::json m;
  m["format"] = "facetransfer-objseq/1";
  m["pattern"] = o.name + "_%0" + std::to_string(o.padding) + "d.obj";
  m["fps"] = o.fps;
  m["first_frame"] = o.startFrame;
  m["last_frame"] = o.startFrame + static_cast<long long>(count) - 1;
  m["frame_count"] = count;
  m["vertex_count"] = mesh.vertexCount();
  // --name and paths may be any bytes; JSON is UTF-8.
  const std::string text = m.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  writeFileAtomic((fs::path(dir) / (o.name + ".json")).string(), [&](std::ostream& out) { out << text; });
  report(progress, "write OBJ sequence", 1.0);
}

}  // namespace ft
