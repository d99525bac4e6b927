#pragma once
//! A guard for JSON text before it is parsed: nlohmann::json parses any depth, but printing or
//! walking a value nested 10^5 levels deep recurses once per level and overflows the stack. Every
//! JSON file latnav reads (Nav2 lattice files, event streams) nests a few levels; readers reject
//! text that nests deeper than a generous limit, naming the line and column where it does.
//!
//!   if (auto at = core::jsonNestingExcess(text, core::kMaxJsonDepth))
//!     return makeError(file + ":" + std::to_string(at->line) + ":" + std::to_string(at->column) + ": ...");
#include <cstddef>
#include <optional>
#include <string_view>

namespace latnav::core {

//! Deeper than any latnav file needs (a Nav2 lattice file nests 4 levels), far below what the stack holds.
inline constexpr int kMaxJsonDepth = 64;

struct JsonNestingExcess {
  std::size_t line = 1;    //!< 1-based
  std::size_t column = 1;  //!< 1-based, of the bracket that opens level maxDepth + 1
};

//! The position of the first '[' or '{' outside a string that opens level maxDepth + 1, if any.
//! Strings (with their escapes) are skipped; the text need not be valid JSON.
std::optional<JsonNestingExcess> jsonNestingExcess(std::string_view text, int maxDepth = kMaxJsonDepth);

}  // namespace latnav::core
