// FCL footprint checks: exact prism-box overlap at poses and along paths, footprint validation.
#include <gtest/gtest.h>

#include <cmath>

#include "latnav/primitives/CollisionChecker.hpp"

namespace {

using namespace latnav::primitives;
using latnav::core::Grid;
using latnav::core::GridGeometry;
using latnav::core::Polygon;
using latnav::core::Pose2;

// 40 x 40 cells of 0.1 m, origin (0, 0); one occupied cell (20, 20) = [2.0, 2.1] x [2.0, 2.1].
Grid<std::uint8_t> oneObstacle() {
  Grid<std::uint8_t> g(GridGeometry{40, 40, 0.1, {0.0, 0.0}}, 0);
  g(20, 20) = 1;
  return g;
}

TEST(CollisionChecker, BoxFootprintAgainstOneCell) {
  auto c = CollisionChecker::create(Polygon::rectangle(-0.5, 0.5, -0.25, 0.25));
  ASSERT_TRUE(c) << c.error().message;
  c->setObstacles(oneObstacle());
  // Front edge at x = 1.99: 1 cm short of the cell; at 2.01: 1 cm into it.
  EXPECT_FALSE(c->collision({1.49, 2.05, 0.0}));
  auto hit = c->collision({1.51, 2.05, 0.0});
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->cell.x, 20);
  EXPECT_EQ(hit->cell.y, 20);
  EXPECT_FALSE(hit->outsideMap);
  // Turned 90 degrees the half-length 0.5 points along y: the centre 0.45 below the cell misses
  // with the box's half-width 0.25 along x... and hits at 0.55 below only when it reaches 2.0.
  EXPECT_FALSE(c->collision({2.05, 1.49, latnav::core::kPi / 2}));
  EXPECT_TRUE(c->collision({2.05, 1.51, latnav::core::kPi / 2}));
  // A corner: at 45 degrees the corner (0.5, -0.25) lies at (+0.530, +0.177) from the centre; put it
  // at the cell's mid-height and 5 mm short of / into its left side.
  const double reach = (0.5 + 0.25) / std::sqrt(2.0), rise = (0.5 - 0.25) / std::sqrt(2.0);
  EXPECT_FALSE(c->collision({2.0 - reach - 0.005, 2.05 - rise, latnav::core::kPi / 4}));
  EXPECT_TRUE(c->collision({2.0 - reach + 0.005, 2.05 - rise, latnav::core::kPi / 4}));
}

TEST(CollisionChecker, OutsideTheMapIsAnObstacleUnlessTold) {
  auto c = CollisionChecker::create(Polygon::rectangle(-0.2, 0.2, -0.2, 0.2));
  ASSERT_TRUE(c);
  c->setObstacles(oneObstacle());
  auto hit = c->collision({0.1, 1.0, 0.0});
  ASSERT_TRUE(hit);
  EXPECT_TRUE(hit->outsideMap);
  EXPECT_EQ(hit->cell.x, -1);
  c->setObstacles(oneObstacle(), false);
  EXPECT_FALSE(c->collision({0.1, 1.0, 0.0}));
}

TEST(CollisionChecker, PathHitsNameTheSegment) {
  auto c = CollisionChecker::create(Polygon::rectangle(-0.1, 0.1, -0.1, 0.1));
  ASSERT_TRUE(c);
  c->setObstacles(oneObstacle());
  // Along y = 2.05 from x = 1.0 to 3.0 in 0.5 m steps: the segment 1.5 -> 2.0 reaches the cell
  // (front edge at 1.9 + 0.1 = 2.0 only at its end, so by a sample within 2.0 +- step), then the
  // segments 2.0 -> 2.5 and (the footprint leaves it at x = 2.2) no more.
  const std::vector<Pose2> path{{1.0, 2.05, 0}, {1.5, 2.05, 0}, {2.0, 2.05, 0}, {2.5, 2.05, 0}, {3.0, 2.05, 0}};
  const auto hits = c->checkPath(path);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].poseIndex, 2u);
  EXPECT_NEAR(hits[0].pose.x, 1.9, 0.1 / 8 + 1e-9);
  EXPECT_EQ(hits[1].poseIndex, 3u);
  // A path that passes 1 cm beside the cell is free.
  EXPECT_TRUE(c->checkPath({{1.0, 2.21, 0}, {3.0, 2.21, 0}}).empty());
}

TEST(CollisionChecker, ExactSweptCellsOfAStraightMove) {
  auto c = CollisionChecker::create(Polygon::rectangle(-0.12, 0.12, -0.07, 0.07));
  ASSERT_TRUE(c);
  // A 0.24 x 0.14 box moving 0.3 m along x at resolution 0.1: x from -0.12 to 0.42 covers cell
  // columns -1..4 (cell i spans [0.1 i - 0.05, 0.1 i + 0.05]), y from -0.07 to 0.07 rows -1..1.
  const auto cells = c->sweptCells({{0, 0, 0}, {0.3, 0, 0}}, 0.1);
  EXPECT_EQ(cells.size(), 6u * 3u);
  EXPECT_EQ(cells.front(), (CellXY{-1, -1}));
  EXPECT_EQ(cells.back(), (CellXY{4, 1}));
}

