// facetransfer: the headless command-line tool. Thin: parse, call lib/, turn
// ft::InputError into exit code 1 with one line naming the file and problem.
#include "facetransfer/base_model.h"
#include "facetransfer/error.h"
#include "facetransfer/eval.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/regions.h"
#include "facetransfer/sequence.h"
#include "facetransfer/timeline.h"
#include "facetransfer/transfer.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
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
  std::string method = "vertex", match = "surface", geodesic = "fmm";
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
    c->add_option("--method", method, "vertex (METHOD.md §4) or cluster (§3)")
        ->check(CLI::IsMember({"vertex", "cluster"}))->capture_default_str();
    c->add_option("--match", match, "vertex: closest base vertex; surface: closest point on the base surface")
        ->check(CLI::IsMember({"vertex", "surface"}))->capture_default_str();
    c->add_option("--geodesic", geodesic, "Region distances: exact (CGAL), fmm (fast marching, near-exact) or dijkstra (edges)")
        ->check(CLI::IsMember({"exact", "fmm", "dijkstra"}))->capture_default_str();
    c->add_option("--smooth-depth", smoothDepth, "k-ring displacement smoothing depth (0 = off)")
        ->check(CLI::Range(0, 10))->capture_default_str();
    c->add_flag("--no-eyelid-correction", noEyelid, "Do not rescale the eyelid regions to the target's lid gap");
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
    return s;
  }
};

struct LoadedPair {
  BaseModel base;
  Mesh target;
  std::unique_ptr<TransferSetup> setup;
};

LoadedPair loadPair(const PairArgs& a, InputGuard& guard) {
  for (const auto* p : {&a.base, &a.baseShapes, &a.baseLandmarks, &a.target, &a.targetLandmarks}) guard.add(*p);
  auto progress = stderrProgress();
  LoadedPair lp;
  progress("load base", 0);
  lp.base = loadBase(a.base, a.baseShapes, progress);
  progress("load target", 0);
  lp.target = readMesh(a.target);
  const Landmarks bl = readLandmarks(a.baseLandmarks, lp.base.neutral);
  const Landmarks tl = readLandmarks(a.targetLandmarks, lp.target);
  lp.setup = std::make_unique<TransferSetup>(lp.base.neutral, bl, lp.target, tl, a.settings(), progress);
  if (!quiet)
    for (const auto& w : lp.setup->warnings()) std::fprintf(stderr, "[facetransfer] warning: %s\n", w.c_str());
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
  if (fs::is_directory(path, ec)) {
    // An OBJ sequence folder: its manifest, or the frames it holds.
    size_t frames = 0;
    for (const auto& e : fs::directory_iterator(path))
      if (extensionOf(e.path().string()) == "obj") ++frames;
    j["kind"] = "obj-sequence";
    j["frames"] = frames;
    for (const auto& e : fs::directory_iterator(path))
      if (extensionOf(e.path().string()) == "json") {
        std::ifstream in(e.path());
        try {
          const auto m = nlohmann::json::parse(in);
          if (m.value("format", "") == "facetransfer-objseq/1") j["manifest"] = m;
        } catch (const std::exception&) {
        }
      }
  } else {
    const std::string ext = extensionOf(path);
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
                const std::string& glb) {
  if (outDir.empty() && glb.empty()) throw InputError("", "give --out-dir and/or --glb: nowhere to write");
  InputGuard guard;
  const auto t0 = std::chrono::steady_clock::now();
  LoadedPair lp = loadPair(a, guard);
  std::vector<int> chosen;
  if (posesArg == "all") {
    for (size_t i = 0; i < lp.base.poses.size(); ++i) chosen.push_back(static_cast<int>(i));
  } else {
    for (const auto& name : splitList(posesArg)) {
      const int i = lp.base.poseIndex(name);
      if (i < 0) {
        std::string avail;
        for (size_t k = 0; k < lp.base.poses.size() && k < 60; ++k) avail += (k ? ", " : "") + lp.base.poses[k].name;
        throw InputError(a.base, "has no pose '" + name + "' (it has: " + avail + ")");
      }
      chosen.push_back(i);
    }
  }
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
    writeGltf(glb, lp.target, lp.target.positions, names, disps);
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet)
    std::fprintf(stderr, "[facetransfer] transferred %zu pose(s) onto %zu vertices in %.2f s\n", names.size(),
                 lp.target.vertexCount(), secs);
  return 0;
}

// --- sequence -----------------------------------------------------------

