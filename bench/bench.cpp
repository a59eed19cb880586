// facetransfer_bench (issue 5): wall time and peak memory of each stage, per
// base and target size. Targets are ICT meshes refined without moving a
// vertex, so the landmarks keep their indices and the surface its shape:
//   m  midpoint subdivision (each triangle into four, vertices x4)
//   s  sqrt(3) split (a vertex at each triangle's centroid, the old edges
//      flipped to join neighbouring centroids; vertices x3)
// "dense:ms" is dev_dense_id refined by m then s. The 100k base is the ICT
// base refined by "ss", every shape the same way (a new vertex is the mean of
// its parents in every shape). Each target size runs in its own child
// process, so the peak memory (getrusage maxrss) of a row is that size's own.
// Not part of ctest.
//
//   build/bin/facetransfer_bench [--shared DIR] [--runs K] [--targets A,B,..]
//       [--base ict|ict:ss] [--exact-max N] [--registration-max N]
//       [--threads SPEC] [--frame-eval] [--frame-target SPEC] [--write-target SPEC DIR]
#include "facetransfer/base_model.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/matching.h"
#include "facetransfer/regions.h"
#include "facetransfer/sequence.h"
#include "facetransfer/threads.h"
#include "facetransfer/transfer.h"
#include "refine.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <unordered_map>

using namespace ft;
using namespace ft::bench;
namespace fs = std::filesystem;

