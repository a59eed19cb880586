// No lost work: a writer killed with SIGKILL at any moment leaves the
// destination with exactly its old or exactly its new content, and the next
// write works and clears what the killed one left behind.
#include "atomic_write_hook.h"
#include "facetransfer/io.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

using namespace ft;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> temporariesOf(const std::string& dest) {
  std::vector<std::string> out;
  const std::string prefix = fs::path(dest).filename().string() + ".tmp-";
  for (const auto& e : fs::directory_iterator(fs::path(dest).parent_path()))
    if (e.path().filename().string().rfind(prefix, 0) == 0) out.push_back(e.path().string());
  return out;
}

void writeText(const std::string& path, const std::string& text) {
  writeFileAtomic(path, [&](std::ostream& os) { os.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

const char* gKillAt = nullptr;
void killAtStage(const char* stage) {
  if (std::string(stage) == gKillAt) ::raise(SIGKILL);
}

// A child that dies by SIGKILL inside `fn`; returns once it is gone.
template <class Fn>
void runAndKill(Fn&& fn) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    fn();
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the child was not killed: " << status;
}

}  // namespace

TEST(AtomicWrite, KilledAtEachStageLeavesOldOrNewNeverTorn) {
  const std::string dir = test::tempDir("atomic_stages");
  const std::string dest = dir + "/project.ftproj";
  const std::string oldText(3 << 20, 'o'), newText(5 << 20, 'n');
  for (const char* stage : {"created", "filled", "synced", "renamed"}) {
    SCOPED_TRACE(stage);
    writeText(dest, oldText);
    gKillAt = stage;
    runAndKill([&] {
      detail::setAtomicWriteHook(&killAtStage);
      writeText(dest, newText);
    });
    const std::string now = slurp(dest);
    // Up to the rename the old file stands; from the rename on, the new one.
    EXPECT_TRUE(now == (std::string(stage) == "renamed" ? newText : oldText)) << now.size() << " bytes";
    if (std::string(stage) != "renamed") {
      EXPECT_EQ(temporariesOf(dest).size(), 1u) << "the killed writer's temporary";
    }
    // The next write succeeds and removes the dead writer's temporary.
    writeText(dest, "after\n");
    EXPECT_EQ(slurp(dest), "after\n");
    EXPECT_TRUE(temporariesOf(dest).empty());
  }
}

TEST(AtomicWrite, RandomKillsMidWriteOfALargeObj) {
  const std::string dir = test::tempDir("atomic_obj");
  const Mesh mesh = test::gridMesh(400, 400, 1.0, 1.0, true);
  Points a = mesh.positions, b = mesh.positions;
  for (auto& p : b) p.z() = 0.25 * p.x() * p.y();
  writeObj(dir + "/a.obj", mesh, a);
  writeObj(dir + "/b.obj", mesh, b);
  const std::string textA = slurp(dir + "/a.obj"), textB = slurp(dir + "/b.obj");
  ASSERT_GT(textB.size(), size_t(8) << 20);

  const std::string dest = dir + "/target.obj";
  writeObj(dest, mesh, a);
  std::mt19937 rng(6);
  int midWrite = 0;
  const int kills = 10;
  // writeObj hands the whole file to the stream in one call, which the
  // kernel copies in a few milliseconds: a kill timed by watching the file
  // grow would mostly land before or after it (CI once saw 4 of 60). So the
  // child writes the same OBJ text through writeFileAtomic in 64 KiB pieces
  // with a pause after each, which leaves the watcher time to kill it at a
  // chosen size. The kill at every stage is KilledAtEachStage's job.
  const size_t piece = size_t(64) << 10;
  int k = 0;
  for (; k < 60 && midWrite < kills; ++k) {
    const bool toB = k % 2 == 0;
    const std::string& text = toB ? textB : textA;
    const std::string before = slurp(dest);
    const size_t killAt = std::uniform_int_distribution<size_t>(1, text.size() - 1)(rng);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      writeFileAtomic(dest, [&](std::ostream& os) {
        for (size_t at = 0; at < text.size(); at += piece) {
          os.write(text.data() + at, static_cast<std::streamsize>(std::min(piece, text.size() - at)));
          os.flush();
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      });
      ::_exit(0);
    }
    // Kill once the temporary holds `killAt` bytes, or when the child is done.
    const auto start = std::chrono::steady_clock::now();
    size_t seen = 0;
    for (;;) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) break;
      for (const auto& t : temporariesOf(dest)) {
        std::error_code ec;
        seen = std::max<size_t>(seen, fs::file_size(t, ec));
      }
      if (seen >= killAt || std::chrono::steady_clock::now() - start > std::chrono::seconds(20)) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        if (seen > 0 && seen < text.size()) ++midWrite;
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    const std::string now = slurp(dest);
    EXPECT_TRUE(now == textA || now == textB) << "torn file after kill " << k << ": " << now.size() << " bytes";
    EXPECT_TRUE(now == before || now == text) << "kill " << k;
  }
  // The kills must really have landed inside writes.
  EXPECT_GE(midWrite, kills / 2) << "in " << k << " tries";
  writeObj(dest, mesh, b);
  EXPECT_EQ(slurp(dest), textB);
  EXPECT_TRUE(temporariesOf(dest).empty());
}

TEST(AtomicWrite, ALiveWritersTemporaryIsLeftAlone) {
  // Another process busy saving the same file must not lose its temporary.
  const std::string dir = test::tempDir("atomic_live");
  const std::string dest = dir + "/x.json";
  const std::string live = dest + ".tmp-" + std::to_string(::getppid()) + "-7";
  std::ofstream(live) << "partial";
  writeText(dest, "{}\n");
  EXPECT_TRUE(fs::exists(live));
  EXPECT_EQ(slurp(dest), "{}\n");
}
