// glTF import/export: round trips through writeGltf/readGltfBase, and small
// files made here byte by byte for transforms, quantized/strided/sparse data,
// several primitives, animations and the ways a file can be broken.
#include "facetransfer/error.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

namespace ft {
namespace {

using nlohmann::json;

// --- building files by hand ------------------------------------------------

/// The bytes of one buffer, each block 4-byte aligned.
struct Bin {
  std::vector<uint8_t> bytes;
  template <typename T>
  size_t add(const std::vector<T>& v) {
    bytes.resize((bytes.size() + 3) / 4 * 4, 0);
    const size_t at = bytes.size();
    const auto* p = reinterpret_cast<const uint8_t*>(v.data());
    bytes.insert(bytes.end(), p, p + v.size() * sizeof(T));
    return at;
  }
};

/// Writes `dir/name.gltf` with its buffer in `dir/name.bin`; returns the .gltf path.
std::string writeFiles(const std::string& dir, const std::string& name, json doc, const Bin& bin) {
  doc["asset"] = {{"version", "2.0"}};
  doc["buffers"] = json::array({{{"uri", name + ".bin"}, {"byteLength", bin.bytes.size()}}});
  test::spit(dir + "/" + name + ".bin", std::string(bin.bytes.begin(), bin.bytes.end()));
  const std::string path = dir + "/" + name + ".gltf";
  test::spit(path, doc.dump(1));
  return path;
}

/// The same as a GLB with the buffer in its BIN chunk.
std::string writeGlb(const std::string& dir, const std::string& name, json doc, const Bin& bin) {
  doc["asset"] = {{"version", "2.0"}};
  doc["buffers"] = json::array({{{"byteLength", bin.bytes.size()}}});
  std::string js = doc.dump();
  while (js.size() % 4) js += ' ';
  std::string payload(bin.bytes.begin(), bin.bytes.end());
  while (payload.size() % 4) payload += '\0';
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = static_cast<uint32_t>(12 + 8 + js.size() + 8 + payload.size());
  const std::string glb = "glTF" + u32(2) + u32(total) + u32(static_cast<uint32_t>(js.size())) + "JSON" + js +
                          u32(static_cast<uint32_t>(payload.size())) + std::string("BIN\0", 4) + payload;
  const std::string path = dir + "/" + name + ".glb";
  test::spit(path, glb);
  return path;
}

json view(size_t offset, size_t length, int target = 0) {
  json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
  if (target) v["target"] = target;
  return v;
}

json accessor(int bufferView, int componentType, size_t count, const std::string& type) {
  return {{"bufferView", bufferView}, {"componentType", componentType}, {"count", count}, {"type", type}};
}

constexpr int kFloat = 5126, kUShort = 5123, kUByte = 5121, kShort = 5122;

/// One triangle (0,0,0) (1,0,0) (0,1,0) with normals +x, indices 0 1 2 and
/// one morph target moving vertex 0 by (1,0,0).
json triangleDoc(Bin& bin) {
  const size_t p = bin.add(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
  const size_t nrm = bin.add(std::vector<float>{1, 0, 0, 1, 0, 0, 1, 0, 0});
  const size_t d = bin.add(std::vector<float>{1, 0, 0, 0, 0, 0, 0, 0, 0});
  const size_t i = bin.add(std::vector<uint16_t>{0, 1, 2});
  json doc;
  doc["bufferViews"] = {view(p, 36, 34962), view(nrm, 36, 34962), view(d, 36, 34962), view(i, 6, 34963)};
  doc["accessors"] = {accessor(0, kFloat, 3, "VEC3"), accessor(1, kFloat, 3, "VEC3"),
                      accessor(2, kFloat, 3, "VEC3"), accessor(3, kUShort, 3, "SCALAR")};
  doc["accessors"][0]["min"] = {0, 0, 0};
  doc["accessors"][0]["max"] = {1, 1, 0};
  doc["meshes"] = {{{"primitives",
                     {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}},
                       {"indices", 3},
                       {"targets", {{{"POSITION", 2}}}}}}}}};
  doc["nodes"] = {{{"mesh", 0}}};
  doc["scenes"] = {{{"nodes", {0}}}};
  doc["scene"] = 0;
  return doc;
}

// Appends float positions (3 per vertex) as a new buffer view and accessor;
// returns the accessor's index.
int addPositions(json& doc, Bin& bin, const std::vector<float>& xyz) {
  const size_t offset = bin.add(xyz);
  doc["bufferViews"].push_back(view(offset, 4 * xyz.size(), 34962));
  doc["accessors"].push_back(accessor(int(doc["bufferViews"].size()) - 1, kFloat, xyz.size() / 3, "VEC3"));
  return int(doc["accessors"].size()) - 1;
}


// --- round trips -------------------------------------------------------------

struct Shapes {
  Mesh mesh;
  std::vector<std::string> names{"smile", "blink"};
  std::vector<Points> targets;
  WeightsAnimation anim;
};

Shapes gridShapes() {
  Shapes s;
  s.mesh = test::gridMesh(4, 3, 1.0, 0.7, true);
  for (size_t i = 0; i < s.mesh.positions.size(); ++i) s.mesh.positions[i].z() = 0.1 * std::sin(0.7 * i);
  const size_t n = s.mesh.vertexCount();
  s.targets.assign(2, Points(n, Vec3::Zero()));
  for (size_t i = 0; i < n; ++i) {
    s.targets[0][i] = Vec3(0, 0, 0.01 * i);
    if (i % 3 == 0) s.targets[1][i] = Vec3(-0.3, 0.05 * i, 0);
  }
  s.anim.name = "talk";
  s.anim.times = {0.0, 0.5, 1.25};
  s.anim.weights = {{0, 0}, {1, 0.25}, {0.5, 1}};
  return s;
}

