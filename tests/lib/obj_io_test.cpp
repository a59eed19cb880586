#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace ft;

namespace {
std::string writeText(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string p = dir + "/" + name;
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(ObjIo, RoundTripKeepsVertexOrderPolygonSizesAndUVs) {
  const std::string dir = test::tempDir("obj_roundtrip");
  // A quad and a triangle sharing an edge, with a UV seam on vertex 1 and
  // split normals: a loader that splits at seams would give 5+ vertices.
  const std::string src = writeText(dir, "in.obj",
                                    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0.5 0\n"
                                    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvt 0.9 0.1\n"
                                    "vn 0 0 1\nvn 0 0 -1\n"
                                    "f 1/1/1 2/2/1 3/3/1 4/4/1\nf 2/6/2 5/5/2 3/3/2\n");
  const Mesh m = readObj(src);
  ASSERT_EQ(m.vertexCount(), 5u);
  ASSERT_EQ(m.polygonCount(), 2u);
  EXPECT_EQ(m.polygonSize(0), 4);
  EXPECT_EQ(m.polygonSize(1), 3);
  EXPECT_EQ(m.polyUV[4], 5);  // second polygon's first corner uses vt 6
  Points moved = m.positions;
  moved[4] += Vec3(0.125, -0.5, 3.0);
  writeObj(dir + "/out.obj", m, moved);
  const Mesh r = readObj(dir + "/out.obj");
  ASSERT_EQ(r.vertexCount(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(r.positions[i], moved[i]) << i;  // exact: shortest round-trip text
  EXPECT_EQ(r.polyVerts, m.polyVerts);
  EXPECT_EQ(r.polyUV, m.polyUV);
  EXPECT_EQ(r.polyNormal, m.polyNormal);
  ASSERT_EQ(r.uvs.size(), 6u);
  EXPECT_DOUBLE_EQ(r.uvs[5].x(), 0.9);
  // Normals are recomputed for the new positions: the moved triangle tilts.
  EXPECT_LT(std::abs(r.normals[1].z()), 0.99);
}

TEST(ObjIo, NegativeIndicesAndFacesBeforeVertices) {
  const std::string dir = test::tempDir("obj_neg");
  const Mesh m = readObj(writeText(dir, "a.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"));
  EXPECT_EQ(m.polyVerts, (std::vector<int>{0, 1, 2}));
}

TEST(ObjIo, FullAndPositionsOnlyReadersAgreeOnWhatAVertexLineIs) {
  // Shape files go through the positions-only reader, neutrals through the
  // full one; fuzz_obj found a carriage return after "v" that only the full
  // reader took as a blank, so a shape had one vertex fewer than its neutral.
  const std::string text = "v\r\r 0 \r1 0\nv\t1 0 0\r\n  v 0 0 1\nvp 1 2 3\nv0 1 2 3\nf 1 2 3\n";
  const Mesh m = parseObj(text, "cr.obj");
  const Points p = parseObjPositions(text, "cr.obj");
  ASSERT_EQ(m.vertexCount(), 3u);
  ASSERT_EQ(p.size(), 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_EQ(p[i], m.positions[i]) << i;
  EXPECT_EQ(p[0], Vec3(0, 1, 0));
  // A bare "v" is an error for both, not a line one of them skips.
  EXPECT_THROW(parseObj("v 0 0 0\nv\n", "bare.obj"), InputError);
  EXPECT_THROW(parseObjPositions("v 0 0 0\nv\n", "bare.obj"), InputError);
}

TEST(ObjIo, BadFilesNameTheFileAndTheProblem) {
  const std::string dir = test::tempDir("obj_bad");
  auto expectError = [&](const std::string& text, const std::string& needle) {
    const std::string p = writeText(dir, "bad.obj", text);
    try {
      readObj(p);
      FAIL() << "no error for: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError("", "no vertices");
  expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "references vertex 9 of 3");
  expectError("v 0 0 nan\n", "NaN");
  expectError("v 0 0 inf\n", "NaN or infinite");
  expectError("v 0 0\n", "three numbers");
  expectError("v 0 0 0\nv 1 0 0\nf 1 2\n", "at least three");
  expectError("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/4 2/1 3/1\nvt 0 0\n", "texture coordinate");
  try {
    readObj(dir + "/missing.obj");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("file not found"), std::string::npos);
  }
}

TEST(ObjIo, DegenerateFacesAreSkippedAndCounted) {
  Mesh m = test::gridMesh(2, 1, 2, 1);
  m.positions.push_back(Vec3(5, 5, 5));
  m.addPolygon({0, 1, 1});  // repeated vertex
  m.positions.push_back(Vec3(6, 5, 5));
  m.positions.push_back(Vec3(7, 5, 5));
  m.addPolygon({6, 7, 8});  // collinear: zero area
  const Triangulation t = triangulate(m);
  EXPECT_EQ(t.tris.size(), 4u);
  EXPECT_EQ(t.skippedDegenerate, 2u);
}

TEST(AtomicFile, FailedWriteLeavesTheOldFileAndNoTemporary) {
  namespace fs = std::filesystem;
  const std::string dir = test::tempDir("atomic");
  const std::string p = writeText(dir, "keep.txt", "old contents\n");
  EXPECT_THROW(writeFileAtomic(p, [](std::ostream& o) {
                 o << "half of the new";
                 throw InputError("x", "simulated failure mid-write");
               }),
               InputError);
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "old contents");
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++files;
  EXPECT_EQ(files, 1u);
  writeFileAtomic(p, [](std::ostream& o) { o << "new\n"; });
  std::ifstream in2(p);
  std::getline(in2, line);
  EXPECT_EQ(line, "new");
}

TEST(MeshIo, PlyAndOffKeepVertexOrder) {
  const std::string dir = test::tempDir("ply_off");
  const std::string off = writeText(dir, "a.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  const Mesh m = readMesh(off);
  ASSERT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.positions[2], Vec3(1, 1, 0));
  EXPECT_EQ(m.polygonCount(), 2u);
  const std::string ply = writeText(dir, "a.ply",
                                    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                    "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 3 2 1 0\n");
  const Mesh p = readMesh(ply);
  ASSERT_EQ(p.vertexCount(), 4u);
  EXPECT_EQ(p.polygonSize(0), 4);
  EXPECT_EQ(p.positions[3], Vec3(0, 1, 0));
  EXPECT_THROW(readMesh(writeText(dir, "x.xyz", "1 2 3\n")), InputError);
}
