// Folders of OBJ frames, <name>_<frame>.obj, as writeObjSequence makes them
// and as other tools export vertex animation: found and ordered here, and
// read as a vertex-driven base Sequence.
#pragma once
#include "facetransfer/base_model.h"
#include "facetransfer/progress.h"

#include <string>
#include <vector>

namespace ft {

struct ObjSequenceFolder {
  std::string dir;
  std::string name;                ///< the part before _<frame>
  std::vector<std::string> files;  ///< paths, in frame-number order
  std::vector<long long> frames;   ///< frame number of each file
  int padding = 0;                 ///< digits, if every frame number has the same count; else 0
  std::string manifest;            ///< <name>.json of format facetransfer-objseq/1, or ""
  double manifestFps = 0;          ///< its frame rate, 0 without a manifest
  std::vector<long long> missing;  ///< frame numbers absent between first and last (at most 100)
  size_t missingCount = 0;
};

/// The frames of `dir`. Files not named <name>_<digits>.obj are left out.
/// With `name` empty, the folder must hold one sequence name (or a manifest
/// that names one). \throw InputError naming the folder: not a folder, no
/// frames, several names, a frame number twice (frame_1 and frame_0001).
ObjSequenceFolder scanObjSequence(const std::string& dir, const std::string& name = "");

/// Every frame as a key of a vertex-driven Sequence, key k at
/// (frame_k - frame_0) / fps seconds, with `rest` as the shape the keys move
/// away from. \throw InputError naming the frame file whose vertex count
/// differs from rest's.
Sequence readObjSequence(const ObjSequenceFolder& folder, const Points& rest, double fps,
                         const ProgressFn& progress = {});

}  // namespace ft
