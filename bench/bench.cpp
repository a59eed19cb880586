// facetransfer_bench: wall time and peak memory of each stage, per target
// size, against the ICT base (../shared/data/ict). Targets of growing size
// are made by midpoint subdivision of dev_remesh_id (original vertices keep
// their indices, so the landmarks stay valid). Not part of ctest.
//
//   build/bin/facetransfer_bench [--shared DIR] [--levels N] [--runs K]
#include "facetransfer/base_model.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/matching.h"
#include "facetransfer/regions.h"
#include "facetransfer/sequence.h"
#include "facetransfer/transfer.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

using namespace ft;
namespace fs = std::filesystem;

namespace {

double peakMB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

template <class Fn>
double medianSeconds(int runs, Fn&& fn) {
  std::vector<double> t;
  for (int r = 0; r < runs; ++r) {
    const auto a = std::chrono::steady_clock::now();
    fn();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// One level of midpoint subdivision: each triangle becomes four.
Mesh subdivide(const Mesh& m) {
  const Triangulation t = triangulate(m);
  Mesh out;
  out.name = m.name + "+sub";
  out.positions = m.positions;
  std::map<std::pair<int, int>, int> mid;
  auto midpoint = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    out.positions.push_back(0.5 * (m.positions[a] + m.positions[b]));
    return mid[key] = static_cast<int>(out.positions.size()) - 1;
  };
  for (const auto& tri : t.tris) {
    const int ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]), ca = midpoint(tri[2], tri[0]);
    out.addPolygon({tri[0], ab, ca});
    out.addPolygon({ab, tri[1], bc});
    out.addPolygon({ca, bc, tri[2]});
    out.addPolygon({ab, bc, ca});
  }
  return out;
}

