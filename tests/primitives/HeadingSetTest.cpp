#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "latnav/core/Pose2.hpp"
#include "latnav/primitives/HeadingSet.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"

namespace latnav::primitives {
namespace {

using core::kPi;
using core::kTwoPi;

TEST(HeadingSet, Uniform) {
  const HeadingSet h = HeadingSet::uniform(16);
  EXPECT_EQ(h.count(), 16);
  EXPECT_TRUE(h.isUniform());
  for (int i = 0; i < 16; ++i) EXPECT_DOUBLE_EQ(h.angle(i), kTwoPi * i / 16);
  EXPECT_EQ(h.wrap(16), 0);
  EXPECT_EQ(h.wrap(-1), 15);
  EXPECT_EQ(h.wrap(-17), 15);
  EXPECT_EQ(h.wrap(35), 3);
  EXPECT_DOUBLE_EQ(h.angle(-1), h.angle(15));
  EXPECT_DOUBLE_EQ(h.angle(18), h.angle(2));
}

TEST(HeadingSet, GridAligned16) {
  const HeadingSet h = HeadingSet::gridAligned16();
  ASSERT_EQ(h.count(), 16);
  EXPECT_FALSE(h.isUniform());
  EXPECT_DOUBLE_EQ(h.angle(0), 0.0);
  EXPECT_DOUBLE_EQ(h.angle(1), std::atan2(1.0, 2.0));
  EXPECT_NEAR(h.angle(1), 0.46364761, 1e-8);
  EXPECT_DOUBLE_EQ(h.angle(2), kPi / 4);
  EXPECT_DOUBLE_EQ(h.angle(3), std::atan2(2.0, 1.0));
  EXPECT_DOUBLE_EQ(h.angle(4), kPi / 2);
  EXPECT_DOUBLE_EQ(h.angle(8), kPi);
  EXPECT_NEAR(h.angle(15), kTwoPi - std::atan2(1.0, 2.0), 1e-12);
  for (int i = 1; i < 16; ++i) EXPECT_LT(h.angle(i - 1), h.angle(i));
  // Mirror symmetry: every heading has its reflection about the x axis.
  for (int i = 1; i < 16; ++i) EXPECT_NEAR(h.angle(16 - i), kTwoPi - h.angle(i), 1e-12);
}

TEST(HeadingSet, GridAligned16EqualsNav2HeadingAngles) {
  const char* root = std::getenv("LATNAV_DATA");
  if (root == nullptr || *root == '\0')
    GTEST_SKIP() << "LATNAV_DATA is unset: set it to the shared data folder (e.g. /work/shared/data) to compare "
                    "with Nav2's heading_angles";
  const HeadingSet grid = HeadingSet::gridAligned16();
  for (const char* name : {"5cm_1m_turning_radius_diff.json", "5cm_1m_turning_radius_ackermann.json"}) {
    SCOPED_TRACE(name);
    const auto set = readNav2LatticeFile((std::filesystem::path(root) / "primitives/nav2" / name).string());
    ASSERT_TRUE(set) << set.error().message;
    const std::vector<double>& nav2 = (*set)->headings().angles();
    ASSERT_EQ(nav2.size(), 16u);
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(grid.angle(i), nav2[static_cast<std::size_t>(i)], 1e-9) << "heading " << i;
  }
}

TEST(HeadingSet, GridAligned8IsTheCompass) {
  const auto h = HeadingSet::gridAligned(8);
  ASSERT_TRUE(h) << h.error().message;
  ASSERT_EQ(h->count(), 8);
  const HeadingSet uniform = HeadingSet::uniform(8);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(h->angle(i), uniform.angle(i), 1e-12);
}

TEST(HeadingSet, GridAligned32) {
  const auto h = HeadingSet::gridAligned(32);
  ASSERT_TRUE(h) << h.error().message;
  ASSERT_EQ(h->count(), 32);
  EXPECT_DOUBLE_EQ(h->angle(4), kPi / 4);
  EXPECT_DOUBLE_EQ(h->angle(8), kPi / 2);
  for (int i = 1; i < 32; ++i) EXPECT_LT(h->angle(i - 1), h->angle(i));
}

TEST(HeadingSet, GridAlignedRejectsCountsThatAreNotMultiplesOf8) {
  for (int count : {0, -8, 4, 12, 17}) {
    const auto h = HeadingSet::gridAligned(count);
    ASSERT_FALSE(h) << count;
    EXPECT_NE(h.error().message.find("multiple of 8"), std::string::npos) << h.error().message;
    EXPECT_NE(h.error().message.find("got " + std::to_string(count)), std::string::npos) << h.error().message;
  }
}

TEST(HeadingSet, NearestBinUniform) {
  const HeadingSet h = HeadingSet::uniform(16);  // bins 0.3927 rad apart
  EXPECT_EQ(h.nearestBin(0.0), 0);
  EXPECT_EQ(h.nearestBin(0.19), 0);
  EXPECT_EQ(h.nearestBin(0.20), 1);
  EXPECT_EQ(h.nearestBin(kPi), 8);
  // Wrap-around near 2 pi and negative angles.
  EXPECT_EQ(h.nearestBin(kTwoPi - 0.05), 0);
  EXPECT_EQ(h.nearestBin(kTwoPi), 0);
  EXPECT_EQ(h.nearestBin(kTwoPi - 1e-12), 0);
  EXPECT_EQ(h.nearestBin(-0.05), 0);
  EXPECT_EQ(h.nearestBin(-0.3927), 15);
  EXPECT_EQ(h.nearestBin(-kPi / 2), 12);
  EXPECT_EQ(h.nearestBin(kTwoPi + 0.4), 1);
  EXPECT_EQ(h.nearestBin(-3 * kTwoPi + 0.4), 1);
}

TEST(HeadingSet, NearestBinNonUniform) {
  const HeadingSet h = HeadingSet::gridAligned16();
  EXPECT_EQ(h.nearestBin(0.47), 1);
  EXPECT_EQ(h.nearestBin(0.23), 0);  // midpoint of bins 0 and 1 is 0.2318
  EXPECT_EQ(h.nearestBin(0.24), 1);
  EXPECT_EQ(h.nearestBin(0.70), 2);
  EXPECT_EQ(h.nearestBin(6.2), 0);  // 0.083 below 2 pi, 0.38 above bin 15
  EXPECT_EQ(h.nearestBin(kTwoPi - 1e-12), 0);
  EXPECT_EQ(h.nearestBin(-0.4), 15);
  EXPECT_EQ(h.nearestBin(-0.1), 0);
  EXPECT_EQ(h.nearestBin(-kPi / 2), 12);
  EXPECT_EQ(h.nearestBin(kTwoPi + 0.47), 1);
}

TEST(HeadingSet, FromAngles) {
  const auto table = HeadingSet::fromAngles({0.0, 1.0, 3.0, 5.0});
  ASSERT_TRUE(table) << table.error().message;
  EXPECT_EQ(table->count(), 4);
  EXPECT_FALSE(table->isUniform());
  EXPECT_EQ(table->nearestBin(6.0), 0);  // 0.28 from 2 pi, 1.0 from 5.0
  EXPECT_EQ(table->nearestBin(4.1), 3);  // 0.9 from 5.0, 1.1 from 3.0
  EXPECT_EQ(table->nearestBin(3.9), 2);  // 0.9 from 3.0, 1.1 from 5.0
  const auto uniform = HeadingSet::fromAngles({0.0, kPi / 2, kPi, 3 * kPi / 2});
  ASSERT_TRUE(uniform);
  EXPECT_TRUE(uniform->isUniform());
}

TEST(HeadingSet, FromAnglesErrors) {
  const auto empty = HeadingSet::fromAngles({});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("empty"), std::string::npos) << empty.error().message;

  const auto decreasing = HeadingSet::fromAngles({0.0, 2.0, 1.0});
  ASSERT_FALSE(decreasing);
  EXPECT_NE(decreasing.error().message.find("heading 2: angles must increase"), std::string::npos)
      << decreasing.error().message;

  const auto repeated = HeadingSet::fromAngles({0.0, 1.0, 1.0});
  ASSERT_FALSE(repeated);
  EXPECT_NE(repeated.error().message.find("heading 2"), std::string::npos) << repeated.error().message;

  const auto outOfRange = HeadingSet::fromAngles({0.0, 7.0});
  ASSERT_FALSE(outOfRange);
  EXPECT_NE(outOfRange.error().message.find("heading 1: expected an angle in [0, 2pi)"), std::string::npos)
      << outOfRange.error().message;

  const auto negative = HeadingSet::fromAngles({-0.5, 1.0});
  ASSERT_FALSE(negative);
  EXPECT_NE(negative.error().message.find("heading 0"), std::string::npos) << negative.error().message;

  const auto nan = HeadingSet::fromAngles({0.0, std::numeric_limits<double>::quiet_NaN()});
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("heading 1"), std::string::npos) << nan.error().message;
}

}  // namespace
}  // namespace latnav::primitives
