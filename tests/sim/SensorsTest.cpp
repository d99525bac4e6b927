#include "latnav/sim/Sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "latnav/perception/CameraConfig.hpp"
#include "latnav/perception/FeatureSources.hpp"
#include "latnav/primitives/Vehicle.hpp"

namespace latnav::sim {
namespace {

constexpr auto u8 = [](Terrain t) { return static_cast<std::uint8_t>(t); };

//! 40 m x 40 m of grass at 0.1 m.
World grassWorld() {
  World w;
  w.terrain = core::Grid<std::uint8_t>(core::GridGeometry{400, 400, 0.1, {0.0, 0.0}}, u8(Terrain::Grass));
  return w;
}

void fillBox(World& w, double x0, double y0, double x1, double y1, Terrain t) {
  const auto& g = w.geometry();
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const auto c = g.cellCenter(x, y);
      if (c.x >= x0 && c.x < x1 && c.y >= y0 && c.y < y1) w.terrain(x, y) = u8(t);
    }
}

//! A building wall x in [20, 20.5) across the whole map.
World wallWorld() {
  World w = grassWorld();
  fillBox(w, 20.0, 0.0, 20.5, 40.0, Terrain::Building);
  return w;
}

LidarParams exactLidar() {
  LidarParams p;
  p.rangeNoise_m = 0.0;
  p.dropoutProbability = 0.0;
  return p;
}

constexpr core::Pose2 kSensor{10.05, 20.05, 0.0};

//! Where a beam from kSensor at world angle a meets the plane x = planeX inside the map and
//! within `range`; inf otherwise.
double expectedPlaneHit(double a, double planeX, double range) {
  if (!(std::cos(a) > 1e-9)) return std::numeric_limits<double>::infinity();
  const double t = (planeX - kSensor.x) / std::cos(a);
  const double y = kSensor.y + t * std::sin(a);
  if (y < 0.0 || y >= 40.0 || t >= range) return std::numeric_limits<double>::infinity();
  return t;
}

TEST(SensorsTest, WallAtKnownDistanceWithNoise) {
  const World w = wallWorld();
  LidarParams p;  // sigma 0.02, dropout 0.01
  std::mt19937_64 rng(1);
  const auto scan = simulateScan(w, kSensor, p, rng, 3.5).value();
  ASSERT_EQ(scan.ranges_m.size(), 360u);
  EXPECT_EQ(scan.time_s, 3.5);
  EXPECT_EQ(scan.rangeMax_m, 30.0);
  EXPECT_NEAR(scan.angleMin_rad, -core::kPi, 1e-15);
  EXPECT_NEAR(scan.angleIncrement_rad, core::kTwoPi / 360.0, 1e-15);
  // Beam 180 points along +x at the wall 9.95 m away.
  EXPECT_NEAR(scan.beamAngle(180), 0.0, 1e-12);
  if (std::isfinite(scan.ranges_m[180])) {  // not a dropout
    EXPECT_NEAR(scan.ranges_m[180], 9.95, 3 * p.rangeNoise_m);
  }
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double e = expectedPlaneHit(scan.beamAngle(i), 20.0, p.rangeMax_m);
    if (!std::isfinite(e)) {
      EXPECT_TRUE(std::isinf(scan.ranges_m[i])) << "beam " << i << " into open grass or off the map";
      continue;
    }
    if (std::isinf(scan.ranges_m[i])) continue;  // a dropout
    sum += scan.ranges_m[i] - e;
    ++n;
  }
  ASSERT_GT(n, 100);
  EXPECT_NEAR(sum / n, 0.0, 4 * p.rangeNoise_m / std::sqrt(n));
}

TEST(SensorsTest, ExactDistancesWithoutNoise) {
  const World w = wallWorld();
  std::mt19937_64 rng(2);
  const auto scan = simulateScan(w, kSensor, exactLidar(), rng).value();
  int hits = 0;
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double e = expectedPlaneHit(scan.beamAngle(i), 20.0, 30.0);
    if (!std::isfinite(e)) {
      EXPECT_TRUE(std::isinf(scan.ranges_m[i])) << "beam " << i;
      continue;
    }
    ++hits;
    // Exact entry distance (float rounding): far tighter than the half cell along the beam.
    EXPECT_NEAR(scan.ranges_m[i], e, 1e-5 * e) << "beam " << i;
    EXPECT_LE(std::fabs(scan.ranges_m[i] - e), 0.05 / std::cos(scan.beamAngle(i)));
  }
  EXPECT_GT(hits, 100);
  // Axis-aligned beams in open grass: nothing within 30 m, or the map's edge.
  EXPECT_TRUE(std::isinf(scan.ranges_m[0]));    // -x: the map edge at 10 m
  EXPECT_TRUE(std::isinf(scan.ranges_m[90]));   // -y
  EXPECT_TRUE(std::isinf(scan.ranges_m[270]));  // +y
}

