// Map building: a simulated room with a pillar (walls occupied, inside free), the real CARMEN
// logs (good-map numbers), the ROS map and PNG written, errors, and `latnav map build`.
#include "latnav/perception/MapBuild.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <random>
#include <string>

#include "latnav/io/RosMap.hpp"
#include "WallCloud.hpp"

namespace latnav::perception {
namespace {

namespace fs = std::filesystem;

std::string data() {
  const char* d = std::getenv("LATNAV_DATA");
  return d ? d : "";
}
fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "latnav_mapbuild_test";
  fs::create_directories(dir);
  return dir / name;
}

struct Box {
  double x0, y0, x1, y1;
};

// Distance along (c, s) from (x, y) to where the ray enters the box (outside) or leaves it
// (inside); inf when it misses.
double rayBox(double x, double y, double c, double s, const Box& b, bool fromInside) {
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  const double o[2] = {x, y}, d[2] = {c, s}, lo[2] = {b.x0, b.y0}, hi[2] = {b.x1, b.y1};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], e = (hi[k] - o[k]) / d[k];
    if (a > e) std::swap(a, e);
    t0 = std::max(t0, a);
    t1 = std::min(t1, e);
  }
  if (t1 < t0) return std::numeric_limits<double>::infinity();
  const double t = fromInside ? t1 : t0;
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

// A 10 m x 8 m room (walls off the cell borders) with a 1 m pillar, seen from 60 poses on an
// ellipse around the pillar by a 360-degree, 360-beam scanner.
const Box kRoom{0.02, 0.02, 10.02, 8.02};
const Box kPillar{4.52, 3.52, 5.52, 4.52};

using latnav::testing::wallCloud;

io::ScanLogData simulatedRoom() {
  io::ScanLogData log;
  log.source = "room";
  for (int k = 0; k < 60; ++k) {
    const double phi = core::kTwoPi * k / 60.0;
    io::LaserScan s;
    s.time_s = 0.1 * k;
    s.sensorPose = {5.02 + 3.0 * std::cos(phi), 4.02 + 2.0 * std::sin(phi), phi + 0.3};
    s.angleMin_rad = -core::kPi;
    s.angleIncrement_rad = core::kTwoPi / 360.0;
    s.rangeMax_m = 20.0;
    for (int i = 0; i < 360; ++i) {
      const double a = s.beamAngle(static_cast<std::size_t>(i));
      const double c = std::cos(a), sn = std::sin(a);
      const double r = std::min(rayBox(s.sensorPose.x, s.sensorPose.y, c, sn, kRoom, true),
                                rayBox(s.sensorPose.x, s.sensorPose.y, c, sn, kPillar, false));
      s.ranges_m.push_back(static_cast<float>(r));
    }
    log.scans.push_back(std::move(s));
  }
  return log;
}

// Distance [m] from a point to the nearest wall or pillar side.
double distanceToStructure(core::Point2 p) {
  const double room = std::min({p.x - kRoom.x0, kRoom.x1 - p.x, p.y - kRoom.y0, kRoom.y1 - p.y});
  const double dx = std::max({kPillar.x0 - p.x, 0.0, p.x - kPillar.x1});
  const double dy = std::max({kPillar.y0 - p.y, 0.0, p.y - kPillar.y1});
  double pillar = std::hypot(dx, dy);
  if (dx == 0 && dy == 0) pillar = 0;  // inside
  return std::min(std::fabs(room), pillar);
}

