#include "latnav/costlayers/Nav2Costmap.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <sstream>

#include "latnav/costlayers/InflationLayer.hpp"
#include "latnav/costlayers/StaticLayer.hpp"
#include "latnav/io/RosMap.hpp"

namespace latnav::costlayers {
namespace {

namespace fs = std::filesystem;
constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNan = std::numeric_limits<float>::quiet_NaN();

fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_nav2_costmap_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A hand-built 10 x 6 grid at 0.1 m: one lethal cell at (2, 2), finite costs 200 at (7, 4) and 40
// at (8, 4), an unknown column x = 9, free elsewhere; under an inflation layer with inscribed
// radius 0.15 m (the lethal cell's 8 neighbours) and inflation radius 0.25 m.
struct Fixture {
  core::GridGeometry g{10, 6, 0.1, {1.0, 2.0}};
  std::unique_ptr<LayeredCostMap> map;
  explicit Fixture(bool inscribedLethal = false) {
    core::CostGrid prior(g, 0.0f);
    prior(2, 2) = kInf;
    prior(7, 4) = 200.0f;
    prior(8, 4) = 40.0f;
    for (int y = 0; y < g.height; ++y) prior(9, y) = kNan;
    map = std::make_unique<LayeredCostMap>(g, LayeredCostMapParams{20.0f});
    EXPECT_TRUE(map->addLayer(std::make_unique<StaticLayer>("static", prior)));
    InflationLayer::Params p;
    p.inscribedRadius_m = 0.15;
    p.inflationRadius_m = 0.25;
    p.costScalingFactor = 3.0;
    p.maxCost = 100.0f;
    p.inscribedLethal = inscribedLethal;
    EXPECT_TRUE(map->addLayer(std::make_unique<InflationLayer>("inflation", p)));
    map->update();
  }
};

TEST(Nav2Costmap, EachClassGetsItsCode) {
  Fixture f;
  auto n = toNav2Costmap(*f.map, {});
  ASSERT_TRUE(n) << n.error().message;
  EXPECT_EQ(n->source, "master");
  const auto& c = n->codes;
  EXPECT_EQ(c(2, 2), 254);  // lethal
  for (const auto& [x, y] : {std::pair{1, 1}, {2, 1}, {3, 1}, {1, 2}, {3, 2}, {1, 3}, {2, 3}, {3, 3}})
    EXPECT_EQ(c(x, y), 253) << x << "," << y;  // within 0.15 m: inscribed (master: max_cost 100)
  EXPECT_FLOAT_EQ((*f.map->master())(3, 2), 100.0f);
  for (int y = 0; y < 6; ++y) EXPECT_EQ(c(9, y), 255) << y;  // unknown (the master gives it 20)
  EXPECT_EQ(c(0, 5), 0);                                     // free
  EXPECT_EQ(c(6, 0), 0);
  // Finite: level = round(cost / (200 / 252)); 200 is the largest finite cost.
  EXPECT_DOUBLE_EQ(n->maxCost, 200.0);
  EXPECT_DOUBLE_EQ(n->scale.costPerLevel, 200.0 / 252.0);
  EXPECT_EQ(c(7, 4), 252);
  EXPECT_EQ(c(8, 4), 50);  // 40 * 1.26 = 50.4
  // (4, 2) is 0.2 m from the lethal cell: 100 exp(-3 (0.2 - 0.15)) = 86.07, level 108.
  EXPECT_NEAR((*f.map->master())(4, 2), 100.0 * std::exp(-0.15), 1e-4);
  EXPECT_EQ(c(4, 2), 108);
  EXPECT_FLOAT_EQ(n->scale.inscribedCost, 100.0f);
  EXPECT_FLOAT_EQ(n->unknownCost, 20.0f);
  EXPECT_EQ(n->counts[253], 8u);
  EXPECT_EQ(n->counts[254], 1u);
  EXPECT_EQ(n->counts[255], 6u);
  EXPECT_EQ(n->saturated, 0u);
}

TEST(Nav2Costmap, InscribedLethalCellsAreStillInscribed) {
  Fixture f(true);
  auto n = toNav2Costmap(*f.map, {});
  ASSERT_TRUE(n) << n.error().message;
  EXPECT_EQ((*f.map->master())(3, 2), kInf);
  EXPECT_EQ(n->codes(3, 2), 253);
  EXPECT_EQ(n->codes(2, 2), 254);
  EXPECT_EQ(n->scale.inscribedCost, kInf);
}

TEST(Nav2Costmap, AGivenMaxCostSaturates) {
  Fixture f;
  auto n = toNav2Costmap(*f.map, {.layers = {}, .maxCost = 100.0});
  ASSERT_TRUE(n) << n.error().message;
  EXPECT_EQ(n->codes(7, 4), 252);  // 200 > 100
  EXPECT_EQ(n->codes(8, 4), 101);  // 40 * 2.52 = 100.8
  EXPECT_EQ(n->saturated, 1u);
  auto bad = toNav2Costmap(*f.map, {.layers = {}, .maxCost = -1.0});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "max cost: expected a finite cost > 0 (0: the largest exported), got -1");
}

TEST(Nav2Costmap, OneLayerAlone) {
  Fixture f;
  auto n = toNav2Costmap(*f.map, {.layers = {"inflation"}});
  ASSERT_TRUE(n) << n.error().message;
  EXPECT_EQ(n->source, "layers inflation");
  EXPECT_EQ(n->codes(2, 2), 254);  // the layer's own +inf on the obstacle
  EXPECT_EQ(n->codes(3, 2), 253);
  EXPECT_EQ(n->codes(4, 2), 252);  // its largest finite cost
  EXPECT_EQ(n->codes(7, 4), 255);  // beyond the inflation radius the layer has no information
  auto missing = toNav2Costmap(*f.map, {.layers = {"obstacles"}});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message, "layer 'obstacles': no such layer (expected one of: static, inflation)");
  auto twice = toNav2Costmap(*f.map, {.layers = {"static", "static"}});
  ASSERT_FALSE(twice);
  EXPECT_EQ(twice.error().message, "layer 'static': given twice");
}