TEST(SensorsTest, BeyondRangeIsNoReturn) {
  const World w = wallWorld();
  LidarParams p = exactLidar();
  p.rangeMax_m = 9.0;  // the wall is 9.95 m away
  std::mt19937_64 rng(3);
  const auto scan = simulateScan(w, kSensor, p, rng).value();
  for (float r : scan.ranges_m) EXPECT_TRUE(std::isinf(r));
}

TEST(SensorsTest, TreeTransparency) {
  World w = wallWorld();
  fillBox(w, 15.0, 0.0, 16.0, 40.0, Terrain::Tree);  // a 1 m band of trees in front of the wall
  LidarParams p = exactLidar();
  std::mt19937_64 rng(4);

  p.treeTransparency = 1.0;  // invisible: the wall as without trees
  const auto seeThrough = simulateScan(w, kSensor, p, rng).value();
  const auto noTrees = simulateScan(wallWorld(), kSensor, p, rng).value();
  EXPECT_EQ(seeThrough, noTrees);

  p.treeTransparency = 0.0;  // opaque: every beam that reaches the band stops at its edge
  const auto opaque = simulateScan(w, kSensor, p, rng).value();
  int stopped = 0;
  for (std::size_t i = 0; i < opaque.ranges_m.size(); ++i) {
    const double e = expectedPlaneHit(opaque.beamAngle(i), 15.0, 30.0);
    if (!std::isfinite(e)) continue;
    EXPECT_NEAR(opaque.ranges_m[i], e, 1e-5 * e) << "beam " << i;
    ++stopped;
  }
  EXPECT_GT(stopped, 100);

  // Partial: the straight-ahead beam crosses 10 tree cells; it passes all with 0.6^10.
  p.treeTransparency = 0.6;
  p.beams = 1;
  p.fov_rad = 0.1;
  int through = 0;
  const int trials = 4000;
  for (int k = 0; k < trials; ++k) {
    const auto s = simulateScan(w, kSensor, p, rng).value();
    if (s.ranges_m[0] > 9.0f) ++through;
  }
  const double q = std::pow(0.6, 10);
  EXPECT_NEAR(static_cast<double>(through) / trials, q, 4 * std::sqrt(q * (1 - q) / trials));
}

TEST(SensorsTest, DropoutRate) {
  World w = grassWorld();  // a building ring: every beam hits within range
  fillBox(w, 0.0, 0.0, 40.0, 0.5, Terrain::Building);
  fillBox(w, 0.0, 39.5, 40.0, 40.0, Terrain::Building);
  fillBox(w, 0.0, 0.0, 0.5, 40.0, Terrain::Building);
  fillBox(w, 39.5, 0.0, 40.0, 40.0, Terrain::Building);
  LidarParams p;
  p.beams = 3600;
  p.dropoutProbability = 0.1;
  std::mt19937_64 rng(5);
  std::size_t dropped = 0, total = 0;
  for (int k = 0; k < 10; ++k) {
    const auto scan = simulateScan(w, {20.05, 20.05, 0.1 * k}, p, rng).value();
    for (float r : scan.ranges_m) dropped += std::isinf(r) ? 1 : 0;
    total += scan.ranges_m.size();
  }
  const double n = static_cast<double>(total);
  EXPECT_NEAR(static_cast<double>(dropped) / n, 0.1, 4 * std::sqrt(0.1 * 0.9 / n));

  p.dropoutProbability = 0.0;
  const auto none = simulateScan(w, {20.05, 20.05, 0.0}, p, rng).value();
  for (float r : none.ranges_m) EXPECT_TRUE(std::isfinite(r));
}

