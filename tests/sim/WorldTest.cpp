#include "latnav/sim/World.hpp"

#include <gtest/gtest.h>

namespace latnav::sim {
namespace {

World smallWorld() {
  World w;
  w.terrain = core::Grid<std::uint8_t>(core::GridGeometry{100, 50, 0.1, {0.0, 0.0}},
                                       static_cast<std::uint8_t>(Terrain::Grass));
  for (int y = 20; y < 30; ++y)
    for (int x = 0; x < 100; ++x) w.terrain(x, y) = static_cast<std::uint8_t>(Terrain::Paved);
  w.terrain(50, 45) = static_cast<std::uint8_t>(Terrain::Building);
  return w;
}

TEST(WorldTest, TerrainLookupAndNames) {
  World w = smallWorld();
  EXPECT_EQ(w.terrainAt({5.0, 2.5}), Terrain::Paved);
  EXPECT_EQ(w.terrainAt({5.0, 1.0}), Terrain::Grass);
  EXPECT_FALSE(w.terrainAt({-0.1, 1.0}).has_value());
  EXPECT_FALSE(w.terrainAt({10.0, 1.0}).has_value());
  for (int i = 0; i < kTerrainCount; ++i) EXPECT_EQ(parseTerrain(toString(static_cast<Terrain>(i))).value(), static_cast<Terrain>(i));
  EXPECT_NE(parseTerrain("lava").error().message.find("lava"), std::string::npos);
  EXPECT_TRUE(isRoad(Terrain::Dirt));
  EXPECT_FALSE(isDrivable(Terrain::Tree));
}

TEST(WorldTest, ZonesAndValidation) {
  World w = smallWorld();
  w.zones.push_back({{5.0, 2.5}, 2.0});
  EXPECT_TRUE(w.inZone({5.5, 2.5}));
  EXPECT_FALSE(w.inZone({8.0, 2.5}));
  EXPECT_NEAR(w.zoneClearance({8.0, 2.5}), 1.0, 1e-12);
  w.waypoints.push_back({"A", {1.0, 2.5}});
  EXPECT_TRUE(validateWorld(w).hasValue());
  w.waypoints.push_back({"B", {5.05, 4.55}});  // the building
  auto bad = validateWorld(w);
  ASSERT_FALSE(bad.hasValue());
  EXPECT_NE(bad.error().message.find("'B' lies on building"), std::string::npos) << bad.error().message;
  w.waypoints.back() = {"A", {2.0, 2.5}};
  EXPECT_NE(validateWorld(w).error().message.find("twice"), std::string::npos);
}

// Site pictures are enlarged by a whole factor to at least 600 px on the shorter side (issue 18):
// each pixel becomes a block and world points map to the same place.
TEST(WorldTest, EnlargedImagesKeepTheirPixelsAndGeometry) {
  WorldImage img;
  img.width = 3, img.height = 2, img.pixelsPerMeter = 2.0, img.origin = {10.0, 20.0};
  for (int i = 0; i < 18; ++i) img.bgr.push_back(static_cast<std::uint8_t>(i));
  const WorldImage big = enlargedTo(img, 5);  // 2 px -> at least 5: factor 3
  ASSERT_EQ(big.width, 9);
  ASSERT_EQ(big.height, 6);
  EXPECT_EQ(big.pixelsPerMeter, 6.0);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 9; ++x)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(big.bgr[(static_cast<std::size_t>(y) * 9 + x) * 3 + c], img.bgr[(static_cast<std::size_t>(y / 3) * 3 + x / 3) * 3 + c]);
  const core::Point2 p{11.0, 20.25};
  EXPECT_DOUBLE_EQ(big.toPixel(p).first, 3.0 * img.toPixel(p).first);
  EXPECT_DOUBLE_EQ(big.toPixel(p).second, 3.0 * img.toPixel(p).second);
  EXPECT_EQ(enlargedTo(img, 2).width, 3);  // large enough already
}

}  // namespace
}  // namespace latnav::sim