TEST(Nav2Costmap, EncodingIsMonotoneAndDecodesWithinHalfALevel) {
  const double perLevel = 0.5;
  const io::Nav2CostScale scale{perLevel, 7.0f};
  int last = 0;
  for (float c = 0.0f; c < 130.0f; c += 0.01f) {
    const int v = io::encodeNav2Cost(c, perLevel);
    EXPECT_GE(v, last) << c;
    last = v;
    if (c == 0.0f) {
      EXPECT_EQ(v, 0);
    } else {
      EXPECT_GE(v, 1);
      EXPECT_LE(v, 252);
    }
    if (c >= perLevel / 2 && c <= 252 * perLevel) {
      EXPECT_NEAR(io::decodeNav2Cost(static_cast<std::uint8_t>(v), scale), c, perLevel / 2 + 1e-4) << c;
    }
  }
  EXPECT_EQ(io::encodeNav2Cost(1e-6f, perLevel), 1);  // positive costs never read as free
  EXPECT_EQ(io::encodeNav2Cost(kInf, perLevel), 254);
  EXPECT_EQ(io::encodeNav2Cost(kNan, perLevel), 255);
  EXPECT_EQ(io::decodeNav2Cost(253, scale), 7.0f);
  EXPECT_EQ(io::decodeNav2Cost(254, scale), kInf);
  EXPECT_TRUE(std::isnan(io::decodeNav2Cost(255, scale)));
}

TEST(Nav2Costmap, WrittenForMapServerAndReadBack) {
  Fixture f;
  auto n = toNav2Costmap(*f.map, {});
  ASSERT_TRUE(n) << n.error().message;
  const fs::path yaml = tmp("master.yaml");
  ASSERT_TRUE(writeNav2Costmap(*n, yaml.string()));
  const std::string text = readText(yaml);
  for (const char* line : {"image: master.pgm\n", "mode: raw\n", "resolution: 0.1\n", "origin: [1, 2, 0.0]\n",
                           "negate: 0\n", "occupied_thresh: 0.65\n", "free_thresh: 0.196\n",
                           "latnav_costmap: nav2_costmap_2d\n", "latnav_costmap_source: \"master\"\n",
                           "latnav_cost_max: 200\n", "latnav_inscribed_cost: 100\n", "latnav_unknown_cost: 20\n"})
    EXPECT_NE(text.find(line), std::string::npos) << line << " in\n" << text;
  // The PGM holds the codes as its bytes, first row = top of the map (map_server's raw mode reads
  // the byte values).
  const std::string pgm = readText(tmp("master.pgm"));
  std::istringstream header(pgm);
  std::string magic;
  int w = 0, h = 0, maxval = 0;
  header >> magic >> w >> h >> maxval;
  ASSERT_EQ(magic, "P5");
  ASSERT_EQ(w, 10);
  ASSERT_EQ(h, 6);
  ASSERT_EQ(maxval, 255);
  const std::size_t start = static_cast<std::size_t>(header.tellg()) + 1;
  ASSERT_EQ(pgm.size(), start + 60);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      EXPECT_EQ(static_cast<unsigned char>(pgm[start + static_cast<std::size_t>((h - 1 - y) * w + x)]), n->codes(x, y))
          << x << "," << y;

  // latnav's own reader decodes the codes with the recorded scale.
  auto back = io::readRosMap(yaml.string());
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->nav2Costs.has_value());
  EXPECT_EQ(back->occupancy.geometry(), f.g);
  const core::CostGrid& costs = *back->nav2Costs;
  const core::CostGrid& master = *f.map->master();
  const double half = n->scale.costPerLevel / 2;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t code = n->codes(x, y);
      if (code == 255) {
        EXPECT_TRUE(std::isnan(costs(x, y)));
      } else if (code == 253) {
        EXPECT_FLOAT_EQ(costs(x, y), 100.0f);
      } else if (code == 254) {
        EXPECT_EQ(costs(x, y), kInf);
      } else {
        EXPECT_NEAR(costs(x, y), master(x, y), half) << x << "," << y;
      }
    }
  // As a static layer's source: unknown stays unknown; with an unknown cost, it is that cost.
  EXPECT_FLOAT_EQ(back->toCostGrid({.unknownCost = 20.0f})(9, 0), 20.0f);
  std::size_t occupied = 0, freeCells = 0, unknown = 0;
  back->countTrinary(occupied, freeCells, unknown);
  EXPECT_EQ(occupied, 1u);
  EXPECT_EQ(unknown, 6u);

  // A costmap YAML with its mode changed is refused rather than read as occupancy.
  std::string trinary = text;
  trinary.replace(trinary.find("mode: raw"), 9, "mode: trinary");
  std::ofstream(tmp("trinary.yaml")) << trinary;
  auto refused = io::readRosMap(tmp("trinary.yaml").string());
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().message,
            tmp("trinary.yaml").string() +
                ": a latnav Nav2 costmap (latnav_costmap) has mode: raw and negate: 0, got mode trinary and negate 0");
}

}  // namespace
}  // namespace latnav::costlayers