TEST(SensorsTest, SameSeedSameScan) {
  World w = wallWorld();
  fillBox(w, 15.0, 0.0, 16.0, 40.0, Terrain::Tree);
  const LidarParams p;
  std::mt19937_64 a(77), b(77), c(78);
  const auto sa = simulateScan(w, kSensor, p, a).value();
  const auto sb = simulateScan(w, kSensor, p, b).value();
  const auto sc = simulateScan(w, kSensor, p, c).value();
  EXPECT_EQ(sa, sb);
  EXPECT_FALSE(sa == sc);
}

TEST(SensorsTest, ScanErrors) {
  const World w = wallWorld();
  std::mt19937_64 rng(6);
  auto inside = simulateScan(w, {20.2, 5.0, 0.0}, LidarParams{}, rng);
  ASSERT_FALSE(inside.hasValue());
  EXPECT_NE(inside.error().message.find("solid cell"), std::string::npos) << inside.error().message;
  EXPECT_NE(inside.error().message.find("building"), std::string::npos) << inside.error().message;
  auto off = simulateScan(w, {-1.0, 5.0, 0.0}, LidarParams{}, rng);
  ASSERT_FALSE(off.hasValue());
  EXPECT_NE(off.error().message.find("off the map"), std::string::npos) << off.error().message;
  auto nan = simulateScan(w, {std::nan(""), 5.0, 0.0}, LidarParams{}, rng);
  ASSERT_FALSE(nan.hasValue());
  EXPECT_NE(nan.error().message.find("finite"), std::string::npos);

  LidarParams p;
  p.beams = 0;
  EXPECT_NE(p.validate().error().message.find("beams"), std::string::npos);
  p = {};
  p.treeTransparency = 1.5;
  const auto e = simulateScan(w, kSensor, p, rng);
  ASSERT_FALSE(e.hasValue());
  EXPECT_NE(e.error().message.find("treeTransparency"), std::string::npos);
  EXPECT_NE(e.error().message.find("1.5"), std::string::npos);
  p = {};
  p.rangeNoise_m = -0.1;
  EXPECT_NE(p.validate().error().message.find("rangeNoise_m"), std::string::npos);
  p = {};
  p.fov_rad = 7.0;
  EXPECT_NE(p.validate().error().message.find("fov_rad"), std::string::npos);
  EXPECT_TRUE(LidarParams{}.validate().hasValue());
}

// ---------------------------------------------------------------------------------------------
// Camera

//! Grass with a paved road y in [19, 21) along x.
World roadWorld() {
  World w = grassWorld();
  fillBox(w, 0.0, 19.0, 40.0, 21.0, Terrain::Paved);
  return w;
}

constexpr perception::CameraPose kCamera{10.0, 20.0, 1.2, 0.0, 0.35, 0.0};

