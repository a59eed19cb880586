// Real scans and exports are messy. For each kind of mess the whole setup
// either works (finite displacements that agree with the clean mesh's where
// the mess does not reach) or refuses with an InputError naming the problem.
#include "facetransfer/error.h"
#include "facetransfer/transfer.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

using namespace ft;

namespace {

Points expression(const Mesh& m, const Landmarks& l) {
  const double slitY = m.positions[l.vertex[lm::UpperLip]].y();
  Points d(m.vertexCount());
  for (size_t v = 0; v < d.size(); ++v) {
    const Vec3& p = m.positions[v];
    d[v] = Vec3(0.01 * std::sin(3 * p.x()), 0.02 * std::cos(2 * p.y()) - (p.y() < slitY ? 0.03 : 0.0),
                0.015 * p.x() * p.y());
  }
  return d;
}

struct Fixture {
  Mesh base, target;
  Landmarks bl, tl;
  Points baseDisp, clean;  // displacement, and the clean target's result
  Fixture() {
    base = test::slitFace(30, 36, &bl);
    target = test::slitFace(23, 29, &tl);
    baseDisp = expression(base, bl);
    clean = TransferSetup(base, bl, target, tl, Settings{}).transferDisplacement(baseDisp);
  }
  Points run(const Mesh& t, const Landmarks& l, Settings s = {}) const {
    return TransferSetup(base, bl, t, l, s).transferDisplacement(baseDisp);
  }
};

const Fixture& fx() {
  static const Fixture f;
  return f;
}

void expectFinite(const Points& d) {
  for (size_t v = 0; v < d.size(); ++v) ASSERT_TRUE(d[v].allFinite()) << "vertex " << v;
}

// The result on the vertices the clean mesh also has, scaled by `scale`.
void expectCloseToClean(const Points& d, double scale, double tol, size_t count = 0) {
  const Points& c = fx().clean;
  if (count == 0) count = c.size();
  double worst = 0;
  for (size_t v = 0; v < count; ++v) worst = std::max(worst, (d[v] / scale - c[v]).norm());
  EXPECT_LT(worst, tol);
}

// A vertex of the target's top row, far from every landmark and the mouth.
int cornerVertex() { return static_cast<int>(fx().target.vertexCount()) - 60; }

}  // namespace

TEST(MessyGeometry, MillimetresAndMetresGiveTheSameResultInTheirUnits) {
  for (double scale : {1000.0, 0.001}) {
    Mesh t = fx().target;
    for (auto& p : t.positions) p *= scale;
    const Points d = fx().run(t, fx().tl);
    expectFinite(d);
    expectCloseToClean(d, scale, 1e-9);
  }
}

TEST(MessyGeometry, FarFromTheOriginStillMatchesTheCleanResult) {
  for (double offset : {1e5, -3e6}) {
    Mesh t = fx().target;
    for (auto& p : t.positions) p += Vec3(offset, -offset, 0.5 * offset);
    const Points d = fx().run(t, fx().tl);
    expectFinite(d);
    // Offsets cost digits: 1e5 leaves ~11 of double's 16 at unit size.
    expectCloseToClean(d, 1.0, 1e-6);
  }
}

TEST(MessyGeometry, IsolatedVerticesDoNotDisturbTheRest) {
  Mesh t = fx().target;
  const size_t n = t.vertexCount();
  t.positions.push_back(Vec3(0.5, 0.5, 3.0));   // floating in front of the face
  t.positions.push_back(Vec3(-50, 20, 7));      // far away
  t.positions.push_back(t.positions[n / 2]);     // on top of a real vertex
  const Points d = fx().run(t, fx().tl);
  ASSERT_EQ(d.size(), n + 3);
  expectFinite(d);
  expectCloseToClean(d, 1.0, 1e-12, n);
}

TEST(MessyGeometry, DuplicatedVerticesAlongASeamWork) {
  // A seam as UV-split exports have it: the quads right of x = 0.2 use copies
  // of the column's vertices, so the two sides are not connected there.
  Mesh t = fx().target;
  const size_t n = t.vertexCount();
  std::map<int, int> copyOf;
  const int col = 5;  // x = 5/23
  for (size_t p = 0; p < t.polygonCount(); ++p) {
    bool right = true;
    for (int k = t.polyStart[p]; k < t.polyStart[p + 1]; ++k)
      right = right && t.positions[t.polyVerts[k]].x() >= col / 23.0 - 1e-9;
    if (!right) continue;
    for (int k = t.polyStart[p]; k < t.polyStart[p + 1]; ++k) {
      int& v = t.polyVerts[k];
      if (std::abs(t.positions[v].x() - col / 23.0) > 1e-9 || t.positions[v].y() < 0.8) continue;
      auto it = copyOf.find(v);
      if (it == copyOf.end()) {
        it = copyOf.emplace(v, static_cast<int>(t.positions.size())).first;
        t.positions.push_back(t.positions[v]);
      }
      v = it->second;
    }
  }
  ASSERT_GT(copyOf.size(), 3u);
  const Points d = fx().run(t, fx().tl);
  ASSERT_EQ(d.size(), t.vertexCount());
  expectFinite(d);
  // A copy moves like its original, both sides of the seam alike.
  for (const auto& [orig, copy] : copyOf) EXPECT_LT((d[orig] - d[copy]).norm(), 0.2 * d[orig].norm() + 1e-9) << orig;
  (void)n;
}

