#pragma once
//! Numbers as text, the three ways latnav writes them (one place instead of a `num()` per file):
//!
//!   formatG(0.1 + 0.2)        -> "0.3"        (printf %g: 6 significant digits; messages, logs)
//!   formatG(1.0 / 3.0, 3)     -> "0.333"
//!   formatExact(0.1 + 0.2)    -> "0.30000000000000004"  (shortest text that reads back bit for bit)
//!   formatTrimmed(2.5)        -> "2.5"        (6 decimals, trailing zeros dropped: 1e-7 -> "0")
//!
//! NaN and infinities are "nan", "inf", "-inf" in all three.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace latnav::core {

inline std::string formatG(double v, int significant = 6) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
}

inline std::string formatExact(double v) {
  if (!std::isfinite(v)) return formatG(v);
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

inline std::string formatTrimmed(double v) {
  if (!std::isfinite(v)) return formatG(v);
  std::string s = std::to_string(v);
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

}  // namespace latnav::core
