// A check run on JSON text before it is parsed. nlohmann's parser is
// iterative, but dump(), copies and tinygltf's conversion of extras recurse
// once per nesting level, so a few hundred kilobytes of "[[[[..." overflow
// the stack. None of our formats nests deeper than a handful of levels.
#pragma once
#include <cstddef>
#include <string>

namespace ft {

constexpr int kMaxJsonNesting = 64;

/// \throw InputError(file, "JSON nested deeper than ...") when arrays and
/// objects nest deeper than `maxDepth` (brackets inside strings do not count).
void checkJsonNesting(const char* text, size_t size, const std::string& file, int maxDepth = kMaxJsonNesting);
inline void checkJsonNesting(const std::string& text, const std::string& file, int maxDepth = kMaxJsonNesting) {
  checkJsonNesting(text.data(), text.size(), file, maxDepth);
}

}  // namespace ft
