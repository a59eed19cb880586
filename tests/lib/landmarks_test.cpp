#include "facetransfer/error.h"
#include "facetransfer/landmarks.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

using namespace ft;

namespace {

nlohmann::json goodJson(const Landmarks& l) { return nlohmann::json::parse(landmarksToJson(l)); }

std::string errorOf(const std::string& text, const Mesh& m) {
  try {
    parseLandmarks(text, "lm.json", m);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Landmarks, JsonRoundTripAndPositionsSnapToNearestVertex) {
  Landmarks l;
  const Mesh m = test::slitFace(20, 24, &l);
  const Landmarks r = parseLandmarks(landmarksToJson(l), "lm.json", m);
  EXPECT_EQ(r.vertex, l.vertex);
  EXPECT_EQ(r.forehead, l.forehead);
  auto j = goodJson(l);
  const Vec3 p = m.positions[l.vertex[10]] + Vec3(0.001, -0.001, 0.002);
  j["landmarks"][10].erase("vertex");
  j["landmarks"][10]["position"] = {p.x(), p.y(), p.z()};
  EXPECT_EQ(parseLandmarks(j.dump(), "lm.json", m).vertex[10], l.vertex[10]);
}

TEST(Landmarks, EveryProblemIsReported) {
  Landmarks l;
  const Mesh m = test::slitFace(20, 24, &l);
  auto j = goodJson(l);
  j["landmarks"].erase(3);           // missing id 4
  j["landmarks"][0]["vertex"] = 99999;  // out of range
  const std::string e = errorOf(j.dump(), m);
  EXPECT_NE(e.find("lm.json"), std::string::npos);
  EXPECT_NE(e.find("landmark 4 (inner_left_eyebrow) is missing"), std::string::npos) << e;

  j = goodJson(l);
  j["landmarks"][0]["vertex"] = 99999;
  EXPECT_NE(errorOf(j.dump(), m).find("vertex 99999 is out of range"), std::string::npos);

  j = goodJson(l);
  j["landmarks"].push_back(j["landmarks"][2]);
  EXPECT_NE(errorOf(j.dump(), m).find("landmark 3 (outer_left_eyebrow) is given twice"), std::string::npos);

  j = goodJson(l);
  j["landmarks"][5]["vertex"] = l.vertex[4];
  EXPECT_NE(errorOf(j.dump(), m).find("are on the same vertex"), std::string::npos);

  j = goodJson(l);
  j["scale_points"]["forehead"] = l.chin;
  EXPECT_NE(errorOf(j.dump(), m).find("scale points are at the same place"), std::string::npos);

  j = goodJson(l);
  j["landmarks"][1]["name"] = "nose";
  EXPECT_NE(errorOf(j.dump(), m).find("must be named 'inner_right_eyebrow'"), std::string::npos);

  EXPECT_NE(errorOf("{not json", m).find("not valid JSON"), std::string::npos);
  EXPECT_NE(errorOf("{\"format\": \"other\"}", m).find("facetransfer-landmarks/1"), std::string::npos);
}

TEST(Landmarks, AllLandmarksMustShareOneConnectedPiece) {
  Landmarks l;
  Mesh m = test::slitFace(20, 24, &l);
  // A separate triangle (an "eyeball"), and one landmark moved onto it.
  const int base = static_cast<int>(m.vertexCount());
  m.positions.push_back(Vec3(5, 5, 5));
  m.positions.push_back(Vec3(6, 5, 5));
  m.positions.push_back(Vec3(5, 6, 5));
  m.addPolygon({base, base + 1, base + 2});
  auto j = goodJson(l);
  j["landmarks"][10]["vertex"] = base;
  EXPECT_NE(errorOf(j.dump(), m).find("landmark 11 (nose_tip) is on another connected piece"), std::string::npos);
}
