#include "latnav/sim/Demonstrator.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>

namespace latnav::sim {
namespace {

constexpr double kRes = 0.1;

World blank(double w_m, double h_m, Terrain fill = Terrain::Grass) {
  World w;
  w.terrain = core::Grid<std::uint8_t>(
      core::GridGeometry{static_cast<int>(std::lround(w_m / kRes)), static_cast<int>(std::lround(h_m / kRes)), kRes, {0.0, 0.0}},
      static_cast<std::uint8_t>(fill));
  return w;
}

void paint(World& w, Box b, Terrain t) {
  for (int y = 0; y < w.terrain.height(); ++y)
    for (int x = 0; x < w.terrain.width(); ++x)
      if (b.contains(w.geometry().cellCenter(x, y))) w.terrain(x, y) = static_cast<std::uint8_t>(t);
}

//! 60 m x 20 m: an 8 m wide paved road along y in [6, 14], grass on both sides.
World roadWorld() {
  World w = blank(60.0, 20.0);
  paint(w, {0.0, 6.0, 60.0, 14.0}, Terrain::Paved);
  return w;
}

double meanEdgeOffset(const std::vector<core::Pose2>& poses, double x0, double x1, std::size_t* count = nullptr) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& p : poses)
    if (p.x >= x0 && p.x <= x1) {
      sum += std::min(p.y - 6.0, 14.0 - p.y);
      ++n;
    }
  if (count) *count = n;
  return n ? sum / static_cast<double>(n) : std::nan("");
}

TEST(DemonstratorTest, BehaviourNames) {
  for (auto b : {DemoBehaviour::EdgeOfRoad, DemoBehaviour::Covert, DemoBehaviour::ZoneAvoidance, DemoBehaviour::KeepRight})
    EXPECT_EQ(parseDemoBehaviour(toString(b)).value(), b);
  EXPECT_EQ(parseDemoBehaviour("keep_right").value(), DemoBehaviour::KeepRight);
  EXPECT_EQ(parseDemoBehaviour("zod").value(), DemoBehaviour::ZoneAvoidance);
  auto bad = parseDemoBehaviour("sneaky");
  ASSERT_FALSE(bad.hasValue());
  EXPECT_NE(bad.error().message.find("'sneaky'"), std::string::npos);
}

TEST(DemonstratorTest, SameSeedSameTrajectoryDifferentSeedsDiffer) {
  const World w = roadWorld();
  const DemonstratorParams p;
  const DriveResult a = demonstrate(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {57.0, 10.0}, p, 5).value();
  const DriveResult b = demonstrate(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {57.0, 10.0}, p, 5).value();
  const DriveResult c = demonstrate(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {57.0, 10.0}, p, 6).value();
  ASSERT_EQ(a.trajectory.poses.size(), b.trajectory.poses.size());
  for (std::size_t i = 0; i < a.trajectory.poses.size(); ++i) {
    ASSERT_EQ(a.trajectory.poses[i].x, b.trajectory.poses[i].x) << i;
    ASSERT_EQ(a.trajectory.poses[i].y, b.trajectory.poses[i].y) << i;
    ASSERT_EQ(a.trajectory.poses[i].theta, b.trajectory.poses[i].theta) << i;
  }
  bool differ = a.trajectory.poses.size() != c.trajectory.poses.size();
  for (std::size_t i = 0; !differ && i < a.trajectory.poses.size(); ++i)
    differ = a.trajectory.poses[i].y != c.trajectory.poses[i].y;
  EXPECT_TRUE(differ);
}

TEST(DemonstratorTest, EdgeOfRoadKeepsThePreferredOffsetFromTheRoadEdge) {
  const World w = roadWorld();
  for (double offset : {1.0, 2.0}) {
    DemonstratorParams p;
    p.edgeOffset_m = offset;
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const DriveResult r = demonstrate(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {57.0, 10.0}, p, seed).value();
      ASSERT_TRUE(r.reachedGoal) << r.status;
      EXPECT_EQ(r.collisionSamples, 0u);
      std::size_t n = 0;
      const double mean = meanEdgeOffset(r.trajectory.poses, 15.0, 45.0, &n);
      EXPECT_GT(n, 100u);
      EXPECT_NEAR(mean, offset, 0.3) << "seed " << seed;
      std::cout << "[ edge_of_road ] offset " << offset << " m, seed " << seed << ": mean lateral offset " << mean
                << " m over " << n << " samples\n";
    }
  }
}

