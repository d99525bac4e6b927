#include "latnav/perception/Intel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace latnav::perception {
namespace {

std::size_t countSet(const core::Grid<std::uint8_t>& m) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < m.size(); ++i) n += m[i] != 0;
  return n;
}

TEST(IntelCircle, AreaWithinOneRingOfCells) {
  const double res = 0.1;
  const core::GridGeometry g{400, 400, res, {-20.0, -20.0}};
  for (const double r : {0.3, 1.0, 2.0, 2.5, 3.0, 7.3, 15.0})
    for (const core::Point2 c :
         {core::Point2{0.0, 0.0}, core::Point2{0.05, 0.05}, core::Point2{1.234, -3.21}, core::Point2{-0.5, 2.47}}) {
      core::Grid<std::uint8_t> m(g, 0);
      const std::size_t n = rasterise(IntelCircle{c, r, "avoidance", ""}, m);
      const double area = std::numbers::pi * r * r / (res * res);
      EXPECT_LE(std::fabs(static_cast<double>(n) - area), 2 * std::numbers::pi * r / res + 1)
          << "r " << r << " centre " << c.x << ", " << c.y << ": " << n << " cells, area " << area;
      EXPECT_EQ(countSet(m), n);
      // The cell-centre rule, cell by cell, around the circle.
      for (int y = 0; y < g.height; ++y)
        for (int x = 0; x < g.width; ++x) {
          const core::Point2 p = g.cellCenter(x, y);
          const double d2 = (p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y);
          if (std::fabs(std::sqrt(d2) - r) > 2 * res) continue;
          ASSERT_EQ(m(x, y) != 0, d2 <= r * r) << "r " << r << " cell " << x << ", " << y;
        }
    }
}

TEST(IntelCircle, ExactSmallCasesAndClipping) {
  const core::GridGeometry g{10, 10, 1.0, {0.0, 0.0}};
  core::Grid<std::uint8_t> m(g, 0);
  // Centred on a cell centre, radius 1: the centre cell and its 4 neighbours (boundary included).
  EXPECT_EQ(rasterise(IntelCircle{{4.5, 4.5}, 1.0, "avoidance", ""}, m), 5u);
  EXPECT_EQ(m(4, 4) + m(3, 4) + m(5, 4) + m(4, 3) + m(4, 5), 5);
  // Radius 0.9 on a cell corner: the 4 cells around it (centres 0.707 away).
  core::Grid<std::uint8_t> corner(g, 0);
  EXPECT_EQ(rasterise(IntelCircle{{2.0, 2.0}, 0.9, "avoidance", ""}, corner), 4u);
  // Partly off the grid: only the cells on it.
  core::Grid<std::uint8_t> edge(g, 0);
  // Centres (0.5, 0.5), (1.5, 0.5), (0.5, 1.5) are within 1.6 m of the corner; (1.5, 1.5) is 2.12 m.
  EXPECT_EQ(rasterise(IntelCircle{{0.0, 0.0}, 1.6, "avoidance", ""}, edge), 3u);
  EXPECT_EQ(edge(1, 0), 1);
  EXPECT_EQ(edge(0, 1), 1);
  EXPECT_EQ(edge(1, 1), 0);
  core::Grid<std::uint8_t> away(g, 0);
  EXPECT_EQ(rasterise(IntelCircle{{-50.0, 3.0}, 2.0, "avoidance", ""}, away), 0u);
  EXPECT_EQ(countSet(away), 0u);
}

TEST(IntelPolygon, TriangleByTheCellCentreRule) {
  // Legs along the axes, hypotenuse x + y = 10.2: centre (i + 0.5, j + 0.5) is in iff i + j <= 9.
  const core::GridGeometry g{20, 20, 1.0, {0.0, 0.0}};
  core::Grid<std::uint8_t> m(g, 0);
  const IntelPolygon tri{core::Polygon({{0.0, 0.0}, {10.2, 0.0}, {0.0, 10.2}}), "building", ""};
  EXPECT_EQ(rasterise(tri, m), 55u);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) ASSERT_EQ(m(x, y) != 0, x + y <= 9) << x << ", " << y;
}

