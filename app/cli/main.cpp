// facetransfer: the headless command-line tool. Thin: parse, call lib/, turn
// ft::InputError into exit code 1 with one line naming the file and problem.
#include "facetransfer/base_model.h"
#include "facetransfer/error.h"
#include "facetransfer/eval.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/livelink.h"
#include "facetransfer/obj_sequence.h"
#include "facetransfer/point_cache.h"
#include "facetransfer/regions.h"
#include "facetransfer/sequence.h"
#include "facetransfer/timeline.h"
#include "facetransfer/transfer.h"

#ifdef FT_HAVE_HEATMAP
#include "heatmap.h"
#endif

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace ft;

namespace {

bool quiet = false;

// Progress on stderr, one line per stage, so logs of batch runs stay readable.
ProgressFn stderrProgress() {
  auto last = std::make_shared<std::string>();
  return [last](const std::string& stage, double f) {
    if (!quiet && stage != *last) {
      std::fprintf(stderr, "[facetransfer] %s...\n", stage.c_str());
      *last = stage;
    }
    (void)f;
    return true;
  };
}

// Outputs must never land on an input file.
struct InputGuard {
  std::set<std::string> inputs;
  void add(const std::string& p) {
    std::error_code ec;
    if (!p.empty() && fs::exists(p, ec)) inputs.insert(fs::weakly_canonical(p, ec).string());
  }
  void check(const std::string& out) const {
    std::error_code ec;
    if (inputs.count(fs::weakly_canonical(out, ec).string()))
      throw InputError(out, "refusing to overwrite an input file");
  }
};

struct PairArgs {
  std::string base, baseShapes, baseLandmarks, target, targetLandmarks;
  std::string method = "registration", match = "surface", geodesic = "fmm", motionScale = "auto";
  int smoothDepth = 0;
  bool noEyelid = false;
  ClusterParams cluster;

  void add(CLI::App* c) {
    c->add_option("--base", base, "Base model: glTF/GLB with morph targets, or a neutral OBJ (with --base-shapes)")
        ->required();
    c->add_option("--base-shapes", baseShapes, "Folder of OBJ shapes with the base's vertices (pose = file name)");
    c->add_option("--base-landmarks", baseLandmarks, "Base landmark file (facetransfer-landmarks/1)")->required();
    c->add_option("--target", target, "Target mesh: OBJ, PLY, OFF, STL, glTF or GLB")->required();
    c->add_option("--target-landmarks", targetLandmarks, "Target landmark file")->required();
    c->add_option("--method", method,
                  "registration (dense non-rigid fit, shape-aware motion), vertex (METHOD.md §4) or cluster (§3)")
        ->check(CLI::IsMember({"registration", "vertex", "cluster"}))->capture_default_str();
    c->add_option("--motion-scale", motionScale,
                  "registration: auto (stretches carried, same-size faces keep the base's motion), "
                  "affine (the fit's stretch always), similarity (landmark scale only)")
        ->check(CLI::IsMember({"auto", "affine", "similarity"}))->capture_default_str();
    c->add_option("--match", match, "vertex: closest base vertex; surface: closest point on the base surface")
        ->check(CLI::IsMember({"vertex", "surface"}))->capture_default_str();
    c->add_option("--geodesic", geodesic, "Region distances: exact (CGAL), fmm (fast marching, near-exact) or dijkstra (edges)")
        ->check(CLI::IsMember({"exact", "fmm", "dijkstra"}))->capture_default_str();
    c->add_option("--smooth-depth", smoothDepth, "k-ring displacement smoothing depth (0 = off)")
        ->check(CLI::Range(0, 10))->capture_default_str();
    c->add_flag("--no-eyelid-correction", noEyelid, "Do not resize the lids' motion to the target's lid gap (vertex method: by the gaps' ratio; registration: so that a blink closes the eye, only where the eyes clearly differ)");
    c->add_option("--cluster-radius", cluster.radius, "Cluster radius r, normalized units")->capture_default_str();
    c->add_option("--cluster-a", cluster.a, "Cluster falloff a")->capture_default_str();
    c->add_option("--cluster-b", cluster.b, "Cluster peak weight b")->capture_default_str();
    c->add_option("--cluster-p", cluster.p, "Cluster plateau exponent p")->capture_default_str();
  }

