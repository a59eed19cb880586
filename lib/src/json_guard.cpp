#include "facetransfer/json_guard.h"

#include "facetransfer/error.h"

namespace ft {

void checkJsonNesting(const char* text, size_t size, const std::string& file, int maxDepth) {
  int depth = 0;
  bool inString = false;
  for (size_t i = 0; i < size; ++i) {
    const char c = text[i];
    if (inString) {
      if (c == '\\') ++i;  // an escaped quote does not end the string
      else if (c == '"') inString = false;
      continue;
    }
    if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > maxDepth)
        throw InputError(file, "JSON nested deeper than " + std::to_string(maxDepth) + " levels (at byte " +
                                   std::to_string(i) + ")");
    } else if (c == ']' || c == '}') {
      --depth;  // unbalanced text is left for the parser to report
    }
  }
}

}  // namespace ft
