// Reading and writing meshes. OBJ has its own reader because vertex identity
// matters here: indices always mean the file's `v` lines, nothing is welded or
// split at UV seams, and 50+ shape files must load in well under a second.
#pragma once
#include "facetransfer/mesh.h"
#include <functional>
#include <iosfwd>
#include <string>

namespace ft {

/// Reads OBJ, PLY, OFF, STL, glTF/GLB (the first mesh, node transforms baked).
/// \throw InputError naming the file and the problem.
Mesh readMesh(const std::string& path);

/// Only the `v` lines of an OBJ, in file order (fast path for shape files).
Points readObjPositions(const std::string& path);

Mesh readObj(const std::string& path);

/// The same readers on text already in memory (the fuzzers' entry points);
/// `path` only names the input in messages.
Mesh parseObj(const std::string& text, const std::string& path);
Points parseObjPositions(const std::string& text, const std::string& path);

/// Writes the mesh with `positions` in place of its own (same count), keeping
/// its polygons, UVs and per-corner normal indices; normals are recomputed
/// for the new positions. Written to a temporary file and renamed.
void writeObj(const std::string& path, const Mesh& mesh, const Points& positions,
              const std::string& header = "");

/// Writes through `fill` into `path.tmp-<pid>-<n>` in the same folder,
/// flushes and fsyncs it, renames it over `path` and fsyncs the folder. On
/// any failure the temporary is removed and the old file (if any) is
/// untouched; a process killed mid-write leaves the old file too, and its
/// temporary is removed by the next write of the same path.
void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& fill);

/// The lower-case extension without the dot ("obj", "glb").
std::string extensionOf(const std::string& path);

}  // namespace ft
