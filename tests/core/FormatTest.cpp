#include "latnav/core/Format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>

using namespace latnav::core;

namespace {

// What the tables printed before formatFixed: a stream with std::fixed and std::setprecision.
std::string streamFixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

TEST(Format, FixedRoundsToTheGivenDecimals) {
  EXPECT_EQ(formatFixed(2.0 / 3.0, 3), "0.667");
  EXPECT_EQ(formatFixed(1.0, 2), "1.00");
  EXPECT_EQ(formatFixed(1234.5678, 0), "1235");
  EXPECT_EQ(formatFixed(-1.25, 1), "-1.2");  // 1.25 is exact: rounds to even, as printf
  EXPECT_EQ(formatFixed(0.0, 3), "0.000");
}

TEST(Format, FixedKeepsTheSignOfZero) {
  EXPECT_EQ(formatFixed(-0.0, 2), "-0.00");
  EXPECT_EQ(formatFixed(-0.001, 2), "-0.00");
}

TEST(Format, FixedNonFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(formatFixed(nan, 3), "nan");
  EXPECT_EQ(formatFixed(inf, 3), "inf");
  EXPECT_EQ(formatFixed(-inf, 3), "-inf");
  EXPECT_EQ(formatFixed(nan, 3, "--"), "--");
  EXPECT_EQ(formatFixed(inf, 2, "-"), "-");
  EXPECT_EQ(formatFixed(-inf, 2, "-"), "-");
  EXPECT_EQ(formatFixed(1.5, 2, "-"), "1.50");
}

TEST(Format, FixedIsTheStreamsText) {
  const double values[] = {0.0,     -0.0,    0.0005,  0.0015, -0.0005, 1e-9,   3.14159265358979, -2.718281828,
                           12.345,  99.995,  1e15,    1e300,  -1e300,  123456789.987654321,
                           std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::max()};
  for (const double v : values)
    for (const int digits : {0, 1, 2, 3, 6})
      EXPECT_EQ(formatFixed(v, digits), streamFixed(v, digits)) << v << " at " << digits << " digits";
}

TEST(Format, TheOtherWays) {
  EXPECT_EQ(formatG(0.1 + 0.2), "0.3");
  EXPECT_EQ(formatG(1.0 / 3.0, 3), "0.333");
  EXPECT_EQ(formatExact(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(formatTrimmed(2.5), "2.5");
  EXPECT_EQ(formatTrimmed(1e-7), "0");
  EXPECT_EQ(formatTrimmed(-1e-7), "0");
}
