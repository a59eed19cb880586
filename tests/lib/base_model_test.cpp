#include "facetransfer/base_model.h"
#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <filesystem>

using namespace ft;

TEST(BaseModel, ObjFolderGivesOnePosePerFileNamedByStem) {
  const std::string dir = test::tempDir("base_folder");
  std::filesystem::create_directories(dir + "/shapes");
  const Mesh m = test::gridMesh(3, 3, 1, 1, true);
  writeObj(dir + "/neutral.obj", m, m.positions);
  Points a = m.positions, b = m.positions;
  a[5] += Vec3(0, 0, 0.5);
  b[0] += Vec3(0.25, 0, 0);
  writeObj(dir + "/shapes/smile.obj", m, a);
  writeObj(dir + "/shapes/blink.obj", m, b);
  const BaseModel base = loadBaseObjFolder(dir + "/neutral.obj", dir + "/shapes");
  ASSERT_EQ(base.poses.size(), 2u);
  EXPECT_EQ(base.poses[0].name, "blink");  // sorted by name
  EXPECT_EQ(base.poseIndex("smile"), 1);
  EXPECT_EQ(base.poses[1].displacement[5], Vec3(0, 0, 0.5));
  EXPECT_EQ(base.poses[1].displacement[4], Vec3::Zero());
  EXPECT_EQ(base.poses[0].displacement[0], Vec3(0.25, 0, 0));
}

TEST(BaseModel, ShapeWithAnotherVertexCountIsRefusedNamingIt) {
  const std::string dir = test::tempDir("base_bad");
  std::filesystem::create_directories(dir + "/shapes");
  const Mesh m = test::gridMesh(3, 3, 1, 1);
  const Mesh other = test::gridMesh(2, 2, 1, 1);
  writeObj(dir + "/neutral.obj", m, m.positions);
  writeObj(dir + "/shapes/ok.obj", m, m.positions);
  writeObj(dir + "/shapes/wrong.obj", other, other.positions);
  try {
    loadBaseObjFolder(dir + "/neutral.obj", dir + "/shapes");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wrong.obj: has 9 vertices but the neutral"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadBaseObjFolder(dir + "/neutral.obj", dir + "/nowhere"), InputError);
  // A plain mesh without shapes is not a base.
  EXPECT_THROW(loadBase(dir + "/neutral.obj"), InputError);
}
