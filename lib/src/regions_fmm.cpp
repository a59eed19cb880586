// Fast marching on the triangles with every landmark as a source, each front
// carrying its landmark's label. The local update unfolds a triangle into the
// plane and places the virtual source that is dA from A and dB from B: exact
// for a front coming straight across the triangle (a plane wave would only be
// first order), so distances, and with them the region borders, stay close to
// CGAL's exact geodesics at a small fraction of the cost.
#include "facetransfer/regions.h"

#include "geodesic_front.h"

#include <cmath>
#include <limits>
#include <queue>

namespace ft {
namespace {

// Distance at C of a front known at A (dA) and B (dB); NaN when the virtual
// source's ray to C does not pass through the edge AB.
double unfoldedUpdate(const Vec3& A, const Vec3& B, const Vec3& C, double dA, double dB) {
  const Vec3 ab = B - A, ac = C - A;
  const double c = ab.norm();
  if (!(c > 0)) return NAN;
  const Vec3 ex = ab / c;
  const double cx = ac.dot(ex);
  const double cy = (ac - cx * ex).norm();  // C at (cx, cy), cy > 0
  if (!(cy > 0)) return NAN;
  const double sx = (dA * dA - dB * dB + c * c) / (2 * c);
  const double sy2 = dA * dA - sx * sx;
  if (sy2 < 0) return NAN;
  const double sy = -std::sqrt(sy2);  // the source lies across AB from C
  // Where the segment S -> C crosses the x axis (the line AB).
  const double t = -sy / (cy - sy);
  const double xCross = sx + t * (cx - sx);
  if (xCross < 0 || xCross > c) return NAN;
  return std::hypot(cx - sx, cy - sy);
}

}  // namespace

Regions fastMarchingRegions(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                            const std::vector<int>& sources) {
  const size_t n = positions.size();
  const VertexTriangles around = vertexTriangles(n, tris);
  std::vector<char> alive(n, 0);
  Front front(n, sources);
  Regions& r = front.regions;
  auto& heap = front.heap;
  auto offer = [&](int v, double d, int label) {
    if (d < r.distance[v]) {
      r.distance[v] = d;
      r.label[v] = label;
      heap.emplace(d, v);
    }
  };
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (alive[v] || d > r.distance[v]) continue;
    alive[v] = 1;
    for (int k = around.start[v]; k < around.start[v + 1]; ++k) {
      const auto& t = tris[around.tri[k]];
      const int i = t[0] == v ? 0 : t[1] == v ? 1 : 2;
      const int p = t[(i + 1) % 3], q = t[(i + 2) % 3];
      for (int side = 0; side < 2; ++side) {
        const int other = side ? q : p, target = side ? p : q;
        if (alive[target]) continue;
        // Along the edge from v: always valid, the fallback of every update.
        offer(target, d + (positions[target] - positions[v]).norm(), r.label[v]);
        // Across the triangle, when both known corners belong to one front.
        if (alive[other] && r.label[other] == r.label[v]) {
          const double u = unfoldedUpdate(positions[v], positions[other], positions[target], d, r.distance[other]);
          if (std::isfinite(u)) offer(target, u, r.label[v]);
        }
      }
    }
  }
  return std::move(r);  // r refers into the front
}

}  // namespace ft
