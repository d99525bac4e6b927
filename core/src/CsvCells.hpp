#pragma once
// Internal to latnav_core: the cells of one CSV line (trajectory and GPS readers).
#include <sstream>
#include <string>
#include <vector>

namespace latnav::core::detail {

//! Comma-separated cells, each trimmed of spaces, tabs and '\r'; a trailing comma gives an empty
//! last cell.
inline std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace latnav::core::detail
