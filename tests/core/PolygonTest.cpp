#include "latnav/core/Polygon.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "latnav/core/Pose2.hpp"

using latnav::core::Polygon;

TEST(Polygon, AreaIsSignedByOrientation) {
  const Polygon ccw = Polygon::rectangle(-0.5, 1.5, -1.0, 0.5);
  EXPECT_DOUBLE_EQ(ccw.area(), 2.0 * 1.5);
  const Polygon cw({{-0.5, -1.0}, {-0.5, 0.5}, {1.5, 0.5}, {1.5, -1.0}});
  EXPECT_DOUBLE_EQ(cw.area(), -3.0);
  const Polygon triangle({{0.0, 0.0}, {4.0, 0.0}, {0.0, 3.0}});
  EXPECT_DOUBLE_EQ(triangle.area(), 6.0);
  EXPECT_DOUBLE_EQ(Polygon{}.area(), 0.0);
}

TEST(Polygon, ContainsPointsInsideNotOutside) {
  const Polygon box = Polygon::rectangle(-0.5, 0.5, -0.3, 0.3);
  EXPECT_TRUE(box.contains({0.0, 0.0}));
  EXPECT_TRUE(box.contains({0.49, -0.29}));
  EXPECT_FALSE(box.contains({0.51, 0.0}));
  EXPECT_FALSE(box.contains({0.0, 0.31}));
  // A concave L: the notch is outside.
  const Polygon l({{0.0, 0.0}, {2.0, 0.0}, {2.0, 1.0}, {1.0, 1.0}, {1.0, 2.0}, {0.0, 2.0}});
  EXPECT_DOUBLE_EQ(l.area(), 3.0);
  EXPECT_TRUE(l.contains({0.5, 1.5}));
  EXPECT_TRUE(l.contains({1.5, 0.5}));
  EXPECT_FALSE(l.contains({1.5, 1.5}));
  EXPECT_FALSE(Polygon{}.contains({0.0, 0.0}));
}

TEST(Polygon, TransformedRotatesThenTranslates) {
  const Polygon box = Polygon::rectangle(0.0, 1.0, 0.0, 0.5);
  const Polygon moved = box.transformed({2.0, 1.0, latnav::core::kPi / 2});
  ASSERT_EQ(moved.size(), 4u);
  // (1, 0) turned a quarter is (0, 1), then shifted by (2, 1).
  EXPECT_NEAR(moved.vertices()[1].x, 2.0, 1e-12);
  EXPECT_NEAR(moved.vertices()[1].y, 2.0, 1e-12);
  EXPECT_NEAR(moved.area(), box.area(), 1e-12);
  EXPECT_TRUE(moved.contains({1.8, 1.5}));
  EXPECT_FALSE(moved.contains({2.2, 1.5}));
}

TEST(Polygon, RadiiAndBounds) {
  const Polygon box = Polygon::rectangle(-0.4, 0.6, -0.3, 0.3);
  EXPECT_NEAR(box.circumscribedRadius(), std::hypot(0.6, 0.3), 1e-12);
  EXPECT_NEAR(box.inscribedRadius(), 0.3, 1e-12);
  double minX, maxX, minY, maxY;
  box.bounds(minX, maxX, minY, maxY);
  EXPECT_DOUBLE_EQ(minX, -0.4);
  EXPECT_DOUBLE_EQ(maxX, 0.6);
  EXPECT_DOUBLE_EQ(minY, -0.3);
  EXPECT_DOUBLE_EQ(maxY, 0.3);
}