  Settings settings() const {
    Settings s;
    s.method = methodFromString(method);
    s.match = matchModeFromString(match);
    s.geodesic = geodesicAlgorithmFromString(geodesic);
    s.smoothDepth = smoothDepth;
    s.eyelidCorrection = !noEyelid;
    s.cluster = cluster;
    s.motionScale = motionScale == "affine"       ? MotionScale::Affine
                    : motionScale == "similarity" ? MotionScale::Similarity
                                                  : MotionScale::Auto;
    return s;
  }
};

struct LoadedPair {
  BaseModel base;
  Mesh target;
  std::unique_ptr<TransferSetup> setup;
};

// `posesRequired` is false when the animation brings its own vertex keys:
// the base is then a neutral mesh alone. `checkBase` runs once the base is
// read, so that a wrong pose name fails before the target and the setup.
LoadedPair loadPair(const PairArgs& a, InputGuard& guard, bool posesRequired = true,
                    const std::function<void(const BaseModel&)>& checkBase = {}) {
  for (const auto* p : {&a.base, &a.baseShapes, &a.baseLandmarks, &a.target, &a.targetLandmarks}) guard.add(*p);
  auto progress = stderrProgress();
  LoadedPair lp;
  progress("load base", 0);
  if (!posesRequired && a.baseShapes.empty())
    lp.base.neutral = readMesh(a.base);
  else
    lp.base = loadBase(a.base, a.baseShapes, progress);
  if (checkBase) checkBase(lp.base);
  progress("load target", 0);
  lp.target = readMesh(a.target);
  const Landmarks bl = readLandmarks(a.baseLandmarks, lp.base.neutral);
  const Landmarks tl = readLandmarks(a.targetLandmarks, lp.target);
  lp.setup = std::make_unique<TransferSetup>(lp.base, bl, lp.target, tl, a.settings(), progress);
  if (!quiet) {
    for (const auto& w : lp.setup->warnings()) std::fprintf(stderr, "[facetransfer] warning: %s\n", w.c_str());
    for (const auto& n : lp.setup->notes()) std::fprintf(stderr, "[facetransfer] note: %s\n", n.c_str());
  }
  return lp;
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// --- info ---------------------------------------------------------------

int runInfo(const std::string& path, bool asJson) {
  nlohmann::json j;
  j["file"] = path;
  std::error_code ec;
  const std::string ext = extensionOf(path);
  if (fs::is_directory(path, ec)) {
    // An OBJ sequence folder: its frames, by the parser --base-obj-seq uses.
    const ObjSequenceFolder f = scanObjSequence(path);
    j["kind"] = "obj-sequence";
    j["name"] = f.name;
    j["frames"] = f.files.size();
    j["first_frame"] = f.frames.front();
    j["last_frame"] = f.frames.back();
    if (f.padding > 0) j["padding"] = f.padding;
    j["missing_frames"] = f.missingCount;
    j["vertices"] = readObjPositions(f.files.front()).size();
    if (!f.manifest.empty()) {
      std::ifstream in(f.manifest);
      j["manifest"] = nlohmann::json::parse(in);
    }
  } else if (ext == "pc2" || ext == "mdd") {
    const PointCacheInfo c = readPointCacheInfo(path);
    j["kind"] = "point-cache";
    j["format"] = ext;
    j["points"] = c.points;
    j["frames"] = c.frames;
    if (c.format == PointCacheInfo::Format::Pc2) {
      j["start_frame"] = c.startFrame;
      j["sample_rate"] = c.sampleRate;  // frames per sample
    } else {
      j["fps"] = c.fps();
      j["start_time"] = c.times.empty() ? 0.0 : c.times.front();
      j["end_time"] = c.times.empty() ? 0.0 : c.times.back();
    }
  } else {
    Mesh m;
    if (ext == "glb" || ext == "gltf") {
      m = readGltfMesh(path);
      try {
        const BaseModel b = readGltfBase(path);
        j["morph_targets"] = b.poses.size();
        nlohmann::json names = nlohmann::json::array();
        for (const auto& p : b.poses) names.push_back(p.name);
        j["morph_target_names"] = names;
        nlohmann::json anims = nlohmann::json::array();
        for (const auto& s : b.sequences)
          anims.push_back({{"name", s.name},
                           {"keys", s.times.size()},
                           {"start", s.times.empty() ? 0.0 : s.times.front()},
                           {"end", s.times.empty() ? 0.0 : s.times.back()}});
        j["animations"] = anims;
      } catch (const InputError&) {
        j["morph_targets"] = 0;
      }
    } else {
      m = readMesh(path);
    }
    const Triangulation t = triangulate(m);
    const auto comp = connectedComponents(vertexAdjacency(m.vertexCount(), t.tris));
    j["kind"] = "mesh";
    j["vertices"] = m.vertexCount();
    j["polygons"] = m.polygonCount();
    j["triangles"] = t.tris.size();
    j["degenerate_triangles"] = t.skippedDegenerate;
    j["components"] = comp.empty() ? 0 : *std::max_element(comp.begin(), comp.end()) + 1;
    j["uvs"] = m.uvs.size();
    j["normals"] = m.normals.size();
    Vec3 lo = m.positions[0], hi = m.positions[0];
    for (const auto& p : m.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    j["bbox_min"] = {lo.x(), lo.y(), lo.z()};
    j["bbox_max"] = {hi.x(), hi.y(), hi.z()};
  }
  if (asJson) {
    std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";  // paths may be any bytes
    return 0;
  }
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "manifest" || it.key() == "morph_target_names") continue;
    std::cout << it.key() << ": " << (it->is_string() ? it->get<std::string>() : it->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)) << "\n";
  }
  if (j.contains("morph_target_names") && !j["morph_target_names"].empty()) {
    std::cout << "morph_target_names:";
    for (const auto& n : j["morph_target_names"]) std::cout << " " << n.get<std::string>();
    std::cout << "\n";
  }
  if (j.contains("manifest")) std::cout << "manifest: " << j["manifest"].dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  return 0;
}