TEST(DemonstratorTest, KeepRightDrivesOnTheRightHalfInBothDirections) {
  // The 8 m road along y in [6, 14]: driving east the right half is y < 10, driving west y > 10,
  // and the preferred line is 1 m from that half's edge (y = 7 east, y = 13 west).
  const World w = roadWorld();
  const DemonstratorParams p;
  for (bool east : {true, false}) {
    const core::Point2 a{east ? 3.0 : 57.0, 10.0}, b{east ? 57.0 : 3.0, 10.0};
    const DriveResult r = demonstrate(w, DemoBehaviour::KeepRight, a, b, p, 4).value();
    ASSERT_TRUE(r.reachedGoal) << r.status;
    std::size_t n = 0, right = 0;
    double sumY = 0.0;
    for (const auto& q : r.trajectory.poses)
      if (q.x >= 15.0 && q.x <= 45.0) {
        ++n;
        sumY += q.y;
        right += east ? q.y < 10.0 : q.y > 10.0;
      }
    ASSERT_GT(n, 100u);
    EXPECT_EQ(right, n) << (east ? "east" : "west");
    EXPECT_NEAR(sumY / static_cast<double>(n), east ? 7.0 : 13.0, 0.3) << (east ? "east" : "west");
    // The edge-of-road demonstrator keeps to one edge whichever way it drives.
    const DriveResult e = demonstrate(w, DemoBehaviour::EdgeOfRoad, a, b, p, 4).value();
    ASSERT_TRUE(e.reachedGoal);
  }
  // The side rule itself.
  const auto dir = demonstratorDirections(w, DemoBehaviour::KeepRight, p).value();
  ASSERT_TRUE(dir.has_value());
  EXPECT_EQ(dir->rightSide({30.0, 7.0}, 0.0), std::optional<bool>(true));
  EXPECT_EQ(dir->rightSide({30.0, 7.0}, M_PI), std::optional<bool>(false));
  EXPECT_EQ(dir->rightSide({30.0, 13.0}, M_PI), std::optional<bool>(true));
  EXPECT_EQ(dir->rightSide({30.0, 3.0}, 0.0), std::nullopt);  // grass
  EXPECT_FALSE(demonstratorDirections(w, DemoBehaviour::EdgeOfRoad, p).value().has_value());
  DemonstratorParams bad;
  bad.wrongSideCost = 0.5;
  auto err = demonstratorDirections(w, DemoBehaviour::KeepRight, bad);
  ASSERT_FALSE(err.hasValue());
  EXPECT_NE(err.error().message.find("wrongSideCost: expected a cost >= 1, got 0.5"), std::string::npos) << err.error().message;
}

double distanceToBox(core::Point2 p, const Box& b) {
  const double dx = std::max({b.minX - p.x, 0.0, p.x - b.maxX});
  const double dy = std::max({b.minY - p.y, 0.0, p.y - b.maxY});
  return std::hypot(dx, dy);
}

TEST(DemonstratorTest, CovertStaysCloserToBuildingsThanTheShortestPath) {
  // 60 m x 40 m of grass: a row of five buildings along the top, open ground below.
  World w = blank(60.0, 40.0);
  std::vector<Box> buildings;
  for (int k = 0; k < 5; ++k) buildings.push_back({5.0 + 11.0 * k, 30.0, 13.0 + 11.0 * k, 36.0});
  for (const auto& b : buildings) paint(w, b, Terrain::Building);
  auto meanDistance = [&](const std::vector<core::Pose2>& poses) {
    double sum = 0.0;
    for (const auto& q : poses) {
      double d = 1e9;
      for (const auto& b : buildings) d = std::min(d, distanceToBox({q.x, q.y}, b));
      sum += d;
    }
    return sum / static_cast<double>(poses.size());
  };
  const DemonstratorParams p;
  const core::Point2 from{4.0, 8.0}, to{56.0, 8.0};
  const DriveResult covert = demonstrate(w, DemoBehaviour::Covert, from, to, p, 4).value();
  ASSERT_TRUE(covert.reachedGoal) << covert.status;
  EXPECT_EQ(covert.collisionSamples, 0u);

  core::CostGrid uniform = demonstratorCost(w, DemoBehaviour::Covert, p).value();
  for (auto& c : uniform.values())
    if (std::isfinite(c)) c = 1.0f;
  const auto shortestPath = planOnCost(uniform, from, to, p, &w).value();
  const DriveResult shortest = drive(w, shortestPath, p.drive, 4).value();
  ASSERT_TRUE(shortest.reachedGoal) << shortest.status;
  const double dc = meanDistance(covert.trajectory.poses), ds = meanDistance(shortest.trajectory.poses);
  std::cout << "[ covert ] mean distance to the nearest building: covert " << dc << " m, shortest " << ds << " m\n";
  EXPECT_LT(dc, ds - 10.0);
  EXPECT_GT(covert.length_m, shortest.length_m);
}

