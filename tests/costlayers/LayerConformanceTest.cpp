// The layer conformance suite (LayerConformance.hpp) over the layers of costlayers (static,
// inflation, unknown, log-odds), and the combination rules, the inflation decay, the layered map
// and the layer registry.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>

#include "LayerConformance.hpp"
#include "latnav/costlayers/InflationLayer.hpp"
#include "latnav/costlayers/LayerRegistry.hpp"
#include "latnav/costlayers/LayeredCostMap.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/costlayers/StaticLayer.hpp"
#include "latnav/costlayers/UnknownLayer.hpp"

namespace latnav::costlayers {
namespace {

using conformance::configured;
using conformance::kInf;
using conformance::kNaN;
using conformance::LayerCase;
using conformance::LayerConformance;

std::vector<LayerCase> layerCases() {
  return {
      {"static",
       [](const core::GridGeometry& g) {
         core::CostGrid src(core::GridGeometry{40, 30, 0.15, {-1.5, 1.2}}, 0.0f);
         for (int x = 0; x < 40; ++x) src(x, 10) = kInf;
         for (int y = 0; y < 30; ++y) src(20, y) = kNaN;
         src(5, 5) = 7.0f;
         return configured(std::make_unique<StaticLayer>("static", src), g);
       }},
      {"inflation",
       [](const core::GridGeometry& g) {
         InflationLayer::Params p;
         p.inflationRadius_m = 0.5;
         p.inscribedRadius_m = 0.15;
         return configured(std::make_unique<InflationLayer>("inflation", p), g);
       }},
      {"unknown",
       [](const core::GridGeometry& g) {
         return configured(std::make_unique<UnknownLayer>("unknown", UnknownLayer::Params{42.0f}), g);
       }},
      {"log_odds",
       [](const core::GridGeometry& g) {
         // Beams need the configured grid: a fan from inside, one from outside the map, a wall hit
         // often enough to be lethal, and no-return beams that only clear.
         LogOddsLayer::Params p;
         auto layer = std::make_unique<LogOddsLayer>("obstacles", p);
         EXPECT_TRUE(layer->configure(g));
         io::LaserScan scan;
         scan.sensorPose = {0.5, 3.0, 0.2};
         scan.angleMin_rad = -1.2;
         scan.angleIncrement_rad = 0.02;
         scan.rangeMax_m = 8.0;
         std::mt19937 rng(11);
         std::uniform_real_distribution<float> r(0.3f, 9.0f);
         for (int i = 0; i < 120; ++i) scan.ranges_m.push_back(i % 17 == 0 ? std::numeric_limits<float>::infinity() : r(rng));
         for (int k = 0; k < 4; ++k) layer->integrateScan(scan);
         scan.sensorPose = {-3.0, 2.0, 0.0};  // off the grid: beams enter from its border
         layer->integrateScan(scan);
         for (int k = 0; k < 5; ++k) layer->integrateBeam({-1.5, 2.0}, {3.05, 4.55}, true);
         return std::unique_ptr<CostLayer>(std::move(layer));
       }},
  };
}

INSTANTIATE_TEST_SUITE_P(Layers, LayerConformance, ::testing::ValuesIn(layerCases()),
                         conformance::layerCaseName);


TEST(CombineRules, NaNNeverOverwritesAndLethalWins) {
  const core::GridGeometry g{4, 1, 1.0, {0, 0}};
  core::CostGrid layer(g, 0.0f);
  layer[0] = 5.0f;
  layer[1] = kNaN;
  layer[2] = 2.0f;
  layer[3] = kInf;
  for (CombineRule rule : {CombineRule::Max, CombineRule::Sum, CombineRule::Overwrite}) {
    core::CostGrid m(g, 0.0f);
    m[0] = 3.0f;
    m[1] = 4.0f;
    m[2] = kInf;
    m[3] = kNaN;
    combineInto(m, layer, rule, CellWindow::all(g));
    const float expected0 = rule == CombineRule::Max ? 5.0f : (rule == CombineRule::Sum ? 8.0f : 5.0f);
    EXPECT_EQ(m[0], expected0) << toString(rule);
    EXPECT_EQ(m[1], 4.0f) << "NaN in the layer changes nothing (" << toString(rule) << ")";
    EXPECT_EQ(m[2], kInf) << "lethal wins (" << toString(rule) << ")";
    EXPECT_EQ(m[3], kInf) << "an unknown master takes the layer's value (" << toString(rule) << ")";
  }
  core::CostGrid m(g, 1.0f);
  combineInto(m, layer, CombineRule::Overwrite, CellWindow{2, 0, 3, 1});
  EXPECT_EQ(m[0], 1.0f) << "outside the window";
  EXPECT_EQ(m[2], 2.0f);
}

TEST(InflationLayer, CostFollowsTheDocumentedDecay) {
  InflationLayer::Params p;
  p.inflationRadius_m = 1.0;
  p.inscribedRadius_m = 0.2;
  p.costScalingFactor = 2.0;
  p.maxCost = 80.0f;
  InflationLayer layer("inflation", p);
  const core::GridGeometry g{41, 41, 0.05, {0, 0}};
  ASSERT_TRUE(layer.configure(g));
  core::CostGrid master(g, 0.0f);
  master(20, 20) = kInf;
  layer.update(master, CellWindow::all(g));
  EXPECT_EQ(layer.costs()(20, 20), kInf);
  EXPECT_EQ(layer.costs()(23, 20), 80.0f);  // 0.15 m: inside the inscribed radius
  EXPECT_NEAR(layer.costs()(30, 20), 80.0 * std::exp(-2.0 * (0.5 - 0.2)), 1e-4);  // 0.5 m
  EXPECT_NEAR(layer.costs()(26, 28), 80.0 * std::exp(-2.0 * (0.5 - 0.2)), 1e-4);  // (6, 8) cells: 0.5 m
  EXPECT_NEAR(layer.costs()(40, 20), 80.0 * std::exp(-2.0 * (1.0 - 0.2)), 1e-4);  // exactly 1 m
  EXPECT_TRUE(std::isnan(layer.costs()(40, 40)));  // 1.41 m: no information
}

TEST(InflationLayer, RadiiComeFromTheFootprint) {
  const auto p = InflationLayer::withFootprint({.inflationRadius_m = -1, .inscribedRadius_m = -1},
                                               core::Polygon::rectangle(-0.5, 0.5, -0.3, 0.3));
  EXPECT_NEAR(p.inscribedRadius_m, 0.3, 1e-12);
  EXPECT_NEAR(p.inflationRadius_m, std::hypot(0.5, 0.3), 1e-12);
}

TEST(LayeredCostMap, UpdateCombinesInOrderAndResolvesUnknown) {
  const core::GridGeometry g{30, 20, 0.1, {0, 0}};
  core::CostGrid prior(g, 0.0f);
  for (int y = 0; y < 20; ++y) prior(15, y) = kInf;  // a wall
  for (int x = 0; x < 5; ++x) prior(x, 0) = kNaN;     // unknown corner
  LayeredCostMap map(g, {.unknownCost = 77.0f});
  ASSERT_TRUE(map.addLayer(std::make_unique<StaticLayer>("static", prior)));
  InflationLayer::Params ip;
  ip.inflationRadius_m = 0.3;
  ip.inscribedRadius_m = 0.0;
  ASSERT_TRUE(map.addLayer(std::make_unique<InflationLayer>("inflation", ip)));
  auto dup = map.addLayer(std::make_unique<UnknownLayer>("static", UnknownLayer::Params{}));
  ASSERT_FALSE(dup);
  EXPECT_NE(dup.error().message.find("duplicate layer name 'static'"), std::string::npos);
  map.update();
  auto m = map.master();
  for (float v : m->values()) EXPECT_FALSE(std::isnan(v)) << "the planner never sees NaN";
  EXPECT_EQ((*m)(15, 5), kInf);
  EXPECT_NEAR((*m)(16, 5), 100.0 * std::exp(-3.0 * 0.1), 1e-3);
  EXPECT_EQ((*m)(2, 0), 77.0f);
  EXPECT_EQ((*m)(2, 10), 0.0f);

  // A windowed update leaves the snapshot a planner holds, and cells outside, unchanged.
  auto held = map.master();
  prior(2, 10) = 5.0f;
  auto* layer = map.findLayer("static");
  ASSERT_NE(layer, nullptr);
  LayeredCostMap map2(g, {.unknownCost = 77.0f});
  ASSERT_TRUE(map2.addLayer(std::make_unique<StaticLayer>("static", prior)));
  map2.update(CellWindow{0, 8, 10, 12});
  EXPECT_EQ((*map2.master())(2, 10), 5.0f);
  EXPECT_EQ((*map2.master())(2, 0), 77.0f) << "outside the window: the initial unknown cost";
  EXPECT_EQ((*held)(2, 10), 0.0f);
}

TEST(LayerRegistry, CreatesByTypeAndNamesBadKeys) {
  const LayerRegistry reg = LayerRegistry::withBuiltins();
  const LayerContext ctx{core::Polygon::rectangle(-0.4, 0.4, -0.25, 0.25), "", "p.yaml"};
  auto ok = reg.create(YAML::Load("{name: infl, type: inflation, inflation_radius_m: 0.6, cost_scaling_factor: 4}"), ctx,
                       "layers[1]");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ((*ok)->type(), "inflation");
  EXPECT_EQ((*ok)->name(), "infl");
  EXPECT_NEAR(static_cast<InflationLayer&>(**ok).params().inscribedRadius_m, 0.25, 1e-12);

  auto unknownType = reg.create(YAML::Load("{name: x, type: lidar}"), ctx, "layers[0]");
  ASSERT_FALSE(unknownType);
  EXPECT_NE(unknownType.error().message.find("unknown layer type 'lidar' (expected one of: inflation, log_odds, static, unknown)"),
            std::string::npos)
      << unknownType.error().message;
  auto unknownKey = reg.create(YAML::Load("{name: u, type: unknown, cost: 10, colour: red}"), ctx, "layers[3]");
  ASSERT_FALSE(unknownKey);
  EXPECT_NE(unknownKey.error().message.find("layers[3] (u).colour: unknown key 'colour'"), std::string::npos)
      << unknownKey.error().message;
  auto badValue = reg.create(YAML::Load("{name: i, type: inflation, cost_scaling_factor: -2}"), ctx, "layers[2]");
  ASSERT_FALSE(badValue);
  EXPECT_NE(badValue.error().message.find("cost_scaling_factor: expected a decay rate in 1/m >= 0, got '-2'"),
            std::string::npos)
      << badValue.error().message;
  auto notNumber = reg.create(YAML::Load("{name: i, type: unknown, cost: lots}"), ctx, "layers[2]");
  ASSERT_FALSE(notNumber);
  EXPECT_NE(notNumber.error().message.find("got 'lots'"), std::string::npos) << notNumber.error().message;
  auto badCombine = reg.create(YAML::Load("{name: i, type: unknown, combine: min}"), ctx, "layers[2]");
  ASSERT_FALSE(badCombine);
  EXPECT_NE(badCombine.error().message.find("combine: expected one of max, sum, overwrite, got 'min'"), std::string::npos)
      << badCombine.error().message;
  auto logOdds = reg.create(YAML::Load("{name: o, type: log_odds, l_hit: 0.9, lethal_opacity: 0.7}"), ctx, "layers[1]");
  ASSERT_TRUE(logOdds) << logOdds.error().message;
  EXPECT_EQ((*logOdds)->type(), "log_odds");
  auto badOdds = reg.create(YAML::Load("{name: o, type: log_odds, l_miss: 0.4}"), ctx, "layers[1]");
  ASSERT_FALSE(badOdds);
  EXPECT_NE(badOdds.error().message.find("l_miss: expected a log-odds increment < 0, got '0.4'"), std::string::npos)
      << badOdds.error().message;
  auto missing = reg.create(YAML::Load("{name: s, type: static}"), ctx, "layers[0]");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("missing key 'file'"), std::string::npos) << missing.error().message;
}

}  // namespace
}  // namespace latnav::costlayers