void expectSameBase(const Shapes& s, const BaseModel& b) {
  const Mesh& m = b.neutral;
  ASSERT_EQ(m.vertexCount(), s.mesh.vertexCount());
  for (size_t i = 0; i < m.vertexCount(); ++i)
    EXPECT_LT((m.positions[i] - s.mesh.positions[i]).norm(), 1e-6) << "vertex " << i;
  EXPECT_EQ(m.polygonCount(), 24u);  // 12 quads fanned into triangles
  ASSERT_EQ(b.poses.size(), 2u);
  EXPECT_EQ(b.poses[0].name, "smile");
  EXPECT_EQ(b.poses[1].name, "blink");
  for (size_t k = 0; k < 2; ++k) {
    ASSERT_EQ(b.poses[k].displacement.size(), m.vertexCount());
    for (size_t i = 0; i < m.vertexCount(); ++i)
      EXPECT_LT((b.poses[k].displacement[i] - s.targets[k][i]).norm(), 1e-6) << "target " << k << " vertex " << i;
  }
  // UVs: one per vertex, indexed by vertex, the grid's own values.
  ASSERT_TRUE(m.hasUV());
  ASSERT_EQ(m.uvs.size(), m.vertexCount());
  for (size_t c = 0; c < m.polyVerts.size(); ++c) {
    ASSERT_EQ(m.polyUV[c], m.polyVerts[c]);
    const Vec2 want = s.mesh.uvs[static_cast<size_t>(m.polyVerts[c])];
    EXPECT_LT((m.uvs[static_cast<size_t>(m.polyUV[c])] - want).norm(), 1e-6);
  }
  // Normals of the flat-ish grid point up.
  ASSERT_TRUE(m.hasNormals());
  for (const auto& nrm : m.normals) {
    EXPECT_NEAR(nrm.norm(), 1.0, 1e-6);
    EXPECT_GT(nrm.z(), 0.5);
  }
}

TEST(GltfIo, GlbRoundTripKeepsPositionsTargetsAnimationAndUVs) {
  const Shapes s = gridShapes();
  const std::string path = test::tempDir("gltf_roundtrip") + "/grid.glb";
  writeGltf(path, s.mesh, s.mesh.positions, s.names, s.targets, &s.anim);
  EXPECT_EQ(test::slurp(path).substr(0, 4), "glTF");

  const BaseModel b = readGltfBase(path);
  expectSameBase(s, b);
  ASSERT_EQ(b.sequences.size(), 1u);
  const Sequence& q = b.sequences[0];
  EXPECT_EQ(q.name, "talk");
  EXPECT_EQ(q.interpolation, Sequence::Interpolation::Linear);
  ASSERT_EQ(q.times.size(), 3u);
  EXPECT_NEAR(q.times[1], 0.5, 1e-7);
  EXPECT_NEAR(q.times[2], 1.25, 1e-7);
  ASSERT_EQ(q.weights.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    ASSERT_EQ(q.weights[k].size(), 2u);
    for (size_t j = 0; j < 2; ++j) EXPECT_NEAR(q.weights[k][j], s.anim.weights[k][j], 1e-7);
  }
  // readMesh goes through the same reader.
  EXPECT_EQ(readMesh(path).vertexCount(), s.mesh.vertexCount());
}

TEST(GltfIo, GltfRoundTripEmbedsBufferAndKeepsStep) {
  Shapes s = gridShapes();
  s.anim.step = true;
  const std::string path = test::tempDir("gltf_roundtrip_text") + "/grid.gltf";
  writeGltf(path, s.mesh, s.mesh.positions, s.names, s.targets, &s.anim);
  const json doc = json::parse(test::slurp(path));
  EXPECT_EQ(doc["asset"]["generator"], "FaceTransfer");
  EXPECT_EQ(doc["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0), 0u);
  EXPECT_EQ(doc["meshes"][0]["extras"]["targetNames"], json({"smile", "blink"}));
  EXPECT_EQ(doc["meshes"][0]["weights"], json({0.0, 0.0}));
  // Every accessor has a bufferView of its own; morph targets carry min/max.
  std::set<int> views;
  for (const auto& a : doc["accessors"]) EXPECT_TRUE(views.insert(a["bufferView"].get<int>()).second);
  for (const auto& t : doc["meshes"][0]["primitives"][0]["targets"])
    EXPECT_TRUE(doc["accessors"][t["POSITION"].get<int>()].contains("min"));
  const auto& sampler = doc["animations"][0]["samplers"][0];
  EXPECT_EQ(sampler["interpolation"], "STEP");
  EXPECT_FALSE(doc["bufferViews"][doc["accessors"][sampler["input"].get<int>()]["bufferView"].get<int>()].contains(
      "target"));

  const BaseModel b = readGltfBase(path);
  expectSameBase(s, b);
  ASSERT_EQ(b.sequences.size(), 1u);
  EXPECT_EQ(b.sequences[0].interpolation, Sequence::Interpolation::Step);
}

TEST(GltfIo, WriteKeepsVertexCountAtUVSeamsAndRejectsMismatches) {
  // Two triangles sharing vertices 1 and 2, with different UVs there (a seam).
  Mesh m;
  m.name = "seam.obj";
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0)};
  m.uvs = {Vec2(0, 0), Vec2(0.5, 0), Vec2(0, 0.5), Vec2(0.9, 0.9), Vec2(0.7, 0.1), Vec2(0.1, 0.7)};
  m.addPolygon({0, 1, 2}, {0, 1, 2});
  m.addPolygon({1, 3, 2}, {4, 3, 5});
  const std::string dir = test::tempDir("gltf_seam");
  const std::string path = dir + "/seam.glb";
  writeGltf(path, m, m.positions, {"up"}, {Points(4, Vec3(0, 0, 1))});
  const BaseModel b = readGltfBase(path);
  ASSERT_EQ(b.neutral.vertexCount(), 4u);
  // Vertex 1 keeps the UV of its first corner, (0.5, 0).
  EXPECT_LT((b.neutral.uvs[1] - Vec2(0.5, 0)).norm(), 1e-6);
  EXPECT_LT((b.neutral.uvs[3] - Vec2(0.9, 0.9)).norm(), 1e-6);
  EXPECT_TRUE(b.sequences.empty());

  EXPECT_THROW(writeGltf(path, m, Points(3), {}, {}), InputError);
  EXPECT_THROW(writeGltf(path, m, m.positions, {"a"}, {}), InputError);
  EXPECT_THROW(writeGltf(path, m, m.positions, {"a"}, {Points(2)}), InputError);
  EXPECT_THROW(writeGltf(dir + "/seam.obj", m, m.positions, {}, {}), InputError);
  WeightsAnimation bad;
  bad.times = {0.0, 0.0};
  bad.weights = {{0.0}, {1.0}};
  EXPECT_THROW(writeGltf(path, m, m.positions, {"up"}, {Points(4, Vec3(0, 0, 1))}, &bad), InputError);
  // The failed writes left the good file alone.
  EXPECT_EQ(readGltfBase(path).poses.size(), 1u);
}