TEST(SensorsTest, CameraRendersGroundTruth) {
  const World w = roadWorld();
  const CameraSimParams p;
  std::mt19937_64 rng(8);
  const auto image = renderLabels(w, kCamera, p, rng).value();
  ASSERT_EQ(image.width, 160);
  ASSERT_EQ(image.height, 120);
  const perception::PosedCamera camera(p.intrinsics, kCamera);
  int labelled = 0, paved = 0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      const auto gp = camera.groundPoint({static_cast<double>(u), static_cast<double>(v)}, 0.0);
      const bool visible = gp && std::hypot(gp->x - kCamera.x, gp->y - kCamera.y) <= p.maxRange_m;
      if (!visible) {
        EXPECT_EQ(image(u, v), kVoidLabel) << u << "," << v;
        continue;
      }
      ASSERT_NE(image(u, v), kVoidLabel) << u << "," << v;
      EXPECT_EQ(image(u, v), u8(*w.terrainAt(*gp))) << u << "," << v;
      ++labelled;
      paved += image(u, v) == u8(Terrain::Paved) ? 1 : 0;
    }
  EXPECT_GT(labelled, 5000);
  EXPECT_GT(paved, 500);
  // Above the horizon (v < cy - fy tan(pitch) = 26.7): void.
  for (int u = 0; u < image.width; ++u) EXPECT_EQ(image(u, 0), kVoidLabel);
  // The road straight ahead: the centre column is paved wherever it sees the ground; the image's
  // left edge sees the grass beside the road.
  int centre = 0;
  for (int v = 0; v < image.height; ++v)
    if (image(80, v) != kVoidLabel) {
      EXPECT_EQ(image(80, v), u8(Terrain::Paved)) << v;
      ++centre;
    }
  EXPECT_GT(centre, 50);
  EXPECT_EQ(image(0, 40), u8(Terrain::Grass));

  // Off the map is void: a camera at the map's edge looking out sees nothing labelled.
  auto out = renderLabels(w, {0.5, 20.0, 1.2, 0.0, 0.35, core::kPi}, p, rng).value();
  int labelledOut = 0;
  for (auto id : out.ids) labelledOut += id != kVoidLabel ? 1 : 0;
  EXPECT_LT(labelledOut, labelled / 10);

  // The class table: road, grass, building, tree, obstacle; void votes nothing.
  const auto classes = simTerrainClasses();
  ASSERT_EQ(classes.classCount(), 5);
  EXPECT_EQ(classes.classOf(u8(Terrain::Gravel)), classes.classIndex("road"));
  EXPECT_EQ(classes.classOf(u8(Terrain::Dirt)), classes.classIndex("road"));
  EXPECT_EQ(classes.classOf(u8(Terrain::Paved)), 0);
  EXPECT_EQ(classes.classOf(u8(Terrain::Grass)), classes.classIndex("grass"));
  EXPECT_EQ(classes.classOf(u8(Terrain::Building)), classes.classIndex("building"));
  EXPECT_EQ(classes.classOf(u8(Terrain::Tree)), classes.classIndex("tree"));
  EXPECT_EQ(classes.classOf(u8(Terrain::Obstacle)), classes.classIndex("obstacle"));
  EXPECT_EQ(classes.classOf(kVoidLabel), perception::TerrainClassTable::kNoClass);
}

TEST(SensorsTest, CameraConfusion) {
  const World w = roadWorld();
  std::mt19937_64 rng(9);
  const auto truth = renderLabels(w, kCamera, CameraSimParams{}, rng).value();
  CameraSimParams p;
  p.confusion[0] = {0.7, 0.3, 0, 0, 0, 0, 0};  // grass reported as paved with 0.3
  const auto seen = renderLabels(w, kCamera, p, rng).value();
  int grass = 0, grassAsRoad = 0;
  for (std::size_t k = 0; k < truth.ids.size(); ++k) {
    EXPECT_EQ(truth.ids[k] == kVoidLabel, seen.ids[k] == kVoidLabel);
    if (truth.ids[k] == u8(Terrain::Paved)) {
      EXPECT_EQ(seen.ids[k], u8(Terrain::Paved));
    }
    if (truth.ids[k] != u8(Terrain::Grass)) continue;
    ++grass;
    if (seen.ids[k] == u8(Terrain::Paved)) {
      ++grassAsRoad;
    } else {
      EXPECT_EQ(seen.ids[k], u8(Terrain::Grass));
    }
  }
  ASSERT_GT(grass, 2000);
  EXPECT_NEAR(static_cast<double>(grassAsRoad) / grass, 0.3, 4 * std::sqrt(0.21 / grass));

  // Same seed, same image.
  std::mt19937_64 a(10), b(10);
  EXPECT_EQ(renderLabels(w, kCamera, p, a)->ids, renderLabels(w, kCamera, p, b)->ids);
}

TEST(SensorsTest, CameraBoundaryBlur) {
  const World w = roadWorld();
  CameraSimParams p;
  p.boundaryBlur_m = 0.5;
  std::mt19937_64 rng(11);
  const auto image = renderLabels(w, kCamera, p, rng).value();
  const perception::PosedCamera camera(p.intrinsics, kCamera);
  int changed = 0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) {
      if (image(u, v) == kVoidLabel) continue;
      const auto gp = *camera.groundPoint({static_cast<double>(u), static_cast<double>(v)}, 0.0);
      const double toBoundary = std::min(std::fabs(gp.y - 19.0), std::fabs(gp.y - 21.0));
      const auto own = u8(*w.terrainAt(gp));
      if (toBoundary > 0.5 + 1e-9) {
        EXPECT_EQ(image(u, v), own) << u << "," << v;
      } else {
        changed += image(u, v) != own ? 1 : 0;
      }
    }
  EXPECT_GT(changed, 50);
}

