// glTF 2.0 in and out (through tinygltf). A base with morph targets becomes a
// BaseModel; a target mesh gets one morph target per transferred pose and,
// optionally, an animation of the morph weights.
#pragma once
#include "facetransfer/base_model.h"
#include "facetransfer/mesh.h"
#include <string>
#include <vector>

namespace ft {

/// Every mesh of the default scene (all their primitives, node transforms
/// baked) as one Mesh: a head whose face, teeth, eyes and lashes are meshes
/// of their own becomes one mesh of several pieces. Vertices are concatenated
/// in scene order (depth first), primitive by primitive; primitives of one
/// mesh that use the very same vertex accessors share their vertices.
/// UVs and normals are indexed by vertex; UVs are flipped to the OBJ
/// convention (v = 1 - v_glTF). A mirroring transform reverses the triangle
/// corner order. With a single mesh node, its world transform is kept in
/// Mesh::nodeTransform.
/// Every range, index and number is checked:
/// \throw InputError naming the file and the element ("accessor 3: ...").
Mesh readGltfMesh(const std::string& path);

/// Mesh + morph targets (names from mesh.extras.targetNames, else
/// "target_<i>") + every animation of the morph weights as a Sequence.
/// \throw InputError if there are no morph targets.
BaseModel readGltfBase(const std::string& path);

/// The same on the bytes of a .gltf or .glb held in memory (the fuzzers'
/// entry points); `name` names the input in messages and decides, by its
/// extension, whether non-GLB bytes are an error. External buffers are refused.
Mesh parseGltfMesh(const std::string& bytes, const std::string& name);
BaseModel parseGltfBase(const std::string& bytes, const std::string& name);

struct WeightsAnimation {
  std::string name = "FaceTransfer";
  std::vector<double> times;                ///< seconds
  std::vector<std::vector<double>> weights;  ///< [key][target]
  bool step = false;                         ///< STEP instead of LINEAR
};

struct GltfWriteOptions {
  /// Also give each morph target NORMAL deltas (the normal of the deformed
  /// mesh minus the rest normal), for renderers that blend normals rather
  /// than recompute them; without them an expression is shaded as neutral.
  bool normalDeltas = false;
};

/// Writes `mesh` at `neutral` positions with one morph target per entry of
/// `targets` (displacements, same vertex count), named in
/// mesh.extras.targetNames, and the animation if given. .glb or .gltf by
/// extension (a .gltf embeds its buffer as a data URI). Atomic write.
/// One glTF vertex per mesh vertex: glTF has one UV per vertex, so each
/// vertex takes the UV of its first corner and UV seams become per-vertex
/// (vertices are never split). Polygons are fanned into triangles
/// (degenerate ones dropped); normals are recomputed.
/// With mesh.nodeTransform set, `neutral` and `targets` are still in world
/// space: the node gets that transform (TRS when it decomposes, else a
/// matrix) and the data is written in its local space, with the triangle
/// corners reversed under a mirror, so the file lines up with its source.
/// \throw InputError if that transform is singular or not affine.
void writeGltf(const std::string& path, const Mesh& mesh, const Points& neutral,
               const std::vector<std::string>& targetNames,
               const std::vector<Points>& targets, const WeightsAnimation* animation = nullptr,
               const GltfWriteOptions& options = {});

}  // namespace ft