TEST(DemonstratorTest, ZoneAvoidanceNeverEntersAZoneWhileEdgeOfRoadDoes) {
  World w = roadWorld();
  w.zones.push_back({{20.0, 7.0}, 2.0});   // on the lower lane
  w.zones.push_back({{40.0, 13.0}, 2.0});  // on the upper lane
  const DemonstratorParams p;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const DriveResult edge = demonstrate(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {57.0, 10.0}, p, seed).value();
    const DriveResult zod = demonstrate(w, DemoBehaviour::ZoneAvoidance, {3.0, 10.0}, {57.0, 10.0}, p, seed).value();
    ASSERT_TRUE(zod.reachedGoal) << zod.status;
    EXPECT_GT(edge.zoneSamples, 0u) << "seed " << seed;
    EXPECT_EQ(zod.zoneSamples, 0u) << "seed " << seed;
    double minClearance = 1e9;
    for (const auto& q : zod.trajectory.poses) minClearance = std::min(minClearance, w.zoneClearance({q.x, q.y}));
    EXPECT_GT(minClearance, 0.5);
    std::cout << "[ zod ] seed " << seed << ": edge_of_road zone samples " << edge.zoneSamples
              << ", zod zone samples " << zod.zoneSamples << ", zod min clearance " << minClearance << " m\n";
  }
  // Inside a zone (or its margin) is no place to start.
  auto inZone = demonstratorPlan(w, DemoBehaviour::ZoneAvoidance, {20.0, 7.5}, {57.0, 10.0}, p);
  ASSERT_FALSE(inZone.hasValue());
  EXPECT_NE(inZone.error().message.find("zone of danger"), std::string::npos) << inZone.error().message;
}

TEST(DemonstratorTest, BadEndpointsAndUnreachableGoalsAreClearErrors) {
  World w = roadWorld();
  paint(w, {30.0, 16.0, 34.0, 19.0}, Terrain::Building);
  const DemonstratorParams p;
  auto off = demonstratorPlan(w, DemoBehaviour::EdgeOfRoad, {-1.0, 10.0}, {57.0, 10.0}, p);
  ASSERT_FALSE(off.hasValue());
  EXPECT_NE(off.error().message.find("from (-1, 10) lies off the map"), std::string::npos) << off.error().message;
  auto offTo = demonstratorPlan(w, DemoBehaviour::Covert, {3.0, 10.0}, {57.0, 25.0}, p);
  ASSERT_FALSE(offTo.hasValue());
  EXPECT_NE(offTo.error().message.find("to (57, 25) lies off the map"), std::string::npos) << offTo.error().message;
  auto onBuilding = demonstratorPlan(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {32.0, 17.5}, p);
  ASSERT_FALSE(onBuilding.hasValue());
  EXPECT_NE(onBuilding.error().message.find("to (32, 17.5) lies on building"), std::string::npos)
      << onBuilding.error().message;
  auto nearBuilding = demonstratorPlan(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {32.0, 15.8}, p);
  ASSERT_FALSE(nearBuilding.hasValue());
  EXPECT_NE(nearBuilding.error().message.find("vehicleHalfWidth_m"), std::string::npos) << nearBuilding.error().message;

  // A wall of trees across the whole map: the far side cannot be reached.
  paint(w, {28.0, 0.0, 29.0, 20.0}, Terrain::Tree);
  auto unreachable = demonstratorPlan(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {57.0, 10.0}, p);
  ASSERT_FALSE(unreachable.hasValue());
  EXPECT_NE(unreachable.error().message.find("unreachable"), std::string::npos) << unreachable.error().message;
  EXPECT_NE(unreachable.error().message.find("(57, 10)"), std::string::npos);

  DemonstratorParams coarse;
  coarse.planResolution_m = 0.25;
  auto badRes = demonstratorCost(w, DemoBehaviour::Covert, coarse);
  ASSERT_FALSE(badRes.hasValue());
  EXPECT_NE(badRes.error().message.find("planResolution_m"), std::string::npos) << badRes.error().message;
}

