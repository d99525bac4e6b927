// core::parseNumber and core::appendExact: the one way latnav's text readers read a number and
// its writers write one back (CARMEN and scan CSV logs, PCD, trajectory and GPS CSV).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "latnav/core/Format.hpp"

namespace latnav::core {
namespace {

TEST(ParseNumber, ReadsTheWholeTokenWithAnOptionalPlus) {
  double d = 0.0;
  EXPECT_TRUE(parseNumber("2.5", d));
  EXPECT_EQ(d, 2.5);
  EXPECT_TRUE(parseNumber("+1e-3", d));  // printf("%+g") writes it; std::from_chars alone refuses it
  EXPECT_EQ(d, 1e-3);
  EXPECT_TRUE(parseNumber("-7", d));
  EXPECT_EQ(d, -7.0);
  for (const char* bad : {"", "+", "1.5m", " 1", "1 ", "--1", "+-1", "++1", "0x10", "1,5"})
    EXPECT_FALSE(parseNumber(bad, d)) << '"' << bad << '"';
  // Out of range for the type is refused, not clamped.
  float f = 0.0f;
  EXPECT_FALSE(parseNumber("1e60", f));
  std::int32_t i = 0;
  EXPECT_TRUE(parseNumber("2147483647", i));
  EXPECT_EQ(i, 2147483647);
  EXPECT_FALSE(parseNumber("2147483648", i));
  EXPECT_FALSE(parseNumber("1.0", i));
  // NaN and inf read as such: finiteness is the caller's check.
  EXPECT_TRUE(parseNumber("nan", d));
  EXPECT_TRUE(std::isnan(d));
  EXPECT_TRUE(parseNumber("-inf", d));
  EXPECT_EQ(d, -std::numeric_limits<double>::infinity());
}

TEST(ParseNumber, WhatAppendExactWritesReadsBackBitForBit) {
  for (const double v : {0.1 + 0.2, 1.0 / 3.0, -2.5e-300, 6.02214076e23, 0.0}) {
    std::string s;
    appendExact(s, v);
    double back = 1.0;
    ASSERT_TRUE(parseNumber(s, back)) << s;
    EXPECT_EQ(back, v) << s;
  }
  std::string s = "x=";
  appendExact(s, 0.1f);
  EXPECT_EQ(s, "x=0.1");  // the float's own shortest text, not the double's
  appendExact(s, std::uint16_t{42});
  EXPECT_EQ(s, "x=0.142");
}

}  // namespace
}  // namespace latnav::core
