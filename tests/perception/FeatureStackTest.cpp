#include "latnav/perception/FeatureStack.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "latnav/io/LayerStack.hpp"
#include "latnav/io/RosMap.hpp"

namespace latnav::perception {
namespace {

namespace fs = std::filesystem;

fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_features_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string shipped(const std::string& name) { return std::string(LATNAV_SOURCE_DIR) + "/features/" + name; }

//! The analytic kernel: exp(-d^2 / (2 sigma^2)) normalised over the (2R+1)^2 square.
double analyticWeight(double radius_cells, int dx, int dy) {
  const double sigma = radius_cells / 2.0;
  const int r = static_cast<int>(std::ceil(3.0 * sigma));
  if (std::abs(dx) > r || std::abs(dy) > r) return 0.0;
  double z = 0.0;
  for (int i = -r; i <= r; ++i) z += std::exp(-0.5 * i * i / (sigma * sigma));
  return std::exp(-0.5 * (dx * dx + dy * dy) / (sigma * sigma)) / (z * z);
}

FeatureSet oneMapSet(const std::string& source, std::vector<double> radii, bool includeMap = true, bool bias = true) {
  FeatureSet s;
  s.name = "test";
  s.maps.push_back({source, std::move(radii), false, includeMap});
  s.bias = bias;
  return s;
}

core::Grid<std::uint8_t> randomMap(const core::GridGeometry& g, double density, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution b(density);
  core::Grid<std::uint8_t> m(g, 0);
  for (std::size_t i = 0; i < m.size(); ++i) m[i] = b(rng) ? 1 : 0;
  return m;
}

BinaryMaps randomStandardMaps(const core::GridGeometry& g, unsigned seed) {
  BinaryMaps maps;
  unsigned s = seed;
  for (const char* name : {"obstacle", "road", "grass", "avoidance"}) maps.emplace(name, randomMap(g, 0.3, s++));
  return maps;
}

FeatureSet standardInCode() {
  FeatureSet s;
  s.name = "standard";
  for (const char* name : {"obstacle", "road", "grass", "avoidance"})
    s.maps.push_back({name, {1, 2, 3, 4}, false, true});
  return s;
}

// ---------------------------------------------------------------------------------------------
// Kernel and blur

TEST(GaussianKernel, SizeAndSum) {
  const std::array<std::pair<double, int>, 8> cases{
      {{1, 2}, {2, 3}, {3, 5}, {4, 6}, {5, 8}, {6, 9}, {9, 14}, {10, 15}}};
  for (const auto& [r, expectR] : cases) {
    EXPECT_EQ(gaussianKernelRadius(r), expectR) << r;
    const auto k = gaussianKernel(r);
    ASSERT_EQ(k.size(), static_cast<std::size_t>(2 * expectR + 1)) << r;
    double sum = 0.0;
    for (double v : k) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-12) << r;
    for (int i = 0; i < expectR; ++i) EXPECT_DOUBLE_EQ(k[i], k[k.size() - 1 - i]) << r;  // symmetric
    const double sigma = r / 2.0;
    EXPECT_NEAR(k[expectR + 1] / k[expectR], std::exp(-0.5 / (sigma * sigma)), 1e-12) << r;
  }
}

TEST(GaussianBlur, ImpulseGivesTheAnalyticKernel) {
  const core::GridGeometry g{41, 41, 0.1, {0.0, 0.0}};
  core::Grid<std::uint8_t> impulse(g, 0);
  impulse(20, 20) = 1;
  const std::vector<double> radii{1, 2, 3, 4, 5, 9, 10};
  auto stack = buildFeatureStack(oneMapSet("x", radii), {{"x", impulse}});
  ASSERT_TRUE(stack) << stack.error().message;
  ASSERT_EQ(stack->count(), radii.size() + 2);
  for (std::size_t f = 0; f < radii.size(); ++f) {
    const double r = radii[f];
    const std::size_t slot = f + 1;
    EXPECT_EQ(stack->info()[slot].name, "x_blur" + std::to_string(static_cast<int>(r)));
    double sum = 0.0;
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const double expected = analyticWeight(r, x - 20, y - 20);
        const float v = stack->value(slot, x, y);
        ASSERT_NEAR(v, expected, 1e-6) << "r " << r << " at offset " << x - 20 << ", " << y - 20;
        if (std::abs(x - 20) > gaussianKernelRadius(r) || std::abs(y - 20) > gaussianKernelRadius(r)) {
          ASSERT_EQ(v, 0.0f) << "r " << r << ": beyond the truncation radius";
        }
        sum += v;
      }
    EXPECT_NEAR(sum, 1.0, 1e-5) << "r " << r;
    // Isotropic: equal squared distances, equal weights (3,4) vs (5,0), (0,5), (4,3).
    if (gaussianKernelRadius(r) >= 5) {
      EXPECT_NEAR(stack->value(slot, 23, 24), stack->value(slot, 25, 20), 1e-7);
      EXPECT_NEAR(stack->value(slot, 20, 15), stack->value(slot, 16, 23), 1e-7);
    }
  }
  // The reference implementation agrees.
  core::Grid<float> fimpulse(g, 0.0f);
  fimpulse(20, 20) = 1.0f;
  const auto ref = gaussianBlur(fimpulse, 4);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) ASSERT_NEAR(ref(x, y), analyticWeight(4, x - 20, y - 20), 1e-7);
}