TEST(GltfIo, LargeMeshGetsUint32IndicesAndKeepsIsolatedVertices) {
  Mesh m = test::gridMesh(300, 220, 3.0, 2.2);  // 66521 vertices: past 16-bit indices
  const size_t grid = m.vertexCount();
  m.positions.emplace_back(9, 9, 9);  // isolated: no polygon uses it
  m.addPolygon({0, 1, 1});             // degenerate: dropped from the triangles
  const std::string path = test::tempDir("gltf_large") + "/large.gltf";
  writeGltf(path, m, m.positions, {}, {});
  const json doc = json::parse(test::slurp(path));
  const int ia = doc["meshes"][0]["primitives"][0]["indices"].get<int>();
  EXPECT_EQ(doc["accessors"][ia]["componentType"], 5125);
  EXPECT_EQ(doc["accessors"][ia]["count"], 300 * 220 * 6);
  EXPECT_FALSE(doc["meshes"][0].contains("weights"));
  const Mesh back = readGltfMesh(path);
  ASSERT_EQ(back.vertexCount(), grid + 1);
  EXPECT_LT((back.positions[grid] - Vec3(9, 9, 9)).norm(), 1e-6);
  EXPECT_EQ(back.polygonCount(), 300u * 220u * 2u);
  EXPECT_THROW(readGltfBase(path), InputError);  // no morph targets
}

/// The JSON and BIN chunks of a GLB.
struct GlbParts {
  json doc;
  std::string bin;
};

GlbParts splitGlb(const std::string& bytes) {
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  GlbParts g;
  const uint32_t jsonLen = u32(12);
  g.doc = json::parse(bytes.substr(20, jsonLen));
  const size_t binAt = 20 + jsonLen;
  g.bin = bytes.substr(binAt + 8, u32(binAt));
  return g;
}

/// A VEC3 float accessor of a GLB as points.
Points vec3s(const GlbParts& g, int accessor) {
  const json& a = g.doc["accessors"][accessor];
  const json& v = g.doc["bufferViews"][a["bufferView"].get<int>()];
  const size_t at = v.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0));
  Points p(a["count"].get<size_t>());
  for (size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      float f;
      std::memcpy(&f, g.bin.data() + at + 12 * i + 4 * k, 4);
      p[i][k] = f;
    }
  return p;
}

TEST(GltfIo, NormalDeltasAreTheDeformedNormalMinusTheRestNormal) {
  const Mesh m = test::gridMesh(3, 2, 1.0, 1.0);  // flat: normals +z
  const size_t n = m.vertexCount();
  Points tilt(n), still(n, Vec3::Zero());
  for (size_t v = 0; v < n; ++v) tilt[v] = Vec3(0, 0, m.positions[v].x());  // onto the plane z = x
  const std::string dir = test::tempDir("gltf_normals");
  GltfWriteOptions o;
  o.normalDeltas = true;
  writeGltf(dir + "/n.glb", m, m.positions, {"tilt", "still"}, {tilt, still}, nullptr, o);
  const GlbParts g = splitGlb(test::slurp(dir + "/n.glb"));
  const json& targets = g.doc["meshes"][0]["primitives"][0]["targets"];
  ASSERT_EQ(targets.size(), 2u);
  const Points dt = vec3s(g, targets[0]["NORMAL"].get<int>());
  const Points ds = vec3s(g, targets[1]["NORMAL"].get<int>());
  const Vec3 want = Vec3(-1, 0, 1).normalized() - Vec3(0, 0, 1);
  ASSERT_EQ(dt.size(), n);
  for (size_t v = 0; v < n; ++v) {
    EXPECT_LT((dt[v] - want).norm(), 1e-6) << v;
    EXPECT_LT(ds[v].norm(), 1e-7) << v;
  }
  // POSITION deltas are unchanged by the option, and the file reads back.
  const BaseModel b = readGltfBase(dir + "/n.glb");
  ASSERT_EQ(b.poses.size(), 2u);
  EXPECT_LT((b.poses[0].displacement[n - 1] - tilt[n - 1]).norm(), 1e-6);

  writeGltf(dir + "/plain.glb", m, m.positions, {"tilt"}, {tilt});
  const GlbParts plain = splitGlb(test::slurp(dir + "/plain.glb"));
  EXPECT_FALSE(plain.doc["meshes"][0]["primitives"][0]["targets"][0].contains("NORMAL"));
}

// --- node transforms on export ----------------------------------------------

/// The grid shapes written as a .gltf whose mesh hangs under `nodes` (the
/// last node gets the mesh, node 0 is the scene's root): a scene made by
/// another tool, with the grid's coordinates as its local data.
std::string placedGrid(const std::string& dir, const json& nodes) {
  const Shapes s = gridShapes();
  const std::string flat = dir + "/flat.gltf";
  writeGltf(flat, s.mesh, s.mesh.positions, s.names, s.targets);
  json doc = json::parse(test::slurp(flat));
  doc["nodes"] = nodes;
  doc["nodes"].back()["mesh"] = 0;
  doc["scenes"] = {{{"nodes", {0}}}};
  const std::string path = dir + "/placed.gltf";
  test::spit(path, doc.dump());
  return path;
}

