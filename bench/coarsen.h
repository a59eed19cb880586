// Mesh coarsening (and a smooth refinement, and closing an opening) for the
// accuracy benchmark and the tests: a target decimated to fewer vertices by
// halfedge collapses (OpenMesh's quadric decimater). A collapse moves no
// vertex, it only removes one, so every vertex that survives is an original
// vertex at its original position: its truth, mask bit and landmark role
// carry over unchanged, and E_rel on the coarse mesh is exact.
#pragma once
#include "facetransfer/landmarks.h"
#include "facetransfer/mesh.h"

#include <vector>

namespace ft::bench {

struct Coarse {
  Mesh mesh;
  Landmarks landmarks;        ///< the given ones, as indices into `mesh`
  std::vector<int> original;  ///< original index of each kept vertex
  std::vector<int> newIndex;  ///< new index of each original vertex, -1 if removed

  /// A per-vertex field of the original mesh (truth, mask) on the kept vertices.
  template <class T>
  std::vector<T> kept(const std::vector<T>& field) const {
    std::vector<T> out;
    out.reserve(original.size());
    for (int v : original) out.push_back(field[static_cast<size_t>(v)]);
    return out;
  }
};

// Down to about `vertices` vertices. By default the quadric error picks the
// collapses, which keeps vertices where the surface bends (eyes, lips), as a
// decimated game head does; `uniform` collapses the shortest edges first,
// which gives about even edges everywhere, as a coarse isotropic remesh does.
// With `keepLandmarks` the landmarks' and scale points' vertices are never
// removed; without, each then goes to the kept vertex nearest it, as the ICT
// cases' landmarks went to the target vertex nearest the base's (on a coarse
// mesh up to half an edge off, or on the other lip).
Coarse decimate(const Mesh& m, size_t vertices, const Landmarks& lms, bool uniform = false,
                bool keepLandmarks = true);

// The mesh refined once by the modified butterfly scheme (OpenMesh): an
// interpolating subdivision, so the original vertices keep their indices and
// positions and the new ones lie on a smooth surface through them.
Mesh butterflyRefine(const Mesh& m);

// The boundary loop with a vertex nearest `near` (within `limit`) closed
// over, as a scanned head's eye or a game head's mouth is: each of its edges
// fanned to one new vertex at the loop's centre, appended last. Returns
// false, leaving the mesh as it was, when no loop comes that close.
bool closeOpening(Mesh& m, const Vec3& near, double limit);

}  // namespace ft::bench
