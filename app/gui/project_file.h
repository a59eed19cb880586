// The `facetransfer-project/1` file as data, parsed without Qt and without
// touching the disk: Project::fromJson loads what it names, and the fuzzer
// (fuzz/project_fuzzer.cpp) runs this parser on its own.
#pragma once
#include "facetransfer/timeline.h"
#include "facetransfer/transfer.h"

#include <optional>
#include <string>
#include <vector>

namespace ftgui {

/// An animation imported into the base: "livelink" (a CSV) or
/// "obj_sequence" (a folder), read again when the project opens.
struct AnimationSource {
  std::string kind, path;  ///< path as written (relative to the project's folder, or absolute)
  double fps = 0;          ///< the import's frame rate; 0: the source's own
};

struct ProjectFile {
  std::string baseMesh, baseShapes, targetMesh;  ///< as written: relative to the project's folder, or absolute
  /// The embedded `facetransfer-landmarks/1` objects as JSON text ("" if
  /// absent); they are checked against their mesh once it is loaded.
  std::string baseLandmarks, targetLandmarks;
  std::string targetTruth;  ///< ground-truth folder for the error heatmap ("" if none)
  std::vector<AnimationSource> baseAnimations;
  std::optional<ft::Settings> settings;
  std::optional<ft::Timeline> timeline;
  std::string autosaveOf;  ///< set in autosaves: the project file they stand for
};

/// \throw ft::InputError(file, problem) for anything but a well-formed project.
ProjectFile parseProjectFile(const std::string& text, const std::string& file);

}  // namespace ftgui