TEST(GaussianBlur, ImpulseAtTheBorderLosesTheWeightOffTheMap) {
  const core::GridGeometry g{20, 20, 1.0, {0.0, 0.0}};
  core::Grid<std::uint8_t> impulse(g, 0);
  impulse(0, 0) = 1;
  auto stack = buildFeatureStack(oneMapSet("x", {4}, false, false), {{"x", impulse}});
  ASSERT_TRUE(stack) << stack.error().message;
  double sum = 0.0;
  for (float v : stack->values()) sum += v;
  // The quarter of the kernel on the map: (sum over d >= 0 of g(d))^2 = ((1 + g(0)) / 2)^2.
  const double g0 = gaussianKernel(4)[6];
  EXPECT_NEAR(sum, std::pow((1.0 + g0) / 2.0, 2.0), 1e-6);
  EXPECT_NEAR(stack->value(0, 0, 0), g0 * g0, 1e-7);
}

TEST(GaussianBlur, ValuesStayInZeroOne) {
  const core::GridGeometry g{97, 61, 0.2, {-3.0, 2.0}};
  for (const double density : {0.05, 0.5, 0.95, 1.0}) {
    BinaryMaps maps = randomStandardMaps(g, 7);
    for (auto& [name, m] : maps) m = randomMap(g, density, static_cast<unsigned>(name.size() * 13));
    auto stack = buildFeatureStack(standardInCode(), maps);
    ASSERT_TRUE(stack) << stack.error().message;
    for (float v : stack->values()) {
      ASSERT_GE(v, 0.0f) << density;
      ASSERT_LE(v, 1.0f) << density;
    }
  }
  // All ones: 1 wherever the kernel is on the map, less near the edges.
  core::Grid<std::uint8_t> ones(g, 1);
  auto stack = buildFeatureStack(oneMapSet("x", {1, 4, 9}), {{"x", ones}});
  ASSERT_TRUE(stack) << stack.error().message;
  for (std::size_t f = 1; f <= 3; ++f) {
    EXPECT_NEAR(stack->value(f, 48, 30), 1.0f, 1e-6);
    const double g0 =
        gaussianKernel(stack->info()[f].radius_cells)[gaussianKernelRadius(stack->info()[f].radius_cells)];
    EXPECT_NEAR(stack->value(f, 0, 0), std::pow((1.0 + g0) / 2.0, 2.0), 1e-6);  // a corner: a quarter plus
  }
}

