// Point caches: every vertex position of every frame, in the target's own
// vertex order, for tools that play vertex animation on a rest mesh (the
// target OBJ) instead of blendshapes. PC2 (Blender, Max, Maya, Houdini) is
// little endian with a start frame and a sample step in frames; MDD
// (LightWave, Blender, Houdini) is big endian with one time in seconds per
// frame. Both store float32.
#pragma once
#include "facetransfer/mesh.h"
#include "facetransfer/progress.h"

#include <functional>
#include <string>
#include <vector>

namespace ft {

/// Fills `out` with the positions of frame i (resized by the callee).
using FrameFn = std::function<void(size_t i, Points& out)>;

struct PointCacheInfo {
  enum class Format { Pc2, Mdd } format = Format::Pc2;
  size_t points = 0;
  size_t frames = 0;
  double startFrame = 0;      ///< PC2: frame number of the first sample
  double sampleRate = 1;      ///< PC2: frames from one sample to the next
  std::vector<double> times;  ///< MDD: seconds, one per frame
  /// Frames per second for MDD (from its times); 0 if unknown (PC2, or < 2 frames).
  double fps() const;
};

struct PointCache {
  PointCacheInfo info;
  std::vector<Points> frames;  ///< [frame][point]
};

/// `frames` samples of `points` positions from `frame`, one frame in memory
/// at a time. Atomic write. \throw InputError on a count a 32-bit header cannot
/// hold, a frame of the wrong size, or a coordinate float cannot hold.
void writePc2(const std::string& path, size_t points, size_t frames, const FrameFn& frame,
              double startFrame = 0, double sampleRate = 1, const ProgressFn& progress = {});

/// One frame per entry of `times` (seconds), as for writePc2.
void writeMdd(const std::string& path, size_t points, const std::vector<double>& times,
              const FrameFn& frame, const ProgressFn& progress = {});

/// The header only (and MDD's times), checked against the file size.
/// PC2 or MDD by extension. \throw InputError naming the file and problem.
PointCacheInfo readPointCacheInfo(const std::string& path);

/// Whole files. The header counts are checked against the file size before
/// anything is allocated, so a hostile header cannot ask for gigabytes.
PointCache readPc2(const std::string& path);
PointCache readMdd(const std::string& path);

}  // namespace ft