TEST(MessyGeometry, ZeroAreaFacesAreSkippedWithAWarning) {
  Mesh t = fx().target;
  const int a = 3, b = 4, c = 5;  // three vertices of the bottom row: collinear
  t.addPolygon({a, b, c});
  t.addPolygon({a, a, b});
  t.positions.push_back(t.positions[a]);
  t.addPolygon({a, static_cast<int>(t.positions.size()) - 1, b});  // two corners at one point
  const TransferSetup s(fx().base, fx().bl, t, fx().tl, Settings{});
  const Points d = s.transferDisplacement(fx().baseDisp);
  expectFinite(d);
  ASSERT_FALSE(s.warnings().empty());
  EXPECT_NE(s.warnings()[0].find("degenerate"), std::string::npos) << s.warnings()[0];
}

TEST(MessyGeometry, FlippedFacesDoNotChangeTheResult) {
  // Winding decides only which side is "out"; the method uses distances.
  // a b c d becomes a d c b: the same fan diagonal, the other orientation.
  Mesh t = fx().target;
  for (size_t p = 0; p < t.polygonCount(); p += 2)
    std::reverse(t.polyVerts.begin() + t.polyStart[p] + 1, t.polyVerts.begin() + t.polyStart[p + 1]);
  const Points d = fx().run(t, fx().tl);
  expectFinite(d);
  expectCloseToClean(d, 1.0, 1e-9);
}

TEST(MessyGeometry, AHoleAwayFromTheLandmarksWorks) {
  Mesh t;
  t.positions = fx().target.positions;
  t.name = "holed";
  const Vec3 centre(0.5, 0.95, 0);  // between the brows and the forehead point
  for (size_t p = 0; p < fx().target.polygonCount(); ++p) {
    const auto& m = fx().target;
    Vec3 c = Vec3::Zero();
    for (int k = m.polyStart[p]; k < m.polyStart[p + 1]; ++k) c += m.positions[m.polyVerts[k]];
    c /= m.polygonSize(p);
    if (std::hypot(c.x() - centre.x(), c.y() - centre.y()) < 0.06) continue;
    t.addPolygon(std::vector<int>(m.polyVerts.begin() + m.polyStart[p], m.polyVerts.begin() + m.polyStart[p + 1]));
  }
  ASSERT_LT(t.polygonCount(), fx().target.polygonCount());
  const Points d = fx().run(t, fx().tl);
  expectFinite(d);
}

TEST(MessyGeometry, NonManifoldEdgeAndVertexWork) {
  Mesh t = fx().target;
  const int corner = cornerVertex();
  // A fin: a third face on an existing edge.
  const int fin = static_cast<int>(t.positions.size());
  t.positions.push_back(t.positions[corner] + Vec3(0, 0, 0.05));
  t.addPolygon({corner, corner + 1, fin});
  // A bowtie: a separate fan touching the mesh at one vertex only.
  const int p = static_cast<int>(t.positions.size());
  t.positions.push_back(t.positions[corner + 3] + Vec3(0.02, 0.03, 0.04));
  t.positions.push_back(t.positions[corner + 3] + Vec3(-0.02, 0.03, 0.04));
  t.addPolygon({corner + 3, p, p + 1});
  const Points d = fx().run(t, fx().tl);
  ASSERT_EQ(d.size(), t.vertexCount());
  expectFinite(d);
}

TEST(MessyGeometry, LandmarksOnAPieceWithoutTheOthersAreRefusedByName) {
  // A stray piece (an eye, say) holding one landmark: the regions could not grow.
  Mesh t = fx().target;
  const int s = static_cast<int>(t.positions.size());
  t.positions.push_back(Vec3(0.3, 0.8, 0.5));
  t.positions.push_back(Vec3(0.35, 0.8, 0.5));
  t.positions.push_back(Vec3(0.3, 0.85, 0.5));
  t.addPolygon({s, s + 1, s + 2});
  Landmarks l = fx().tl;
  l.vertex[lm::NoseTip] = s;
  try {
    fx().run(t, l);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("landmark 11 (nose_tip) is on another connected piece"), std::string::npos)
        << e.what();
  }
}

TEST(MessyGeometry, ALandmarkOnAnIsolatedVertexIsRefusedByName) {
  Mesh t = fx().target;
  t.positions.push_back(Vec3(0.5, 0.7, 0.4));
  Landmarks l = fx().tl;
  l.vertex[lm::NoseTip] = static_cast<int>(t.positions.size()) - 1;
  try {
    fx().run(t, l);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("landmark 11 (nose_tip)"), std::string::npos) << e.what();
  }
}

TEST(MessyGeometry, ScalePointsOnOneSpotAreRefused) {
  Mesh t = fx().target;
  Landmarks l = fx().tl;
  t.positions.push_back(t.positions[l.forehead]);
  l.chin = static_cast<int>(t.positions.size()) - 1;  // a duplicate of the forehead vertex
  EXPECT_THROW(fx().run(t, l), InputError);
}
