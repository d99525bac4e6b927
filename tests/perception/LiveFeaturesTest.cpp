#include "latnav/perception/LiveFeatures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "latnav/costlayers/LogOddsLayer.hpp"

namespace latnav::perception {
namespace {

FeatureSet standardSet() {
  return FeatureSet::load(std::string(LATNAV_SOURCE_DIR) + "/features/standard.yaml").value();
}

double worstDifference(const FeatureStack& a, const FeatureStack& b) {
  EXPECT_EQ(a.values().size(), b.values().size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.values().size() && i < b.values().size(); ++i)
    worst = std::max(worst, std::abs(double(a.values()[i]) - double(b.values()[i])));
  return worst;
}

TEST(LiveFeatures, WindowRebuildEqualsAFullRebuildAndTouchesOnlyTheKernelReach) {
  const core::GridGeometry g{90, 70, 0.25, {0.0, 0.0}};
  const FeatureSet set = standardSet();
  std::mt19937 rng(3);
  BinaryMaps maps;
  for (const auto& src : set.sources()) {
    core::Grid<std::uint8_t> m(g, 0);
    for (auto& v : m.values()) v = rng() % 5 == 0;
    maps.emplace(src, std::move(m));
  }
  FeatureStack stack = buildFeatureStack(set, maps).value();
  const FeatureStack before = stack;
  // Change a 6 x 4 block of one map, rebuild its window only.
  const costlayers::CellWindow changed{40, 30, 46, 34};
  for (int y = changed.y0; y < changed.y1; ++y)
    for (int x = changed.x0; x < changed.x1; ++x) maps.at("road")(x, y) ^= 1;
  auto w = rebuildFeatureStackWindow(stack, set, maps, changed);
  ASSERT_TRUE(w.hasValue()) << w.error().message;
  const int reach = featureReach(set, g.resolution_m).value();
  EXPECT_EQ(reach, gaussianKernelRadius(4.0));
  EXPECT_EQ(*w, changed.grown(reach).clipped(g));
  const FeatureStack full = buildFeatureStack(set, maps).value();
  EXPECT_LT(worstDifference(stack, full), 1e-6);
  // Outside the window nothing was written.
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (!w->contains(x, y)) {
        for (std::size_t f = 0; f < stack.count(); ++f) {
          ASSERT_EQ(stack.value(f, x, y), before.value(f, x, y));
        }
      }
  // A window at the map's corner is clipped and still exact.
  maps.at("grass")(0, 0) ^= 1;
  ASSERT_TRUE(rebuildFeatureStackWindow(stack, set, maps, {0, 0, 1, 1}).hasValue());
  EXPECT_LT(worstDifference(stack, buildFeatureStack(set, maps).value()), 1e-6);
}

TEST(LiveFeatures, SensorInputsUpdateTheMapsTheObservedAndTheSolidCells) {
  const core::GridGeometry g{80, 80, 0.25, {0.0, 0.0}};
  CameraIntrinsics cam{.width = 64, .height = 48, .fx = 50, .fy = 50, .cx = 31.5, .cy = 23.5};
  auto classes = TerrainClassTable::identity({"road", "grass", "building"}).value();
  auto proj = GroundProjection::create(g, cam, classes).value();
  auto live = LiveFeatures::create(standardSet(), std::move(proj));
  ASSERT_TRUE(live.hasValue()) << live.error().message;
  EXPECT_FALSE(live->dirty());
  EXPECT_EQ(live->update().value(), costlayers::CellWindow{});  // nothing changed: nothing rebuilt
  // The camera at (2, 10) looking along +x sees "building" (id 2): solid, observed, in `obstacle`.
  ASSERT_TRUE(live->addKeyframe(LabelImage(64, 48, 2), {2.0, 10.0, 1.5, 0.0, 30.0 * core::kPi / 180.0, 0.0}).hasValue());
  EXPECT_TRUE(live->dirty());
  const auto c = g.worldToCell({6.0, 10.0}).value();
  EXPECT_EQ((*live->observed())(c.x, c.y), 1);
  EXPECT_EQ((*live->solid())(c.x, c.y), 1);
  EXPECT_EQ(live->maps().at("obstacle")(c.x, c.y), 1);
  EXPECT_EQ(live->maps().at("road")(c.x, c.y), 0);
  const auto behind = g.worldToCell({0.5, 10.0}).value();
  EXPECT_EQ((*live->observed())(behind.x, behind.y), 0);
  // Road seen later over the same cells replaces the building (majority vote) and clears them.
  for (int k = 0; k < 3; ++k)
    ASSERT_TRUE(live->addKeyframe(LabelImage(64, 48, 0), {2.0, 10.0, 1.5, 0.0, 30.0 * core::kPi / 180.0, 0.0}).hasValue());
  EXPECT_EQ(live->maps().at("road")(c.x, c.y), 1);
  EXPECT_EQ((*live->solid())(c.x, c.y), 0);
  // The LiDAR: returns at 10.1 m from (5, 10): the cell hit straight ahead is occupied, hence solid.
  costlayers::LogOddsLayer::Params lp;
  costlayers::LogOddsLayer lidar("obstacles", lp);
  ASSERT_TRUE(lidar.configure(g).hasValue());
  io::LaserScan scan;
  scan.sensorPose = {5.0, 10.0, 0.0};
  scan.angleMin_rad = -0.2;
  scan.angleIncrement_rad = 0.01;
  scan.rangeMax_m = 30.0;
  scan.ranges_m.assign(41, 10.1f);
  for (int k = 0; k < 5; ++k) lidar.integrateScan(scan);
  ASSERT_TRUE(live->updateObstacles(lidar, lidar.dirtyWindow()).hasValue());
  const auto wall = g.worldToCell({15.1, 10.0}).value();
  EXPECT_EQ((*live->solid())(wall.x, wall.y), 1);
  EXPECT_EQ(live->maps().at("obstacle")(wall.x, wall.y), 1);
  // Intel: a zone, then another: the first one's cells are cleared.
  Intel a, b;
  a.circles.push_back({{10.0, 5.0}, 1.0, "avoidance", "a"});
  b.circles.push_back({{10.0, 15.0}, 1.0, "avoidance", "b"});
  ASSERT_TRUE(live->setIntel(a).hasValue());
  const auto za = g.worldToCell({10.0, 5.0}).value(), zb = g.worldToCell({10.0, 15.0}).value();
  EXPECT_EQ(live->maps().at("avoidance")(za.x, za.y), 1);
  ASSERT_TRUE(live->setIntel(b).hasValue());
  EXPECT_EQ(live->maps().at("avoidance")(za.x, za.y), 0);
  EXPECT_EQ(live->maps().at("avoidance")(zb.x, zb.y), 1);
  // After update() the features equal a full build from the maps, in the same stack object.
  const auto* before = live->stack().get();
  auto w = live->update();
  ASSERT_TRUE(w.hasValue()) << w.error().message;
  EXPECT_FALSE(live->dirty());
  EXPECT_EQ(live->stack().get(), before);
  EXPECT_LT(worstDifference(*live->stack(), buildFeatureStack(live->featureSet(), live->maps()).value()), 1e-6);
  // Another geometry's layer is refused, naming both sizes.
  costlayers::LogOddsLayer other("o", lp);
  ASSERT_TRUE(other.configure(core::GridGeometry{10, 10, 0.25, {0.0, 0.0}}).hasValue());
  auto bad = live->updateObstacles(other, costlayers::CellWindow{0, 0, 10, 10});
  ASSERT_FALSE(bad.hasValue());
  EXPECT_NE(bad.error().message.find("10 x 10"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("80 x 80"), std::string::npos) << bad.error().message;
}

}  // namespace
}  // namespace latnav::perception