TEST(IntelPolygon, DiamondAndOffsetGrid) {
  // |x - 10| + |y - 10| < 5.2 at 0.5 m cells with origin (0, 0): centres at (i + 0.5) / 2.
  const core::GridGeometry g{40, 40, 0.5, {0.0, 0.0}};
  core::Grid<std::uint8_t> m(g, 0);
  const IntelPolygon diamond{core::Polygon({{10.0, 4.8}, {15.2, 10.0}, {10.0, 15.2}, {4.8, 10.0}}), "avoidance", ""};
  std::size_t expected = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const core::Point2 p = g.cellCenter(x, y);
      expected += std::fabs(p.x - 10) + std::fabs(p.y - 10) < 5.2;
    }
  // Centres are (k + 0.5) * 0.5 - 10 = +-0.25, +-0.75, ...: |u| + |v| = 0.5 (p + q + 1) < 5.2,
  // p + q <= 9, so 4 * (10 * 11 / 2) = 220 cells.
  EXPECT_EQ(expected, 220u);
  EXPECT_EQ(rasterise(diamond, m), 220u);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const core::Point2 p = g.cellCenter(x, y);
      ASSERT_EQ(m(x, y) != 0, std::fabs(p.x - 10) + std::fabs(p.y - 10) < 5.2) << x << ", " << y;
    }
}

TEST(IntelPolygon, AgreesWithPolygonContainsOnRandomPolygons) {
  const core::GridGeometry g{90, 70, 0.13, {-1.7, 0.4}};
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(-3.0, 12.0), uy(-1.0, 10.0);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<core::Point2> v;
    const int n = 3 + trial % 9;  // self-intersecting ones too: the even-odd rule decides
    for (int i = 0; i < n; ++i) v.push_back({ux(rng), uy(rng)});
    const IntelPolygon p{core::Polygon(v), "avoidance", ""};
    core::Grid<std::uint8_t> m(g, 0);
    const std::size_t count = rasterise(p, m);
    std::size_t expected = 0;
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const bool in = p.polygon.contains(g.cellCenter(x, y));
        expected += in;
        ASSERT_EQ(m(x, y) != 0, in) << "trial " << trial << " cell " << x << ", " << y;
      }
    EXPECT_EQ(count, expected) << trial;
  }
}

void expectError(const std::string& yaml, const std::vector<std::string>& parts) {
  auto s = parseIntel(yaml, "intel/zones.yaml");
  ASSERT_FALSE(s) << yaml;
  for (const auto& p : parts)
    EXPECT_NE(s.error().message.find(p), std::string::npos) << s.error().message << "\nlacks: " << p;
}

TEST(IntelYaml, ParsesCirclesAndPolygons) {
  auto intel = parseIntel(
      "description: site Q\n"
      "circles:\n"
      "  - {center: [12.0, 4.5], radius: 2.5, name: zod_1}\n"
      "  - center: [1, 2]\n"
      "    radius: 3\n"
      "    feature: danger\n"
      "polygons:\n"
      "  - vertices: [[0, 0], [8, 0], [8, 5], [0, 5]]\n"
      "    feature: building\n",
      "zones.yaml");
  ASSERT_TRUE(intel) << intel.error().message;
  EXPECT_EQ(intel->description, "site Q");
  ASSERT_EQ(intel->circles.size(), 2u);
  EXPECT_DOUBLE_EQ(intel->circles[0].center.x, 12.0);
  EXPECT_DOUBLE_EQ(intel->circles[0].center.y, 4.5);
  EXPECT_DOUBLE_EQ(intel->circles[0].radius_m, 2.5);
  EXPECT_EQ(intel->circles[0].feature, "avoidance");  // the default
  EXPECT_EQ(intel->circles[0].name, "zod_1");
  EXPECT_EQ(intel->circles[1].feature, "danger");
  ASSERT_EQ(intel->polygons.size(), 1u);
  EXPECT_EQ(intel->polygons[0].polygon.size(), 4u);
  EXPECT_DOUBLE_EQ(intel->polygons[0].polygon.area(), 40.0);
  EXPECT_EQ(intel->features(), (std::vector<std::string>{"avoidance", "building", "danger"}));

  auto empty = parseIntel("", "empty.yaml");
  ASSERT_TRUE(empty) << empty.error().message;
  EXPECT_TRUE(empty->empty());
}