Eigen::Matrix4d trs(const Vec3& t, const Eigen::Quaterniond& q, const Vec3& scale) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.block<3, 3>(0, 0) = q.toRotationMatrix() * scale.asDiagonal();
  M.block<3, 1>(0, 3) = t;
  return M;
}

/// The node's transform as a matrix, from `matrix` or TRS.
Eigen::Matrix4d nodeMatrix(const json& node) {
  if (node.contains("matrix")) {
    const auto v = node["matrix"].get<std::vector<double>>();
    return Eigen::Map<const Eigen::Matrix4d>(v.data());
  }
  const auto t = node.value("translation", std::vector<double>{0, 0, 0});
  const auto r = node.value("rotation", std::vector<double>{0, 0, 0, 1});
  const auto sc = node.value("scale", std::vector<double>{1, 1, 1});
  return trs(Vec3(t[0], t[1], t[2]), Eigen::Quaterniond(r[3], r[0], r[1], r[2]), Vec3(sc[0], sc[1], sc[2]));
}

/// Reads `src` as a base, writes it back as `out` (.glb) and reads that:
/// the world data must survive, the file must be in the source's local
/// space. Returns the written JSON.
json expectNodeRoundTrip(const std::string& src, const std::string& out, const Eigen::Matrix4d& world) {
  const BaseModel a = readGltfBase(src);
  EXPECT_TRUE(a.neutral.nodeTransform.has_value());
  if (!a.neutral.nodeTransform) return {};
  EXPECT_LT((*a.neutral.nodeTransform - world).cwiseAbs().maxCoeff(), 1e-12);
  std::vector<std::string> names;
  std::vector<Points> targets;
  for (const auto& p : a.poses) {
    names.push_back(p.name);
    targets.push_back(p.displacement);
  }
  GltfWriteOptions o;
  o.normalDeltas = true;
  writeGltf(out, a.neutral, a.neutral.positions, names, targets, nullptr, o);

  const GlbParts g = splitGlb(test::slurp(out));
  EXPECT_EQ(g.doc["nodes"].size(), 1u);
  EXPECT_LT((nodeMatrix(g.doc["nodes"][0]) - world).cwiseAbs().maxCoeff(), 1e-9) << g.doc["nodes"][0].dump();
  // The written vertices are the grid's own (local) coordinates.
  const Shapes s = gridShapes();
  const Points local = vec3s(g, g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<int>());
  EXPECT_EQ(local.size(), s.mesh.vertexCount());
  for (size_t v = 0; v < local.size() && v < s.mesh.vertexCount(); ++v)
    EXPECT_LT((local[v] - s.mesh.positions[v]).norm(), 1e-5) << v;

  const BaseModel b = readGltfBase(out);
  const double tol = 1e-5 * boundingDiagonal(a.neutral.positions);
  EXPECT_EQ(b.neutral.vertexCount(), a.neutral.vertexCount());
  if (b.neutral.vertexCount() != a.neutral.vertexCount()) return g.doc;
  for (size_t v = 0; v < a.neutral.vertexCount(); ++v)
    EXPECT_LT((b.neutral.positions[v] - a.neutral.positions[v]).norm(), tol) << v;
  EXPECT_EQ(b.poses.size(), a.poses.size());
  for (size_t k = 0; k < a.poses.size() && k < b.poses.size(); ++k)
    for (size_t v = 0; v < a.neutral.vertexCount(); ++v)
      EXPECT_LT((b.poses[k].displacement[v] - a.poses[k].displacement[v]).norm(), tol) << k << " " << v;
  // The same triangles with the same corner order: the same outward side.
  EXPECT_EQ(b.neutral.polyVerts, a.neutral.polyVerts);
  EXPECT_TRUE(b.neutral.nodeTransform.has_value());
  if (b.neutral.nodeTransform) {
    EXPECT_LT((*b.neutral.nodeTransform - world).cwiseAbs().maxCoeff(), 1e-9);
  }
  // The written normals, as a renderer places them, face the world's outside.
  const Points outward = vertexNormals(b.neutral.positions, triangulate(b.neutral).tris);
  for (size_t v = 0; v < outward.size(); ++v) EXPECT_GT(b.neutral.normals[v].dot(outward[v]), 0.99) << v;
  return g.doc;
}

TEST(GltfNode, TranslatedRotatedScaledNodeIsWrittenBackAsTRS) {
  const std::string dir = test::tempDir("gltf_node_trs");
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  const Vec3 t(0.5, -2, 10);
  // Rotation and translation on a parent, a non-uniform scale on the mesh's node.
  const json nodes = {{{"children", {1}}, {"translation", {t.x(), t.y(), t.z()}},
                       {"rotation", {q.x(), q.y(), q.z(), q.w()}}},
                      {{"scale", {2, 3, 0.5}}}};
  const Eigen::Matrix4d world = trs(t, q, Vec3(2, 3, 0.5));
  const json doc = expectNodeRoundTrip(placedGrid(dir, nodes), dir + "/out.glb", world);
  ASSERT_FALSE(doc.empty());
  const json& node = doc["nodes"][0];
  EXPECT_FALSE(node.contains("matrix")) << node.dump();
  ASSERT_TRUE(node.contains("scale"));
  EXPECT_NEAR(node["scale"][0].get<double>(), 2, 1e-12);
  EXPECT_NEAR(node["scale"][1].get<double>(), 3, 1e-12);
  EXPECT_NEAR(node["scale"][2].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(node["translation"][2].get<double>(), 10, 1e-12);
}

TEST(GltfNode, MirroredNodeKeepsTheOutwardSide) {
  const std::string dir = test::tempDir("gltf_node_mirror");
  // x -> -x, then a quarter turn about y, uniform scale 1.5, moved.
  Eigen::Matrix4d world = trs(Vec3(1, 2, 3), Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY())),
                              Vec3(-1.5, 1.5, 1.5));
  std::vector<double> m(world.data(), world.data() + 16);
  const std::string src = placedGrid(dir, json::array({{{"matrix", m}}}));
  const Mesh read = readGltfMesh(src);
  // Reading reversed the corners (the mirror); writing must reverse them back.
  const json doc = expectNodeRoundTrip(src, dir + "/out.glb", world);
  ASSERT_FALSE(doc.empty());
  const Eigen::Matrix3d written = nodeMatrix(doc["nodes"][0]).block<3, 3>(0, 0);
  EXPECT_LT(written.determinant(), 0);

  // At weight 1 the blended NORMAL, through the node's inverse transpose, is
  // the deformed mesh's outward normal in the world.
  const GlbParts g = splitGlb(test::slurp(dir + "/out.glb"));
  const json& prim = g.doc["meshes"][0]["primitives"][0];
  const Points rest = vec3s(g, prim["attributes"]["NORMAL"].get<int>());
  const Points delta = vec3s(g, prim["targets"][0]["NORMAL"].get<int>());
  const BaseModel a = readGltfBase(src);
  Points deformed = a.neutral.positions;
  for (size_t v = 0; v < deformed.size(); ++v) deformed[v] += a.poses[0].displacement[v];
  const Points want = vertexNormals(deformed, triangulate(read).tris);
  const Eigen::Matrix3d invT = world.block<3, 3>(0, 0).inverse().transpose();
  for (size_t v = 0; v < want.size(); ++v)
    EXPECT_LT(((invT * (rest[v] + delta[v])).normalized() - want[v]).norm(), 1e-5) << v;
}

