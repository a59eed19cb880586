// The mesh as the user gave it: vertices in file order, polygons of any size,
// and per-corner UV and normal indices. Nothing here welds or reorders
// vertices, so every export can give back the user's own vertex order.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace ft {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Points = std::vector<Vec3>;

struct Mesh {
  std::string name;  ///< the file it came from, used in messages
  Points positions;

  // Polygons in compressed rows: polygon p has corners
  // polyStart[p] .. polyStart[p+1]-1 in polyVerts (and polyUV / polyNormal).
  std::vector<int> polyStart{0};
  std::vector<int> polyVerts;
  std::vector<int> polyUV;      ///< per corner, -1 for none; empty if no UVs
  std::vector<int> polyNormal;  ///< per corner, -1 for none; empty if no normals
  std::vector<Vec2> uvs;
  Points normals;

  /// Where a glTF mesh sat in its scene: the world transform of its node
  /// (the product down the node hierarchy), already baked into `positions`,
  /// so everything here works in world space. It is kept so that writeGltf
  /// can put the node back and write local coordinates, and the exported
  /// file lines up with the source scene. Only one node's mesh is ever read
  /// (its primitives all share the node, so one transform covers them all);
  /// a mesh merged from several nodes would have no single transform and
  /// must leave this empty. Empty for other formats, for meshes without a
  /// node, and for singular transforms (those cannot be undone).
  std::optional<Eigen::Matrix4d> nodeTransform;

  size_t vertexCount() const { return positions.size(); }
  size_t polygonCount() const { return polyStart.size() - 1; }
  int polygonSize(size_t p) const { return polyStart[p + 1] - polyStart[p]; }
  bool hasUV() const { return !polyUV.empty(); }
  bool hasNormals() const { return !polyNormal.empty(); }

  /// Appends a polygon; uv/normal lists are either empty or the polygon's size.
  void addPolygon(const std::vector<int>& verts, const std::vector<int>& uv = {},
                  const std::vector<int>& nrm = {});
};

/// A triangle list derived from a Mesh: fan triangulation of each polygon,
/// with degenerate (zero-area) triangles left out and counted.
struct Triangulation {
  std::vector<std::array<int, 3>> tris;
  std::vector<int> polygonOf;  ///< source polygon of each triangle
  size_t skippedDegenerate = 0;
};

Triangulation triangulate(const Mesh& mesh);

/// Vertex-vertex adjacency in compressed rows, from the polygon edges.
struct Adjacency {
  std::vector<int> start;  ///< size n+1
  std::vector<int> nbr;
  int degree(int v) const { return start[v + 1] - start[v]; }
};

Adjacency vertexAdjacency(size_t vertexCount, const std::vector<std::array<int, 3>>& tris);

/// The triangles around each vertex, in compressed rows: vertex v's are
/// tri[start[v]] .. tri[start[v+1]-1].
struct VertexTriangles {
  std::vector<int> start;  ///< size n+1
  std::vector<int> tri;
};

VertexTriangles vertexTriangles(size_t vertexCount, const std::vector<std::array<int, 3>>& tris);

/// Connected component id of every vertex (isolated vertices get their own).
std::vector<int> connectedComponents(const Adjacency& adj);

/// Per-vertex area-weighted normals of a triangle set at the given positions.
Points vertexNormals(const Points& positions, const std::vector<std::array<int, 3>>& tris);

/// Diagonal of the axis-aligned bounding box.
double boundingDiagonal(const Points& p);

}  // namespace ft
