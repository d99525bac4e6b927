#include "latnav/learn/RewardLayer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "../costlayers/LayerConformance.hpp"
#include "LearnTestSupport.hpp"
#include "latnav/costlayers/LayerRegistry.hpp"
#include "latnav/costlayers/LayeredCostMap.hpp"
#include "latnav/costlayers/Nav2Costmap.hpp"
#include "latnav/costlayers/StaticLayer.hpp"
#include "latnav/learn/MaxEntIoc.hpp"

namespace latnav::learn {
namespace {

using costlayers::conformance::LayerConformance;

using costlayers::CellWindow;

std::shared_ptr<const perception::FeatureStack> stack4x4() {
  const core::GridGeometry g{4, 4, 0.5, {0, 0}};
  perception::BinaryMaps maps;
  maps["road"] = core::Grid<std::uint8_t>(g, 0);
  for (int y = 0; y < 4; ++y) maps["road"](1, y) = 1;
  return testing::makeStack(testing::featureSet("r", {{"road", {}}}), maps);  // road, bias
}

TEST(IocRewardLayer, CostPerMetreIsTheLearnedCostPerCellOverTheResolution) {
  IocRewardLayer layer("reward");
  // Master grid at 0.25 m over the same 2 m x 2 m, plus one column outside the features.
  const core::GridGeometry master{9, 8, 0.25, {0, 0}};
  ASSERT_TRUE(layer.configure(master));
  ASSERT_TRUE(layer.setFeatures(stack4x4()));
  ASSERT_TRUE(layer.setWeights({-1.0, 0.5}));
  core::CostGrid m(master, 0.0f);
  layer.update(m, CellWindow::all(master));
  const double road = (kMinStepCost + std::exp(-0.5)) / 0.5, off = (kMinStepCost + std::exp(0.5)) / 0.5;
  EXPECT_NEAR(layer.costs()(2, 0), road, 1e-5);  // x in [0.5, 0.75): feature column 1
  EXPECT_NEAR(layer.costs()(3, 7), road, 1e-5);
  EXPECT_NEAR(layer.costs()(0, 0), off, 1e-5);
  EXPECT_NEAR(layer.costs()(7, 3), off, 1e-5);
  EXPECT_TRUE(std::isnan(layer.costs()(8, 3)));  // outside the feature stack: unknown
  EXPECT_TRUE(layer.dirtyWindow().empty());
  // Swapping weights marks the layer dirty and the next update uses them.
  ASSERT_TRUE(layer.setWeights({0.0, 0.0}));
  EXPECT_EQ(layer.dirtyWindow(), CellWindow::all(master));
  layer.update(m, CellWindow::all(master));
  EXPECT_NEAR(layer.costs()(2, 0), (kMinStepCost + 1.0) / 0.5, 1e-5);
  // A lattice behaviour with its own floor: c = 1.5 + exp(theta^T phi) per cell length.
  Behaviour b;
  b.name = "low_floor";
  b.featureSet = testing::featureSet("r", {{"road", {}}});
  b.weights = {-1.0, 0.5};
  b.model = "lattice";
  b.primitiveTerms = {1.0, 1.0, 1.0, 1.0};
  b.minTurnInPlaceCost = 4.0;
  b.minStepCost = 1.5;
  ASSERT_TRUE(layer.setBehaviour(b));
  layer.update(m, CellWindow::all(master));
  EXPECT_NEAR(layer.costs()(2, 0), (1.5 + std::exp(-0.5)) / 0.5, 1e-5);
  EXPECT_NEAR(layer.costs()(0, 0), (1.5 + std::exp(0.5)) / 0.5, 1e-5);
  // Back to a grid behaviour: the grid learner's floor again.
  b.model = "grid";
  b.primitiveTerms.clear();
  b.minTurnInPlaceCost = 0.0;
  b.minStepCost = kMinStepCost;
  ASSERT_TRUE(layer.setBehaviour(b));
  layer.update(m, CellWindow::all(master));
  EXPECT_NEAR(layer.costs()(2, 0), road, 1e-5);
}

TEST(IocRewardLayer, RejectsBadWeights) {
  IocRewardLayer layer("reward");
  ASSERT_TRUE(layer.setFeatures(stack4x4()));
  auto wrong = layer.setWeights({1.0});
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().message, "reward layer reward: expected 2 weights (one per feature), got 1");
  auto nan = layer.setWeights({1.0, NAN});
  ASSERT_FALSE(nan);
  EXPECT_EQ(nan.error().message, "reward layer reward: weight 1 is not finite");
}

TEST(IocRewardLayer, WeightsSwapWhileAnotherThreadUpdates) {
  IocRewardLayer layer("reward");
  const core::GridGeometry master{4, 4, 0.5, {0, 0}};
  ASSERT_TRUE(layer.configure(master));
  ASSERT_TRUE(layer.setFeatures(stack4x4()));
  ASSERT_TRUE(layer.setWeights({0.0, 0.0}));
  std::atomic<bool> done{false};
  std::thread swapper([&] {
    for (int i = 0; i < 2000; ++i) {
      const double w = i % 2 == 0 ? 1.0 : -1.0;
      (void)layer.setWeights({w, w});
    }
    done = true;
  });
  core::CostGrid m(master, 0.0f);
  auto cost = [](double u) { return static_cast<float>((kMinStepCost + std::exp(u)) / 0.5); };
  int updates = 0;
  while (!done || updates == 0) {
    layer.update(m, CellWindow::all(master));
    ++updates;
    // One update uses one whole weight vector: road (u = 2w) and off-road (u = w) agree on w.
    const float road = layer.costs()(1, 2), off = layer.costs()(3, 0);
    const bool plus = std::abs(road - cost(2.0)) < 1e-4 && std::abs(off - cost(1.0)) < 1e-4;
    const bool minus = std::abs(road - cost(-2.0)) < 1e-4 && std::abs(off - cost(-1.0)) < 1e-4;
    const bool zero = std::abs(road - cost(0.0)) < 1e-4 && std::abs(off - cost(0.0)) < 1e-4;
    EXPECT_TRUE(plus || minus || zero) << road << " " << off;
  }
  swapper.join();
}

TEST(IocRewardLayer, RegistryCreatesItFromAProfileEntry) {
  auto reg = costlayers::LayerRegistry::withBuiltins();
  registerLearnLayers(reg);
  EXPECT_TRUE(reg.has("ioc_reward"));
  // Without a behaviour the layer waits for weights from its stack's builder (which insists).
  const YAML::Node bare = YAML::Load("{name: reward, type: ioc_reward}");
  EXPECT_TRUE(reg.create(bare, {{}, ".", "p.yaml"}, "layers[3]").hasValue());
  const YAML::Node missing = YAML::Load("{name: reward, type: ioc_reward, site: somewhere}");
  auto m = reg.create(missing, {{}, ".", "p.yaml"}, "layers[3]");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("`site:` needs `behaviour:`"), std::string::npos) << m.error().message;
  const YAML::Node bad = YAML::Load("{name: reward, type: ioc_reward, behaviour: nowhere.yaml, colour: red}");
  auto b = reg.create(bad, {{}, ".", "p.yaml"}, "layers[3]");
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("unknown key 'colour'"), std::string::npos) << b.error().message;
}

