// The accuracy benchmark's harder targets (bench/coarsen.h) are only worth
// their figures if they keep what they promise: the scored vertices where
// they were.
#include "coarsen.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ft {
namespace {

// A unit icosahedron: 12 vertices on the sphere, 20 faces, 30 edges.
Mesh icosahedron() {
  const double g = (1 + std::sqrt(5.0)) / 2;
  Mesh m;
  for (const Vec3& p : {Vec3(-1, g, 0), Vec3(1, g, 0), Vec3(-1, -g, 0), Vec3(1, -g, 0), Vec3(0, -1, g), Vec3(0, 1, g),
                        Vec3(0, -1, -g), Vec3(0, 1, -g), Vec3(g, 0, -1), Vec3(g, 0, 1), Vec3(-g, 0, -1), Vec3(-g, 0, 1)})
    m.positions.push_back(p.normalized());
  const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (const auto& t : f) m.addPolygon({t[0], t[1], t[2]});
  return m;
}

TEST(BenchVariants, ButterflyKeepsTheOriginalVerticesAndRoundsOffTheSurface) {
  const Mesh m = icosahedron();
  const Mesh r = bench::butterflyRefine(m);
  // One new vertex per edge, each triangle into four.
  ASSERT_EQ(r.vertexCount(), 12u + 30u);
  EXPECT_EQ(triangulate(r).tris.size(), 80u);
  for (size_t v = 0; v < m.vertexCount(); ++v) EXPECT_EQ(r.positions[v], m.positions[v]) << v;
  // An edge's midpoint lies at 0.85 of the radius; the butterfly's new
  // vertices, bent out by the neighbouring triangles, much nearer the sphere.
  const double midpoint = (0.5 * (m.positions[0] + m.positions[11])).norm();
  for (size_t v = m.vertexCount(); v < r.vertexCount(); ++v) {
    EXPECT_GT(r.positions[v].norm(), midpoint + 0.08) << v;
    EXPECT_LT(r.positions[v].norm(), 1.02) << v;
  }
}

}  // namespace
}  // namespace ft