TEST(CollisionChecker, PolygonObstacles) {
  auto c = CollisionChecker::create(Polygon::rectangle(-0.5, 0.5, -0.25, 0.25));
  ASSERT_TRUE(c);
  // A triangle whose left tip is at (2, 0): the footprint's front edge at x = 1.99 misses, 2.01 hits.
  ASSERT_TRUE(c->setPolygonObstacles({Polygon({{2.0, 0.0}, {3.0, -1.0}, {3.0, 1.0}})}));
  EXPECT_FALSE(c->collision({1.49, 0.0, 0.0}));
  auto hit = c->collision({1.51, 0.0, 0.0});
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->polygon, 0);
  // Along a path, sampled every 0.01 m without a grid: first contact within a step of x = 1.5.
  const auto hits = c->checkPath({{0.0, 0.0, 0.0}, {2.0, 0.0, 0.0}});
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].pose.x, 1.5, 0.01 + 1e-9);
  FeasibilityReport report;
  appendCollisionViolations(*c, {{1.6, 0.0, 0.0}}, report);
  ASSERT_EQ(report.violations.size(), 1u);
  EXPECT_EQ(report.violations[0].message, "collision: path pose 0: the footprint at (1.6, 0, 0) overlaps obstacle polygon 0");
  auto bad = c->setPolygonObstacles({Polygon({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}})});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message,
            "collision checker: obstacle polygon 0: expected a convex polygon, vertex 3 (1, 1) is a reflex corner");
  EXPECT_TRUE(c->collision({1.6, 0.0, 0.0}));  // the previous obstacles stay
}

TEST(CollisionChecker, RejectsNonConvexFootprints) {
  auto tooFew = CollisionChecker::create(Polygon({{0, 0}, {1, 0}}));
  ASSERT_FALSE(tooFew);
  EXPECT_EQ(tooFew.error().message,
            "collision checker: footprint: expected a convex polygon with >= 3 vertices, got 2 vertices");
  auto ell = CollisionChecker::create(Polygon({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}));
  ASSERT_FALSE(ell);
  EXPECT_EQ(ell.error().message, "collision checker: footprint: expected a convex polygon, vertex 3 (1, 1) is a reflex corner");
  // Clockwise is fine.
  EXPECT_TRUE(CollisionChecker::create(Polygon({{0, 0}, {0, 1}, {1, 1}, {1, 0}})));
}

TEST(CollisionChecker, HeadingsFromTravelKeepTheHeadingAtACusp) {
  // Forward along +x, then back (a cusp: reversing keeps heading 0), then travel along +y: the
  // travel direction turns by -pi/2 (not more than pi/2: no cusp), so the vehicle keeps reversing
  // and its heading turns with it, to -pi/2.
  const auto h = headingsFromTravel({{0, 0, 9}, {1, 0, 9}, {0.5, 0, 9}, {0.5, 0, 9}, {0.5, 1, 9}});
  ASSERT_EQ(h.size(), 5u);
  EXPECT_DOUBLE_EQ(h[0].theta, 0.0);
  EXPECT_DOUBLE_EQ(h[1].theta, 0.0);   // leaving backwards: still facing +x
  EXPECT_DOUBLE_EQ(h[2].theta, 0.0);   // a repeated point keeps it
  EXPECT_DOUBLE_EQ(h[3].theta, -latnav::core::kPi / 2);
  EXPECT_DOUBLE_EQ(h[4].theta, -latnav::core::kPi / 2);
  const auto turn = headingsFromTravel({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}});
  EXPECT_DOUBLE_EQ(turn[1].theta, latnav::core::kPi / 2);
  EXPECT_DOUBLE_EQ(turn[2].theta, latnav::core::kPi / 2);
}

TEST(CollisionChecker, CollisionViolationsJoinTheFeasibilityReport) {
  auto c = CollisionChecker::create(Polygon::rectangle(-0.1, 0.1, -0.1, 0.1));
  ASSERT_TRUE(c);
  c->setObstacles(oneObstacle());
  FeasibilityReport report;
  appendCollisionViolations(*c, {{2.05, 2.05, 0}, {2.05, 3.0, 0}}, report);
  ASSERT_EQ(report.violations.size(), 2u);
  EXPECT_EQ(report.violations[0].type, FeasibilityViolation::Type::Collision);
  EXPECT_EQ(report.violations[0].message,
            "collision: path pose 0: the footprint at (2.05, 2.05, 0) overlaps occupied cell (20, 20)");
  EXPECT_EQ(report.violations[1].poseIndex, 1u);
  EXPECT_EQ(report.summary().substr(0, 27), "2 violations (collision 2)\n");
}

}  // namespace