// --- regions ------------------------------------------------------------

int runRegions(const std::string& meshPath, const std::string& lmPath, const std::string& out,
               const std::string& ply, const std::string& algo) {
  InputGuard guard;
  guard.add(meshPath);
  guard.add(lmPath);
  guard.check(out);
  if (!ply.empty()) guard.check(ply);
  const Mesh m = readMesh(meshPath);
  const Landmarks l = readLandmarks(lmPath, m);
  const Triangulation t = triangulate(m);
  const Regions r = geodesicRegions(m.positions, t.tris, {l.vertex.begin(), l.vertex.end()},
                                    geodesicAlgorithmFromString(algo), stderrProgress());
  nlohmann::json j;
  j["format"] = "facetransfer-regions/1";
  j["mesh"] = fs::path(meshPath).filename().string();
  j["algorithm"] = algo;
  j["landmark_names"] = kLandmarkNames;
  j["label"] = r.label;  // per vertex: 0-based landmark index (id - 1), -1 = no region
  std::vector<double> dist(r.distance.size());
  for (size_t i = 0; i < dist.size(); ++i) dist[i] = std::isfinite(r.distance[i]) ? r.distance[i] : -1.0;
  j["distance"] = dist;
  std::vector<int> counts(kLandmarkCount, 0);
  for (int x : r.label)
    if (x >= 0) ++counts[x];
  j["region_sizes"] = counts;
  const std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  writeFileAtomic(out, [&](std::ostream& o) { o << text; });
  if (!ply.empty()) {
    // A vertex-coloured PLY, for a look in any viewer.
    static const unsigned char palette[14][3] = {
        {230, 25, 75}, {60, 180, 75},  {255, 225, 25}, {0, 130, 200},  {245, 130, 48},
        {145, 30, 180}, {70, 240, 240}, {240, 50, 230}, {210, 245, 60}, {250, 190, 212},
        {0, 128, 128},  {220, 190, 255}, {170, 110, 40}, {128, 0, 0}};
    writeFileAtomic(ply, [&](std::ostream& o) {
      o << "ply\nformat ascii 1.0\ncomment FaceTransfer regions\nelement vertex " << m.vertexCount()
        << "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty uchar "
           "green\nproperty uchar blue\nelement face "
        << m.polygonCount() << "\nproperty list uchar int vertex_indices\nend_header\n";
      char buf[128];
      for (size_t v = 0; v < m.vertexCount(); ++v) {
        const int lab = r.label[v];
        const unsigned char* c = lab >= 0 ? palette[lab] : nullptr;
        std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %d %d %d\n", m.positions[v].x(), m.positions[v].y(),
                      m.positions[v].z(), c ? c[0] : 128, c ? c[1] : 128, c ? c[2] : 128);
        o << buf;
      }
      for (size_t p = 0; p < m.polygonCount(); ++p) {
        o << m.polygonSize(p);
        for (int k = m.polyStart[p]; k < m.polyStart[p + 1]; ++k) o << ' ' << m.polyVerts[k];
        o << '\n';
      }
    });
  }
  if (!quiet) {
    std::cout << "regions of " << meshPath << " (" << algo << "):\n";
    for (int i = 0; i < kLandmarkCount; ++i) std::cout << "  " << i + 1 << " " << kLandmarkNames[i] << ": " << counts[i] << " vertices\n";
  }
  return 0;
}

// --- transfer -----------------------------------------------------------

int runTransfer(const PairArgs& a, const std::string& posesArg, const std::string& outDir,
                const std::string& glb, bool gltfNormals) {
  if (outDir.empty() && glb.empty()) throw InputError("", "give --out-dir and/or --glb: nowhere to write");
  InputGuard guard;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> chosen;
  LoadedPair lp = loadPair(a, guard, true, [&](const BaseModel& base) {
    if (posesArg == "all") {
      for (size_t i = 0; i < base.poses.size(); ++i) chosen.push_back(static_cast<int>(i));
      return;
    }
    for (const auto& name : splitList(posesArg)) {
      const int i = base.poseIndex(name);
      if (i < 0) {
        std::string avail;
        for (size_t k = 0; k < base.poses.size() && k < 60; ++k) avail += (k ? ", " : "") + base.poses[k].name;
        throw InputError(a.base, "has no pose '" + name + "' (it has: " + avail + ")");
      }
      chosen.push_back(i);
    }
  });
  auto progress = stderrProgress();
  std::vector<std::string> names;
  std::vector<Points> disps;
  for (int i : chosen) {
    progress("transfer poses", 0);
    names.push_back(lp.base.poses[i].name);
    disps.push_back(lp.setup->transferDisplacement(lp.base.poses[i].displacement));
  }
  if (!outDir.empty()) {
    std::error_code ec;
    fs::create_directories(outDir, ec);
    if (!fs::is_directory(outDir)) throw InputError(outDir, "cannot create the output folder");
    progress("write OBJ", 0);
    Points p(lp.target.vertexCount());
    for (size_t k = 0; k < names.size(); ++k) {
      const std::string out = (fs::path(outDir) / (names[k] + ".obj")).string();
      guard.check(out);
      for (size_t v = 0; v < p.size(); ++v) p[v] = lp.target.positions[v] + disps[k][v];
      writeObj(out, lp.target, p, "FaceTransfer: " + names[k] + " transferred from " + a.base);
    }
  }
  if (!glb.empty()) {
    guard.check(glb);
    progress("write glTF", 0);
    GltfWriteOptions go;
    go.normalDeltas = gltfNormals;
    writeGltf(glb, lp.target, lp.target.positions, names, disps, nullptr, go);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet)
    std::fprintf(stderr, "[facetransfer] transferred %zu pose(s) onto %zu vertices in %.2f s\n", names.size(),
                 lp.target.vertexCount(), secs);
  return 0;
}