TEST(GltfNode, ShearIsWrittenAsAMatrixAndIdentityOrNoNodeWritesNone) {
  const std::string dir = test::tempDir("gltf_node_shear");
  Eigen::Matrix4d shear = Eigen::Matrix4d::Identity();
  shear(0, 1) = 0.4;  // x += 0.4 y: no rotation and scale make this
  shear(2, 3) = -1;
  std::vector<double> m(shear.data(), shear.data() + 16);
  const json doc = expectNodeRoundTrip(placedGrid(dir, json::array({{{"matrix", m}}})), dir + "/out.glb", shear);
  ASSERT_FALSE(doc.empty());
  EXPECT_TRUE(doc["nodes"][0].contains("matrix"));

  // A mesh from a file without transforms writes a bare node.
  const Shapes s = gridShapes();
  EXPECT_FALSE(s.mesh.nodeTransform.has_value());
  writeGltf(dir + "/bare.glb", s.mesh, s.mesh.positions, {}, {});
  const json bare = splitGlb(test::slurp(dir + "/bare.glb")).doc["nodes"][0];
  for (const char* key : {"matrix", "translation", "rotation", "scale"}) EXPECT_FALSE(bare.contains(key)) << key;

  // A flattening node cannot be undone: the mesh keeps no transform, and a
  // singular one given to the writer is refused.
  const Mesh flat = readGltfMesh(placedGrid(dir, json::array({{{"scale", {1, 0, 1}}}})));
  EXPECT_FALSE(flat.nodeTransform.has_value());
  Mesh bad = s.mesh;
  bad.nodeTransform = Eigen::Matrix4d::Identity();
  (*bad.nodeTransform)(1, 1) = 0;
  test::expectInputError([&] { writeGltf(dir + "/bad.glb", bad, bad.positions, {}, {}); }, dir + "/bad.glb",
                   "node transform is singular");
}

// --- reading hand-made files -------------------------------------------------------

TEST(GltfRead, BakesParentScaleAndNodeTranslationRotation) {
  Bin bin;
  json doc = triangleDoc(bin);
  const double h = std::sqrt(0.5);
  doc["nodes"] = {{{"children", {1}}, {"scale", {2, 2, 2}}},
                  {{"mesh", 0}, {"translation", {1, 2, 3}}, {"rotation", {0, 0, h, h}}}};  // 90 deg about z
  const std::string path = writeFiles(test::tempDir("gltf_trs"), "trs", doc, bin);
  const BaseModel b = readGltfBase(path);
  const Mesh& m = b.neutral;
  ASSERT_EQ(m.vertexCount(), 3u);
  // world = S(2) * (T + R p): (0,0,0)->(2,4,6); (1,0,0)->(2,6,6); (0,1,0)->(0,4,6)
  EXPECT_LT((m.positions[0] - Vec3(2, 4, 6)).norm(), 1e-6);
  EXPECT_LT((m.positions[1] - Vec3(2, 6, 6)).norm(), 1e-6);
  EXPECT_LT((m.positions[2] - Vec3(0, 4, 6)).norm(), 1e-6);
  // Normals rotate (and stay unit); the delta gets the linear part only.
  ASSERT_EQ(m.normals.size(), 3u);
  EXPECT_LT((m.normals[0] - Vec3(0, 1, 0)).norm(), 1e-6);
  ASSERT_EQ(b.poses.size(), 1u);
  EXPECT_LT((b.poses[0].displacement[0] - Vec3(0, 2, 0)).norm(), 1e-6);
  EXPECT_EQ(b.poses[0].name, "target_0");
  EXPECT_EQ(m.polyVerts, (std::vector<int>{0, 1, 2}));
}