namespace {

double peakMB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Wall and CPU time (all threads) of the median run: on a machine
// shared with other jobs, wall time also counts the time spent waiting for a
// core, CPU time does not.
struct Timing {
  double wall = 0, cpu = 0;
  operator double() const { return wall; }
};

template <class Fn>
Timing medianSeconds(int runs, Fn&& fn) {
  std::vector<std::pair<double, double>> t;
  for (int r = 0; r < std::max(1, runs); ++r) {
    const double a = now(), c = cpuSeconds();
    fn();
    t.emplace_back(now() - a, cpuSeconds() - c);
  }
  std::sort(t.begin(), t.end());
  return {t[t.size() / 2].first, t[t.size() / 2].second};
}

std::string opsOf(const std::string& spec) {
  const auto c = spec.find(':');
  return c == std::string::npos ? "" : spec.substr(c + 1);
}

// "remesh", "dense", "moved" are the ICT targets; ":ops" refines them.
Mesh makeTarget(const std::string& shared, const std::string& spec, Landmarks& lm, std::string& lmFile) {
  const std::string name = spec.substr(0, spec.find(':'));
  const std::string dir = shared + "/targets/dev_" + (name == "remesh" ? "remesh_id" : name == "dense" ? "dense_id" : name);
  Mesh m = readMesh(dir + "/neutral.obj");
  lmFile = dir + "/landmarks.json";
  lm = readLandmarks(lmFile, m);
  for (char op : opsOf(spec)) m = refine(m, op).mesh;
  m.name = spec;
  return m;
}

BaseModel refineBase(const BaseModel& b, const std::string& ops) {
  BaseModel out = b;
  for (char op : ops) {
    const Refined r = refine(out.neutral, op);
    for (auto& p : out.poses) p.displacement = refineField(p.displacement, r);
    out.neutral = r.mesh;
  }
  return out;
}

struct Options {
  std::string shared = "../shared/data/ict";
  int runs = 3;
  std::vector<std::string> targets{"remesh", "dense", "dense:m", "dense:ms", "dense:mss"};
  std::string base = "ict";
  size_t exactMax = 130000, registrationMax = 400000, bruteMax = 40000;
  std::string threads;  ///< a target spec for the 1- vs 2-thread rows
  bool frameEval = false;
  std::string frameTarget = "dense:m";
  std::string tmp;
};

std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

struct Printer {
  std::string base, target;
  void row(const char* stage, size_t n, Timing t, const std::string& extra = "") const {
    const std::string cpu = t.cpu > 0 ? fmt("%8.3f", t.cpu) : "       -";
    std::printf("| %-9s | %-10s | %8zu | %-34s | %9.3f | %s | %7.0f | %s\n", base.c_str(), target.c_str(), n, stage,
                t.wall, cpu.c_str(), peakMB(), extra.c_str());
    std::fflush(stdout);
  }
};


double agreement(const Regions& a, const Regions& b) {
  size_t same = 0;
  for (size_t v = 0; v < a.label.size(); ++v) same += a.label[v] == b.label[v];
  return 100.0 * same / a.label.size();
}

// The base as the CLI meets it: a neutral OBJ and 53 shape OBJs on disk.
BaseModel loadBaseTimed(const Options& o, const Printer& pr, Landmarks& bl) {
  const std::string ops = opsOf(o.base);
  std::string neutral = o.shared + "/base/neutral.obj", shapes = o.shared + "/base/shapes";
  const Mesh ictNeutral = readMesh(neutral);
  bl = readLandmarks(o.shared + "/base/landmarks.json", ictNeutral);
  if (!ops.empty()) {
    const BaseModel refined = refineBase(loadBaseObjFolder(neutral, shapes), ops);
    neutral = o.tmp + "/base/neutral.obj";
    shapes = o.tmp + "/base/shapes";
    fs::create_directories(shapes);
    writeObj(neutral, refined.neutral, refined.neutral.positions);
    for (const auto& p : refined.poses) {
      Points q = refined.neutral.positions;
      for (size_t v = 0; v < q.size(); ++v) q[v] += p.displacement[v];
      writeObj(shapes + "/" + p.name + ".obj", refined.neutral, q);
    }
  }
  BaseModel base;
  const Timing t = medianSeconds(o.runs, [&] { base = loadBaseObjFolder(neutral, shapes); });
  pr.row("load base (54 OBJ)", base.neutral.vertexCount(), t);
  return base;
}

void benchTarget(const Options& o, const std::string& spec) {
  Printer pr{o.base, spec};
  Landmarks bl, tl;
  const BaseModel base = loadBaseTimed(o, pr, bl);
  std::string lmFile;
  {
    const Mesh made = makeTarget(o.shared, spec, tl, lmFile);
    writeObj(o.tmp + "/target.obj", made, made.positions);
  }
  Mesh target;
  const Timing tLoad = medianSeconds(o.runs, [&] { target = readMesh(o.tmp + "/target.obj"); });
  const size_t n = target.vertexCount();
  pr.row("load target OBJ", n, tLoad);
  const int heavyRuns = n > 150000 ? 1 : o.runs;  // one run of the slow stages on big meshes

  Frame bf, tf;
  Points bc, tc;
  const Timing tNorm = medianSeconds(o.runs, [&] {
    bf = baseFrame(base.neutral.positions, bl);
    tf = targetFrame(target.positions, tl, base.neutral.positions, bl);
    bc = bf.toCommon(base.neutral.positions);
    tc = tf.toCommon(target.positions);
  });
  pr.row("normalize (both)", n, tNorm);

  const Triangulation bt = triangulate(base.neutral), tt = triangulate(target);
  const std::vector<int> bsrc(bl.vertex.begin(), bl.vertex.end()), tsrc(tl.vertex.begin(), tl.vertex.end());
  Regions br, tr, tdj, tex;
  const Timing tBr = medianSeconds(o.runs, [&] { br = fastMarchingRegions(bc, bt.tris, bsrc); });
  pr.row("regions base, fast marching", base.neutral.vertexCount(), tBr);
  const Timing tTr = medianSeconds(o.runs, [&] { tr = fastMarchingRegions(tc, tt.tris, tsrc); });
  const Timing tDj = medianSeconds(o.runs, [&] { tdj = dijkstraRegions(tc, vertexAdjacency(n, tt.tris), tsrc); });
  if (n <= o.exactMax) {
    const Timing tEx = medianSeconds(1, [&] { tex = exactGeodesicRegions(tc, tt.tris, tsrc); });
    pr.row("regions target, CGAL exact", n, tEx, "reference, 1 run");
    pr.row("regions target, fast marching", n, tTr,
           fmt("%.2f%% equal to exact, %.0fx faster", agreement(tr, tex), tEx / tTr));
    pr.row("regions target, dijkstra", n, tDj, fmt("%.2f%% equal to exact", agreement(tdj, tex)));
  } else {
    pr.row("regions target, fast marching", n, tTr, "CGAL exact skipped (too slow above --exact-max)");
    pr.row("regions target, dijkstra", n, tDj, fmt("%.2f%% equal to fast marching", agreement(tdj, tr)));
  }

  const Timing tMatch = medianSeconds(heavyRuns, [&] {
    matchVertices(bc, bt.tris, br, bsrc, tc, tr, tsrc, MatchMode::Surface);
  });
  pr.row("matching, kd-tree (surface)", n, tMatch);
  if (n <= o.bruteMax) {
    const Timing tTree = medianSeconds(o.runs, [&] { matchVertices(bc, bt.tris, br, bsrc, tc, tr, tsrc, MatchMode::Vertex); });
    const Timing tBrute = medianSeconds(1, [&] { matchVerticesBruteForce(bc, br, bsrc, tc, tr, tsrc); });
    pr.row("matching, kd-tree (vertex)", n, tTree);
    pr.row("matching, brute force (thesis)", n, tBrute, fmt("kd-tree is %.0fx faster", tBrute / tTree));
  }

  Settings vs;
  vs.method = Method::Vertex;
  std::unique_ptr<TransferSetup> setup;
  const Timing tVs = medianSeconds(heavyRuns, [&] { setup = std::make_unique<TransferSetup>(base.neutral, bl, target, tl, vs); });
  pr.row("setup vertex (regions+matching)", n, tVs);
  if (n <= o.registrationMax) {
    std::unique_ptr<TransferSetup> reg;
    const Timing tRs = medianSeconds(n > 20000 ? 1 : o.runs, [&] {
      reg = std::make_unique<TransferSetup>(base, bl, target, tl, Settings{});
    });
    pr.row("setup registration (default)", n, tRs);
  }

  std::vector<Points> poses;
  const Timing tPoses = medianSeconds(o.runs, [&] { poses = transferPoses(*setup, base); });
  pr.row("transfer all 53 poses", n, tPoses);

  // A 1000-frame weight animation: three poses overlapping at a time.
  auto weightsAt = [&](size_t f, std::vector<double>& w) {
    w.assign(poses.size(), 0.0);
    for (size_t k = 0; k < 3; ++k) w[(f / 40 + k * 7) % w.size()] = 0.5 + 0.5 * std::sin(0.05 * double(f) + double(k));
  };
  // The bake: float frames (what a point cache or a GPU buffer stores),
  // made 32 at a time into one reused buffer and handed on, as a writer
  // would take them. The checksum reads one vertex of every frame.
  double checksum = 0;
  const Timing tBake = medianSeconds(heavyRuns, [&] {
    checksum = 0;
    bakeSequence(target.positions, poses, 1000, weightsAt, [&](size_t first, size_t count, const float* xyz) {
      for (size_t k = 0; k < count; ++k) checksum += xyz[3 * (n * k + (first + k) % n)];
    });
  });
  pr.row("bake 1000 frames (3 active), float", n, tBake, fmt("checksum %.6g", checksum));
  // The same frames one at a time in double, as the app's timeline makes them.
  Points frame;
  std::vector<double> w;
  const Timing tFrames = medianSeconds(heavyRuns, [&] {
    checksum = 0;
    for (size_t f = 0; f < 1000; ++f) {
      weightsAt(f, w);
      evaluateFrame(target.positions, poses, w, frame);
      checksum += frame[f % n].x();
    }
  });
  pr.row("1000 x evaluateFrame (3 active)", n, tFrames, fmt("checksum %.6g", checksum));

  std::vector<std::string> names;
  for (const auto& p : base.poses) names.push_back(p.name);
  const Timing tGlb = medianSeconds(heavyRuns, [&] { writeGltf(o.tmp + "/bench.glb", target, target.positions, names, poses); });
  pr.row("export .glb (53 morph targets)", n, tGlb, fmt("%.0f MB", fs::file_size(o.tmp + "/bench.glb") / 1e6));
  fs::remove(o.tmp + "/bench.glb");
  ObjSequenceOptions so;
  const Timing tSeq = medianSeconds(1, [&] {
    writeObjSequence(o.tmp + "/seq", target, 100, [&](size_t f, Points& p) {
      w.assign(poses.size(), 0.0);
      w[f % w.size()] = 1;
      evaluateFrame(target.positions, poses, w, p);
    }, so);
  });
  pr.row("export OBJ sequence x100", n, tSeq);
  fs::remove_all(o.tmp + "/seq");
  pr.row("peak of the whole pipeline", n, Timing{}, "maxrss of this size's process");
}

// The same stages on 1 and on 2 threads.
void benchThreads(const Options& o, const std::string& spec) {
  Printer pr{o.base, spec};
  Landmarks bl, tl;
  std::string lmFile;
  const BaseModel base = loadBaseObjFolder(o.shared + "/base/neutral.obj", o.shared + "/base/shapes");
  bl = readLandmarks(o.shared + "/base/landmarks.json", base.neutral);
  const Mesh target = makeTarget(o.shared, spec, tl, lmFile);
  const size_t n = target.vertexCount();
  Settings vs;
  vs.method = Method::Vertex;
  std::map<unsigned, std::vector<Timing>> t;
  for (unsigned threads : {1u, 2u}) {
    setThreadCount(threads);
    std::unique_ptr<TransferSetup> setup;
    t[threads].push_back(medianSeconds(o.runs, [&] { setup = std::make_unique<TransferSetup>(base.neutral, bl, target, tl, vs); }));
    std::vector<Points> poses;
    t[threads].push_back(medianSeconds(o.runs, [&] { poses = transferPoses(*setup, base); }));
    t[threads].push_back(medianSeconds(1, [&] { TransferSetup r(base, bl, target, tl, Settings{}); }));
  }
  setThreadCount(0);
  const char* stages[] = {"setup vertex", "transfer all 53 poses", "setup registration"};
  for (size_t i = 0; i < 3; ++i) {
    pr.row((std::string(stages[i]) + ", 1 thread").c_str(), n, t[1][i]);
    pr.row((std::string(stages[i]) + ", 2 threads").c_str(), n, t[2][i], fmt("speedup %.2fx", t[1][i] / t[2][i]));
  }
}

// The app's timeline: one frame of a 100k target (dense:m, as in the
// table's 105k column) from the transferred poses, the way the app asks for
// it (TransferSetup::evaluateFrame) and as the plain sum of transferred
// poses (evaluateFrame), which it must equal.
void benchFrameEval(const Options& o) {
  const BaseModel base = loadBaseObjFolder(o.shared + "/base/neutral.obj", o.shared + "/base/shapes");
  const Landmarks bl = readLandmarks(o.shared + "/base/landmarks.json", base.neutral);
  Landmarks tl;
  std::string lmFile;
  const Mesh target = makeTarget(o.shared, o.frameTarget, tl, lmFile);
  Printer pr{"ict", o.frameTarget};
  Settings vs;
  vs.method = Method::Vertex;
  const TransferSetup setup(base.neutral, bl, target, tl, vs);
  const std::vector<Points> poses = transferPoses(setup, base);
  Points out, plain;
  for (int active : {3, 53}) {
    std::vector<double> w(poses.size(), 0.0);
    for (int k = 0; k < active; ++k) w[static_cast<size_t>(k)] = 0.3 + 0.01 * k;
    const Timing t = medianSeconds(201, [&] { setup.evaluateFrame(target.positions, base, poses, w, out); });
    const Timing tp = medianSeconds(201, [&] { evaluateFrame(target.positions, poses, w, plain); });
    double diff = 0, motion = 0;
    for (size_t v = 0; v < out.size(); ++v) {
      diff = std::max(diff, (out[v] - plain[v]).norm());
      motion = std::max(motion, (plain[v] - target.positions[v]).norm());
    }
    const std::string label = std::to_string(active) + " active";
    pr.row(("app frame, " + label).c_str(), target.vertexCount(), t,
           fmt("%.2f ms (%.2f ms CPU; target <= 5 ms)", 1e3 * t.wall, 1e3 * t.cpu) +
               fmt(", max difference %.1e of the motion", diff / motion));
    pr.row(("sum of transferred, " + label).c_str(), target.vertexCount(), tp,
           fmt("%.2f ms (%.2f ms CPU)", 1e3 * tp.wall, 1e3 * tp.cpu));
  }
}

// Runs fn in a child process so its peak memory is its own.
void inChild(const std::function<void()>& fn) {
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    int rc = 0;
    try {
      fn();
    } catch (const std::exception& e) {
      std::printf("facetransfer_bench: %s\n", e.what());
      rc = 1;
    }
    std::fflush(stdout);
    _exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) std::printf("(child for this row failed, status %d)\n", status);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string writeSpec, writeDir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool more = i + 1 < argc;
    if (a == "--shared" && more) o.shared = argv[++i];
    else if (a == "--runs" && more) o.runs = std::atoi(argv[++i]);
    else if (a == "--targets" && more) o.targets = split(argv[++i]);
    else if (a == "--base" && more) o.base = argv[++i];
    else if (a == "--exact-max" && more) o.exactMax = std::strtoul(argv[++i], nullptr, 10);
    else if (a == "--registration-max" && more) o.registrationMax = std::strtoul(argv[++i], nullptr, 10);
    else if (a == "--threads" && more) o.threads = argv[++i];
    else if (a == "--frame-eval") o.frameEval = true;
    else if (a == "--frame-target" && more) o.frameTarget = argv[++i];
    else if (a == "--write-target" && i + 2 < argc) writeSpec = argv[++i], writeDir = argv[++i];
    else {
      std::printf(
          "usage: facetransfer_bench [--shared DIR] [--runs K] [--targets remesh,dense,dense:m,...]\n"
          "         [--base ict|ict:ss] [--exact-max N] [--registration-max N] [--threads SPEC]\n"
          "         [--frame-eval] [--frame-target SPEC] [--write-target SPEC DIR]\n"
          "  a target SPEC is remesh|dense|moved, refined by ':' then m (midpoint, x4) and s (sqrt3, x3)\n"
          "  an empty --targets \"\" skips the per-size rows\n");
      return 2;
    }
  }
  if (!fs::exists(o.shared + "/base/neutral.obj")) {
    std::printf("facetransfer_bench: %s not found (needs ../shared/data/ict)\n", o.shared.c_str());
    return 1;
  }
  if (!writeSpec.empty()) {
    // A refined target on disk with its landmarks, for timing the CLI.
    Landmarks lm;
    std::string lmFile;
    const Mesh m = makeTarget(o.shared, writeSpec, lm, lmFile);
    fs::create_directories(writeDir);
    writeObj(writeDir + "/neutral.obj", m, m.positions);
    fs::copy_file(lmFile, writeDir + "/landmarks.json", fs::copy_options::overwrite_existing);
    std::printf("%s: %zu vertices\n", writeDir.c_str(), m.vertexCount());
    return 0;
  }
  o.tmp = (fs::temp_directory_path() / ("facetransfer_bench." + std::to_string(getpid()))).string();
  fs::create_directories(o.tmp);
  std::printf("| %-9s | %-10s | %8s | %-34s | %9s | %8s | %7s | notes\n", "base", "target", "vertices", "stage",
              "median s", "CPU s", "peak MB");
  std::printf("|-----------|------------|----------|------------------------------------|-----------|----------|---------|------\n");
  for (const auto& spec : o.targets) inChild([&] { benchTarget(o, spec); });
  if (!o.threads.empty()) inChild([&] { benchThreads(o, o.threads); });
  if (o.frameEval) inChild([&] { benchFrameEval(o); });
  fs::remove_all(o.tmp);
  return 0;
}