TEST(DemonstratorTest, CoarserPlanningResolutionStillKeepsTheOffset) {
  const World w = roadWorld();
  DemonstratorParams p;
  p.planResolution_m = 0.2;
  const core::CostGrid c = demonstratorCost(w, DemoBehaviour::EdgeOfRoad, p).value();
  EXPECT_EQ(c.width(), 300);
  EXPECT_DOUBLE_EQ(c.resolution(), 0.2);
  const DriveResult r = demonstrate(w, DemoBehaviour::EdgeOfRoad, {3.0, 10.0}, {57.0, 10.0}, p, 1).value();
  ASSERT_TRUE(r.reachedGoal) << r.status;
  EXPECT_NEAR(meanEdgeOffset(r.trajectory.poses, 15.0, 45.0), 1.0, 0.3);
}

TEST(DemonstratorTest, TheCommittedParameterFileHoldsTheDefaults) {
  const DemonstratorParams p = readDemonstratorParams(std::string(LATNAV_SOURCE_DIR) + "/sim/demonstrator.yaml").value();
  const DemonstratorParams d;
  EXPECT_EQ(p.planResolution_m, d.planResolution_m);
  EXPECT_EQ(p.vehicleHalfWidth_m, d.vehicleHalfWidth_m);
  EXPECT_EQ(p.edgeOffset_m, d.edgeOffset_m);
  EXPECT_EQ(p.edgeWeight, d.edgeWeight);
  EXPECT_EQ(p.edgeCostCap, d.edgeCostCap);
  EXPECT_EQ(p.grassCost, d.grassCost);
  EXPECT_EQ(p.coverDistance_m, d.coverDistance_m);
  EXPECT_EQ(p.coverWeight, d.coverWeight);
  EXPECT_EQ(p.coverExponent, d.coverExponent);
  EXPECT_EQ(p.coverCostCap, d.coverCostCap);
  EXPECT_EQ(p.zoneMargin_m, d.zoneMargin_m);
  EXPECT_EQ(p.zoneDecay_m, d.zoneDecay_m);
  EXPECT_EQ(p.zoneCost, d.zoneCost);
  EXPECT_EQ(p.wrongSideCost, d.wrongSideCost);
  EXPECT_EQ(p.pathSpacing_m, d.pathSpacing_m);
  EXPECT_EQ(p.smoothingIterations, d.smoothingIterations);
  EXPECT_EQ(p.smoothingWeight, d.smoothingWeight);
  EXPECT_EQ(p.drive.dt_s, d.drive.dt_s);
  EXPECT_EQ(p.drive.logRate_hz, d.drive.logRate_hz);
  EXPECT_EQ(p.drive.steeringNoise_radps, d.drive.steeringNoise_radps);
  EXPECT_EQ(p.drive.speedNoise_mps, d.drive.speedNoise_mps);
  EXPECT_EQ(p.drive.noiseCorrelation_s, d.drive.noiseCorrelation_s);
  EXPECT_EQ(p.drive.timeLimit_s, d.drive.timeLimit_s);
  const auto &t = p.drive.tracker, &u = d.drive.tracker;
  EXPECT_EQ(t.lookahead_m, u.lookahead_m);
  EXPECT_EQ(t.lookaheadGain_s, u.lookaheadGain_s);
  EXPECT_EQ(t.maxLookahead_m, u.maxLookahead_m);
  EXPECT_EQ(t.maxSpeed_mps, u.maxSpeed_mps);
  EXPECT_EQ(t.minSpeed_mps, u.minSpeed_mps);
  EXPECT_EQ(t.maxAccel_mps2, u.maxAccel_mps2);
  EXPECT_EQ(t.maxDecel_mps2, u.maxDecel_mps2);
  EXPECT_EQ(t.maxYawRate_radps, u.maxYawRate_radps);
  EXPECT_EQ(t.maxLateralAccel_mps2, u.maxLateralAccel_mps2);
  EXPECT_EQ(t.goalTolerance_m, u.goalTolerance_m);
  EXPECT_EQ(t.stopSpeed_mps, u.stopSpeed_mps);
  EXPECT_EQ(t.searchWindow_m, u.searchWindow_m);
  EXPECT_EQ(t.rotateInPlace_rad, u.rotateInPlace_rad);
  EXPECT_EQ(t.curvatureWindow_m, u.curvatureWindow_m);
}

