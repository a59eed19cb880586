#include "facetransfer/threads.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <thread>

namespace ft {
namespace {

// Read once: the loops ask for it on every call, and a machine shared with
// other jobs (or a benchmark comparing 1 and 2 threads) wants one knob.
unsigned defaultThreads() {
  static const unsigned n = [] {
    if (const char* e = std::getenv("FACETRANSFER_THREADS")) {
      const long v = std::strtol(e, nullptr, 10);
      if (v > 0) return static_cast<unsigned>(v);
    }
    return std::max(1u, std::thread::hardware_concurrency());
  }();
  return n;
}

std::atomic<unsigned> override_{0};

}  // namespace

unsigned threadCount() {
  const unsigned o = override_.load(std::memory_order_relaxed);
  return o ? o : defaultThreads();
}

void setThreadCount(unsigned n) { override_.store(n, std::memory_order_relaxed); }

}  // namespace ft