TEST(GaussianBlur, HalfPlaneIsOneHalfAtTheEdge) {
  const core::GridGeometry g{100, 60, 0.1, {0.0, 0.0}};
  core::Grid<std::uint8_t> half(g, 0);
  for (int y = 0; y < g.height; ++y)
    for (int x = 50; x < g.width; ++x) half(x, y) = 1;
  const std::vector<double> radii{1, 2, 3, 4, 5, 10};
  auto stack = buildFeatureStack(oneMapSet("x", radii, false, false), {{"x", half}});
  ASSERT_TRUE(stack) << stack.error().message;
  for (std::size_t f = 0; f < radii.size(); ++f) {
    const int R = gaussianKernelRadius(radii[f]);
    const double g0 = gaussianKernel(radii[f])[R];
    for (int y = 20; y < 40; ++y) {  // rows far from the top and bottom edges
      const float in = stack->value(f, 50, y), out = stack->value(f, 49, y);
      EXPECT_NEAR(0.5 * (in + out), 0.5, 1e-6) << "r " << radii[f];  // the edge, between x = 49 and 50
      EXPECT_NEAR(in, 0.5 + g0 / 2, 1e-6) << "r " << radii[f];
      EXPECT_NEAR(stack->value(f, 50 + R, y), 1.0, 1e-6);
      EXPECT_NEAR(stack->value(f, 49 - R, y), 0.0, 1e-7);
      for (int d = 1; d <= R; ++d)  // antisymmetric about the edge
        EXPECT_NEAR(stack->value(f, 50 + d, y) + stack->value(f, 49 - d, y), 1.0, 1e-6);
    }
  }
}

TEST(GaussianBlur, BuilderMatchesTheDoublePrecisionReference) {
  const core::GridGeometry g{83, 47, 0.1, {0.0, 0.0}};
  const auto m = randomMap(g, 0.4, 3);
  core::Grid<float> f(g, 0.0f);
  for (std::size_t i = 0; i < m.size(); ++i) f[i] = m[i];
  auto stack = buildFeatureStack(oneMapSet("x", {1, 2.5, 6, 9}, false, false), {{"x", m}});
  ASSERT_TRUE(stack) << stack.error().message;
  for (std::size_t k = 0; k < 4; ++k) {
    const auto ref = gaussianBlur(f, stack->info()[k].radius_cells);
    float maxDiff = 0.0f;
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) maxDiff = std::max(maxDiff, std::fabs(ref(x, y) - stack->value(k, x, y)));
    EXPECT_LT(maxDiff, 2e-6f) << stack->info()[k].name;
  }
}

// ---------------------------------------------------------------------------------------------
// Feature sets

TEST(FeatureSet, ShippedSetsHaveThePapersFeatures) {
  // Convention: every map's unblurred binary map is a feature (include_map defaults to true),
  // then its blurred copies in the order given, then the bias.
  auto edge = FeatureSet::load(shipped("edge_of_road.yaml"));
  ASSERT_TRUE(edge) << edge.error().message;
  EXPECT_EQ(edge->name, "edge_of_road");
  EXPECT_EQ(edge->featureCount(), 1u + 1 + 1 + 2 + 1 + 3 + 1);  // 10
  EXPECT_EQ(edge->featureNames(),
            (std::vector<std::string>{"obstacle", "obstacle_blur4", "road", "road_blur3", "road_blur6", "grass",
                                      "grass_blur3", "grass_blur6", "grass_blur9", "bias"}));

  auto covert = FeatureSet::load(shipped("covert.yaml"));
  ASSERT_TRUE(covert) << covert.error().message;
  EXPECT_EQ(covert->featureCount(), 4u * (1 + 2) + 1);  // 13: Table 1's set plus the building map
  EXPECT_EQ(covert->featureNames(),
            (std::vector<std::string>{"obstacle", "obstacle_blur5", "obstacle_blur10", "building", "building_blur10",
                                      "building_blur20", "road", "road_blur5", "road_blur10", "grass", "grass_blur5",
                                      "grass_blur10", "bias"}));

  auto standard = FeatureSet::load(shipped("standard.yaml"));
  ASSERT_TRUE(standard) << standard.error().message;
  EXPECT_EQ(standard->featureCount(), 4u + 16 + 1);  // 21
  EXPECT_EQ(standard->sources(), (std::vector<std::string>{"obstacle", "road", "grass", "avoidance"}));
  const auto names = standard->featureNames();
  ASSERT_EQ(names.size(), 21u);
  EXPECT_EQ(names[0], "obstacle");
  EXPECT_EQ(names[4], "obstacle_blur4");
  EXPECT_EQ(names[15], "avoidance");
  EXPECT_EQ(names[19], "avoidance_blur4");
  EXPECT_EQ(names[20], "bias");

  // Built, the stack has the same features.
  const core::GridGeometry g{30, 20, 0.25, {0.0, 0.0}};
  auto stack = buildFeatureStack(*standard, randomStandardMaps(g, 1));
  ASSERT_TRUE(stack) << stack.error().message;
  EXPECT_EQ(stack->count(), 21u);
  EXPECT_EQ(stack->names(), names);
  EXPECT_EQ(stack->setName, "standard");
}