TEST(DemonstratorTest, MalformedParameterFilesNameFileLineAndKey) {
  const std::string head = "format: latnav_demonstrator\nformat_version: 1\n";
  auto unknown = parseDemonstratorParams(head + "edge_of_road:\n  offset_m: 1.0\n  ofset_m: 2.0\n", "demo.yaml");
  ASSERT_FALSE(unknown.hasValue());
  EXPECT_NE(unknown.error().message.find("demo.yaml:5: edge_of_road.ofset_m: unknown key 'ofset_m'"), std::string::npos)
      << unknown.error().message;
  auto unknownTop = parseDemonstratorParams(head + "speed: 3\n", "demo.yaml");
  ASSERT_FALSE(unknownTop.hasValue());
  EXPECT_NE(unknownTop.error().message.find("demo.yaml:3: speed: unknown key"), std::string::npos)
      << unknownTop.error().message;
  auto badValue = parseDemonstratorParams(head + "drive:\n  tracker:\n    max_speed_mps: -2\n", "demo.yaml");
  ASSERT_FALSE(badValue.hasValue());
  EXPECT_NE(badValue.error().message.find("demo.yaml:5: drive.tracker.max_speed_mps: expected a speed > 0"),
            std::string::npos)
      << badValue.error().message;
  auto notNumber = parseDemonstratorParams(head + "covert:\n  weight: heavy\n", "demo.yaml");
  ASSERT_FALSE(notNumber.hasValue());
  EXPECT_NE(notNumber.error().message.find("covert.weight"), std::string::npos) << notNumber.error().message;
  EXPECT_NE(notNumber.error().message.find("'heavy'"), std::string::npos);
  auto noFormat = parseDemonstratorParams("edge_of_road: {offset_m: 1}\n", "demo.yaml");
  ASSERT_FALSE(noFormat.hasValue());
  EXPECT_NE(noFormat.error().message.find("format"), std::string::npos) << noFormat.error().message;
  auto syntax = parseDemonstratorParams(head + "covert: [1, 2\n", "demo.yaml");
  ASSERT_FALSE(syntax.hasValue());
  EXPECT_NE(syntax.error().message.find("malformed YAML"), std::string::npos) << syntax.error().message;
  auto missing = readDemonstratorParams("/nonexistent/demonstrator.yaml");
  ASSERT_FALSE(missing.hasValue());
  EXPECT_NE(missing.error().message.find("/nonexistent/demonstrator.yaml"), std::string::npos);
  auto cross = parseDemonstratorParams(head + "drive:\n  tracker:\n    lookahead_m: 3\n", "demo.yaml");
  ASSERT_FALSE(cross.hasValue());  // above max_lookahead_m
  EXPECT_NE(cross.error().message.find("maxLookahead_m"), std::string::npos) << cross.error().message;
}

//! A 200 m x 200 m world at 0.1 m (4M cells): a grid of roads, buildings in the blocks.
TEST(DemonstratorTest, PlansA200MetreWorld) {
  World w = blank(200.0, 200.0);
  auto& t = w.terrain;
  for (int y = 0; y < t.height(); ++y)
    for (int x = 0; x < t.width(); ++x) {
      const double cx = (x + 0.5) * kRes, cy = (y + 0.5) * kRes;
      const double mx = std::fmod(cx, 50.0), my = std::fmod(cy, 50.0);
      Terrain c = Terrain::Grass;
      if (mx < 6.0 || my < 6.0) c = Terrain::Gravel;
      else if (mx > 15.0 && mx < 30.0 && my > 15.0 && my < 30.0) c = Terrain::Building;
      t(x, y) = static_cast<std::uint8_t>(c);
    }
  const DemonstratorParams p;
  for (auto b : {DemoBehaviour::EdgeOfRoad, DemoBehaviour::Covert}) {
    auto path = demonstratorPlan(w, b, {3.0, 3.0}, {197.0, 153.0}, p);
    ASSERT_TRUE(path.hasValue()) << path.error().message;
    // It ends at the goal, every pose is drivable, and it is no shorter than the straight line.
    EXPECT_LT(std::hypot(path->back().x - 197.0, path->back().y - 153.0), 0.3) << toString(b);
    double length = 0.0;
    for (std::size_t i = 0; i < path->size(); ++i) {
      ASSERT_TRUE(isDrivable(*w.terrainAt({(*path)[i].x, (*path)[i].y}))) << toString(b) << " pose " << i;
      if (i > 0) length += std::hypot((*path)[i].x - (*path)[i - 1].x, (*path)[i].y - (*path)[i - 1].y);
    }
    EXPECT_GE(length, std::hypot(194.0, 150.0) - 1e-6);
  }
}

}  // namespace
}  // namespace latnav::sim