TEST(IntelYaml, ErrorsNameFileLineAndKey) {
  expectError("circles:\n  - {center: [1, 2], radius: 2, colour: red}\n",
              {"intel/zones.yaml:2", "circles[0].colour", "unknown key 'colour'"});
  expectError("circles:\n  - center: [1, 2]\n    radius: -1\n",
              {"intel/zones.yaml:3", "circles[0].radius", "in (0, 1e5]", "-1"});
  // 1e308 made the zone vanish from the map; a centre beyond 1e7 m is a corrupted number.
  expectError("circles:\n  - center: [1, 2]\n    radius: 1e308\n",
              {"intel/zones.yaml:3", "circles[0].radius", "in (0, 1e5]", "1e308"});
  expectError("circles:\n  - center: [1e308, 2]\n    radius: 3\n",
              {"intel/zones.yaml:2", "circles[0].center", "within +-1e7", "1e308"});
  expectError("circles:\n  - center: [1, 2, 3]\n    radius: 1\n",
              {"intel/zones.yaml:2", "circles[0].center", "[x, y]"});
  expectError("circles:\n  - radius: 1\n", {"intel/zones.yaml:2", "circles[0]", "missing key 'center'"});
  expectError("circles:\n  - {center: [1, 2], radius: 1, feature: bias}\n",
              {"intel/zones.yaml:2", "circles[0].feature"});
  expectError("circles:\n  - {center: [1, 2], radius: 1}\n  - [3, 4]\n", {"intel/zones.yaml:3", "circles[1]"});
  expectError("polygons:\n  - vertices: [[0, 0], [1, 1]]\n",
              {"intel/zones.yaml:2", "polygons[0].vertices", "at least 3"});
  expectError("polygons:\n  - vertices: [[0, 0], [1, 1], [2, 2]]\n",
              {"intel/zones.yaml:2", "polygons[0].vertices", "no area"});
  expectError("polygons:\n  - vertices: [[0, 0], [1, 0], [1, x]]\n", {"intel/zones.yaml:2", "polygons[0].vertices"});
  expectError("zones:\n  - {center: [1, 2], radius: 1}\n", {"intel/zones.yaml:1", "zones", "unknown key"});
  expectError("circles: {center: [1, 2]}\n", {"intel/zones.yaml:1", "circles", "a list"});
  expectError("circles:\n  - {center: [1, 2], radius: 1, radius: 2}\n", {"intel/zones.yaml:2", "radius", "twice"});
  expectError("circles: [\n", {"intel/zones.yaml", "malformed YAML"});
  auto missing = loadIntel("/nonexistent/zones.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/zones.yaml"), std::string::npos);
}

TEST(IntelMaps, RasteriseAndAddToMaps) {
  const core::GridGeometry g{20, 20, 1.0, {0.0, 0.0}};
  Intel intel;
  intel.circles.push_back({{4.5, 4.5}, 1.0, "avoidance", "a"});
  intel.circles.push_back({{14.5, 14.5}, 1.0, "avoidance", "b"});
  intel.polygons.push_back({core::Polygon::rectangle(0.0, 3.0, 10.0, 12.0), "building", ""});
  const BinaryMaps maps = rasteriseIntel(intel, g);
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(countSet(maps.at("avoidance")), 10u);
  EXPECT_EQ(countSet(maps.at("building")), 6u);

  BinaryMaps sensed;
  sensed.emplace("avoidance", core::Grid<std::uint8_t>(g, 0));
  sensed.at("avoidance")(0, 0) = 1;
  ASSERT_TRUE(addIntel(intel, g, sensed));
  EXPECT_EQ(countSet(sensed.at("avoidance")), 11u);  // ORed in, the sensed cell kept
  EXPECT_EQ(countSet(sensed.at("building")), 6u);    // created

  BinaryMaps other;
  other.emplace("building", core::Grid<std::uint8_t>(core::GridGeometry{5, 5, 1.0, {0.0, 0.0}}, 0));
  auto s = addIntel(intel, g, other);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("map 'building'"), std::string::npos) << s.error().message;
}

TEST(IntelMaps, ZonesOfDangerInTheStandardStack) {
  const core::GridGeometry g{40, 40, 0.25, {0.0, 0.0}};
  BinaryMaps maps;
  for (const char* n : {"obstacle", "road", "grass"}) maps.emplace(n, core::Grid<std::uint8_t>(g, 0));
  Intel intel;
  intel.circles.push_back({{5.0, 5.0}, 2.0, "avoidance", "zod"});
  ASSERT_TRUE(addIntel(intel, g, maps));
  FeatureSet set;
  set.name = "standard";
  for (const char* n : {"obstacle", "road", "grass", "avoidance"}) set.maps.push_back({n, {1, 2, 3, 4}, false, true});
  auto stack = buildFeatureStack(set, maps);
  ASSERT_TRUE(stack) << stack.error().message;
  const std::size_t a = *stack->indexOf("avoidance"), a4 = *stack->indexOf("avoidance_blur4");
  EXPECT_EQ(stack->value(a, 20, 20), 1.0f);     // the zone's centre
  EXPECT_GT(stack->value(a4, 20, 20), 0.999f);  // 8 cells deep inside the zone (its corners reach out)
  EXPECT_EQ(stack->value(a, 0, 39), 0.0f);
  EXPECT_EQ(stack->value(a4, 0, 39), 0.0f);
  // Just outside the 8-cell radius the blurred copy is between 0 and 1.
  const float edge = stack->value(a4, 29, 20);
  EXPECT_GT(edge, 0.0f);
  EXPECT_LT(edge, 0.5f);
}

}  // namespace
}  // namespace latnav::perception