// `latnav costmap export --learned-only`: the reward layer alone in Nav2's codes (docs/nav2.md).
TEST(IocRewardLayer, ExportsAloneInNav2Codes) {
  const core::GridGeometry g{5, 4, 0.5, {0, 0}};  // one column beyond the 4 x 4 feature stack
  costlayers::LayeredCostMap map(g, {.unknownCost = 9.0f});
  core::CostGrid prior(g, 0.0f);
  prior(0, 0) = std::numeric_limits<float>::infinity();
  ASSERT_TRUE(map.addLayer(std::make_unique<costlayers::StaticLayer>("static", prior)));
  auto reward = std::make_unique<IocRewardLayer>("reward");
  ASSERT_TRUE(reward->setFeatures(stack4x4()));
  ASSERT_TRUE(reward->setWeights({-1.0, 0.5}));
  ASSERT_TRUE(map.addLayer(std::move(reward)));
  map.update();
  auto n = costlayers::toNav2Costmap(map, {.layers = {"reward"}});
  ASSERT_TRUE(n) << n.error().message;
  EXPECT_EQ(n->source, "layers reward");
  const double road = (kMinStepCost + std::exp(-0.5)) / 0.5, off = (kMinStepCost + std::exp(0.5)) / 0.5;
  EXPECT_NEAR(n->maxCost, off, 1e-5);
  EXPECT_EQ(n->codes(0, 0), 252);  // the static layer's lethal cell is not in the learned cost
  EXPECT_EQ(n->codes(3, 2), 252);
  EXPECT_NEAR(n->codes(1, 2) * n->scale.costPerLevel, road, n->scale.costPerLevel / 2);
  for (int y = 0; y < 4; ++y) EXPECT_EQ(n->codes(4, y), 255);  // outside the feature stack
  auto master = costlayers::toNav2Costmap(map, {});
  ASSERT_TRUE(master);
  EXPECT_EQ(master->codes(0, 0), 254);
}

// The layer conformance suite (tests/costlayers/LayerConformance.hpp) over the reward layer:
// a feature stack that covers part of the master (the rest unknown), a lethal and an observed
// mask, set after configure().
std::vector<costlayers::conformance::LayerCase> rewardLayerCases() {
  return {{"ioc_reward", [](const core::GridGeometry& g) {
             const core::GridGeometry fg{20, 14, 0.25, {-1.5, 1.5}};
             std::mt19937 rng(5);
             std::bernoulli_distribution on(0.3);
             perception::BinaryMaps maps;
             maps["road"] = core::Grid<std::uint8_t>(fg, 0);
             for (auto& v : maps["road"].values()) v = on(rng) ? 1 : 0;
             auto layer = std::make_unique<IocRewardLayer>("reward", costlayers::CombineRule::Sum, 2.0);
             EXPECT_TRUE(layer->configure(g));
             EXPECT_TRUE(layer->setFeatures(testing::makeStack(testing::featureSet("r", {{"road", {2.0}}}), maps)));
             EXPECT_TRUE(layer->setWeights({-1.0, 0.5, 0.25}));
             auto lethal = std::make_shared<core::Grid<std::uint8_t>>(fg, 0);
             (*lethal)(4, 4) = 1;
             layer->setLethalMask(lethal);
             auto observed = std::make_shared<core::Grid<std::uint8_t>>(fg, 1);
             for (int x = 0; x < 5; ++x) (*observed)(x, 10) = 0;
             layer->setObservedMask(observed, 30.0f);
             return std::unique_ptr<costlayers::CostLayer>(std::move(layer));
           }}};
}

INSTANTIATE_TEST_SUITE_P(RewardLayers, LayerConformance, ::testing::ValuesIn(rewardLayerCases()),
                         costlayers::conformance::layerCaseName);

}  // namespace
}  // namespace latnav::learn
