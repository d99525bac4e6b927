#pragma once
//! Numbers as text, the four ways latnav writes them (one place instead of a `num()` per file):
//!
//!   formatG(0.1 + 0.2)        -> "0.3"        (printf %g: 6 significant digits; messages, logs)
//!   formatG(1.0 / 3.0, 3)     -> "0.333"
//!   formatExact(0.1 + 0.2)    -> "0.30000000000000004"  (shortest text that reads back bit for bit)
//!   formatTrimmed(2.5)        -> "2.5"        (6 decimals, trailing zeros dropped: 1e-7 -> "0")
//!   formatFixed(2.0 / 3, 3)   -> "0.667"      (printf %.*f, as std::fixed << std::setprecision(3); tables)
//!
//! NaN and infinities are "nan", "inf", "-inf" in all of them; formatFixed takes the text a
//! table shows for them instead ("--", "-") as its third argument. appendExact appends
//! formatExact's text of a float, double or integer.
//!
//! And the one way latnav reads a number from text: parseNumber (the whole token, an optional
//! leading '+', which printf-style writers emit and std::from_chars refuses).
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <system_error>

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

//! Appends the shortest text of `v` (float, double or an integer) that reads back to it exactly.
template <typename T>
void appendExact(std::string& out, T v) {
  std::array<char, 64> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.append(buf.data(), ec == std::errc() ? static_cast<std::size_t>(ptr - buf.data()) : 0);
}

//! The number `s` holds as a whole, into `out` (any arithmetic type std::from_chars reads); false
//! for an empty token, trailing characters or a value out of the type's range. Finiteness is the
//! caller's to check: "nan" and "inf" read as such.
template <typename T>
bool parseNumber(std::string_view s, T& out) {
  if (s.empty()) return false;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (*first == '+') {
    ++first;
    if (first == last || *first == '-') return false;  // "+" alone, "+-1"
  }
  const auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last;
}

//! `digits` decimals, rounded as printf's %.*f, the same text as an ostream with std::fixed and
//! std::setprecision(digits) in the classic locale: negative zero keeps its sign ("-0.00"), and
//! so does a negative value that rounds to zero (-0.001 at 2 digits: "-0.00").
inline std::string formatFixed(double v, int digits) {
  if (!std::isfinite(v)) return formatG(v);
  const int n = std::snprintf(nullptr, 0, "%.*f", digits, v);
  if (n <= 0) return std::string();
  std::string s(static_cast<std::size_t>(n) + 1, '\0');
  std::snprintf(s.data(), s.size(), "%.*f", digits, v);
  s.pop_back();
  return s;
}

//! As formatFixed(v, digits), with NaN and infinities written as `nonFinite`.
inline std::string formatFixed(double v, int digits, std::string_view nonFinite) {
  return std::isfinite(v) ? formatFixed(v, digits) : std::string(nonFinite);
}

}  // namespace latnav::core
