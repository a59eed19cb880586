// Atomic replacement of a file: write a temporary in the same folder, fsync
// it, rename it over the destination, fsync the folder. A process killed at
// any point leaves the destination with its old content or its new content.
// What it can leave is its temporary, `<name>.tmp-<pid>-<n>`: each writer
// removes those of the same destination whose process no longer runs, so
// they do not pile up across crashes.
#include "atomic_write_hook.h"
#include "facetransfer/error.h"
#include "facetransfer/io.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace ft {

namespace detail {
namespace {
std::atomic<AtomicWriteHook> hook{nullptr};
}
void setAtomicWriteHook(AtomicWriteHook h) { hook = h; }
}  // namespace detail

namespace {

void stage(const char* name) {
  if (auto h = detail::hook.load()) h(name);
}

void fsyncPath(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// Temporaries of `name` left by processes that died mid-write. A live
// writer's temporary (another process saving the same file) is left alone.
void removeStaleTemporaries(const std::filesystem::path& dir, const std::string& name) {
  namespace fs = std::filesystem;
  const std::string prefix = name + ".tmp-";
  std::error_code ec;
  for (fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    if (f.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = f.substr(prefix.size());
    const size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || rest.find_first_not_of("0123456789-") != std::string::npos) continue;
    const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) {
      std::error_code rm;
      fs::remove(it->path(), rm);
    }
  }
}

}  // namespace

void writeFileAtomic(const std::string& path, const std::function<void(std::ostream&)>& fill) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  const fs::path dest(path);
  removeStaleTemporaries(dest.parent_path(), dest.filename().string());
  // Same folder as the destination, so the final rename never crosses a
  // file system and is atomic: readers see the old file or the new one.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw InputError(path, "cannot create the file (is the folder writable?)");
      stage("created");
      fill(out);
      out.flush();
      if (!out) throw InputError(path, "write failed (disk full?)");
      stage("filled");
    }
    fsyncPath(tmp, O_RDONLY);  // the data must be on disk before the rename makes it visible
    stage("synced");
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw InputError(path, "cannot replace the file: " + ec.message());
    stage("renamed");
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  // The rename itself is durable only once the folder is on disk too.
  const std::string dir = dest.parent_path().empty() ? std::string(".") : dest.parent_path().string();
  fsyncPath(dir, O_RDONLY | O_DIRECTORY);
}

std::string extensionOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace ft