void expectError(const std::string& yaml, const std::vector<std::string>& parts) {
  auto s = FeatureSet::parse(yaml, "sets/test.yaml");
  ASSERT_FALSE(s) << yaml;
  for (const auto& p : parts)
    EXPECT_NE(s.error().message.find(p), std::string::npos) << s.error().message << "\nlacks: " << p;
}

TEST(FeatureSet, UnknownKeysAreErrorsWithFileLineAndKey) {
  expectError("name: a\nmaps:\n  - source: road\n    radius: [3]\n",
              {"sets/test.yaml:4", "maps[0].radius", "unknown key 'radius'"});
  expectError("name: a\nblurr: gauss\nmaps:\n  - source: road\n", {"sets/test.yaml:2", "blurr", "unknown key"});
  expectError("name: a\nmaps:\n  - source: road\n    radii: [3]\n    radii: [4]\n",
              {"sets/test.yaml:5", "maps[0].radii", "appears twice"});
}

TEST(FeatureSet, BadRadiiAreErrorsWithFileLineAndKey) {
  expectError("name: a\nmaps:\n  - source: road\n    radii: [3, -1]\n",
              {"sets/test.yaml:4", "maps[0].radii", "[3, -1]"});
  expectError("name: a\nmaps:\n  - source: grass\n    radii: [0]\n", {"sets/test.yaml:4", "maps[0].radii", "> 0"});
  expectError("name: a\nmaps:\n  - source: road\n  - source: grass\n    radii: [3, three]\n",
              {"sets/test.yaml:5", "maps[1].radii", "three"});
  expectError("name: a\nmaps:\n  - source: road\n    radii: [300]\n", {"sets/test.yaml:4", "maps[0].radii", "<= 256"});
  expectError("name: a\nmaps:\n  - source: road\n    radii: [3, 3]\n",
              {"sets/test.yaml:4", "maps[0].radii", "distinct"});
  expectError("name: a\nmaps:\n  - source: road\n    radii: 3\n", {"sets/test.yaml:4", "maps[0].radii", "a list"});
  expectError("name: a\nmaps:\n  - source: road\n    radii: [.nan]\n", {"sets/test.yaml:4", "maps[0].radii"});
  expectError("name: a\nmaps:\n  - source: road\n    radii_m: [-0.5]\n", {"sets/test.yaml:4", "maps[0].radii_m"});
  expectError("name: a\nmaps:\n  - source: road\n    radii: [3]\n    radii_m: [0.5]\n",
              {"sets/test.yaml:5", "maps[0].radii_m", "not both"});
}

TEST(FeatureSet, OtherBadSetsAreErrors) {
  expectError("maps:\n  - source: road\n", {"sets/test.yaml", "missing key 'name'"});
  expectError("name: a\n", {"sets/test.yaml", "missing key 'maps'"});
  expectError("name: a\nmaps: []\n", {"sets/test.yaml:2", "maps", "non-empty list"});
  expectError("name: a\nmaps:\n  - source: bias\n", {"sets/test.yaml:3", "maps[0].source", "not 'bias'"});
  expectError("name: a\nmaps:\n  - source: road\n  - source: road\n", {"sets/test.yaml:4", "maps[1].source", "twice"});
  expectError("name: a\nmaps:\n  - source: road\n    include_map: false\n", {"sets/test.yaml:3", "gives no feature"});
  expectError("name: a\nmaps:\n  - source: road\n    include_map: maybe\n", {"sets/test.yaml:4", "include_map"});
  expectError("name: a\nbias: 1.5\nmaps:\n  - source: road\n", {"sets/test.yaml:2", "bias", "true or false"});
  expectError("name: a\nmaps:\n  - road\n", {"sets/test.yaml:3", "maps[0]"});
  expectError("name: [a\n", {"sets/test.yaml:", "malformed YAML"});
  auto missing = FeatureSet::load("/nonexistent/set.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/set.yaml"), std::string::npos);
}