void row(const char* stage, size_t n, double secs, const std::string& extra = "") {
  std::printf("| %-28s | %9zu | %10.3f | %8.0f | %s\n", stage, n, secs, peakMB(), extra.c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::string shared = "../shared/data/ict";
  int levels = 2, runs = 3;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--shared") && i + 1 < argc) shared = argv[++i];
    else if (!std::strcmp(argv[i], "--levels") && i + 1 < argc) levels = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
    else {
      std::printf("usage: facetransfer_bench [--shared DIR] [--levels N] [--runs K]\n");
      return 2;
    }
  }
  if (!fs::exists(shared + "/base/neutral.obj")) {
    std::printf("facetransfer_bench: %s not found (needs ../shared/data/ict)\n", shared.c_str());
    return 1;
  }
  std::printf("| %-28s | %9s | %10s | %8s | notes\n", "stage", "vertices", "median s", "peak MB");
  std::printf("|%s|%s|%s|%s|------\n", std::string(30, '-').c_str(), std::string(11, '-').c_str(),
              std::string(12, '-').c_str(), std::string(10, '-').c_str());
  BaseModel base;
  const double tLoad = medianSeconds(runs, [&] {
    base = loadBaseObjFolder(shared + "/base/neutral.obj", shared + "/base/shapes");
  });
  row("load base (54 OBJ)", base.neutral.vertexCount(), tLoad);
  const Landmarks bl = readLandmarks(shared + "/base/landmarks.json", base.neutral);

  Mesh target = readMesh(shared + "/targets/dev_remesh_id/neutral.obj");
  const Landmarks tl = readLandmarks(shared + "/targets/dev_remesh_id/landmarks.json", target);
  const std::string tmp = (fs::temp_directory_path() / "facetransfer_bench").string();
  fs::create_directories(tmp);

  for (int level = 0; level <= levels; ++level) {
    if (level > 0) target = subdivide(target);
    const size_t n = target.vertexCount();
    const Triangulation tt = triangulate(target);
    const std::vector<int> src(tl.vertex.begin(), tl.vertex.end());
    Regions exact, dj;
    const int exactRuns = n > 100000 ? 1 : runs;
    const double tExact = medianSeconds(exactRuns, [&] { exact = exactGeodesicRegions(target.positions, tt.tris, src); });
    const double tDj = medianSeconds(runs, [&] {
      dj = dijkstraRegions(target.positions, vertexAdjacency(n, tt.tris), src);
    });
    Regions fm;
    const double tFm = medianSeconds(runs, [&] { fm = fastMarchingRegions(target.positions, tt.tris, src); });
    size_t same = 0, sameFm = 0;
    for (size_t v = 0; v < n; ++v) same += exact.label[v] == dj.label[v], sameFm += exact.label[v] == fm.label[v];
    char buf[128];
    row("regions exact (CGAL)", n, tExact, "reference");
    std::snprintf(buf, sizeof buf, "agreement with exact %.2f%%", 100.0 * same / n);
    row("regions dijkstra", n, tDj, buf);
    std::snprintf(buf, sizeof buf, "agreement with exact %.2f%%", 100.0 * sameFm / n);
    row("regions fast marching", n, tFm, buf);

    for (GeodesicAlgorithm g : {GeodesicAlgorithm::FastMarching, GeodesicAlgorithm::Exact}) {
      Settings s;
      s.geodesic = g;
      std::unique_ptr<TransferSetup> setup;
      const double tSetup = medianSeconds(g == GeodesicAlgorithm::Exact ? exactRuns : runs, [&] {
        setup = std::make_unique<TransferSetup>(base.neutral, bl, target, tl, s);
      });
      row(g == GeodesicAlgorithm::Exact ? "setup (exact regions+match)" : "setup (fmm regions+match)", n, tSetup);
      if (g == GeodesicAlgorithm::Exact) continue;
      std::vector<Points> poses;
      const double tPoses = medianSeconds(runs, [&] { poses = transferPoses(*setup, base); });
      row("transfer all 53 poses", n, tPoses);
      // A 1000-frame weight animation: three poses overlapping at a time.
      Points frame;
      double checksum = 0;
      std::vector<double> w(poses.size(), 0.0);
      const double tBake = medianSeconds(1, [&] {
        for (int f = 0; f < 1000; ++f) {
          std::fill(w.begin(), w.end(), 0.0);
          for (int k = 0; k < 3; ++k) w[(f / 40 + k * 7) % w.size()] = 0.5 + 0.5 * std::sin(0.05 * f + k);
          evaluateFrame(target.positions, poses, w, frame);
          checksum += frame[f % n].x();
        }
      });
      std::snprintf(buf, sizeof buf, "3 active poses per frame (checksum %.3g)", checksum);
      row("bake 1000 frames", n, tBake, buf);
      std::vector<std::string> names;
      for (const auto& p : base.poses) names.push_back(p.name);
      const double tGlb = medianSeconds(1, [&] {
        writeGltf(tmp + "/bench.glb", target, target.positions, names, poses);
      });
      row("export .glb (53 targets)", n, tGlb);
      ObjSequenceOptions o;
      const double tSeq = medianSeconds(1, [&] {
        writeObjSequence(tmp + "/seq", target, 100, [&](size_t f, Points& p) {
          std::fill(w.begin(), w.end(), 0.0);
          w[f % w.size()] = 1;
          evaluateFrame(target.positions, poses, w, p);
        }, o);
      });
      row("export OBJ sequence x100", n, tSeq);
    }
    if (n < 40000) {
      // The thesis's brute-force scan against the per-region kd-tree.
      const Triangulation bt = triangulate(base.neutral);
      const Frame bf = baseFrame(base.neutral.positions, bl);
      const Frame tf = targetFrame(target.positions, tl, base.neutral.positions, bl);
      const Points bc = bf.toCommon(base.neutral.positions), tc = tf.toCommon(target.positions);
      const std::vector<int> bsrc(bl.vertex.begin(), bl.vertex.end());
      const Regions br = dijkstraRegions(bc, vertexAdjacency(bc.size(), bt.tris), bsrc);
      const Regions tr = dijkstraRegions(tc, vertexAdjacency(tc.size(), tt.tris), src);
      const double tTree = medianSeconds(runs, [&] {
        matchVertices(bc, bt.tris, br, bsrc, tc, tr, src, MatchMode::Vertex);
      });
      const double tBrute = medianSeconds(1, [&] { matchVerticesBruteForce(bc, br, bsrc, tc, tr, src); });
      row("match kd-tree (vertex)", n, tTree);
      std::snprintf(buf, sizeof buf, "kd-tree is %.0fx faster", tBrute / tTree);
      row("match brute force (thesis)", n, tBrute, buf);
    }
  }
  fs::remove_all(tmp);
  return 0;
}
