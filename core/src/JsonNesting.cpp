#include "latnav/core/JsonNesting.hpp"

namespace latnav::core {

std::optional<JsonNestingExcess> jsonNestingExcess(std::string_view text, int maxDepth) {
  int depth = 0;
  bool inString = false, escaped = false;
  std::size_t line = 1, column = 0;
  for (const char c : text) {
    if (c == '\n') {
      ++line;
      column = 0;
      escaped = false;
      continue;
    }
    ++column;
    if (inString) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        inString = false;
      continue;
    }
    if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > maxDepth) return JsonNestingExcess{line, column};
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

}  // namespace latnav::core