TEST(MapBuild, SimulatedRoomHasOccupiedWallsAndFreeInside) {
  const io::ScanLogData log = simulatedRoom();
  MapBuildParams p;
  p.resolution_m = 0.05;
  auto geometry = mapBounds(log, p);
  ASSERT_TRUE(geometry) << geometry.error().message;
  EXPECT_NEAR(geometry->origin.x, -1.0, 1e-9);  // 0.02 - 1 m padding, floored to the 0.05 grid
  EXPECT_NEAR(geometry->origin.y, -1.0, 1e-9);
  EXPECT_EQ(geometry->width, 241);              // up to 10.02 + 1 m
  EXPECT_EQ(geometry->height, 201);
  auto layer = buildMap(log, p);
  ASSERT_TRUE(layer) << layer.error().message;
  const auto& g = (*layer)->geometry();
  EXPECT_EQ(g, *geometry);
  EXPECT_EQ((*layer)->counters().beams, 60u * 360u);
  const auto occupancy = (*layer)->occupancy();
  std::size_t occupied = 0, occupiedNearStructure = 0, inside = 0, insideFree = 0, wallCells = 0, wallOccupied = 0;
  const core::Grid<float> tri = trinaryOccupancy(**layer, p.freeLogOdds);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const core::Point2 c = g.cellCenter(x, y);
      const double d = distanceToStructure(c);
      const bool inRoom = c.x > kRoom.x0 && c.x < kRoom.x1 && c.y > kRoom.y0 && c.y < kRoom.y1;
      const bool inPillar = c.x > kPillar.x0 && c.x < kPillar.x1 && c.y > kPillar.y0 && c.y < kPillar.y1;
      if (occupancy(x, y)) {
        ++occupied;
        occupiedNearStructure += d <= 0.5 * g.resolution_m * std::sqrt(2.0) + 1e-9 ? 1 : 0;
      }
      if (inRoom && !inPillar && d > 2 * g.resolution_m) {
        ++inside;
        insideFree += tri(x, y) == 0.0f ? 1 : 0;
      }
      // The cell each wall line runs through (the walls lie 0.02 m into their cells).
      if (d < 0.5 * g.resolution_m && (std::fabs(c.x - kRoom.x0) < 0.025 || std::fabs(c.x - kRoom.x1) < 0.025 ||
                                       std::fabs(c.y - kRoom.y0) < 0.025 || std::fabs(c.y - kRoom.y1) < 0.025)) {
        ++wallCells;
        wallOccupied += occupancy(x, y);
      }
    }
  EXPECT_GT(occupied, 700u) << "the room's perimeter is 720 cells, the pillar's 80";
  EXPECT_EQ(occupiedNearStructure, occupied) << "every occupied cell touches a wall or the pillar";
  EXPECT_GT(static_cast<double>(insideFree), 0.98 * static_cast<double>(inside)) << insideFree << " of " << inside;
  EXPECT_GT(static_cast<double>(wallOccupied), 0.9 * static_cast<double>(wallCells)) << wallOccupied << " of " << wallCells;
  const MapStats stats = computeMapStats(**layer, p.freeLogOdds);
  EXPECT_EQ(stats.occupied, occupied);
  EXPECT_LT(stats.contradictedFraction(), 0.05);
  EXPECT_GT(stats.largestFreeComponentFraction(), 0.99);
  // Beyond the walls nothing was seen.
  EXPECT_EQ((*layer)->hits(0, 0) + (*layer)->passes(0, 0), 0u);
  EXPECT_TRUE(std::isnan((*layer)->costs()(0, 0)));
}

TEST(MapBuild, WritesRosMapAndPng) {
  const io::ScanLogData log = simulatedRoom();
  MapBuildParams p;
  p.resolution_m = 0.1;
  auto layer = buildMap(log, p);
  ASSERT_TRUE(layer) << layer.error().message;
  const std::string yaml = tmp("room.yaml").string(), png = tmp("room.png").string();
  ASSERT_TRUE(writeMapYaml(**layer, yaml, p));
  ASSERT_TRUE(writeMapPng(**layer, png, p));
  auto back = io::readRosMap(yaml);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->occupancy.geometry().width, (*layer)->geometry().width);
  EXPECT_NEAR(back->occupancy.geometry().origin.x, (*layer)->geometry().origin.x, 1e-9);
  std::size_t o = 0, f = 0, u = 0;
  back->countTrinary(o, f, u);
  const MapStats stats = computeMapStats(**layer, p.freeLogOdds);
  EXPECT_EQ(o, stats.occupied);
  EXPECT_EQ(f, stats.free);
  EXPECT_EQ(u, stats.unknown);
  std::ifstream in(png, std::ios::binary);
  std::array<char, 8> sig{};
  in.read(sig.data(), sig.size());
  EXPECT_EQ(std::string(sig.data() + 1, 3), "PNG");
}

// Good-map numbers of the corrected Radish logs, measured with this code (margins in brackets):
//   log    res   contradicted  occupied fraction  largest free region
//   aces   0.05  0.375 [0.45]  0.032 [0.01, 0.1]  0.997 [0.97]
//   aces   0.10  0.474 [0.55]  0.072 [0.01, 0.12]  0.993
//   csail  0.05  0.509 [0.58]  0.020              0.986
//   csail  0.10  0.562 [0.63]  0.038              0.986
// "Contradicted": hit cells crossed by >= 10 beams and more often crossed than hit. It is not
// small even for perfect poses: a beam meeting a wall at a grazing angle crosses the wall's
// cells before the one it ends in (a simulated straight corridor with exact poses gives 0.39).
// So the test also checks that it measures pose quality: the same logs with seeded pose noise
// (0.1 m, 0.01 rad) score clearly worse (aces +0.09, csail +0.16 measured; asserted +0.04).
TEST(MapBuild, RealLogsGiveGoodMaps) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the CARMEN logs are not available";
  struct Case {
    const char* log;
    double resolution, maxContradicted;
  };
  for (const Case& c : {Case{"aces", 0.05, 0.45}, Case{"aces", 0.1, 0.55}, Case{"csail", 0.05, 0.58},
                        Case{"csail", 0.1, 0.63}}) {
    auto log = io::readCarmenLog(data() + "/lidar/" + c.log + "-corrected.log.gz");
    ASSERT_TRUE(log) << log.error().message;
    MapBuildParams p;
    p.resolution_m = c.resolution;
    auto layer = buildMap(*log, p);
    ASSERT_TRUE(layer) << layer.error().message;
    const MapStats s = computeMapStats(**layer, p.freeLogOdds);
    const std::string what = std::string(c.log) + " at " + std::to_string(c.resolution) + " m";
    std::cout << what << ": " << (*layer)->geometry().width << " x " << (*layer)->geometry().height << ", occupied "
              << s.occupied << ", free " << s.free << ", unknown " << s.unknown << ", contradicted "
              << s.contradictedFraction() << ", occupied fraction " << s.occupiedFraction() << ", largest free region "
              << s.largestFreeComponentFraction() << "\n";
    EXPECT_LT(s.contradictedFraction(), c.maxContradicted) << what;
    EXPECT_GT(s.occupiedFraction(), 0.01) << what;
    EXPECT_LT(s.occupiedFraction(), c.resolution < 0.07 ? 0.1 : 0.12) << what;
    EXPECT_GT(s.largestFreeComponentFraction(), 0.97) << what;
    EXPECT_GT(s.free, 80'000u) << what;
    if (c.resolution > 0.07) continue;
    io::ScanLogData noisy = *log;
    std::mt19937 rng(11);
    std::normal_distribution<double> n(0.0, 1.0);
    for (io::LaserScan& scan : noisy.scans) {
      scan.sensorPose.x += 0.1 * n(rng);
      scan.sensorPose.y += 0.1 * n(rng);
      scan.sensorPose.theta += 0.01 * n(rng);
    }
    auto blurred = buildMap(noisy, p);
    ASSERT_TRUE(blurred) << blurred.error().message;
    const MapStats b = computeMapStats(**blurred, p.freeLogOdds);
    std::cout << what << " with pose noise: contradicted " << b.contradictedFraction() << "\n";
    EXPECT_GT(b.contradictedFraction(), s.contradictedFraction() + 0.04) << what;
  }
}