TEST(FeatureSet, RadiiInMetresUseTheGridResolution) {
  auto set = FeatureSet::parse(
      "name: m\nbias: false\nmaps:\n  - source: road\n    include_map: false\n"
      "    radii_m: [0.5, 0.75]\n",
      "m.yaml");
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ(set->featureNames(), (std::vector<std::string>{"road_blur0.5m", "road_blur0.75m"}));
  const core::GridGeometry g{40, 30, 0.25, {0.0, 0.0}};
  const auto road = randomMap(g, 0.5, 9);
  auto metres = buildFeatureStack(*set, {{"road", road}});
  ASSERT_TRUE(metres) << metres.error().message;
  EXPECT_DOUBLE_EQ(metres->info()[0].radius_cells, 2.0);
  EXPECT_DOUBLE_EQ(metres->info()[1].radius_cells, 3.0);
  auto cells = buildFeatureStack(oneMapSet("road", {2, 3}, false, false), {{"road", road}});
  ASSERT_TRUE(cells);
  ASSERT_EQ(metres->values().size(), cells->values().size());
  EXPECT_TRUE(std::equal(metres->values().begin(), metres->values().end(), cells->values().begin()));
  // Too many cells at a fine resolution.
  core::GridGeometry fine = g;
  fine.resolution_m = 0.001;
  auto tooFine = buildFeatureStack(*set, {{"road", core::Grid<std::uint8_t>(fine, 0)}});
  ASSERT_FALSE(tooFine);
  EXPECT_NE(tooFine.error().message.find("maps[0].radii_m"), std::string::npos) << tooFine.error().message;
  EXPECT_NE(tooFine.error().message.find("500 cells"), std::string::npos) << tooFine.error().message;
}

// ---------------------------------------------------------------------------------------------
// Stacks

TEST(FeatureStack, CellMajorLayoutBinaryMapsAndBias) {
  const core::GridGeometry g{37, 23, 0.2, {1.0, -2.0}};
  const auto maps = randomStandardMaps(g, 21);
  auto stack = buildFeatureStack(standardInCode(), maps);
  ASSERT_TRUE(stack) << stack.error().message;
  ASSERT_EQ(stack->values().size(), g.cellCount() * 21);
  const std::size_t bias = *stack->indexOf("bias");
  EXPECT_EQ(bias, 20u);
  EXPECT_FALSE(stack->indexOf("road_blur5"));
  for (std::size_t f = 0; f < stack->count(); ++f) {
    const auto grid = stack->featureGrid(f);
    for (std::size_t i = 0; i < g.cellCount(); ++i) ASSERT_EQ(stack->features(i)[f], grid[i]);
  }
  for (std::size_t i = 0; i < g.cellCount(); ++i) {
    EXPECT_EQ(stack->features(i)[bias], 1.0f);
    EXPECT_EQ(stack->features(i)[*stack->indexOf("road")], static_cast<float>(maps.at("road")[i]));
    EXPECT_EQ(stack->features(i)[*stack->indexOf("avoidance")], static_cast<float>(maps.at("avoidance")[i]));
  }
  EXPECT_EQ(stack->features(5, 7), stack->features(g.index(5, 7)));
  const auto byName = stack->featureGrid("grass_blur3");
  ASSERT_TRUE(byName);
  EXPECT_EQ(byName->geometry(), g);
  EXPECT_FALSE(stack->featureGrid("nope"));
}

TEST(FeatureStack, ThreadsGiveTheSameValues) {
  const core::GridGeometry g{120, 77, 0.1, {0.0, 0.0}};
  const auto maps = randomStandardMaps(g, 5);
  auto one = buildFeatureStack(standardInCode(), maps);
  ASSERT_TRUE(one);
  for (int threads : {2, 3, 7, 0}) {
    auto many = buildFeatureStack(standardInCode(), maps, {.missingMapsEmpty = false, .threads = threads});
    ASSERT_TRUE(many);
    EXPECT_EQ(0, std::memcmp(one->values().data(), many->values().data(), one->values().size_bytes())) << threads;
  }
}

