#include "latnav/primitives/Feasibility.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace latnav::primitives {
namespace {

using Type = FeasibilityViolation::Type;
using core::kPi;
using core::Pose2;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::vector<std::size_t> indicesOf(const FeasibilityReport& r, Type type) {
  std::vector<std::size_t> out;
  for (const auto& v : r.violations)
    if (v.type == type) out.push_back(v.poseIndex);
  return out;
}

std::vector<std::size_t> range(std::size_t first, std::size_t last) {  // inclusive
  std::vector<std::size_t> out;
  for (std::size_t i = first; i <= last; ++i) out.push_back(i);
  return out;
}

VehicleLimits strict(double radius = 0.0) {
  VehicleLimits l;
  l.minTurningRadius_m = radius;
  l.reverseAllowed = false;
  l.turnInPlaceAllowed = false;
  l.sidewaysAllowed = false;
  return l;
}

std::vector<Pose2> straightLine(int n, double step = 0.1, double heading = 0.3) {
  std::vector<Pose2> path;
  for (int i = 0; i < n; ++i) path.push_back({i * step * std::cos(heading), i * step * std::sin(heading), heading});
  return path;
}

//! Counter-clockwise circle of radius r, n points, yaw along the tangent.
std::vector<Pose2> circle(double r, int n) {
  std::vector<Pose2> path;
  for (int i = 0; i < n; ++i) {
    const double phi = 2 * kPi * i / n;
    path.push_back({r * std::cos(phi), r * std::sin(phi), core::normalizeAngle(phi + kPi / 2)});
  }
  return path;
}

TEST(FeasibilityTest, StraightLineIsFeasibleForAnyVehicle) {
  const auto path = straightLine(20);
  for (bool hasTheta : {true, false}) {
    const FeasibilityReport r = checkPath(path, hasTheta, strict(5.0));
    EXPECT_TRUE(r.feasible()) << r.summary();
    EXPECT_EQ(r.summary(), "feasible: no violations");
  }
}

TEST(FeasibilityTest, CircleOfRadiusOneWithTheta) {
  const auto path = circle(1.0, 64);
  EXPECT_TRUE(checkPath(path, true, strict(0.9)).feasible());
  const FeasibilityReport r = checkPath(path, true, strict(1.5));
  ASSERT_EQ(r.violations.size(), 63u) << r.summary();
  EXPECT_EQ(indicesOf(r, Type::Curvature), range(1, 63));
  for (const auto& v : r.violations) {
    EXPECT_NEAR(v.value, 1.0, 1e-3);  // chord: dtheta / (2 sin(dtheta / 2))
    EXPECT_NEAR(v.limit, 1 / 1.5, 1e-12);
    EXPECT_EQ(v.primitiveId, -1);
  }
  const FeasibilityViolation& v = r.violations[4];
  EXPECT_EQ(v.poseIndex, 5u);
  EXPECT_DOUBLE_EQ(v.pose.x, path[5].x);
  EXPECT_TRUE(contains(v.message, "path pose 5 (x=")) << v.message;
  EXPECT_TRUE(contains(v.message, "curvature 1 1/m")) << v.message;
  EXPECT_TRUE(contains(v.message, "limit 0.6667 1/m")) << v.message;
}

TEST(FeasibilityTest, CircleOfRadiusOneWithoutThetaUsesMengerCurvature) {
  auto path = circle(1.0, 64);
  for (auto& p : path) p.theta = std::numeric_limits<double>::quiet_NaN();  // ignored
  EXPECT_TRUE(checkPath(path, false, strict(0.9)).feasible()) << checkPath(path, false, strict(0.9)).summary();
  const FeasibilityReport r = checkPath(path, false, strict(1.5));
  EXPECT_EQ(indicesOf(r, Type::Curvature), range(1, 62));
  ASSERT_EQ(r.violations.size(), 62u) << r.summary();
  for (const auto& v : r.violations) EXPECT_NEAR(v.value, 1.0, 1e-9);  // exact for points on a circle
}

TEST(FeasibilityTest, ReverseSegmentIsFlaggedWhereItHappens) {
  // Forward along x to 0.5 (poses 0..5), then backwards to 0.2 (poses 6..8), heading 0 throughout.
  std::vector<Pose2> path;
  for (int i = 0; i <= 5; ++i) path.push_back({0.1 * i, 0.0, 0.0});
  for (int i = 4; i >= 2; --i) path.push_back({0.1 * i, 0.0, 0.0});
  const FeasibilityReport r = checkPath(path, true, strict(1.0));
  EXPECT_EQ(indicesOf(r, Type::Reverse), range(6, 8));
  EXPECT_EQ(r.violations.size(), 3u) << r.summary();
  EXPECT_TRUE(contains(r.violations[0].message, "path pose 6 (x=0.4, y=0): moves backwards")) << r.violations[0].message;
  VehicleLimits allowed = strict(1.0);
  allowed.reverseAllowed = true;
  EXPECT_TRUE(checkPath(path, true, allowed).feasible()) << checkPath(path, true, allowed).summary();

  // Without theta the cusp at pose 5 makes the rest a reverse segment.
  const FeasibilityReport noTheta = checkPath(path, false, strict(1.0));
  EXPECT_EQ(indicesOf(noTheta, Type::Reverse), range(6, 8));
  EXPECT_EQ(noTheta.violations.size(), 3u) << noTheta.summary();
  EXPECT_TRUE(checkPath(path, false, allowed).feasible()) << checkPath(path, false, allowed).summary();
}

TEST(FeasibilityTest, NonFinitePosesAreInvalid) {
  auto path = straightLine(8);
  path[3].x = std::numeric_limits<double>::quiet_NaN();
  const FeasibilityReport r = checkPath(path, true, strict(1.0));
  ASSERT_EQ(r.violations.size(), 1u) << r.summary();
  EXPECT_EQ(r.violations[0].type, Type::InvalidPose);
  EXPECT_EQ(r.violations[0].poseIndex, 3u);
  EXPECT_TRUE(contains(r.violations[0].message, "path pose 3 (x=nan")) << r.violations[0].message;
  EXPECT_EQ(indicesOf(checkPath(path, false, strict(1.0)), Type::InvalidPose), std::vector<std::size_t>{3});

  auto badTheta = straightLine(8);
  badTheta[5].theta = std::numeric_limits<double>::infinity();
  EXPECT_EQ(indicesOf(checkPath(badTheta, true, strict(1.0)), Type::InvalidPose), std::vector<std::size_t>{5});
  EXPECT_TRUE(checkPath(badTheta, false, strict(1.0)).feasible());  // theta is not used
}

TEST(FeasibilityTest, HeadingJumpInAStraightPathIsADiscontinuity) {
  // Straight along x, but pose 5's yaw jumps to 0.8 and back.
  auto path = straightLine(10, 0.1, 0.0);
  path[5].theta = 0.8;
  const FeasibilityReport any = checkPath(path, true, VehicleLimits{});
  EXPECT_EQ(indicesOf(any, Type::HeadingDiscontinuity), (std::vector<std::size_t>{5, 6}));
  EXPECT_EQ(any.violations.size(), 2u) << any.summary();
  EXPECT_NEAR(any.violations[0].value, 0.4, 1e-12);  // travel direction vs mid yaw
  EXPECT_NEAR(any.violations[0].limit, 0.2, 1e-12);
  // With a turning radius limit the jump is also far too tight a curve.
  const FeasibilityReport car = checkPath(path, true, strict(1.0));
  EXPECT_EQ(indicesOf(car, Type::HeadingDiscontinuity), (std::vector<std::size_t>{5, 6}));
  EXPECT_EQ(indicesOf(car, Type::Curvature), (std::vector<std::size_t>{5, 6}));
  EXPECT_EQ(car.violations.size(), 4u) << car.summary();
}

TEST(FeasibilityTest, YawJumpBeyondTheCurvatureLimitIsADiscontinuity) {
  // The yaw steps by 0.35 rad over a 0.1 m segment: within the heading tolerance of the travel
  // direction at mid yaw (0.175), but more than 0.1 m at radius 1 can turn plus the tolerance.
  auto path = straightLine(6, 0.1, 0.0);
  path[3].theta = path[4].theta = path[5].theta = 0.35;
  for (std::size_t i = 4; i < 6; ++i) {
    path[i].x = path[3].x + 0.1 * (i - 3.0) * std::cos(0.35);
    path[i].y = 0.1 * (i - 3.0) * std::sin(0.35);
  }
  const FeasibilityReport r = checkPath(path, true, strict(1.0));
  ASSERT_EQ(indicesOf(r, Type::HeadingDiscontinuity), std::vector<std::size_t>{3}) << r.summary();
  EXPECT_EQ(indicesOf(r, Type::Curvature), std::vector<std::size_t>{3});
  const FeasibilityViolation& jump = r.violations[0];
  EXPECT_NEAR(jump.value, 0.35, 1e-12);
  EXPECT_NEAR(jump.limit, 0.1 * 1.0 * 1.05 + 0.2, 1e-12);
  EXPECT_TRUE(checkPath(path, true, VehicleLimits{}).feasible());  // no radius limit: a sharp but legal turn
}

TEST(FeasibilityTest, ZigZagWithoutTheta) {
  // 90 degree corners: the estimated heading at every corner is along x, the segments at +-45 deg.
  const std::vector<Pose2> path = {{0, 0, 0}, {1, 1, 0}, {2, 0, 0}, {3, 1, 0}, {4, 0, 0}};
  const FeasibilityReport any = checkPath(path, false, VehicleLimits{});
  EXPECT_EQ(indicesOf(any, Type::HeadingDiscontinuity), range(1, 4));
  EXPECT_EQ(any.violations.size(), 4u) << any.summary();
  EXPECT_NEAR(any.violations[0].value, kPi / 8, 1e-12);  // first segment: a quarter of the 90 deg change
  EXPECT_NEAR(any.violations[1].value, kPi / 4, 1e-12);
  const FeasibilityReport car = checkPath(path, false, strict(2.0));
  EXPECT_EQ(indicesOf(car, Type::Curvature), range(1, 3));
  for (const auto& v : car.violations)
    if (v.type == Type::Curvature) {  // circumradius of each corner: 1
      EXPECT_NEAR(v.value, 1.0, 1e-12);
    }
  EXPECT_EQ(checkPath(path, false, strict(0.9)).violations.size(), 4u);  // curvature 1 is fine at 0.9
}

TEST(FeasibilityTest, TurnInPlaceAndSideways) {
  const std::vector<Pose2> spin = {{0, 0, 0}, {0, 0, 0.5}, {0, 0, 1.0}, {0.1 * std::cos(1.0), 0.1 * std::sin(1.0), 1.0}};
  const FeasibilityReport r = checkPath(spin, true, strict());
  EXPECT_EQ(indicesOf(r, Type::TurnInPlace), range(1, 2));
  EXPECT_EQ(r.violations.size(), 2u) << r.summary();
  EXPECT_NEAR(r.violations[0].value, 0.5, 1e-12);
  VehicleLimits diff = strict();
  diff.turnInPlaceAllowed = true;
  EXPECT_TRUE(checkPath(spin, true, diff).feasible());

  std::vector<Pose2> crab;
  for (int i = 0; i < 4; ++i) crab.push_back({0.0, 0.1 * i, 0.0});  // moves along y facing x
  const FeasibilityReport s = checkPath(crab, true, strict());
  EXPECT_EQ(indicesOf(s, Type::Sideways), range(1, 3));
  EXPECT_EQ(s.violations.size(), 3u) << s.summary();
  VehicleLimits omni = strict();
  omni.sidewaysAllowed = true;
  EXPECT_TRUE(checkPath(crab, true, omni).feasible());
}

TEST(FeasibilityTest, PrimitiveSetViolationsNameThePrimitive) {
  MotionPrimitive spin;
  spin.id = 4;
  spin.startHeading = 1;
  spin.endHeading = 2;
  spin.poses = {{0, 0, kPi / 2}, {0, 0, kPi / 2 + 0.3}, {0, 0, kPi}};
  computeDerivedFields(spin);
  MotionPrimitive back;
  back.id = 0;
  back.startHeading = 0;
  back.dx = -2;
  back.poses = {{0, 0, 0}, {-0.05, 0, 0}, {-0.1, 0, 0}};
  computeDerivedFields(back);
  std::vector<MotionPrimitive> prims = {back, spin};
  for (int h : {2, 3}) {
    MotionPrimitive s;
    s.startHeading = h;
    s.endHeading = h;
    s.poses = {{0, 0, h * kPi / 2}, {0.1 * std::cos(h * kPi / 2), 0.1 * std::sin(h * kPi / 2), h * kPi / 2}};
    prims.push_back(s);
  }
  const MotionPrimitiveSet set(0.05, HeadingSet::uniform(4), prims);
  const FeasibilityReport r = checkPrimitiveSet(set, strict());
  ASSERT_EQ(r.violations.size(), 2u) << r.summary();
  const FeasibilityViolation& rev = r.violations[0];
  EXPECT_EQ(rev.type, Type::Reverse);
  EXPECT_EQ(rev.primitiveId, 0);
  EXPECT_EQ(rev.startHeading, 0);
  EXPECT_TRUE(contains(rev.message, "primitive 0 (start heading 0, end heading 0, reverse), pose ")) << rev.message;
  EXPECT_TRUE(contains(rev.message, "[on 2 of 2 segments]")) << rev.message;
  const FeasibilityViolation& tip = r.violations[1];
  EXPECT_EQ(tip.type, Type::TurnInPlace);
  EXPECT_EQ(tip.primitiveId, 4);
  EXPECT_EQ(tip.startHeading, 1);
  EXPECT_EQ(tip.poseIndex, 2u);  // the worst of the two steps: 1.27 rad
  EXPECT_NEAR(tip.value, kPi / 2 - 0.3, 1e-12);
  const std::string summary = r.summary();
  EXPECT_TRUE(contains(summary, "2 violations (reverse 1, turn_in_place 1)")) << summary;
  EXPECT_TRUE(contains(summary, "\n  primitive 4 (start heading 1")) << summary;
}

TEST(FeasibilityTest, TypeNames) {
  EXPECT_STREQ(toString(Type::Curvature), "curvature");
  EXPECT_STREQ(toString(Type::Reverse), "reverse");
  EXPECT_STREQ(toString(Type::TurnInPlace), "turn_in_place");
  EXPECT_STREQ(toString(Type::Sideways), "sideways");
  EXPECT_STREQ(toString(Type::HeadingDiscontinuity), "heading_discontinuity");
  EXPECT_STREQ(toString(Type::InvalidPose), "invalid_pose");
}

TEST(FeasibilityTest, SummaryListsAtMostTenMessages) {
  const FeasibilityReport r = checkPath(circle(1.0, 64), true, strict(1.5));
  const std::string s = r.summary();
  EXPECT_TRUE(contains(s, "63 violations (curvature 63)")) << s;
  EXPECT_TRUE(contains(s, "... and 53 more")) << s;
}

}  // namespace
}  // namespace latnav::primitives
