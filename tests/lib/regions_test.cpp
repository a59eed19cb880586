#include "facetransfer/regions.h"
#include "test_support.h"

#include <gtest/gtest.h>

using namespace ft;

namespace {

struct SlitCase {
  Landmarks l;
  Mesh m;
  Triangulation t;
  std::vector<int> sources;
  SlitCase() : m(test::slitFace(40, 48, &l)), t(triangulate(m)), sources(l.vertex.begin(), l.vertex.end()) {}
};

}  // namespace

class RegionsBothAlgorithms : public ::testing::TestWithParam<GeodesicAlgorithm> {};

TEST_P(RegionsBothAlgorithms, UpperLipRegionNeverTakesLowerLipVertices) {
  SlitCase c;
  const Regions r = geodesicRegions(c.m.positions, c.t.tris, c.sources, GetParam());
  const double slitY = c.m.positions[c.l.vertex[lm::UpperLip]].y();
  size_t upperCount = 0, lowerCount = 0;
  for (size_t v = 0; v < c.m.vertexCount(); ++v) {
    const Vec3& p = c.m.positions[v];
    const bool nearMouth = std::abs(p.x() - 0.5) < 0.15 && std::abs(p.y() - slitY) < 0.08;
    if (!nearMouth) continue;
    // Below the slit (the lower copies sit 0.002 below it) nothing is upper lip.
    if (p.y() < slitY - 1e-3) {
      EXPECT_NE(r.label[v], lm::UpperLip) << v;
    } else {
      EXPECT_NE(r.label[v], lm::LowerLip) << v;
    }
    upperCount += r.label[v] == lm::UpperLip;
    lowerCount += r.label[v] == lm::LowerLip;
  }
  EXPECT_GT(upperCount, 10u);
  EXPECT_GT(lowerCount, 10u);
  for (int s = 0; s < kLandmarkCount; ++s) {
    EXPECT_EQ(r.label[c.sources[s]], s);
    EXPECT_EQ(r.distance[c.sources[s]], 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Algorithms, RegionsBothAlgorithms,
                         ::testing::Values(GeodesicAlgorithm::Exact, GeodesicAlgorithm::FastMarching,
                                           GeodesicAlgorithm::Dijkstra),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(Regions, ExactDistanceOnAFlatGridIsStraightLine) {
  // On a plane the polyhedral geodesic is the Euclidean distance; edge
  // Dijkstra overestimates it along diagonals.
  const Mesh m = test::gridMesh(20, 20, 1, 1);
  const Triangulation t = triangulate(m);
  const Regions exact = exactGeodesicRegions(m.positions, t.tris, {0});
  const Regions dj = dijkstraRegions(m.positions, vertexAdjacency(m.vertexCount(), t.tris), {0});
  const int far = 20 * 21 + 7;  // (0.35, 1.0)
  const double truth = m.positions[far].norm();
  EXPECT_NEAR(exact.distance[far], truth, 1e-9);
  EXPECT_GT(dj.distance[far], truth + 1e-3);
}

TEST(Regions, PiecesWithoutALandmarkGetNoRegion) {
  SlitCase c;
  const int first = static_cast<int>(c.m.vertexCount());
  c.m.positions.push_back(Vec3(5, 5, 5));
  c.m.positions.push_back(Vec3(6, 5, 5));
  c.m.positions.push_back(Vec3(5, 6, 5));
  c.m.positions.push_back(Vec3(9, 9, 9));  // an isolated vertex: CGAL must not see it
  c.m.addPolygon({first, first + 1, first + 2});
  const Triangulation t = triangulate(c.m);
  for (auto algo : {GeodesicAlgorithm::Exact, GeodesicAlgorithm::Dijkstra}) {
    const Regions r = geodesicRegions(c.m.positions, t.tris, c.sources, algo);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(r.label[first + k], -1);
    EXPECT_GE(r.label[0], 0);
  }
}

TEST(Regions, ExactAndDijkstraMostlyAgree) {
  SlitCase c;
  const Regions a = geodesicRegions(c.m.positions, c.t.tris, c.sources, GeodesicAlgorithm::Exact);
  const Regions b = geodesicRegions(c.m.positions, c.t.tris, c.sources, GeodesicAlgorithm::Dijkstra);
  size_t same = 0;
  for (size_t v = 0; v < a.label.size(); ++v) same += a.label[v] == b.label[v];
  EXPECT_GT(double(same) / a.label.size(), 0.9);
  EXPECT_LT(same, a.label.size());  // Dijkstra does err near borders
}