TEST(FeatureStack, RebuildReusesTheStorage) {
  const core::GridGeometry g{64, 40, 0.1, {0.0, 0.0}};
  FeatureStack stack;
  ASSERT_TRUE(rebuildFeatureStack(stack, standardInCode(), randomStandardMaps(g, 1)));
  const float* storage = stack.values().data();
  const auto maps = randomStandardMaps(g, 2);
  ASSERT_TRUE(rebuildFeatureStack(stack, standardInCode(), maps));
  EXPECT_EQ(stack.values().data(), storage);  // same geometry and count: no new allocation
  auto fresh = buildFeatureStack(standardInCode(), maps);
  ASSERT_TRUE(fresh);
  EXPECT_EQ(stack.info(), fresh->info());
  EXPECT_EQ(0, std::memcmp(stack.values().data(), fresh->values().data(), fresh->values().size_bytes()));
  // An error leaves the stack as it was.
  BinaryMaps partial = maps;
  partial.erase("road");
  EXPECT_FALSE(rebuildFeatureStack(stack, standardInCode(), partial));
  EXPECT_EQ(0, std::memcmp(stack.values().data(), fresh->values().data(), fresh->values().size_bytes()));
  // Another set on the same maps: new features, new size.
  ASSERT_TRUE(rebuildFeatureStack(stack, oneMapSet("road", {2}), maps));
  EXPECT_EQ(stack.count(), 3u);
  EXPECT_EQ(stack.values().size(), g.cellCount() * 3);
}

TEST(FeatureStack, MissingMapsAndMismatchedGeometries) {
  const core::GridGeometry g{10, 10, 0.5, {0.0, 0.0}};
  BinaryMaps maps = randomStandardMaps(g, 2);
  maps.erase("avoidance");
  auto missing = buildFeatureStack(standardInCode(), maps);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("missing binary map(s) avoidance"), std::string::npos)
      << missing.error().message;
  EXPECT_NE(missing.error().message.find("given: grass, obstacle, road"), std::string::npos);

  auto empty = buildFeatureStack(standardInCode(), maps, {.missingMapsEmpty = true, .threads = 1});
  ASSERT_TRUE(empty) << empty.error().message;
  for (std::size_t i = 0; i < g.cellCount(); ++i)
    for (std::size_t f = 15; f < 20; ++f) EXPECT_EQ(empty->features(i)[f], 0.0f);

  core::GridGeometry other = g;
  other.origin.x = 0.5;
  maps["avoidance"] = core::Grid<std::uint8_t>(other, 0);
  auto mismatch = buildFeatureStack(standardInCode(), maps);
  ASSERT_FALSE(mismatch);
  EXPECT_NE(mismatch.error().message.find("map 'avoidance'"), std::string::npos) << mismatch.error().message;
  EXPECT_NE(mismatch.error().message.find("origin (0.5, 0)"), std::string::npos) << mismatch.error().message;
}

TEST(FeatureStack, LayerStackRoundTrip) {
  const core::GridGeometry g{64, 48, 0.2, {-6.4, 3.0}};
  auto set = FeatureSet::load(shipped("edge_of_road.yaml"));
  ASSERT_TRUE(set) << set.error().message;
  auto stack = buildFeatureStack(*set, randomStandardMaps(g, 17));
  ASSERT_TRUE(stack) << stack.error().message;

  auto layers = stack->toLayerStack();
  ASSERT_TRUE(layers) << layers.error().message;
  ASSERT_EQ(layers->size(), 10u);
  EXPECT_EQ(layers->layers()[0].name, "obstacle");
  EXPECT_EQ(layers->layers()[0].type, "binary");
  EXPECT_EQ(layers->layers()[1].name, "obstacle_blur4");
  EXPECT_EQ(layers->layers()[1].type, "feature");
  EXPECT_EQ(layers->layers()[1].units, "1");
  EXPECT_EQ(layers->layers()[9].type, "bias");
  EXPECT_EQ(layers->metadata.at("feature_set"), "edge_of_road");
  EXPECT_EQ(layers->metadata.at("feature_count"), "10");
  EXPECT_EQ(layers->metadata.at("feature.grass_blur9.radius_cells"), "9");
  EXPECT_EQ(layers->metadata.at("feature.grass_blur9.source"), "grass");

  const fs::path folder = tmp("roundtrip_stack");
  fs::remove_all(folder);
  ASSERT_TRUE(io::writeLayerStack(*layers, folder.string()));
  auto read = io::readLayerStack(folder.string());
  ASSERT_TRUE(read) << read.error().message;
  auto back = FeatureStack::fromLayerStack(*read);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->geometry(), g);
  EXPECT_EQ(back->info(), stack->info());
  EXPECT_EQ(back->setName, "edge_of_road");
  ASSERT_EQ(back->values().size(), stack->values().size());
  EXPECT_EQ(0, std::memcmp(back->values().data(), stack->values().data(), stack->values().size_bytes()));

  // Other layers are ignored; a stack with none of the feature types is an error.
  io::LayerStack occupancy(g);
  ASSERT_TRUE(occupancy.add({"occupancy", "occupancy", "1"}, core::Grid<float>(g, 0.0f)));
  auto none = FeatureStack::fromLayerStack(occupancy);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("occupancy (occupancy)"), std::string::npos) << none.error().message;
  fs::remove_all(folder);
}