TEST(MapBuild, ErrorsNameTheProblem) {
  io::ScanLogData empty;
  empty.source = "empty.log";
  auto e = buildMap(empty, {});
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("empty.log: no laser scans"), std::string::npos) << e.error().message;
  const io::ScanLogData log = simulatedRoom();
  MapBuildParams tiny;
  tiny.resolution_m = 0.001;
  tiny.maxCells = 1'000'000;
  auto big = buildMap(log, tiny);
  ASSERT_FALSE(big);
  EXPECT_NE(big.error().message.find("room: the map would be "), std::string::npos) << big.error().message;
  EXPECT_NE(big.error().message.find("more than the limit of 1000000"), std::string::npos) << big.error().message;
  MapBuildParams badRes;
  badRes.resolution_m = -1;
  auto br = buildMap(log, badRes);
  ASSERT_FALSE(br);
  EXPECT_NE(br.error().message.find("resolution: expected a finite resolution in m/cell > 0, got -1"), std::string::npos)
      << br.error().message;
  MapBuildParams badLayer;
  badLayer.layer.clearingRange_m = -2;
  auto bl = buildMap(log, badLayer);
  ASSERT_FALSE(bl);
  EXPECT_NE(bl.error().message.find("map build: log_odds parameter 'clearing_range_m'"), std::string::npos)
      << bl.error().message;
  io::ScanLogData nanPose = log;
  nanPose.scans[7].sensorPose.y = std::nan("");
  auto np = buildMap(nanPose, {});
  ASSERT_FALSE(np);
  EXPECT_NE(np.error().message.find("room: scan 8 of 60: expected a finite sensor pose"), std::string::npos)
      << np.error().message;
  auto stopped = buildMap(log, {}, core::StopCondition().withMaxIterations(25));
  ASSERT_FALSE(stopped);
  EXPECT_NE(stopped.error().message.find("map build stopped after 25 of 60 scans"), std::string::npos)
      << stopped.error().message;
}

TEST(MapBuild, PointCloudsExtendTheBoundsAndMarkTheWall) {
  const io::PointCloud wall = wallCloud();
  const io::PcdCloud pcd{"wall.pcd", wall, wall.points.size(), 0};
  MapBuildParams p;
  auto g = mapBounds(io::ScanLogData{}, {pcd}, p);
  ASSERT_TRUE(g) << g.error().message;
  // Sensor at (1, 2), wall points 3 m ahead along +x: x in [0, 4 + 1 m padding].
  EXPECT_NEAR(g->origin.x, 0.0, 1e-9);
  EXPECT_NEAR(g->origin.x + g->widthMeters(), 5.05, 0.05 + 1e-9);
  auto layer = buildMap(io::ScanLogData{}, {pcd}, p);
  ASSERT_TRUE(layer) << layer.error().message;
  costlayers::LogOddsLayer direct("direct", p.layer);
  ASSERT_TRUE(direct.configure(*g));
  direct.integratePointCloud(wall);
  EXPECT_EQ((*layer)->counters().cellVisits, direct.counters().cellVisits);
  const auto wallCell = g->worldToCell({4.02, 2.0}).value();
  EXPECT_GE((*layer)->hits(wallCell.x, wallCell.y), 1u);
  auto none = mapBounds(io::ScanLogData{"empty.log", {}, 0}, {}, p);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("empty.log: no laser scans"), std::string::npos) << none.error().message;
}

}  // namespace
}  // namespace latnav::perception