TEST(GltfRead, MirroringMatrixReversesWinding) {
  Bin bin;
  json doc = triangleDoc(bin);
  doc["nodes"][0]["matrix"] = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 0, 1};  // x -> 5 - x
  const std::string path = writeFiles(test::tempDir("gltf_mirror"), "mirror", doc, bin);
  const Mesh m = readGltfMesh(path);
  EXPECT_LT((m.positions[1] - Vec3(4, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(m.polyVerts, (std::vector<int>{0, 2, 1}));
  EXPECT_LT((m.normals[0] - Vec3(-1, 0, 0)).norm(), 1e-12);
}

TEST(GltfRead, UnnamedTargetsGetDefaultNamesAndNoAnimation) {
  Bin bin;
  json doc = triangleDoc(bin);
  const int d = addPositions(doc, bin, {0, 0, 0, 0, 0, 2, 0, 0, 0});
  doc["meshes"][0]["primitives"][0]["targets"].push_back({{"POSITION", d}});
  doc["meshes"][0]["extras"] = {{"targetNames", {"", 7}}};  // neither is a usable name
  const std::string path = writeFiles(test::tempDir("gltf_unnamed"), "unnamed", doc, bin);
  const BaseModel b = readGltfBase(path);
  ASSERT_EQ(b.poses.size(), 2u);
  EXPECT_EQ(b.poses[0].name, "target_0");
  EXPECT_EQ(b.poses[1].name, "target_1");
  EXPECT_LT((b.poses[1].displacement[1] - Vec3(0, 0, 2)).norm(), 1e-12);
  EXPECT_TRUE(b.sequences.empty());
}

TEST(GltfRead, WithoutSceneTakesTheFirstMeshPlacedByItsNode) {
  Bin bin;
  json doc = triangleDoc(bin);
  doc.erase("scene");
  doc.erase("scenes");
  doc["nodes"] = {{{"name", "empty"}}, {{"mesh", 0}, {"translation", {0, 0, -2}}}};
  const std::string path = writeFiles(test::tempDir("gltf_noscene"), "noscene", doc, bin);
  const Mesh m = readGltfMesh(path);
  ASSERT_EQ(m.vertexCount(), 3u);
  EXPECT_LT((m.positions[1] - Vec3(1, 0, -2)).norm(), 1e-12);
}

TEST(GltfRead, TargetMergesEveryMeshOfTheSceneAndBaseKeepsTheFirst) {
  // A "face" (mesh 0, under a translated parent) and a "tooth" (mesh 1, a
  // second node that also instances mesh 0 as a mirrored "eye"), as DCCs
  // export heads whose pieces are objects of their own.
  Bin bin;
  json doc = triangleDoc(bin);
  const int p = addPositions(doc, bin, {0, 0, 0, 0, 0, 1, 0, 1, 0});
  doc["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", p}}}}}}});
  doc["nodes"] = {{{"name", "head"}, {"children", {1, 2}}, {"translation", {0, 10, 0}}},
                  {{"name", "face"}, {"mesh", 0}},
                  {{"name", "tooth"}, {"mesh", 1}, {"translation", {0, -1, 0}}},
                  {{"name", "eye"}, {"mesh", 0}, {"scale", {-1, 1, 1}}}};
  doc["scenes"] = {{{"nodes", {0, 3}}}};
  const std::string path = writeFiles(test::tempDir("gltf_pieces"), "pieces", doc, bin);
  const Mesh m = readGltfMesh(path);
  ASSERT_EQ(m.vertexCount(), 9u);
  ASSERT_EQ(m.polygonCount(), 3u);
  EXPECT_LT((m.positions[1] - Vec3(1, 10, 0)).norm(), 1e-12);  // face, under head
  EXPECT_LT((m.positions[4] - Vec3(0, 9, 1)).norm(), 1e-12);   // tooth: head + its own shift
  EXPECT_LT((m.positions[7] - Vec3(-1, 0, 0)).norm(), 1e-12);  // eye: mirrored instance of mesh 0
  EXPECT_EQ(m.polyVerts, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 8, 7}));  // the mirror reverses its winding
  // The tooth has no normals: its corners say so rather than borrowing.
  ASSERT_EQ(m.polyNormal.size(), 9u);
  EXPECT_EQ(m.polyNormal[3], -1);
  EXPECT_EQ(m.polyNormal[6], 6);
  EXPECT_FALSE(m.nodeTransform) << "three nodes have no one transform to write back";
  // A base is the first mesh and its morph targets.
  const BaseModel b = readGltfBase(path);
  EXPECT_EQ(b.neutral.vertexCount(), 3u);
  ASSERT_EQ(b.poses.size(), 1u);
}

