// Every broken file in tests/data/bad/ goes through the public reader named
// in expected.tsv and must come back as an InputError whose message names the
// file and the problem: never a crash, never another exception type.
#include "facetransfer/error.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/livelink.h"
#include "facetransfer/timeline.h"
#include "project_file.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <sys/stat.h>

using namespace ft;
namespace fs = std::filesystem;

namespace {

struct Case {
  std::string file, reader, expected;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.file << " (" << c.reader << ")"; }

std::string badDir() { return test::sourceDir() + "/tests/data/bad"; }

std::vector<Case> manifest() {
  std::vector<Case> cases;
  std::ifstream in(badDir() + "/expected.tsv");
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    Case c;
    std::getline(f, c.file, '\t');
    std::getline(f, c.reader, '\t');
    std::getline(f, c.expected);
    cases.push_back(c);
  }
  return cases;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void readWith(const std::string& reader, const std::string& path) {
  if (reader == "mesh") {
    (void)readMesh(path);
  } else if (reader == "positions") {
    (void)readObjPositions(path);
  } else if (reader == "base") {
    (void)readGltfBase(path);
  } else if (reader == "landmarks") {
    static const Mesh mesh = readMesh(test::sourceDir() + "/data/demo/target_coarse/neutral.obj");
    (void)readLandmarks(path, mesh);
  } else if (reader == "timeline") {
    (void)readTimeline(path);
  } else if (reader == "livelink") {
    (void)readLiveLinkCsv(path);
  } else if (reader == "project") {
    (void)ftgui::parseProjectFile(slurp(path), path);
  } else {
    FAIL() << "unknown reader '" << reader << "' in expected.tsv";
  }
}

class BadFile : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(BadFile, IsRefusedWithAMessageNamingFileAndProblem) {
  const Case& c = GetParam();
  const std::string path = badDir() + "/" + c.file;
  ASSERT_TRUE(fs::exists(path)) << path;
  try {
    readWith(c.reader, path);
    ADD_FAILURE() << c.file << " was accepted by the " << c.reader << " reader";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(c.expected), std::string::npos) << "wanted '" << c.expected << "' in: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "the CLI prints one line: " << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << c.file << ": " << typeid(e).name() << " instead of InputError: " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Manifest, BadFile, ::testing::ValuesIn(manifest()), [](const auto& info) {
  std::string n = info.param.file + "_" + info.param.reader;
  for (auto& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
});

TEST(BadFiles, EveryFileInTheFolderIsInTheManifest) {
  std::set<std::string> listed;
  for (const auto& c : manifest()) listed.insert(c.file);
  EXPECT_GT(listed.size(), 50u);
  for (const auto& e : fs::directory_iterator(badDir())) {
    const std::string name = e.path().filename().string();
    if (name == "expected.tsv" || name == "make_bad.py") continue;
    EXPECT_TRUE(listed.count(name)) << name << " is not listed in expected.tsv";
  }
}

TEST(BadFiles, ANonUtf8FileNameIsReportedByteForByte) {
  const std::string dir = test::tempDir("bad_names");
  const std::string path = dir + "/caf\xe9_\xff\xfe.obj";
  fs::copy_file(badDir() + "/face_index_out_of_range.obj", path);
  try {
    (void)readMesh(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": line 4: face 1 references vertex 7 of 3");
  }
}

TEST(BadFiles, GltfInMemoryNeverReadsExternalFiles) {
  // The same file reads from disk, where its external buffer exists, and is
  // refused from memory, where a name could only point anywhere on the disk.
  const std::string dir = test::tempDir("gltf_external");
  const std::string text = slurp(badDir() + "/gltf_missing_external_buffer.gltf");
  const float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint16_t idx[4] = {0, 1, 2, 0};
  std::string bin(reinterpret_cast<const char*>(pos), sizeof pos);
  bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
  bin.append(reinterpret_cast<const char*>(pos), sizeof pos);
  std::ofstream(dir + "/missing-buffer.bin", std::ios::binary) << bin;
  std::ofstream(dir + "/external.gltf") << text;
  EXPECT_EQ(readGltfMesh(dir + "/external.gltf").vertexCount(), 3u);
  try {
    (void)parseGltfMesh(text, "memory.gltf");
    FAIL() << "an external buffer was read for in-memory input";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("memory.gltf: ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing-buffer.bin"), std::string::npos) << e.what();
  }
}

TEST(BadFiles, AFifoNamedAsAMeshIsRefusedWithoutBlocking) {
  const std::string dir = test::tempDir("fifo");
  for (const char* name : {"pipe.obj", "pipe.glb", "pipe.ply"}) {
    const std::string path = dir + "/" + name;
    ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
    EXPECT_THROW((void)readMesh(path), InputError) << name;
  }
}

TEST(BadFiles, NonUtf8PoseNamesBecomeReplacementCharactersInGltf) {
  // Pose names are shape-file stems, which may be any bytes; glTF is UTF-8.
  const std::string dir = test::tempDir("utf8_names");
  const Mesh m = test::gridMesh(2, 2, 1, 1);
  const Points d(m.vertexCount(), Vec3(0, 0, 0.1));
  writeGltf(dir + "/out.glb", m, m.positions, {"caf\xe9", "ok"}, {d, d});
  const BaseModel b = readGltfBase(dir + "/out.glb");
  ASSERT_EQ(b.poses.size(), 2u);
  EXPECT_EQ(b.poses[0].name, "caf\xef\xbf\xbd");
  EXPECT_EQ(b.poses[1].name, "ok");
}
