#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "latnav/sim/WorldGen.hpp"

namespace latnav::sim {
namespace {

namespace fs = std::filesystem;

WorldGenParams params(WorldKind kind, std::uint64_t seed) {
  WorldGenParams p;
  p.kind = kind;
  p.seed = seed;
  p.size_m = kind == WorldKind::Village ? 160.0 : 100.0;
  p.resolution_m = 0.2;
  p.zoneCount = 4;
  return p;
}

std::array<std::size_t, kTerrainCount> histogram(const World& w) {
  std::array<std::size_t, kTerrainCount> h{};
  for (std::size_t i = 0; i < w.terrain.size(); ++i) ++h[w.terrain[i]];
  return h;
}

TEST(WorldGenTest, SameSeedSameWorldDifferentSeedsDiffer) {
  for (WorldKind kind : {WorldKind::Intersection, WorldKind::Village}) {
    const World a = generateWorld(params(kind, 3)).value();
    const World b = generateWorld(params(kind, 3)).value();
    const World c = generateWorld(params(kind, 4)).value();
    EXPECT_TRUE(a.terrain == b.terrain) << toString(kind);
    ASSERT_EQ(a.zones.size(), b.zones.size());
    for (std::size_t i = 0; i < a.zones.size(); ++i) EXPECT_EQ(a.zones[i].centre.x, b.zones[i].centre.x);
    EXPECT_FALSE(a.terrain == c.terrain) << toString(kind);
  }
}

TEST(WorldGenTest, IntersectionHasPavedRoadsGrassTreesAndSites) {
  const World w = generateWorld(params(WorldKind::Intersection, 1)).value();
  const auto h = histogram(w);
  const double n = static_cast<double>(w.terrain.size());
  EXPECT_GT(h[static_cast<int>(Terrain::Paved)] / n, 0.05);
  EXPECT_GT(h[static_cast<int>(Terrain::Grass)] / n, 0.5);
  EXPECT_GT(h[static_cast<int>(Terrain::Tree)], 0u);
  EXPECT_EQ(h[static_cast<int>(Terrain::Building)], 0u);
  for (const char* name : {"A", "B", "T1", "T2"}) {
    const Waypoint* wp = w.waypoint(name);
    ASSERT_NE(wp, nullptr) << name;
    EXPECT_TRUE(isRoad(*w.terrainAt(wp->position))) << name;
  }
  ASSERT_TRUE(w.trainingArea.has_value());
  EXPECT_TRUE(w.trainingArea->contains(w.waypoint("T1")->position));
  EXPECT_FALSE(w.trainingArea->contains(w.waypoint("A")->position));
  EXPECT_FALSE(w.trainingArea->contains(w.waypoint("B")->position));
}

TEST(WorldGenTest, VillageHasGravelAndDirtRoadsBuildingsAndLetteredWaypoints) {
  const World w = generateWorld(params(WorldKind::Village, 2)).value();
  const auto h = histogram(w);
  EXPECT_GT(h[static_cast<int>(Terrain::Gravel)] + h[static_cast<int>(Terrain::Dirt)], w.terrain.size() / 20);
  EXPECT_GT(h[static_cast<int>(Terrain::Building)], w.terrain.size() / 50);
  EXPECT_NE(w.waypoint("A"), nullptr);
  EXPECT_NE(w.waypoint("B"), nullptr);
  EXPECT_NE(w.waypoint("T1"), nullptr);
  // Zones of danger sit over roads or road edges and never on a waypoint.
  EXPECT_FALSE(w.zones.empty());
  for (const auto& z : w.zones) {
    EXPECT_GE(z.radius_m, 2.0);
    EXPECT_LE(z.radius_m, 3.0);
    bool roadInside = false;
    const auto& g = w.geometry();
    for (int y = 0; y < g.height && !roadInside; ++y)
      for (int x = 0; x < g.width && !roadInside; ++x)
        roadInside = isRoad(w.cell(x, y)) && w.inZone(g.cellCenter(x, y));
    EXPECT_TRUE(roadInside);
    for (const auto& wp : w.waypoints) EXPECT_FALSE(w.inZone(wp.position)) << wp.name;
  }
}

TEST(WorldGenTest, BadParametersAreRefused) {
  WorldGenParams p = params(WorldKind::Village, 1);
  p.size_m = 10.0;
  EXPECT_NE(generateWorld(p).error().message.find("size_m"), std::string::npos);
  p = params(WorldKind::Village, 1);
  p.resolution_m = std::nan("");
  EXPECT_NE(generateWorld(p).error().message.find("resolution_m"), std::string::npos);
  p = params(WorldKind::Imported, 1);
  EXPECT_FALSE(generateWorld(p).hasValue());
}

TEST(WorldGenTest, WriteReadRoundTripAndStrictReader) {
  const World w = generateWorld(params(WorldKind::Village, 5)).value();
  const fs::path dir = fs::temp_directory_path() / "latnav_worldgen_test";
  fs::remove_all(dir);
  ASSERT_TRUE(writeWorld(w, dir.string()).hasValue());
  const World back = readWorld(dir.string()).value();
  EXPECT_TRUE(back.terrain == w.terrain);
  EXPECT_EQ(back.kind, w.kind);
  EXPECT_EQ(back.seed, w.seed);
  ASSERT_EQ(back.waypoints.size(), w.waypoints.size());
  for (std::size_t i = 0; i < w.waypoints.size(); ++i) {
    EXPECT_EQ(back.waypoints[i].name, w.waypoints[i].name);
    EXPECT_EQ(back.waypoints[i].position.x, w.waypoints[i].position.x);
  }
  ASSERT_EQ(back.zones.size(), w.zones.size());
  ASSERT_TRUE(back.trainingArea.has_value());
  // An unknown key names itself, with the file and line.
  {
    std::ofstream f(dir / "world.yaml", std::ios::app);
    f << "colour: blue\n";
  }
  auto bad = readWorld(dir.string());
  ASSERT_FALSE(bad.hasValue());
  EXPECT_NE(bad.error().message.find("unknown key 'colour'"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("world.yaml:"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace latnav::sim