TEST(SensorsTest, CameraErrors) {
  const World w = roadWorld();
  std::mt19937_64 rng(12);
  CameraSimParams p;
  p.confusion[0] = {0.7, 0.2, 0, 0, 0, 0, 0};
  auto e = renderLabels(w, kCamera, p, rng);
  ASSERT_FALSE(e.hasValue());
  EXPECT_NE(e.error().message.find("row 0"), std::string::npos) << e.error().message;
  EXPECT_NE(e.error().message.find("grass"), std::string::npos) << e.error().message;
  p = {};
  p.confusion[1] = {0, 1.5, -0.5, 0, 0, 0, 0};
  const std::string m = p.validate().error().message;
  EXPECT_NE(m.find("confusion[1][1]"), std::string::npos) << m;
  EXPECT_NE(m.find("paved"), std::string::npos) << m;
  p = {};
  p.maxRange_m = 0.0;
  EXPECT_NE(p.validate().error().message.find("maxRange_m"), std::string::npos);
  p = {};
  p.rate_hz = -1.0;
  EXPECT_NE(p.validate().error().message.find("rate_hz"), std::string::npos);
  p = {};
  p.boundaryBlur_m = std::nan("");
  EXPECT_NE(p.validate().error().message.find("boundaryBlur_m"), std::string::npos);
  p = {};
  p.intrinsics.fx = 0.0;
  EXPECT_NE(p.validate().error().message.find("intrinsics"), std::string::npos);
  auto low = renderLabels(w, {10.0, 20.0, 0.0, 0.0, 0.35, 0.0}, CameraSimParams{}, rng);
  ASSERT_FALSE(low.hasValue());
  EXPECT_NE(low.error().message.find("z"), std::string::npos);
  EXPECT_TRUE(CameraSimParams{}.validate().hasValue());
}

// ---------------------------------------------------------------------------------------------
// Rig and logging

TEST(SensorsTest, SenseAlongRatesKeyframesAndMounts) {
  World w = roadWorld();
  fillBox(w, 12.0, 24.0, 14.0, 26.0, Terrain::Building);
  SensorRig rig;
  rig.lidarMount = {0.3, 0.1, 0.0};
  rig.cameraMount = {0.2, 0.0, 1.2, 0.0, 0.35, 0.0};
  rig.camera.rate_hz = 10.0;
  std::vector<core::Pose2> poses;
  std::vector<double> times;
  const double dt = 0.01, speed = 0.3;
  for (int i = 0; i <= 3000; ++i) {  // 30 s at 0.3 m/s: 9 m along the road
    times.push_back(i * dt);
    poses.push_back({5.0 + speed * i * dt, 20.0, 0.0});
  }
  std::mt19937_64 rng(13);
  const auto log = senseAlong(w, poses, times, rig, rng).value();

  ASSERT_EQ(log.scans.scans.size(), 301u);  // 10 Hz over 30 s, both ends
  for (std::size_t k = 0; k < log.scans.scans.size(); ++k) {
    const auto& s = log.scans.scans[k];
    EXPECT_NEAR(s.time_s, 0.1 * static_cast<double>(k), 1e-9);
    const std::size_t i = static_cast<std::size_t>(std::lround(s.time_s / dt));
    EXPECT_NEAR(s.sensorPose.x, poses[i].x + 0.3, 1e-12);
    EXPECT_NEAR(s.sensorPose.y, poses[i].y + 0.1, 1e-12);
  }

  ASSERT_EQ(log.keyframes.size(), log.keyframeTimes_s.size());
  ASSERT_GE(log.keyframes.size(), 16u);  // ~9 m / 0.5 m + the first
  ASSERT_LE(log.keyframes.size(), 19u);
  EXPECT_EQ(log.keyframeTimes_s.front(), 0.0);
  for (std::size_t k = 0; k < log.keyframes.size(); ++k) {
    const auto& [image, pose] = log.keyframes[k];
    EXPECT_EQ(image.width, 160);
    const std::size_t i = static_cast<std::size_t>(std::lround(log.keyframeTimes_s[k] / dt));
    EXPECT_NEAR(pose.x, poses[i].x + 0.2, 1e-12);
    EXPECT_NEAR(pose.y, poses[i].y, 1e-12);
    EXPECT_NEAR(pose.z, 1.2, 1e-12);
    EXPECT_NEAR(pose.pitch, 0.35, 1e-12);
    if (k > 0) {
      const double step = pose.x - log.keyframes[k - 1].second.x;
      EXPECT_GE(step, 0.5 - 1e-9);
      EXPECT_LT(step, 0.5 + speed / rig.camera.rate_hz + 1e-9);
    }
  }

  // The scans map the building through the log-odds layer, and not the road.
  const core::GridGeometry coarse{80, 80, 0.5, {0.0, 0.0}};
  const auto obstacle = perception::obstacleFromScans(log.scans, coarse).value();
  int buildingMarked = 0;
  for (int x = 24; x < 28; ++x)  // the building's south face (noise puts some returns just before it)
    buildingMarked += (obstacle(x, 48) != 0 || obstacle(x, 47) != 0) ? 1 : 0;
  EXPECT_GE(buildingMarked, 3);
  EXPECT_EQ(obstacle(20, 40), 0);
  EXPECT_EQ(obstacle(30, 30), 0);

  // The keyframes project back to the road.
  auto proj = perception::GroundProjection::create(coarse, rig.camera.intrinsics, simTerrainClasses()).value();
  for (const auto& [image, pose] : log.keyframes) ASSERT_TRUE(proj.addKeyframe(image, pose).hasValue());
  EXPECT_EQ(proj.labels()(24, 40), proj.classes().classIndex("road"));
  EXPECT_EQ(proj.labels()(24, 34), proj.classes().classIndex("grass"));

  // Same seed, same log.
  std::mt19937_64 again(13);
  const auto log2 = senseAlong(w, poses, times, rig, again).value();
  ASSERT_EQ(log2.scans.scans.size(), log.scans.scans.size());
  for (std::size_t k = 0; k < log.scans.scans.size(); ++k) EXPECT_EQ(log2.scans.scans[k], log.scans.scans[k]);
  EXPECT_EQ(log2.keyframes.back().first.ids, log.keyframes.back().first.ids);
}

