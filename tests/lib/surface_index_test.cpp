// Closest points on the surface (lib/src/surface_index.h): near the surface
// they are the true closest points over every allowed triangle, seams and
// normals respected.
#include "surface_index.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

using namespace ft;

namespace {

struct Brute {
  int tri = -1;
  double dist2 = std::numeric_limits<double>::infinity();
};

// Every triangle the query may use: none with a vertex on the excluded side,
// none facing away from `normal` by more than acos(cosMax).
Brute bruteClosest(const Points& x, const std::vector<std::array<int, 3>>& tris, const std::vector<signed char>& sides,
                   const Vec3& p, int side, const Vec3* normal, double cosMax) {
  const int excluded = oppositeSide(side);
  Brute b;
  for (size_t i = 0; i < tris.size(); ++i) {
    const auto& t = tris[i];
    if (excluded != NoSide && (sides[t[0]] == excluded || sides[t[1]] == excluded || sides[t[2]] == excluded)) continue;
    const Vec3 fn = (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]);
    if (normal && fn.dot(*normal) < cosMax * fn.norm()) continue;
    const auto w = closestOnTriangle(p, x[t[0]], x[t[1]], x[t[2]]);
    const double d = (w[0] * x[t[0]] + w[1] * x[t[1]] + w[2] * x[t[2]] - p).squaredNorm();
    if (d < b.dist2) b = {static_cast<int>(i), d};
  }
  return b;
}

struct Sheet {
  Landmarks lms;
  Mesh mesh = test::slitFace(40, 48, &lms);
  std::vector<std::array<int, 3>> tris = triangulate(mesh).tris;
  Points normals = vertexNormals(mesh.positions, tris);
  // The slit's lower copies (appended after the grid) are the lower lip, the
  // row above the slit the upper lip.
  std::vector<signed char> sides = [this] {
    std::vector<signed char> s(mesh.vertexCount(), NoSide);
    for (size_t v = 41 * 49; v < s.size(); ++v) s[v] = LowerLipSide;
    const int row = static_cast<int>(std::lround(0.4 / 1.2 * 48));
    for (int i = 0; i <= 40; ++i)
      if (i / 40.0 > 0.3 && i / 40.0 < 0.7) s[static_cast<size_t>(row * 41 + i)] = UpperLipSide;
    return s;
  }();
};

// Random query points near the sheet: off a random vertex along its normal
// and sideways, by up to ~half an edge.
struct NearSheet {
  const Sheet& s;
  std::mt19937 rng;
  std::uniform_int_distribution<size_t> vertex;
  std::uniform_real_distribution<double> u{-1, 1};
  static constexpr double edge = 1.0 / 40;
  NearSheet(const Sheet& sheet, unsigned seed) : s(sheet), rng(seed), vertex(0, sheet.mesh.vertexCount() - 1) {}
  double any() { return u(rng); }
  /// A point near the vertex it also returns.
  std::pair<Vec3, size_t> draw() {
    const size_t v = vertex(rng);
    const double along = any(), x = any(), y = any();
    return {s.mesh.positions[v] + 0.5 * edge * (along * s.normals[v] + Vec3(x, y, 0)), v};
  }
};

}  // namespace

TEST(SurfaceIndex, NearTheSurfaceItFindsTheClosestAllowedPoint) {
  const Sheet s;
  SurfaceIndex index(s.tris, s.sides, s.mesh.vertexCount());
  index.build(s.mesh.positions);
  NearSheet near(s, 3);
  int checked = 0;
  for (int q = 0; q < 400; ++q) {
    const auto [p, v] = near.draw();
    const int side = q % 3 == 0 ? LowerLipSide : NoSide;
    const Vec3* normal = q % 2 ? &s.normals[v] : nullptr;
    const SurfaceHit h = index.closest(p, side, normal, 0.5);
    const Brute b = bruteClosest(s.mesh.positions, s.tris, s.sides, p, side, normal, 0.5);
    ASSERT_GE(h.tri, 0) << q;
    EXPECT_NEAR(h.dist2, b.dist2, 1e-15) << q;
    EXPECT_NEAR((h.point - p).squaredNorm(), h.dist2, 1e-15);
    const auto& t = s.tris[static_cast<size_t>(h.tri)];
    const Vec3 fromBary = h.bary[0] * s.mesh.positions[t[0]] + h.bary[1] * s.mesh.positions[t[1]] +
                          h.bary[2] * s.mesh.positions[t[2]];
    EXPECT_LT((fromBary - h.point).norm(), 1e-12);
    ++checked;
  }
  EXPECT_EQ(checked, 400);
}

