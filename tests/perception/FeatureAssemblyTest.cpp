#include "latnav/perception/FeatureAssembly.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace latnav::perception {
namespace {

core::GridGeometry geometry10() { return core::GridGeometry{10, 8, 0.5, {0.0, 0.0}}; }

core::Grid<std::uint8_t> mapWith(const core::GridGeometry& g, std::initializer_list<std::pair<int, int>> cells) {
  core::Grid<std::uint8_t> m(g, 0);
  for (auto [x, y] : cells) m(x, y) = 1;
  return m;
}

FeatureSet setOf(const std::string& mapsYaml) {
  auto s = FeatureSet::parse("name: t\nmaps:\n" + mapsYaml, "t.yaml");
  EXPECT_TRUE(s) << s.error().message;
  return *s;
}

void expectContains(const std::string& message, const std::string& part) {
  EXPECT_NE(message.find(part), std::string::npos) << message << "\nlacks: " << part;
}

TEST(FeatureAssembly, TheFirstMapFixesTheGridAndAnotherGeometryIsAnErrorNamingBoth) {
  FeatureAssembly a;
  ASSERT_TRUE(a.add("obstacle", mapWith(geometry10(), {{1, 1}}), "run.log"));
  ASSERT_TRUE(a.geometry());
  EXPECT_EQ(a.geometryFrom(), "run.log");
  core::GridGeometry other = geometry10();
  other.resolution_m = 0.25;
  auto s = a.add("road", core::Grid<std::uint8_t>(other, 0), "road.yaml");
  ASSERT_FALSE(s);
  expectContains(s.error().message, "road.yaml is 10 x 8 cells at 0.25 m/cell");
  expectContains(s.error().message, "run.log is 10 x 8 cells at 0.5 m/cell");
  expectContains(s.error().message, "all maps need one geometry");
  EXPECT_EQ(a.maps().count("road"), 0u);
}

TEST(FeatureAssembly, AMapGivenTwiceIsAnErrorNamingBothSources) {
  FeatureAssembly a;
  a.setGeometry(geometry10(), "--grid 10,8,0.5,0,0");
  ASSERT_TRUE(a.add("road", mapWith(geometry10(), {}), "a.yaml"));
  auto s = a.add("road", mapWith(geometry10(), {}), "b.yaml");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "map 'road' is given twice: by a.yaml and by b.yaml");
  EXPECT_EQ(a.geometryFrom(), "--grid 10,8,0.5,0,0");
}

TEST(FeatureAssembly, SolidTerrainJoinsTheLidarObstacleMapAndUnusedClassesAreReported) {
  const auto g = geometry10();
  FeatureAssembly a;
  ASSERT_TRUE(a.add("obstacle", mapWith(g, {{0, 0}}), "run.log"));
  TerrainMaps t;
  t.maps.emplace("road", mapWith(g, {{2, 2}, {3, 2}}));
  t.maps.emplace("building", mapWith(g, {{5, 5}}));
  t.maps.emplace("obstacle", mapWith(g, {{6, 6}}));
  t.maps.emplace("water", mapWith(g, {{7, 7}}));
  t.labels = core::Grid<std::int16_t>(g, -1);
  t.labels(2, 2) = 0;
  t.labels(5, 5) = 1;
  const FeatureSet set = setOf("  - source: obstacle\n  - source: road\n");
  auto unused = a.addTerrain(std::move(t), {"road", "building", "obstacle", "water"}, set,
                             {{"building", "obstacle"}, "kf.yaml", "--keyframes"});
  ASSERT_TRUE(unused) << unused.error().message;
  // water is in no map of the set; building is fused into the obstacle map the set uses.
  EXPECT_EQ(*unused, std::vector<std::string>{"water"});
  const auto& obstacle = a.maps().at("obstacle");
  EXPECT_EQ(obstacle(0, 0), 1);  // the LiDAR's
  EXPECT_EQ(obstacle(5, 5), 1);  // the camera's building
  EXPECT_EQ(obstacle(6, 6), 1);  // the camera's obstacle class
  EXPECT_EQ(a.cellsSet("obstacle"), 3u);
  EXPECT_EQ(a.cellsSet("road"), 2u);
  EXPECT_EQ(a.sources().at("obstacle"),
            "run.log + kf.yaml (terrain class 'obstacle') + kf.yaml (solid terrain classes building)");
  EXPECT_EQ(a.sources().at("road"), "kf.yaml (terrain class 'road')");

  auto built = a.build(set, {});
  ASSERT_TRUE(built) << built.error().message;
  EXPECT_EQ(built->layers.metadata.at("map.road.source"), "kf.yaml (terrain class 'road')");
  EXPECT_EQ(built->layers.metadata.at("terrain_label.classes"), "0:road,1:building,2:obstacle,3:water");
  const auto* label = built->layers.find(kTerrainLabelLayer);
  ASSERT_NE(label, nullptr);
  EXPECT_EQ((*label)(2, 2), 0.0f);
  EXPECT_EQ((*label)(5, 5), 1.0f);
  EXPECT_TRUE(std::isnan((*label)(0, 0)));
}