// --- sequence -----------------------------------------------------------

struct SequenceArgs {
  // The animation: at most one of these, else the base's own glTF animation.
  std::string timeline, animation, livelink, livelinkMap, baseObjSeq;
  std::string objSeq, glb, pc2, mdd;
  double fps = 0;  // 0: the source's own rate
  bool gltfNormals = false;
  ObjSequenceOptions seqOpt;
};

void warn(const std::string& what) {
  if (!quiet) std::fprintf(stderr, "[facetransfer] warning: %s\n", what.c_str());
}

std::string joinNames(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// What the outputs are made from. Weight-driven: `morphs` are the transferred
// poses and `track` weights them. Vertex-driven: `vertexSeq` holds the base
// keys, transferred one at a time unless the glb needs them all.
struct TargetAnimation {
  WeightTrack track;
  std::vector<std::string> names;
  std::vector<Points> morphs;
  const Sequence* vertexSeq = nullptr;
  double fps = 30;
};

// Streams frames at uniform times for OBJ sequences and point caches: a
// weight track is interpolated, vertex keys are blended two at a time.
class FrameSampler {
public:
  FrameSampler(const TargetAnimation& anim, const Mesh& target, const TransferSetup& setup)
      : a_(anim), target_(target), setup_(setup) {}

  void operator()(double t, Points& out) {
    if (!a_.vertexSeq) {
      evaluateFrame(target_.positions, a_.morphs, weightsAt(a_.track, t), out);
      return;
    }
    const KeyBlend kb = keyBlendAt(a_.vertexSeq->times, t, a_.track.step);
    const Points& d0 = key(kb.k0);
    out = target_.positions;
    if (kb.alpha > 0) {
      const Points& d1 = key(kb.k1);
      for (size_t v = 0; v < out.size(); ++v) out[v] += (1 - kb.alpha) * d0[v] + kb.alpha * d1[v];
    } else {
      for (size_t v = 0; v < out.size(); ++v) out[v] += d0[v];
    }
  }

private:
  // Frames move forward, so the last two keys are all that is ever reused.
  const Points& key(size_t k) {
    if (!a_.morphs.empty()) return a_.morphs[k];
    for (auto& c : cache_)
      if (c.first == k) return c.second;
    auto& slot = cache_[next_++ % 2];
    slot.first = k;
    slot.second = transferVertexKey(setup_, *a_.vertexSeq, k);
    return slot.second;
  }

  const TargetAnimation& a_;
  const Mesh& target_;
  const TransferSetup& setup_;
  std::pair<size_t, Points> cache_[2] = {{SIZE_MAX, {}}, {SIZE_MAX, {}}};
  size_t next_ = 0;
};

int runSequence(const PairArgs& a, SequenceArgs s) {
  if (s.objSeq.empty() && s.glb.empty() && s.pc2.empty() && s.mdd.empty())
    throw InputError("", "give --obj-seq, --glb, --pc2 and/or --mdd: nowhere to write");
  InputGuard guard;
  for (const auto* p : {&s.timeline, &s.livelink, &s.livelinkMap, &s.baseObjSeq}) guard.add(*p);
  const bool vertexSource = !s.baseObjSeq.empty();
  LoadedPair lp = loadPair(a, guard, !vertexSource);
  auto progress = stderrProgress();
  std::vector<std::string> poseNames;
  for (const auto& p : lp.base.poses) poseNames.push_back(p.name);

  TargetAnimation anim;
  anim.names = poseNames;
  Sequence seqStore;  // a sequence read here (Live Link, OBJ frames)
  const Sequence* seq = nullptr;
  if (!s.timeline.empty()) {
    Timeline tl = readTimeline(s.timeline);
    for (const auto& c : tl.clips)
      if (lp.base.poseIndex(c.pose) < 0)
        throw InputError(s.timeline, "clip pose '" + c.pose + "' is not a pose of the base");
    if (s.fps > 0) tl.fps = s.fps;  // sampled at the asked rate directly, not resampled
    anim.fps = tl.fps;
    anim.track = sampleTimeline(tl, poseNames);
  } else if (!s.livelink.empty()) {
    anim.fps = s.fps > 0 ? s.fps : 60;  // Live Link Face records at 60
    const LiveLinkTake take = readLiveLinkCsv(s.livelink, anim.fps);
    const ShapeMap map = s.livelinkMap.empty() ? ShapeMap{} : readShapeMap(s.livelinkMap);
    const ChannelMapping m = mapChannels(take.channels, poseNames, map, s.livelinkMap);
    if (m.mappedCount() == 0)
      throw InputError(s.livelink, "none of its " + std::to_string(take.channels.size()) +
                                       " channels matches a pose of the base " + a.base +
                                       " (give a map with --livelink-map)");
    if (!quiet)
      std::fprintf(stderr, "[facetransfer] %s: %zu rows, %zu of %zu channels drive poses\n", s.livelink.c_str(),
                   take.times.size(), m.mappedCount(), take.channels.size());
    if (!m.unmapped.empty())
      warn(s.livelink + ": " + std::to_string(m.unmapped.size()) +
           " channel(s) match no pose of the base and are dropped: " + joinNames(m.unmapped));
    if (!m.rotations.empty())
      warn(s.livelink + ": head/eye rotation channels ignored (poses cannot rotate): " + joinNames(m.rotations));
    if (!m.ignoredByMap.empty()) warn(s.livelink + ": ignored by the map: " + joinNames(m.ignoredByMap));
    // Notes are matches worth a look (one channel on two halves, a map entry
    // that matched nothing), not failures.
    if (!quiet)
      for (const auto& n : m.notes) std::fprintf(stderr, "[facetransfer] note: %s: %s\n", s.livelink.c_str(), n.c_str());
    seqStore = liveLinkSequence(take, m, poseNames.size());
    seq = &seqStore;
  } else if (vertexSource) {
    const ObjSequenceFolder f = scanObjSequence(s.baseObjSeq);
    anim.fps = s.fps > 0 ? s.fps : f.manifestFps > 0 ? f.manifestFps : 30;
    if (f.missingCount)
      warn(s.baseObjSeq + ": " + std::to_string(f.missingCount) + " frame number(s) missing between " +
           std::to_string(f.frames.front()) + " and " + std::to_string(f.frames.back()) +
           "; the frames around them are blended");
    seqStore = readObjSequence(f, lp.base.neutral.positions, anim.fps, progress);
    seq = &seqStore;
  } else {
    if (lp.base.sequences.empty())
      throw InputError(a.base, "has no animation: give --timeline, --livelink, --base-obj-seq, or a base glTF "
                               "with a weights animation");
    seq = &lp.base.sequences.front();
    if (!s.animation.empty()) {
      seq = nullptr;
      for (const auto& q : lp.base.sequences)
        if (q.name == s.animation) seq = &q;
      if (!seq) throw InputError(a.base, "has no animation named '" + s.animation + "'");
    }
    anim.fps = s.fps > 0 ? s.fps : 30;
  }
  if (seq) {
    anim.track.times = seq->times;
    anim.track.step = seq->interpolation == Sequence::Interpolation::Step;
    if (seq->weightDriven()) {
      anim.track.weights = seq->weights;
    } else {
      anim.vertexSeq = seq;
      anim.names.clear();
      for (size_t k = 0; k < seq->positions.size(); ++k) anim.names.push_back("key_" + std::to_string(k));
    }
  }
  if (anim.track.times.empty()) throw InputError(a.base, "the animation has no keys");

  // Weight-driven: the transfer is per blendshape; only the curves move over.
  if (!anim.vertexSeq)
    anim.morphs = transferPoses(*lp.setup, lp.base, progress);
  else if (!s.glb.empty())
    anim.morphs = transferVertexSequence(*lp.setup, *anim.vertexSeq, progress);

  // Frame outputs are sampled at a uniform rate from the first key to the last.
  const std::vector<double> times = frameTimes(anim.track.times.back(), anim.fps);
  s.seqOpt.fps = anim.fps;
  FrameSampler sample(anim, lp.target, *lp.setup);
  auto frame = [&](size_t f, Points& p) { sample(times[f], p); };
  const size_t n = lp.target.vertexCount();
  if (!s.objSeq.empty()) {
    guard.check(s.objSeq);
    writeObjSequence(s.objSeq, lp.target, times.size(), frame, s.seqOpt, progress);
  }
  if (!s.pc2.empty()) {
    guard.check(s.pc2);
    // Sample k at frame start + k, as in the OBJ sequence's numbering.
    writePc2(s.pc2, n, times.size(), frame, s.seqOpt.startFrame, 1.0, progress);
  }
  if (!s.mdd.empty()) {
    guard.check(s.mdd);
    writeMdd(s.mdd, n, times, frame, progress);
  }
  if (!s.glb.empty()) {
    guard.check(s.glb);
    progress("write glTF", 0);
    // glTF interpolates between its own keys, so the glb keeps the source's.
    WeightsAnimation w;
    w.times = anim.track.times;
    w.step = anim.track.step;
    if (anim.vertexSeq) {
      for (size_t k = 0; k < anim.morphs.size(); ++k) {
        std::vector<double> onehot(anim.morphs.size(), 0.0);
        onehot[k] = 1;
        w.weights.push_back(std::move(onehot));
      }
    } else {
      w.weights = anim.track.weights;
    }
    GltfWriteOptions go;
    go.normalDeltas = s.gltfNormals;
    writeGltf(s.glb, lp.target, lp.target.positions, anim.names, anim.morphs, &w, go);
  }
  if (!quiet)
    std::fprintf(stderr, "[facetransfer] wrote %zu frame(s) at %g fps, %zu key(s)\n", times.size(), anim.fps,
                 anim.track.times.size());
  return 0;
}

// --- eval ---------------------------------------------------------------

struct EvalArgs {
  std::string caseDir, predDir, json, heatmapDir, targetLandmarks;
  std::vector<std::string> expressions;  // empty: every expression the case has truth for
  double heatmapMax = 0;  // 0: the default scale
};

#ifdef FT_HAVE_HEATMAP
// One PNG per expression, all on one colour scale so they compare.
void writeHeatmaps(const EvalArgs& a, const EvalCase& c, const std::map<std::string, Points>& preds,
                   const EvalResult& r, const InputGuard& guard) {
  std::error_code ec;
  fs::create_directories(a.heatmapDir, ec);
  if (!fs::is_directory(a.heatmapDir)) throw InputError(a.heatmapDir, "cannot create the heatmap folder");
  const Mesh mesh = readMesh(c.dir + "/neutral.obj");
  if (mesh.vertexCount() != c.neutral.size())
    throw InputError(c.dir + "/neutral.obj", "reads as a mesh of a different vertex count");
  ftrender::ViewFrame view;  // +z forward, +y up when there are no landmarks
  if (!a.targetLandmarks.empty()) {
    try {
      view = ftrender::faceFrame(mesh.positions, readLandmarks(a.targetLandmarks, mesh));
    } catch (const InputError& e) {
      throw InputError(a.targetLandmarks, e.problem());
    }
  }
  std::map<std::string, std::vector<double>> errors;
  std::vector<double> pooled, motion;
  for (const auto& name : c.expressions) {
    const Points truth = c.truth(name);
    errors[name] = vertexErrors(c, truth, preds.at(name));
    for (size_t i = 0; i < truth.size(); ++i)
      if (c.mask[i]) {
        pooled.push_back(errors[name][i]);
        motion.push_back((truth[i] - c.neutral[i]).norm());
      }
  }
  const bool given = a.heatmapMax > 0;
  const double maxError = given ? a.heatmapMax : ftrender::defaultErrorScale(pooled, motion);
  auto progress = stderrProgress();
  progress("render heatmaps", 0);
  ftrender::HeatmapRenderer renderer;
  char buf[256];
  std::snprintf(buf, sizeof buf, "|prediction - truth| per vertex; grey: outside the face mask; top of the bar: %s",
                given ? "--heatmap-max" : "95th percentile of all expressions' errors");
  const std::string subtitle = buf;
  for (const auto& row : r.rows) {
    ftrender::HeatmapPicture pic;
    pic.mesh = &mesh;
    pic.positions = mesh.positions;
    pic.errors = errors[row.expression];
    pic.mask = c.mask;
    pic.maxError = maxError;
    if (std::isfinite(row.eRel)) std::snprintf(buf, sizeof buf, "%s    E_rel %.3f", row.expression.c_str(), row.eRel);
    else std::snprintf(buf, sizeof buf, "%s    E_rel n/a (no motion)", row.expression.c_str());
    pic.title = buf;
    pic.subtitle = subtitle;
    pic.barTitle = ftrender::errorBarTitle(c.units);
    pic.view = view;
    const std::string out = (fs::path(a.heatmapDir) / (row.expression + ".png")).string();
    guard.check(out);
    renderer.writePng(pic, out);
  }
  if (!quiet)
    std::fprintf(stderr, "[facetransfer] wrote %zu heatmap(s) to %s, colour bar 0 to %.4g %s\n", r.rows.size(),
                 a.heatmapDir.c_str(), maxError, c.units.empty() ? "(mesh units)" : c.units.c_str());
}
#endif

int runEval(const EvalArgs& a) {
  if (!a.heatmapDir.empty()) {
#ifdef FT_HAVE_HEATMAP
    // Before any work: without an X server VTK would abort the process.
    const std::string why = ftrender::offscreenUnavailableReason();
    if (!why.empty()) throw InputError("", "--heatmap needs a display; run under xvfb-run (" + why + ")");
#else
    throw InputError("", "--heatmap is not available: this facetransfer was built without VTK");
#endif
  }
  EvalCase c = loadEvalCase(a.caseDir);
  const size_t truthCount = c.expressions.size();
  if (!a.expressions.empty()) {
    for (const auto& name : a.expressions)
      if (std::find(c.expressions.begin(), c.expressions.end(), name) == c.expressions.end())
        throw InputError(c.dir + "/truth", "has no " + name + ".obj: --expressions asks for '" + name + "'");
    std::vector<std::string> kept;
    for (const auto& name : c.expressions)
      if (std::find(a.expressions.begin(), a.expressions.end(), name) != a.expressions.end()) kept.push_back(name);
    c.expressions = kept;
  }
  // Pooled E_rel is over every expression scored, so a missing prediction is
  // an error, not a row left out; say how to score a subset on purpose.
  for (const auto& name : c.expressions) {
    const std::string file = a.predDir + "/" + name + ".obj";
    if (!fs::exists(file))
      throw InputError(file, "not found: the case has truth for " + name +
                                 "; transfer it too, or score only some expressions with --expressions");
  }
  InputGuard guard;
  for (const char* f : {"/neutral.obj", "/face_mask.txt"}) guard.add(c.dir + f);
  for (const auto& name : c.expressions) {
    guard.add(c.dir + "/truth/" + name + ".obj");
    guard.add(a.predDir + "/" + name + ".obj");
  }
  guard.add(a.targetLandmarks);
  if (!a.json.empty()) guard.check(a.json);
  const std::map<std::string, Points> preds = readPredictions(c, a.predDir);
  const EvalResult r = evaluate(c, preds);
  size_t width = 6;
  for (const auto& row : r.rows) width = std::max(width, row.expression.size());
  for (const auto& row : r.rows)
    std::printf("%-*s E_rel=%.3f mean_abs=%.4f p95_abs=%.4f max_abs=%.4f\n", static_cast<int>(width),
                row.expression.c_str(), row.eRel, row.meanAbs, row.p95Abs, row.maxAbs);
  std::printf("pooled E_rel=%.3f mean_abs=%.4f p95_abs=%.4f shapes=%zu", r.pooled.eRel, r.pooled.meanAbs,
              r.pooled.p95Abs, r.rows.size());
  if (r.rows.size() < truthCount) std::printf(" (of the %zu the case has)", truthCount);
  std::printf("\n");
  std::fflush(stdout);
  if (!a.json.empty()) {
    nlohmann::json j;
    j["case"] = a.caseDir;
    j["pred"] = a.predDir;
    auto rowJson = [](const EvalRow& e) {
      return nlohmann::json{{"expression", e.expression}, {"E_rel", e.eRel},   {"mean_abs", e.meanAbs},
                            {"p95_abs", e.p95Abs},        {"max_abs", e.maxAbs}, {"sum_err", e.sumErr},
                            {"sum_motion", e.sumMotion}};
    };
    j["pooled"] = rowJson(r.pooled);
    for (const auto& row : r.rows) j["per_expression"].push_back(rowJson(row));
    const std::string text = j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    writeFileAtomic(a.json, [&](std::ostream& o) { o << text; });
  }
#ifdef FT_HAVE_HEATMAP
  if (!a.heatmapDir.empty()) writeHeatmaps(a, c, preds, r, guard);
#endif
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"FaceTransfer: carry facial expressions and animation from a base face model to any "
               "target face model, whatever its topology, vertex count or vertex order."};
  app.set_version_flag("--version", std::string("facetransfer ") + FACETRANSFER_VERSION);
  app.require_subcommand(1);
  app.add_flag("-q,--quiet", quiet, "No progress or summary on stderr");

  std::string infoPath;
  bool infoJson = false;
  auto* info = app.add_subcommand(
      "info", "Describe a mesh, a glTF (morph targets, animations), an OBJ sequence folder or a PC2/MDD point cache");
  info->add_option("model", infoPath, "Mesh file, OBJ sequence folder, .pc2 or .mdd")->required();
  info->add_flag("--json", infoJson, "Print JSON");

  std::string rMesh, rLm, rOut, rPly, rAlgo = "exact";
  auto* regions = app.add_subcommand("regions", "Compute the geodesic landmark regions of a mesh (METHOD.md §4.1)");
  regions->add_option("--mesh", rMesh, "Mesh file")->required();
  regions->add_option("--landmarks", rLm, "Landmark file")->required();
  regions->add_option("--out", rOut, "Output JSON: per-vertex label and distance")->required();
  regions->add_option("--ply", rPly, "Also write a vertex-coloured PLY");
  regions->add_option("--geodesic", rAlgo, "exact, fmm or dijkstra")->check(CLI::IsMember({"exact", "fmm", "dijkstra"}))->capture_default_str();

  PairArgs tArgs;
  std::string poses = "all", outDir, tGlb;
  auto* transfer = app.add_subcommand("transfer", "Transfer base poses onto a target: one OBJ per pose and/or a GLB with morph targets");
  tArgs.add(transfer);
  transfer->add_option("--poses", poses, "all, or a comma-separated list of pose names")->capture_default_str();
  transfer->add_option("--out-dir", outDir, "Write <pose>.obj here (target vertices, order and frame)");
  transfer->add_option("--glb", tGlb, "Write the target with one morph target per pose");
  bool tNormals = false;
  transfer->add_flag("--gltf-normals", tNormals, "Give the GLB's morph targets NORMAL deltas too");

  PairArgs sArgs;
  SequenceArgs sq;
  auto* sequence = app.add_subcommand(
      "sequence", "Transfer a base animation, a Live Link Face take or a timeline of pose clips; write an OBJ "
                  "sequence, point caches (PC2, MDD) and/or a GLB");
  sArgs.add(sequence);
  auto* oTimeline = sequence->add_option("--timeline", sq.timeline,
                                         "Timeline file (facetransfer-timeline/1); else the base's own animation");
  auto* oAnimation = sequence->add_option("--animation", sq.animation, "Name of the base glTF animation (default: the first)");
  auto* oLivelink = sequence->add_option("--livelink", sq.livelink,
                                         "Live Link Face / ARKit CSV take: its blendshape channels drive the base poses");
  sequence->add_option("--livelink-map", sq.livelinkMap,
                       "JSON {\"CSVName\": \"pose\" or [\"pose\", ...] or \"\" to ignore}: overrides the automatic matching")
      ->needs(oLivelink);
  auto* oObjSeq = sequence->add_option("--base-obj-seq", sq.baseObjSeq,
                                       "Folder of <name>_<frame>.obj base frames (the base's vertices); each frame "
                                       "moves away from --base");
  oTimeline->excludes(oLivelink)->excludes(oObjSeq)->excludes(oAnimation);
  oLivelink->excludes(oObjSeq)->excludes(oAnimation);
  oObjSeq->excludes(oAnimation);
  sequence->add_option("--fps", sq.fps,
                       "Frame rate of the frame outputs (and of Live Link timecodes); default: the timeline's, 60 "
                       "for Live Link, the OBJ sequence manifest's, else 30")
      ->check(CLI::Range(0.001, 10000.0));
  sequence->add_option("--obj-seq", sq.objSeq, "Folder for <name>_<frame>.obj frames and a manifest");
  sequence->add_option("--pc2", sq.pc2, "PC2 point cache of every frame (target vertex order; rest mesh = the target)");
  sequence->add_option("--mdd", sq.mdd, "MDD point cache of every frame (target vertex order; rest mesh = the target)");
  sequence->add_option("--glb", sq.glb, "GLB with morph targets and the weights animation");
  sequence->add_flag("--gltf-normals", sq.gltfNormals, "Give the GLB's morph targets NORMAL deltas too");
  sequence->add_option("--name", sq.seqOpt.name, "Frame file name stem")->capture_default_str();
  sequence->add_option("--start-frame", sq.seqOpt.startFrame, "Number of the first frame (OBJ names, PC2 start)")
      ->capture_default_str();
  sequence->add_option("--padding", sq.seqOpt.padding, "Zero padding of frame numbers")->check(CLI::Range(1, 9))->capture_default_str();

  EvalArgs eArgs;
  auto* eval = app.add_subcommand("eval", "Score predictions against a ground-truth case (E_rel, as in shared/data/ict/README.md)");
  eval->add_option("--case", eArgs.caseDir, "Case folder: neutral.obj, face_mask.txt, truth/")->required();
  eval->add_option("--pred", eArgs.predDir, "Folder of <expression>.obj predictions")->required();
  eval->add_option("--expressions", eArgs.expressions,
                   "Score only these expressions (comma-separated; default: every one in the case's truth/)")
      ->delimiter(',');
  eval->add_option("--json", eArgs.json, "Also write the numbers as JSON");
  auto* heatOpt = eval->add_option("--heatmap", eArgs.heatmapDir,
                                   "Also write <expression>.png here: the per-vertex error on the target's neutral, "
                                   "front view, with a colour bar (renders with VTK: needs an X display or xvfb-run)");
  eval->add_option("--heatmap-max", eArgs.heatmapMax,
                   "Top of the heatmaps' colour bar in the mesh's units (default: the 95th percentile of the "
                   "errors over all expressions)")
      ->check(CLI::PositiveNumber)->needs(heatOpt);
  eval->add_option("--target-landmarks", eArgs.targetLandmarks,
                   "Landmarks of the case's neutral: the heatmaps then face the face (default: look along -z)")
      ->needs(heatOpt);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*info) return runInfo(infoPath, infoJson);
    if (*regions) return runRegions(rMesh, rLm, rOut, rPly, rAlgo);
    if (*transfer) return runTransfer(tArgs, poses, outDir, tGlb, tNormals);
    if (*sequence) return runSequence(sArgs, sq);
    if (*eval) return runEval(eArgs);
  } catch (const InputError& e) {
    std::fprintf(stderr, "facetransfer: error: %s\n", e.what());
    return 1;
  } catch (const Cancelled&) {
    std::fprintf(stderr, "facetransfer: cancelled\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "facetransfer: error: %s\n", e.what());
    return 1;
  }
  return 2;
}
