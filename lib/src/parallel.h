// A minimal parallel loop over an index range on all cores (internal).
#pragma once
#include "facetransfer/threads.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace ft {

/// Calls fn(i) for i in [0, n) in chunks on up to threadCount() threads
/// (threads.h). The first exception thrown by fn is rethrown here.
template <class Fn>
void parallelFor(size_t n, Fn&& fn, size_t chunk = 1024) {
  const unsigned hw = threadCount();
  const unsigned threads = static_cast<unsigned>(std::min<size_t>(hw, (n + chunk - 1) / chunk));
  if (threads <= 1) {
    for (size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::exception_ptr error;
  std::mutex m;
  auto work = [&] {
    try {
      for (size_t b; (b = next.fetch_add(chunk)) < n;)
        for (size_t i = b, e = std::min(n, b + chunk); i < e; ++i) fn(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(m);
      if (!error) error = std::current_exception();
      next = n;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace ft