TEST(SurfaceIndex, AQueryFromOneLipNeverLandsOnTheOther) {
  const Sheet s;
  SurfaceIndex index(s.tris, s.sides, s.mesh.vertexCount());
  index.build(s.mesh.positions);
  // Just below a lower-lip copy, 0.002 from it: from the upper lip's side the
  // lower lip's triangles are off limits, however near.
  for (size_t v = 41 * 49; v < s.mesh.vertexCount(); ++v) {
    const Vec3 p = s.mesh.positions[v] - Vec3(0, 0.0005, 0);
    const SurfaceHit free = index.closest(p, NoSide);
    const SurfaceHit upper = index.closest(p, UpperLipSide);
    ASSERT_GE(upper.tri, 0);
    EXPECT_LT(free.dist2, 1e-6);
    for (int k = 0; k < 3; ++k) EXPECT_NE(s.sides[s.tris[static_cast<size_t>(upper.tri)][k]], LowerLipSide) << v;
    EXPECT_GT(upper.dist2, free.dist2);
  }
}

TEST(SurfaceIndex, TrianglesFacingAwayAreNotMatched) {
  const Sheet s;
  SurfaceIndex index(s.tris, s.sides, s.mesh.vertexCount());
  index.build(s.mesh.positions);
  const size_t v = 20 * 41 + 20;  // mid-sheet
  const Vec3 p = s.mesh.positions[v] + 0.01 * s.normals[v];
  const Vec3 away = -s.normals[v];
  EXPECT_GE(index.closest(p, NoSide, &s.normals[v], 0.5).tri, 0);
  EXPECT_LT(index.closest(p, NoSide, &away, 0.5).tri, 0);  // every nearby triangle faces the other way
  // Rebuilt at moved positions, it answers for those.
  const SurfaceHit before = index.closest(p, NoSide, &s.normals[v], 0.5);
  Points moved = s.mesh.positions;
  for (Vec3& q : moved) q.z() += 1;
  index.build(moved);
  const SurfaceHit after = index.closest(p + Vec3(0, 0, 1), NoSide, &s.normals[v], 0.5);
  EXPECT_EQ(after.tri, before.tri);
  EXPECT_NEAR(after.dist2, before.dist2, 1e-15);
  EXPECT_GT(index.closest(p, NoSide).dist2, 0.5);  // the old place is now 1 away
}

// Where the line through p along d meets an allowed triangle facing d's
// way, nearest p and within reach: the parameter t of p + t d (NaN: none).
double bruteAlong(const Points& x, const std::vector<std::array<int, 3>>& tris, const std::vector<signed char>& sides,
                  const Vec3& p, const Vec3& d, double reach, int side) {
  const int excluded = oppositeSide(side);
  double best = std::numeric_limits<double>::quiet_NaN();
  for (const auto& t : tris) {
    if (excluded != NoSide && (sides[t[0]] == excluded || sides[t[1]] == excluded || sides[t[2]] == excluded)) continue;
    const Vec3 fn = (x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]);
    if (fn.dot(d) <= 0) continue;
    // p + t d = a + u (b - a) + v (c - a), as a 3 x 3 system.
    Eigen::Matrix3d M;
    M << x[t[1]] - x[t[0]], x[t[2]] - x[t[0]], -d;
    const Vec3 uvt = M.partialPivLu().solve(p - x[t[0]]);
    if (uvt[0] < 0 || uvt[1] < 0 || uvt[0] + uvt[1] > 1 || std::abs(uvt[2]) > reach) continue;
    if (std::isnan(best) || std::abs(uvt[2]) < std::abs(best)) best = uvt[2];
  }
  return best;
}