TEST(GltfRead, ConcatenatesPrimitivesAndSharesIdenticalOnes) {
  Bin bin;
  json doc = triangleDoc(bin);
  // Primitive 1: its own three vertices, no indices, with UVs; primitive 2
  // reuses primitive 0's accessors (a second material on the same vertices).
  const size_t p = bin.add(std::vector<float>{0, 0, 1, 1, 0, 1, 0, 1, 1});
  const size_t uv = bin.add(std::vector<float>{0.25f, 0.1f, 0.5f, 0.5f, 1, 1});
  const size_t d = bin.add(std::vector<float>{0, 0, 0, 0, 0, 0, 0, 0, 3});
  const size_t i2 = bin.add(std::vector<uint8_t>{2, 1, 0});
  for (auto off : {p, uv, d}) doc["bufferViews"].push_back(view(off, off == uv ? 24 : 36, 34962));
  doc["bufferViews"].push_back(view(i2, 3, 34963));
  doc["accessors"].push_back(accessor(4, kFloat, 3, "VEC3"));
  doc["accessors"].push_back(accessor(5, kFloat, 3, "VEC2"));
  doc["accessors"].push_back(accessor(6, kFloat, 3, "VEC3"));
  doc["accessors"].push_back(accessor(7, kUByte, 3, "SCALAR"));
  auto& prims = doc["meshes"][0]["primitives"];
  prims.push_back({{"attributes", {{"POSITION", 4}, {"TEXCOORD_0", 5}}}, {"targets", {{{"POSITION", 6}}}}});
  json third = prims[0];
  third["indices"] = 7;
  prims.push_back(third);
  const std::string path = writeFiles(test::tempDir("gltf_prims"), "prims", doc, bin);

  const BaseModel b = readGltfBase(path);
  const Mesh& m = b.neutral;
  ASSERT_EQ(m.vertexCount(), 6u);
  EXPECT_LT((m.positions[4] - Vec3(1, 0, 1)).norm(), 1e-12);
  EXPECT_EQ(m.polyVerts, (std::vector<int>{0, 1, 2, 3, 4, 5, 2, 1, 0}));
  ASSERT_TRUE(m.hasUV());
  EXPECT_EQ(m.polyUV, (std::vector<int>{-1, -1, -1, 3, 4, 5, -1, -1, -1}));
  // glTF's v runs down the image, the mesh's up.
  EXPECT_LT((m.uvs[3] - Vec2(0.25, 0.9)).norm(), 1e-6);
  EXPECT_EQ(m.polyNormal, (std::vector<int>{0, 1, 2, -1, -1, -1, 2, 1, 0}));
  ASSERT_EQ(b.poses.size(), 1u);
  EXPECT_LT((b.poses[0].displacement[0] - Vec3(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((b.poses[0].displacement[5] - Vec3(0, 0, 3)).norm(), 1e-12);
}

TEST(GltfRead, QuantizedStridedAndSparseAccessors) {
  Bin bin;
  // Positions as normalized SHORTs interleaved with 2 bytes of padding
  // (byteStride 8), dequantized by the node scale of 4; UBYTE indices.
  const size_t p = bin.add(std::vector<int16_t>{0, 0, 0, -1, 32767, 0, 0, -1, 0, -32767, 16384, -1});
  const size_t i = bin.add(std::vector<uint8_t>{0, 1, 2, 0});
  // A morph target with no bufferView: zeros plus one sparse entry (vertex 2).
  const size_t si = bin.add(std::vector<uint16_t>{2, 0});
  const size_t sv = bin.add(std::vector<int8_t>{127, 0, -127, 0});
  json doc;
  doc["bufferViews"] = {view(p, 24, 34962), view(i, 3, 34963), view(si, 2), view(sv, 3)};
  doc["bufferViews"][0]["byteStride"] = 8;
  json pos = accessor(0, kShort, 3, "VEC3");
  pos["normalized"] = true;
  json target = {{"componentType", 5120}, {"normalized", true}, {"count", 3}, {"type", "VEC3"}};
  target["sparse"] = {{"count", 1},
                      {"indices", {{"bufferView", 2}, {"componentType", kUShort}}},
                      {"values", {{"bufferView", 3}}}};
  doc["accessors"] = {pos, accessor(1, kUByte, 3, "SCALAR"), target};
  doc["meshes"] = {{{"primitives",
                     {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"targets", {{{"POSITION", 2}}}}}}}}};
  doc["nodes"] = {{{"mesh", 0}, {"scale", {4, 4, 4}}}};
  doc["scenes"] = {{{"nodes", {0}}}};
  doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  const std::string path = writeGlb(test::tempDir("gltf_quant"), "quant", doc, bin);

  const BaseModel b = readGltfBase(path);
  const Mesh& m = b.neutral;
  ASSERT_EQ(m.vertexCount(), 3u);
  EXPECT_LT((m.positions[1] - Vec3(4, 0, 0)).norm(), 1e-12);
  EXPECT_LT((m.positions[2] - Vec3(0, -4, 4 * 16384 / 32767.0)).norm(), 1e-12);
  EXPECT_EQ(m.polyVerts, (std::vector<int>{0, 1, 2}));
  EXPECT_LT(b.poses[0].displacement[0].norm(), 1e-12);
  EXPECT_LT((b.poses[0].displacement[2] - Vec3(4, 0, -4)).norm(), 1e-12);
}

/// A triangle with a weights animation of the given interpolation; output
/// values as given (one target).
std::string animatedTriangle(const std::string& dir, const std::string& interpolation,
                             const std::vector<float>& times, const std::vector<float>& values) {
  Bin bin;
  json doc = triangleDoc(bin);
  const size_t t = bin.add(times), v = bin.add(values);
  doc["bufferViews"].push_back(view(t, times.size() * 4));
  doc["bufferViews"].push_back(view(v, values.size() * 4));
  json in = accessor(4, kFloat, times.size(), "SCALAR");
  in["min"] = {times.front()};
  in["max"] = {times.back()};
  doc["accessors"].push_back(in);
  doc["accessors"].push_back(accessor(5, kFloat, values.size(), "SCALAR"));
  doc["animations"] = {
      {{"samplers", {{{"input", 4}, {"output", 5}, {"interpolation", interpolation}}}},
       {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                     {{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}}}};
  return writeFiles(dir, "anim", doc, bin);
}

TEST(GltfRead, CubicSplineKeepsValuesAndUnnamedAnimationGetsDefaultName) {
  // Per key: in-tangent, value, out-tangent.
  const std::string path =
      animatedTriangle(test::tempDir("gltf_cubic"), "CUBICSPLINE", {0.f, 1.f, 2.f}, {9, 0.f, 9, 8, 1.f, 8, 7, 0.5f, 7});
  const BaseModel b = readGltfBase(path);
  ASSERT_EQ(b.sequences.size(), 1u);  // the translation channel is not a weights channel
  const Sequence& s = b.sequences[0];
  EXPECT_EQ(s.name, "animation_0");
  EXPECT_EQ(s.interpolation, Sequence::Interpolation::CubicSpline);
  EXPECT_EQ(s.times, (std::vector<double>{0, 1, 2}));
  ASSERT_EQ(s.weights.size(), 3u);
  EXPECT_DOUBLE_EQ(s.weights[0][0], 0.0);
  EXPECT_DOUBLE_EQ(s.weights[1][0], 1.0);
  EXPECT_DOUBLE_EQ(s.weights[2][0], 0.5);
}

TEST(GltfRead, BrokenAnimationsAreInputErrors) {
  const std::string dir = test::tempDir("gltf_badanim");
  // LINEAR needs one value per key and target, not three.
  std::string path = animatedTriangle(dir, "LINEAR", {0.f, 1.f, 2.f}, {0, 1, 0.5f, 0, 0, 0, 0, 0, 0});
  test::expectInputError([&] { readGltfBase(path); }, path, "accessor 5: count is 9");
  path = animatedTriangle(dir, "LINEAR", {0.f, 2.f, 1.f}, {0, 1, 0.5f});
  test::expectInputError([&] { readGltfBase(path); }, path, "not strictly increasing");
  path = animatedTriangle(dir, "BOUNCY", {0.f, 1.f}, {0, 1});
  test::expectInputError([&] { readGltfBase(path); }, path, "interpolation 'BOUNCY'");
}

TEST(GltfRead, TruncatedGlbIsInputErrorNamingTheFile) {
  const Shapes s = gridShapes();
  const std::string dir = test::tempDir("gltf_truncated");
  const std::string good = dir + "/good.glb";
  writeGltf(good, s.mesh, s.mesh.positions, s.names, s.targets, &s.anim);
  const std::string bytes = test::slurp(good);
  for (size_t keep : {size_t(3), size_t(19), bytes.size() / 2, bytes.size() - 4}) {
    const std::string path = dir + "/cut" + std::to_string(keep) + ".glb";
    test::spit(path, bytes.substr(0, keep));
    test::expectInputError([&] { readGltfMesh(path); }, path, "");
    test::expectInputError([&] { readGltfBase(path); }, path, "");
  }
  const std::string empty = dir + "/empty.glb";
  test::spit(empty, "");
  test::expectInputError([&] { readGltfMesh(empty); }, empty, "empty");
  test::expectInputError([&] { readGltfMesh(dir + "/missing.glb"); }, dir + "/missing.glb", "file not found");  // as the OBJ and PLY readers say
}

TEST(GltfRead, AccessorOutOfRangeIsInputErrorNamingTheFile) {
  const std::string dir = test::tempDir("gltf_range");
  {
    Bin bin;
    json doc = triangleDoc(bin);
    doc["accessors"][0]["count"] = 4;  // 48 bytes from a 36-byte view
    const std::string path = writeFiles(dir, "count", doc, bin);
    test::expectInputError([&] { readGltfMesh(path); }, path,
                     "accessor 0: byteOffset + count*stride exceeds bufferView 0 (length 36)");
  }
  {
    Bin bin;
    json doc = triangleDoc(bin);
    doc["accessors"][1]["byteOffset"] = 4;
    const std::string path = writeFiles(dir, "offset", doc, bin);
    test::expectInputError([&] { readGltfMesh(path); }, path, "accessor 1: byteOffset + count*stride exceeds bufferView 1");
  }
  {
    Bin bin;
    json doc = triangleDoc(bin);
    doc["bufferViews"][2]["byteLength"] = 1000;  // past the end of the buffer
    const std::string path = writeFiles(dir, "view", doc, bin);
    test::expectInputError([&] { readGltfBase(path); }, path, "bufferView 2: byteOffset + byteLength exceeds buffer 0");
  }
  {
    Bin bin;
    json doc = triangleDoc(bin);
    doc["accessors"][0]["count"] = 4000000000ull;  // huge, checked before any allocation
    const std::string path = writeFiles(dir, "huge", doc, bin);
    test::expectInputError([&] { readGltfMesh(path); }, path, "accessor 0:");
    doc["accessors"][0].erase("bufferView");
    const std::string path2 = writeFiles(dir, "huge_noview", doc, bin);
    test::expectInputError([&] { readGltfMesh(path2); }, path2, "accessor 0:");
  }
  {
    Bin bin;
    json doc = triangleDoc(bin);
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 42;
    const std::string path = writeFiles(dir, "noaccessor", doc, bin);
    test::expectInputError([&] { readGltfMesh(path); }, path, "accessor 42 does not exist");
  }
}

TEST(GltfRead, BadIndicesNumbersAndHierarchiesAreInputErrors) {
  const std::string dir = test::tempDir("gltf_bad");
  {
    Bin bin;
    json doc = triangleDoc(bin);
    const size_t i = bin.add(std::vector<uint16_t>{0, 1, 3});
    doc["bufferViews"][3]["byteOffset"] = i;
    const std::string path = writeFiles(dir, "index", doc, bin);
    test::expectInputError([&] { readGltfMesh(path); }, path, "primitive 0: index 3 (at 2) is out of range (3 vertices)");
  }
  {
    Bin bin;
    json doc = triangleDoc(bin);
    const size_t p = bin.add(std::vector<float>{0, 0, 0, std::numeric_limits<float>::quiet_NaN(), 0, 0, 0, 1, 0});
    doc["bufferViews"][0]["byteOffset"] = p;
    const std::string path = writeFiles(dir, "nan", doc, bin);
    test::expectInputError([&] { readGltfMesh(path); }, path, "accessor 0: element 1 is not a finite number");
  }
  {
    Bin bin;
    json doc = triangleDoc(bin);
    doc["nodes"] = {{{"children", {1}}}, {{"children", {0}}}};  // a cycle, and no mesh reachable
    const std::string path = writeFiles(dir, "cycle", doc, bin);
    test::expectInputError([&] { readGltfMesh(path); }, path, "node 0: appears twice");
  }
  {
    Bin bin;
    json doc = triangleDoc(bin);
    doc["nodes"][0]["translation"] = {1, 2};
    const std::string path = writeFiles(dir, "trs", doc, bin);
    test::expectInputError([&] { readGltfMesh(path); }, path, "node 0: translation needs 3 numbers");
  }
  {
    Bin bin;
    json doc = triangleDoc(bin);
    doc["meshes"][0]["primitives"][0].erase("targets");
    const std::string path = writeFiles(dir, "notargets", doc, bin);
    EXPECT_EQ(readGltfMesh(path).vertexCount(), 3u);
    test::expectInputError([&] { readGltfBase(path); }, path, "has no morph targets: a base needs blendshapes");
  }
  {
    const std::string path = dir + "/garbage.gltf";
    test::spit(path, "{ \"asset\": ");
    test::expectInputError([&] { readGltfMesh(path); }, path, "not a valid glTF");
  }
}

TEST(GltfRead, NonTriangleModeIsRejectedNamingThePrimitive) {
  Bin bin;
  json doc = triangleDoc(bin);
  doc["meshes"][0]["primitives"].push_back(doc["meshes"][0]["primitives"][0]);
  doc["meshes"][0]["primitives"][1]["mode"] = 1;  // LINES
  const std::string path = writeFiles(test::tempDir("gltf_mode"), "lines", doc, bin);
  test::expectInputError([&] { readGltfMesh(path); }, path, "primitive 1: mode 1 (LINES) is not supported");
}

}  // namespace
}  // namespace ft
