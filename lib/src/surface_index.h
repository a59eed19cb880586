// Closest points on a triangle surface that respect the seams of the face
// (internal). A query made from one side of the mouth or an eye opening never
// lands on the other side, however close the two lips or lids are.
#pragma once
#include "facetransfer/mesh.h"
#include "facetransfer/registration.h"
#include "kdtree.h"

#include <array>
#include <memory>
#include <vector>

namespace ft {

/// The side a point of `side` must never match (NoSide for none).
inline int oppositeSide(int side) {
  if (side == NoSide) return NoSide;
  return side % 2 == 1 ? side + 1 : side - 1;
}

/// An edge that only one triangle uses: that triangle and the two vertices.
struct BoundaryEdge {
  int tri, a, b;
};
std::vector<BoundaryEdge> boundaryEdges(const std::vector<std::array<int, 3>>& tris);

/// 1 for vertices on an edge that only one triangle uses.
std::vector<char> boundaryVertices(size_t vertexCount, const std::vector<std::array<int, 3>>& tris);

/// For each vertex, the first vertex at exactly the same position: copies made
/// at UV or normal seams are one point of the surface, not an opening.
std::vector<int> coincidentRepresentatives(const Points& positions);

/// The triangles with every vertex replaced by its representative, and
/// oriented alike across shared edges within each piece (the majority's way
/// wins), so that one flipped face does not read as a fold.
std::vector<std::array<int, 3>> weldedAndOriented(const std::vector<std::array<int, 3>>& tris,
                                                  const std::vector<int>& representative);

/// The indices 0..n-1 of the points in Morton (Z-curve) order of their
/// positions, ties by position then index: neighbours in space come out
/// near each other, and the order depends on the positions alone.
std::vector<size_t> spatialOrder(const Points& positions);

/// x -> linear x + shift.
struct AffineMap {
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();
  Vec3 shift = Vec3::Zero();
};

/// The affine map best taking `from` onto `to` over the vertices with use[i]
/// (the identity when they are too few or flat).
AffineMap affineFit(const Points& from, const Points& to, const std::vector<char>& use);

struct SurfaceHit {
  int tri = -1;
  std::array<double, 3> bary{1, 0, 0};
  Vec3 point = Vec3::Zero();
  double dist2 = 0;
};

/// The boundary edges of a surface as one curve to project onto. A coarse
/// mesh has few vertices around an opening, so the nearest boundary vertex
/// can be a centimetre from the nearest boundary point. Brute force: the
/// openings and the neck cut have a few hundred edges.
class BoundaryCurve {
public:
  BoundaryCurve(const std::vector<std::array<int, 3>>& tris, std::vector<signed char> sides)
      : tris_(&tris), edges_(boundaryEdges(tris)), sides_(std::move(sides)) {}
  bool empty() const { return edges_.empty(); }
  /// The closest boundary point to p at these vertex positions (as a point
  /// of the edge's triangle), skipping edges that touch the side opposite
  /// to `side`; tri < 0 when there is none.
  SurfaceHit closest(const Points& positions, const Vec3& p, int side) const;

private:
  const std::vector<std::array<int, 3>>* tris_;
  std::vector<BoundaryEdge> edges_;
  std::vector<signed char> sides_;
};

class SurfaceIndex {
public:
  SurfaceIndex(const std::vector<std::array<int, 3>>& tris, std::vector<signed char> sides,
               size_t vertexCount);
  /// (Re)indexes the surface at these vertex positions; topology is kept.
  void build(const Points& positions);

  /// The closest surface point to p allowed for a query from `side`. With a
  /// `normal`, only triangles facing within acos(cosMax) of it count, so a
  /// point on a lid finds the lid, not the fold behind it.
  SurfaceHit closest(const Vec3& p, int side, const Vec3* normal = nullptr, double cosMax = -1) const;

  /// The surface point on the line through p along the unit `normal`
  /// nearest p, within `reach` of it, on a triangle facing the normal's way
  /// and allowed for a query from `side`; tri < 0 when there is none. Only
  /// the triangles around p's nearest vertices are tried.
  SurfaceHit alongNormal(const Vec3& p, const Vec3& normal, double reach, int side) const;

  const std::vector<std::array<int, 3>>& tris() const { return *tris_; }
  /// True for vertices on a boundary edge (mouth, eyes, neck cut).
  const std::vector<char>& boundary() const { return boundary_; }
  /// A hit lying on the surface's boundary: every vertex it weights is on one.
  bool onBoundary(const SurfaceHit& h) const;
  const std::vector<signed char>& sides() const { return sides_; }

private:
  /// Up to k nearest internal vertices not on the `excluded` side.
  size_t nearestAllowed(const Vec3& p, int excluded, size_t k, int* ids, double* d2) const;

  const std::vector<std::array<int, 3>>* tris_;
  std::vector<signed char> sides_;
  std::vector<char> boundary_;

  // === Built by build(), in the spatial order of its positions
  // A query reads the fans of 8 neighbouring vertices and ~25 triangles; in
  // the mesh's own order those are scattered over ~20 MB for a 100k target,
  // and the query waits on memory. Renumbered along a Z-curve, neighbours
  // share cache lines (a query costs ~40% less).
  /// Per triangle, what the query reads, in one cache line: the centroid and
  /// the radius of the sphere around it through the farthest corner, and
  /// (b - a) x (c - a) and its length for the normal check.
  struct TriangleGeometry {
    Vec3 centre;
    double radius;
    Vec3 normal;
    double normalLength;
  };
  Points position_;                              ///< per internal vertex
  std::vector<signed char> side_;                ///< per internal vertex
  std::vector<std::array<int, 3>> corner_;       ///< per internal triangle: internal vertices, the caller's order
  std::vector<int> original_;                    ///< per internal triangle: its index in tris()
  std::vector<unsigned char> triSides_;          ///< per internal triangle: bit e set for a vertex on side e
  std::vector<TriangleGeometry> geometry_;       ///< per internal triangle
  VertexTriangles around_;                       ///< internal vertex -> internal triangles
  std::unique_ptr<PointTree> tree_;              ///< internal vertices, ids = internal ids
};

}  // namespace ft