int runSequence(const PairArgs& a, const std::string& timelinePath, const std::string& animation,
                const std::string& objSeq, const std::string& glb, ObjSequenceOptions seqOpt) {
  if (objSeq.empty() && glb.empty()) throw InputError("", "give --obj-seq and/or --glb: nowhere to write");
  InputGuard guard;
  guard.add(timelinePath);
  LoadedPair lp = loadPair(a, guard);
  auto progress = stderrProgress();
  std::vector<std::string> names;
  for (const auto& p : lp.base.poses) names.push_back(p.name);

  // The animation to carry: a timeline of pose clips, or one of the base's.
  WeightTrack track;
  std::vector<Points> morphs;  // target displacements that the track weights
  if (!timelinePath.empty()) {
    const Timeline tl = readTimeline(timelinePath);
    for (const auto& c : tl.clips)
      if (lp.base.poseIndex(c.pose) < 0) throw InputError(timelinePath, "clip pose '" + c.pose + "' is not a pose of the base");
    seqOpt.fps = tl.fps;
    track = sampleTimeline(tl, names);
    morphs = transferPoses(*lp.setup, lp.base, progress);
  } else {
    if (lp.base.sequences.empty())
      throw InputError(a.base, "has no animation: give --timeline, or a base glTF with a weights animation");
    const Sequence* seq = &lp.base.sequences.front();
    if (!animation.empty()) {
      seq = nullptr;
      for (const auto& s : lp.base.sequences)
        if (s.name == animation) seq = &s;
      if (!seq) throw InputError(a.base, "has no animation named '" + animation + "'");
    }
    track.times = seq->times;
    track.step = seq->interpolation == Sequence::Interpolation::Step;
    if (seq->weightDriven()) {
      // Weight-driven: the transfer is per blendshape; only the curves move over.
      track.weights = seq->weights;
      morphs = transferPoses(*lp.setup, lp.base, progress);
    } else {
      morphs = transferVertexSequence(*lp.setup, *seq, progress);
      names.clear();
      for (size_t k = 0; k < morphs.size(); ++k) {
        names.push_back("key_" + std::to_string(k));
        std::vector<double> onehot(morphs.size(), 0.0);
        onehot[k] = 1;
        track.weights.push_back(onehot);
      }
    }
  }
  if (!objSeq.empty()) {
    guard.check(objSeq);
    writeObjSequence(objSeq, lp.target, track.times.size(),
                     [&](size_t f, Points& p) { evaluateFrame(lp.target.positions, morphs, track.weights[f], p); },
                     seqOpt, progress);
  }
  if (!glb.empty()) {
    guard.check(glb);
    progress("write glTF", 0);
    WeightsAnimation anim;
    anim.times = track.times;
    anim.weights = track.weights;
    anim.step = track.step;
    writeGltf(glb, lp.target, lp.target.positions, names, morphs, &anim);
  }
  if (!quiet) std::fprintf(stderr, "[facetransfer] wrote %zu frame(s)\n", track.times.size());
  return 0;
}

// --- eval ---------------------------------------------------------------

int runEval(const std::string& caseDir, const std::string& predDir, const std::string& jsonOut) {
  const EvalCase c = loadEvalCase(caseDir);
  const EvalResult r = evaluateDir(c, predDir);
  size_t width = 6;
  for (const auto& row : r.rows) width = std::max(width, row.expression.size());
  for (const auto& row : r.rows)
    std::printf("%-*s E_rel=%.3f mean_abs=%.4f p95_abs=%.4f max_abs=%.4f\n", static_cast<int>(width),
                row.expression.c_str(), row.eRel, row.meanAbs, row.p95Abs, row.maxAbs);
  std::printf("pooled E_rel=%.3f mean_abs=%.4f p95_abs=%.4f shapes=%zu\n", r.pooled.eRel, r.pooled.meanAbs,
              r.pooled.p95Abs, r.rows.size());
  if (!jsonOut.empty()) {
    nlohmann::json j;
    j["case"] = caseDir;
    j["pred"] = predDir;
    auto rowJson = [](const EvalRow& e) {
      return nlohmann::json{{"expression", e.expression}, {"E_rel", e.eRel},   {"mean_abs", e.meanAbs},
                            {"p95_abs", e.p95Abs},        {"max_abs", e.maxAbs}, {"sum_err", e.sumErr},
                            {"sum_motion", e.sumMotion}};
    };
    j["pooled"] = rowJson(r.pooled);
    for (const auto& row : r.rows) j["per_expression"].push_back(rowJson(row));
    const std::string text = j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    writeFileAtomic(jsonOut, [&](std::ostream& o) { o << text; });
  }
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
  auto* info = app.add_subcommand("info", "Describe a mesh, a glTF (morph targets, animations) or an OBJ sequence folder");
  info->add_option("model", infoPath, "Mesh file or OBJ sequence folder")->required();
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

  PairArgs sArgs;
  std::string timeline, animation, objSeq, sGlb;
  ObjSequenceOptions seqOpt;
  auto* sequence = app.add_subcommand("sequence", "Transfer a base animation or a timeline of pose clips; write an OBJ sequence and/or a GLB");
  sArgs.add(sequence);
  sequence->add_option("--timeline", timeline, "Timeline file (facetransfer-timeline/1); else the base's own animation");
  sequence->add_option("--animation", animation, "Name of the base glTF animation (default: the first)");
  sequence->add_option("--obj-seq", objSeq, "Folder for <name>_<frame>.obj frames and a manifest");
  sequence->add_option("--glb", sGlb, "GLB with morph targets and the weights animation");
  sequence->add_option("--name", seqOpt.name, "Frame file name stem")->capture_default_str();
  sequence->add_option("--start-frame", seqOpt.startFrame, "Number of the first frame")->capture_default_str();
  sequence->add_option("--padding", seqOpt.padding, "Zero padding of frame numbers")->check(CLI::Range(1, 9))->capture_default_str();

  std::string eCase, ePred, eJson;
  auto* eval = app.add_subcommand("eval", "Score predictions against a ground-truth case (E_rel, as in shared/data/ict/README.md)");
  eval->add_option("--case", eCase, "Case folder: neutral.obj, face_mask.txt, truth/")->required();
  eval->add_option("--pred", ePred, "Folder of <expression>.obj predictions")->required();
  eval->add_option("--json", eJson, "Also write the numbers as JSON");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*info) return runInfo(infoPath, infoJson);
    if (*regions) return runRegions(rMesh, rLm, rOut, rPly, rAlgo);
    if (*transfer) return runTransfer(tArgs, poses, outDir, tGlb);
    if (*sequence) return runSequence(sArgs, timeline, animation, objSeq, sGlb, seqOpt);
    if (*eval) return runEval(eCase, ePred, eJson);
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