TEST(FeatureStack, ColourPictureInThePapersColours) {
  const core::GridGeometry g{6, 4, 0.5, {0.0, 0.0}};
  BinaryMaps maps;
  for (const char* n : {"obstacle", "road", "grass", "avoidance", "gravel", "crater"})
    maps.emplace(n, core::Grid<std::uint8_t>(g, 0));
  maps.at("obstacle")(0, 0) = 1;
  maps.at("road")(1, 0) = 1;
  maps.at("grass")(2, 0) = 1;
  maps.at("avoidance")(3, 0) = 1;
  maps.at("gravel")(4, 0) = 1;
  maps.at("crater")(5, 0) = 1;
  maps.at("road")(0, 3) = 1;  // overlaps: obstacle over avoidance over terrain
  maps.at("obstacle")(0, 3) = 1;
  maps.at("grass")(1, 3) = 1;
  maps.at("avoidance")(1, 3) = 1;
  const fs::path png = tmp("colours.png");
  ASSERT_TRUE(writeFeatureMapPng(maps, png.string(), 2));
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(img.cols, 12);
  ASSERT_EQ(img.rows, 8);
  const auto at = [&](int x, int y) {  // cell (x, y); image row 0 is the top of the map
    const cv::Vec3b p = img.at<cv::Vec3b>((g.height - 1 - y) * 2 + 1, x * 2 + 1);
    return Bgr{p[0], p[1], p[2]};
  };
  EXPECT_EQ(at(0, 0), (Bgr{0, 0, 0}));      // obstacle black
  EXPECT_EQ(at(1, 0), (Bgr{0, 215, 255}));  // road gold
  EXPECT_EQ(at(2, 0), (Bgr{34, 139, 34}));  // grass green
  EXPECT_EQ(at(3, 0), (Bgr{0, 0, 230}));    // avoidance red
  EXPECT_EQ(at(4, 0), featureColour("gravel"));
  EXPECT_EQ(at(5, 0), featureColour("crater", 0));
  EXPECT_EQ(at(2, 2), (Bgr{255, 255, 255}));  // nothing: white
  EXPECT_EQ(at(0, 3), (Bgr{0, 0, 0}));
  EXPECT_EQ(at(1, 3), (Bgr{0, 0, 230}));
  // Distinct colours for distinct names.
  const std::vector<Bgr> all{featureColour("obstacle"),  featureColour("road"),     featureColour("grass"),
                             featureColour("avoidance"), featureColour("building"), featureColour("gravel"),
                             featureColour("x", 0),      featureColour("y", 1),     featureColour("z", 2)};
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j) EXPECT_FALSE(all[i] == all[j]) << i << " " << j;

  auto stack = buildFeatureStack(oneMapSet("road", {2}), {{"road", maps.at("road")}});
  ASSERT_TRUE(stack);
  ASSERT_TRUE(writeFeatureMapPng(*stack, tmp("stack.png").string()));
  EXPECT_FALSE(writeFeatureMapPng(maps, tmp("noext").string()));
  fs::remove(png);
}

// ---------------------------------------------------------------------------------------------
// latnav features build

}  // namespace
}  // namespace latnav::perception