TEST(SurfaceIndex, AlongANormalItFindsWhereTheLineMeetsTheSurface) {
  const Sheet s;
  SurfaceIndex index(s.tris, s.sides, s.mesh.vertexCount());
  index.build(s.mesh.positions);
  NearSheet near(s, 11);
  int hits = 0, misses = 0;
  for (int q = 0; q < 400; ++q) {
    const auto [p, v] = near.draw();
    // Tilted from the vertex normal by up to ~35 degrees.
    const double x = near.any(), y = near.any(), z = near.any();
    Vec3 d = (s.normals[v] + 0.7 * Vec3(x, y, z)).normalized();
    if (q % 4 == 0) d = -d;  // facing away from every nearby triangle: no hit
    const double reach = q % 5 == 0 ? 0.1 * NearSheet::edge : NearSheet::edge;
    const int side = q % 3 == 0 ? LowerLipSide : NoSide;
    const SurfaceHit h = index.alongNormal(p, d, reach, side);
    const double t = bruteAlong(s.mesh.positions, s.tris, s.sides, p, d, reach, side);
    ASSERT_EQ(h.tri >= 0, !std::isnan(t)) << q;
    if (h.tri < 0) {
      ++misses;
      continue;
    }
    ++hits;
    EXPECT_NEAR((h.point - p).dot(d), t, 1e-12) << q;
    EXPECT_LT(((h.point - p) - (h.point - p).dot(d) * d).norm(), 1e-12) << "on the line";
    const auto& tri = s.tris[static_cast<size_t>(h.tri)];
    const Vec3 fromBary = h.bary[0] * s.mesh.positions[tri[0]] + h.bary[1] * s.mesh.positions[tri[1]] +
                          h.bary[2] * s.mesh.positions[tri[2]];
    EXPECT_LT((fromBary - h.point).norm(), 1e-12) << "on the surface";
    EXPECT_NEAR(h.dist2, t * t, 1e-15);
  }
  EXPECT_GT(hits, 150);
  EXPECT_GT(misses, 80);  // the reversed quarter and the short reaches
}

TEST(BoundaryCurve, FindsTheClosestPointOnTheBoundaryEdgesNotJustAVertex) {
  const Sheet s;
  const BoundaryCurve curve(s.tris, s.sides);
  const std::vector<char> boundary = boundaryVertices(s.mesh.vertexCount(), s.tris);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.05, 0.95), off(-0.03, 0.03);
  int betweenVertices = 0;
  for (int q = 0; q < 200; ++q) {
    const Vec3 p(u(rng), 1.2 * u(rng), off(rng));
    const SurfaceHit h = curve.closest(s.mesh.positions, p, NoSide);
    ASSERT_GE(h.tri, 0);
    // Brute force over the boundary edges: the ones with both ends on the boundary in one triangle.
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : s.tris)
      for (int k = 0; k < 3; ++k) {
        const auto a = static_cast<size_t>(t[k]), b = static_cast<size_t>(t[(k + 1) % 3]);
        if (!boundary[a] || !boundary[b]) continue;
        const Vec3 d = s.mesh.positions[b] - s.mesh.positions[a];
        const double tt = std::clamp((p - s.mesh.positions[a]).dot(d) / d.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (s.mesh.positions[a] + tt * d - p).squaredNorm());
      }
    EXPECT_NEAR(h.dist2, best, 1e-12) << q;
    const auto& t = s.tris[static_cast<size_t>(h.tri)];
    Vec3 fromBary = Vec3::Zero();
    int corners = 0;
    for (int k = 0; k < 3; ++k) {
      fromBary += h.bary[k] * s.mesh.positions[t[k]];
      if (h.bary[k] > 0) {
        ++corners;
        EXPECT_TRUE(boundary[static_cast<size_t>(t[k])]) << q;
      }
    }
    EXPECT_LT((fromBary - h.point).norm(), 1e-12);
    betweenVertices += corners == 2;
  }
  // Most closest boundary points lie inside an edge, where the nearest
  // boundary vertex would be off by up to half an edge.
  EXPECT_GT(betweenVertices, 150);
}

TEST(BoundaryCurve, AQueryFromOneLipSkipsTheOtherLipsRim) {
  const Sheet s;
  const BoundaryCurve curve(s.tris, s.sides);
  for (size_t v = 41 * 49; v < s.mesh.vertexCount(); ++v) {
    const Vec3 p = s.mesh.positions[v] - Vec3(0, 0.0005, 0);
    const SurfaceHit free = curve.closest(s.mesh.positions, p, NoSide);
    const SurfaceHit upper = curve.closest(s.mesh.positions, p, UpperLipSide);
    EXPECT_LT(free.dist2, 1e-6);
    ASSERT_GE(upper.tri, 0);
    const auto& t = s.tris[static_cast<size_t>(upper.tri)];
    for (int k = 0; k < 3; ++k) {
      if (upper.bary[k] > 0) {
        EXPECT_NE(s.sides[static_cast<size_t>(t[k])], LowerLipSide) << v;
      }
    }
    EXPECT_GT(upper.dist2, free.dist2);
  }
}
