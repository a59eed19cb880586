// Heads made of several pieces (issue 6): a face surface plus teeth, gums,
// tongue, eyeballs, lashes... as separate components (internal).
//
// Landmarks and regions live on the face; the registration fits the base onto
// the pieces that carry them (the "face"). Every other target vertex is
// carried over in one of three ways:
//  - welded to the face but off the fitted base (lashes glued to a lid, a
//    mouth socket): it follows the nearest face vertex the base covers,
//    measured along the surface, so a lash moves with its root;
//  - on a piece the base has too (base teeth, base eyeballs): it takes that
//    piece's motion, by closest point;
//  - on any other piece: it moves rigidly with the skull or the jaw, whose
//    motions are fitted per pose to the face above and below the mouth. A
//    closed piece (a tooth, an eyeball) takes one side whole, by its centre;
//    an open one (gums and tongue) blends the two by height, so its upper
//    part stays with the skull and its lower part opens with the jaw.
#pragma once
#include "facetransfer/matching.h"
#include "facetransfer/mesh.h"

#include <array>
#include <limits>
#include <string>
#include <vector>

namespace ft {

/// The connected pieces of a mesh, copies at seams counting as one vertex.
struct PieceSplit {
  std::vector<int> piece;      ///< per vertex; -1 for a vertex on no triangle
  std::vector<char> face;      ///< per piece: holds a key point
  std::vector<char> closed;    ///< per piece: no boundary edge
  std::vector<int> representative;  ///< per vertex: the copy it was welded to (itself unwelded)
  int count = 0;
  bool onFace(size_t v) const { return piece[v] >= 0 && face[static_cast<size_t>(piece[v])]; }
  size_t faceVertexCount() const;
};

/// With `weldCopies` false, vertices join only through shared triangles (the
/// file's own connectivity): a lash strip glued onto a lid is then a piece.
PieceSplit splitPieces(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                       const std::vector<int>& keyPoints, bool weldCopies = true);

/// The triangles with each vertex replaced by its representative.
std::vector<std::array<int, 3>> welded(const std::vector<std::array<int, 3>>& tris, const std::vector<int>& representative);

/// The triangles of the face pieces only.
std::vector<std::array<int, 3>> faceTriangles(const PieceSplit& s, const std::vector<std::array<int, 3>>& tris);

/// Rigid skull and jaw motion for the pieces that no base surface carries.
/// Works in the target's own units on its own positions.
class RigidFollow {
public:
  RigidFollow() = default;
  /// `neutral`: target positions; `up`, `mouth`, `scale`: the target's up
  /// direction (chin to forehead), mouth centre and forehead-chin distance;
  /// `chin`: the chin point. `covered`: per vertex, on the face and under the
  /// fitted base. `pieces`: the split. `share`: per vertex, how much of its
  /// motion is the rigid one (1 for a tooth, 0 on the covered face).
  RigidFollow(const Points& neutral, const Vec3& up, const Vec3& mouth, const Vec3& chin, double scale,
              const std::vector<char>& covered, const PieceSplit& pieces, const std::vector<double>& share);

  bool empty() const { return vertices_.empty(); }
  /// Adds its share of the skull/jaw motion of this pose's face displacement
  /// `disp` to each following vertex (whose map row gave the rest).
  void apply(Points& disp) const;

  size_t skullAnchors() const { return skull_.size(); }
  size_t jawAnchors() const { return jaw_.size(); }
  /// Following vertices that lean to the jaw (weight > 0.5).
  size_t jawVertices() const;
  size_t vertexCount() const { return vertices_.size(); }

private:
  Points neutral_;
  std::vector<int> skull_, jaw_;       ///< covered face vertices the fits use
  std::vector<int> vertices_;          ///< the following vertices
  std::vector<double> jawWeight_;      ///< 0 = skull, 1 = jaw
  std::vector<double> share_;
  double sigma_ = 0;                   ///< robust-fit residual scale
};

/// Shortest paths along the edges from several sources at once: per vertex,
/// the index into `sources` of the nearest one, or -1 beyond `reach`.
std::vector<int> nearestAlongEdges(const Points& positions, const Adjacency& adjacency, const std::vector<int>& sources,
                                   double reach = std::numeric_limits<double>::infinity());

/// For each vertex off the covered face but welded to it, the covered face
/// vertex nearest along the surface (-1 when none is reachable, or for
/// covered vertices themselves).
std::vector<int> nearestCoveredAlongSurface(const Points& positions, const std::vector<std::array<int, 3>>& weldedTris,
                                            const std::vector<int>& representative, const std::vector<char>& covered);

}  // namespace ft
