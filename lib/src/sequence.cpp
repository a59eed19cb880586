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

namespace {

// One pass over a block: s = from[j] + w[0] d[0][j] + ... + w[K-1] d[K-1][j],
// added left to right as evaluateFrame adds its poses, into `acc` or, on
// the last pass, rounded into `out`. K is fixed at compile time so that the
// whole sum is one vectorized loop with one load of each input and one store.
template <int K, bool Last>
void blockPass(const double* __restrict from, const double* const* d, const double* w, size_t len,
               double* __restrict acc, float* __restrict out) {
  const double* __restrict p[K > 0 ? K : 1];
  for (int k = 0; k < K; ++k) p[k] = d[k];
  for (size_t j = 0; j < len; ++j) {
    double s = from[j];
    for (int k = 0; k < K; ++k) s += w[k] * p[k][j];
    if constexpr (Last) out[j] = static_cast<float>(s);
    else acc[j] = s;
  }
}

template <bool Last>
void blockPass(int k, const double* from, const double* const* d, const double* w, size_t len, double* acc,
               float* out) {
  switch (k) {
    case 0: blockPass<0, Last>(from, d, w, len, acc, out); break;
    case 1: blockPass<1, Last>(from, d, w, len, acc, out); break;
    case 2: blockPass<2, Last>(from, d, w, len, acc, out); break;
    case 3: blockPass<3, Last>(from, d, w, len, acc, out); break;
    default: blockPass<4, Last>(from, d, w, len, acc, out); break;
  }
}

}  // namespace

void bakeFrames(const Points& neutral, const std::vector<Points>& poses,
                const std::vector<std::vector<double>>& weights, float* out) {
  const size_t n = neutral.size(), frames = weights.size();
  for (size_t i = 0; i < poses.size(); ++i)
    if (poses[i].size() != n)
      throw InputError("", "pose " + std::to_string(i) + " has " + std::to_string(poses[i].size()) +
                               " vertices, the neutral " + std::to_string(n));
  if (n == 0 || frames == 0) return;
  // Per frame, the poses with a nonzero weight (as evaluateFrame takes them)
  // and those weights, in pose order.
  std::vector<std::vector<const double*>> pose(frames);
  std::vector<std::vector<double>> weight(frames);
  for (size_t f = 0; f < frames; ++f)
    for (size_t i = 0; i < poses.size() && i < weights[f].size(); ++i)
      if (weights[f][i] != 0) {
        pose[f].push_back(poses[i].data()->data());
        weight[f].push_back(weights[f][i]);
      }
  // Memory-bound, as evaluateFrame is, but a block of 512 vertices of the
  // neutral and of every pose (12 KB each) stays in L2 while all the call's
  // frames are made from it: memory then sees the float frames written and
  // the inputs read once. Each coordinate sums in the same order as in
  // evaluateFrame (no FMA without -mfma), so rounding the sum to float gives
  // exactly evaluateFrame's frame rounded to float.
  constexpr size_t kBlock = 512;
  constexpr int kPass = 4;  // poses added per pass over a block
  const double* base = neutral.data()->data();
  const size_t blocks = (n + kBlock - 1) / kBlock;
  parallelFor(blocks, [&](size_t b) {
    const size_t lo = 3 * b * kBlock, len = 3 * std::min(n, (b + 1) * kBlock) - lo;
    double acc[2][3 * kBlock];  // passes alternate between the two
    const double* at[kPass];
    for (size_t f = 0; f < frames; ++f) {
      const size_t active = pose[f].size();
      const double* from = base + lo;
      size_t done = 0;
      for (int side = 0;; side ^= 1) {
        const int k = static_cast<int>(std::min<size_t>(kPass, active - done));
        for (int i = 0; i < k; ++i) at[i] = pose[f][done + static_cast<size_t>(i)] + lo;
        const double* w = weight[f].data() + done;
        done += static_cast<size_t>(k);
        if (done == active) {
          blockPass<true>(k, from, at, w, len, nullptr, out + 3 * n * f + lo);
          break;
        }
        blockPass<false>(k, from, at, w, len, acc[side], nullptr);
        from = acc[side];
      }
    }
  }, n * frames >= 100000 ? 4 : blocks);  // a few small frames: not worth a thread
}

void bakeSequence(const Points& neutral, const std::vector<Points>& poses, size_t count,
                  const FrameWeightsFn& weightsOf, const BakedFramesFn& consume, size_t batch) {
  batch = std::max<size_t>(1, std::min(batch, count));
  std::vector<std::vector<double>> w;
  std::vector<float> buffer(3 * neutral.size() * batch);
  for (size_t first = 0; first < count; first += batch) {
    w.resize(std::min(batch, count - first));
    for (size_t f = 0; f < w.size(); ++f) weightsOf(first + f, w[f]);
    bakeFrames(neutral, poses, w, buffer.data());
    consume(first, w.size(), buffer.data());
  }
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