TEST(FeatureAssembly, WithoutFusionTheObstacleMapStaysTheLidarsAlone) {
  const auto g = geometry10();
  FeatureAssembly a;
  ASSERT_TRUE(a.add("obstacle", mapWith(g, {{0, 0}}), "run.log"));
  TerrainMaps t;
  t.maps.emplace("building", mapWith(g, {{5, 5}}));
  t.labels = core::Grid<std::int16_t>(g, -1);
  const FeatureSet set = setOf("  - source: obstacle\n");
  auto unused = a.addTerrain(std::move(t), {"building"}, set, {{}, "kf.yaml", "--keyframes"});
  ASSERT_TRUE(unused);
  EXPECT_EQ(*unused, std::vector<std::string>{"building"});
  EXPECT_EQ(a.cellsSet("obstacle"), 1u);
  EXPECT_EQ(a.sources().at("obstacle"), "run.log");
}

TEST(FeatureAssembly, TerrainOnAnotherGridIsAnErrorNamingTheInput) {
  FeatureAssembly a;
  a.setGeometry(geometry10(), "--grid");
  core::GridGeometry other = geometry10();
  other.width = 12;
  TerrainMaps t;
  t.maps.emplace("road", core::Grid<std::uint8_t>(other, 0));
  auto r = a.addTerrain(std::move(t), {"road"}, setOf("  - source: road\n"), {{}, "bag (/labels)", "--image-topic"});
  ASSERT_FALSE(r);
  expectContains(r.error().message, "--image-topic: bag (/labels) (terrain class 'road') is 12 x 8 cells");
}

TEST(FeatureAssembly, IntelIsRasterisedOnTheGridAndJoinsItsFeaturesSources) {
  FeatureAssembly a;
  auto intel = parseIntel("circles:\n  - center: [2.5, 2.0]\n    radius: 1.0\n", "zones.yaml");
  ASSERT_TRUE(intel) << intel.error().message;
  auto early = a.addIntel(*intel, "zones.yaml");
  ASSERT_FALSE(early);
  expectContains(early.error().message, "zones.yaml: intel needs a grid");

  ASSERT_TRUE(a.add("avoidance", mapWith(geometry10(), {{0, 0}}), "mask.png"));
  auto features = a.addIntel(*intel, "zones.yaml");
  ASSERT_TRUE(features) << features.error().message;
  EXPECT_EQ(*features, std::vector<std::string>{"avoidance"});
  EXPECT_EQ(a.sources().at("avoidance"), "mask.png + zones.yaml");
  // A 1 m circle at 0.5 m cells: the cell centres within 1 m of (2.5, 2.0), and the mask's cell.
  std::size_t inside = 0;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 10; ++x) inside += std::hypot((x + 0.5) * 0.5 - 2.5, (y + 0.5) * 0.5 - 2.0) <= 1.0;
  EXPECT_EQ(a.cellsSet("avoidance"), inside + 1);
}

TEST(FeatureAssembly, BuildingWithoutMapsOrWithAMissingMapIsAnError) {
  FeatureAssembly empty;
  auto none = empty.build(setOf("  - source: road\n"), {});
  ASSERT_FALSE(none);
  expectContains(none.error().message, "no binary maps");

  FeatureAssembly a;
  ASSERT_TRUE(a.add("road", mapWith(geometry10(), {{1, 1}}), "road.yaml"));
  auto missing = a.build(setOf("  - source: road\n  - source: grass\n"), {});
  ASSERT_FALSE(missing);
  expectContains(missing.error().message, "grass");
  BuildOptions zeros;
  zeros.missingMapsEmpty = true;
  auto built = a.build(setOf("  - source: road\n  - source: grass\n"), zeros);
  ASSERT_TRUE(built) << built.error().message;
  EXPECT_EQ(built->layers.metadata.at("map.road.source"), "road.yaml");
  EXPECT_FALSE(built->layers.has(kTerrainLabelLayer));
}

}  // namespace
}  // namespace latnav::perception
