// Shared by the fuzz targets. Each target feeds the bytes to one public
// reader and accepts exactly one outcome besides success: ft::InputError.
// Any other exception escapes, and libFuzzer reports it as a crash, as it
// does for ASan/UBSan findings, timeouts and allocations over -rss_limit_mb.
#pragma once
#include "facetransfer/error.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace ftfuzz {

inline std::string text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

template <class Fn>
void expectInputErrorOnly(Fn&& fn) {
  try {
    fn();
  } catch (const ft::InputError& e) {
    // The CLI prints what() as its one line: it must never be empty.
    if (e.problem().empty()) __builtin_trap();
  }
}

}  // namespace ftfuzz