TEST(SensorsTest, SenseAlongErrorsAndRigFor) {
  const World w = roadWorld();
  std::mt19937_64 rng(14);
  SensorRig rig;
  auto sizes = senseAlong(w, {{5, 20, 0}}, {}, rig, rng);
  ASSERT_FALSE(sizes.hasValue());
  EXPECT_NE(sizes.error().message.find("1 poses and 0 times"), std::string::npos);
  auto back = senseAlong(w, {{5, 20, 0}, {6, 20, 0}}, {1.0, 0.5}, rig, rng);
  ASSERT_FALSE(back.hasValue());
  EXPECT_NE(back.error().message.find("times[1]"), std::string::npos);
  auto off = senseAlong(w, {{5, 20, 0}, {50, 20, 0}}, {0.0, 1.0}, rig, rng);
  ASSERT_FALSE(off.hasValue());
  EXPECT_NE(off.error().message.find("robot pose 1"), std::string::npos) << off.error().message;
  rig.lidarRate_hz = 0.0;
  EXPECT_NE(rig.validate().error().message.find("lidarRate_hz"), std::string::npos);
  EXPECT_TRUE(senseAlong(w, {}, {}, SensorRig{}, rng)->scans.scans.empty());

  primitives::Vehicle v;
  v.sensors.push_back({"front_laser", primitives::SensorType::Lidar, "base_link", {0.4, -0.1, 0.3, 0, 0, 0.2}});
  v.sensors.push_back({"cam", primitives::SensorType::Camera, "base_link", {0.1, 0.0, 1.0, 0.0, 0.3, 0.0}});
  const SensorRig r = rigFor(v, SensorRig{});
  EXPECT_EQ(r.lidarMount.x, 0.4);
  EXPECT_EQ(r.lidarMount.y, -0.1);
  EXPECT_EQ(r.lidarMount.theta, 0.2);
  EXPECT_EQ(r.cameraMount.z, 1.0);
  EXPECT_EQ(r.cameraMount.pitch, 0.3);
  const SensorRig none = rigFor(primitives::Vehicle{}, SensorRig{});
  EXPECT_EQ(none.cameraMount.z, 1.2);
}

}  // namespace
}  // namespace latnav::sim
