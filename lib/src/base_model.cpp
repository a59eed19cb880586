// METHOD.md §2: extraction from the base. A pose is its displacement field
// D(v) = expressed(v) - neutral(v).
#include "facetransfer/base_model.h"
#include "facetransfer/threads.h"

#include "facetransfer/error.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

namespace ft {

int BaseModel::poseIndex(const std::string& name) const {
  for (size_t i = 0; i < poses.size(); ++i)
    if (poses[i].name == name) return static_cast<int>(i);
  return -1;
}

BaseModel loadBaseObjFolder(const std::string& neutral, const std::string& shapesDir,
                            const ProgressFn& progress) {
  namespace fs = std::filesystem;
  BaseModel base;
  base.neutral = readMesh(neutral);
  std::error_code ec;
  if (!fs::is_directory(shapesDir, ec)) throw InputError(shapesDir, "shapes folder not found");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(shapesDir))
    if (e.is_regular_file() && extensionOf(e.path().string()) == "obj" &&
        fs::weakly_canonical(e.path(), ec) != fs::weakly_canonical(neutral, ec))
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(shapesDir, "no .obj shape files in the folder");

  base.poses.resize(files.size());
  // Shape files are independent: read them on every core. Only the `v` lines
  // are needed, since a shape shares the neutral's polygons.
  std::atomic<size_t> next{0}, done{0};
  std::exception_ptr error;
  std::mutex errorMutex;
  const size_t n = base.neutral.vertexCount();
  auto worker = [&] {
    for (size_t i; (i = next++) < files.size();) {
      try {
        Points p = readObjPositions(files[i].string());
        if (p.size() != n)
          throw InputError(files[i].string(), "has " + std::to_string(p.size()) +
                                                  " vertices but the neutral " + neutral + " has " +
                                                  std::to_string(n));
        for (size_t v = 0; v < n; ++v) p[v] -= base.neutral.positions[v];
        base.poses[i] = Pose{files[i].stem().string(), std::move(p)};
        ++done;
      } catch (...) {
        std::lock_guard<std::mutex> lock(errorMutex);
        if (!error) error = std::current_exception();
        next = files.size();
      }
    }
  };
  const unsigned threads = std::max(1u, std::min<unsigned>(threadCount(), 8));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  report(progress, "load base shapes", 1.0);
  return base;
}

BaseModel loadBase(const std::string& path, const std::string& shapesDir, const ProgressFn& progress) {
  const std::string ext = extensionOf(path);
  if (shapesDir.empty()) {
    if (ext == "glb" || ext == "gltf") return readGltfBase(path);
    throw InputError(path, "a base needs poses: give a glTF/GLB with morph targets, or a shapes "
                           "folder (--base-shapes) of OBJs with the same vertices");
  }
  return loadBaseObjFolder(path, shapesDir, progress);
}

}  // namespace ft
