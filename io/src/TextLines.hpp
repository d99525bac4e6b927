#pragma once
// Internal to latnav_costlayers: lines and whitespace-separated tokens of the text formats it
// reads (CARMEN logs, scan CSV, PCD headers and ASCII data), without copying.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace latnav::io::detail {

//! `s` in single quotes for a message, cut to `maxShown` characters with "..." after.
inline std::string quoted(std::string_view s, std::size_t maxShown) {
  std::string out = "'";
  out += s.size() > maxShown ? std::string(s.substr(0, maxShown)) + "..." : std::string(s);
  out += "'";
  return out;
}

//! The tokens of `line` separated by spaces and tabs (views into it).
inline void splitWhitespace(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
}

//! The line of `text` that starts at `pos`, without its '\n' and a trailing '\r'; moves `pos` to
//! the next line (at most text.size()) and counts it in `lineNo`. False when pos is at the end.
inline bool nextLine(std::string_view text, std::size_t& pos, std::size_t& lineNo, std::string_view& line) {
  if (pos >= text.size()) return false;
  std::size_t end = text.find('\n', pos);
  if (end == std::string_view::npos) end = text.size();
  line = text.substr(pos, end - pos);
  pos = end < text.size() ? end + 1 : text.size();
  ++lineNo;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return true;
}

}  // namespace latnav::io::detail
