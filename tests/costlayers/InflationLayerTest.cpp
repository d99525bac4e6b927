// InflationLayer against a brute-force distance search: every cell's cost is costAt() of the
// exact distance to the nearest lethal cell, for radii on both the 16- and the 32-bit path, on
// windows touching every border and on masters with no lethal cell at all.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "latnav/costlayers/InflationLayer.hpp"

namespace latnav::costlayers {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

core::CostGrid randomMaster(const core::GridGeometry& g, double lethalFraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  core::CostGrid m(g, 0.0f);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double r = u(rng);
    m[i] = r < lethalFraction ? kInf : (r < lethalFraction + 0.1 ? kNaN : static_cast<float>(5 * u(rng)));
  }
  return m;
}

// The layer's documented rule, evaluated by trying every lethal cell.
float bruteForce(const InflationLayer& layer, const core::CostGrid& master, int x, int y) {
  long best = -1;
  for (int yy = 0; yy < master.height(); ++yy)
    for (int xx = 0; xx < master.width(); ++xx)
      if (master(xx, yy) == kInf) {
        const long k = static_cast<long>(xx - x) * (xx - x) + static_cast<long>(yy - y) * (yy - y);
        if (best < 0 || k < best) best = k;
      }
  if (best < 0) return kNaN;
  return layer.costAt(std::sqrt(static_cast<double>(best)) * master.resolution());
}

struct Case {
  double radius_m, inscribed_m, resolution_m, lethalFraction;
};

TEST(InflationLayer, EqualsBruteForceDistanceSearch) {
  // reach = ceil(radius / resolution): 3, 10, 11 (16-bit squared distances) and 130 (32-bit).
  const std::vector<Case> cases{
      {0.3, 0.1, 0.1, 0.02}, {0.5, 0.2, 0.05, 0.01}, {0.52, 0.0, 0.05, 0.003}, {13.0, 2.0, 0.1, 0.002}};
  unsigned seed = 1;
  for (const Case& c : cases) {
    InflationLayer::Params p;
    p.inflationRadius_m = c.radius_m;
    p.inscribedRadius_m = c.inscribed_m;
    p.costScalingFactor = 2.5;
    InflationLayer layer("inflation", p);
    const core::GridGeometry g{73, 61, c.resolution_m, {0.0, 0.0}};
    ASSERT_TRUE(layer.configure(g));
    EXPECT_EQ(layer.influenceRadiusCells(), static_cast<int>(std::ceil(c.radius_m / c.resolution_m)));
    const core::CostGrid master = randomMaster(g, c.lethalFraction, seed++);
    layer.update(master, CellWindow::all(g));
    int lethal = 0, inflated = 0, unknown = 0;
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const float expected = bruteForce(layer, master, x, y);
        ASSERT_TRUE(sameBits(layer.costs()(x, y), expected))
            << "radius " << c.radius_m << " at " << x << "," << y << ": " << layer.costs()(x, y) << " vs " << expected;
        lethal += expected == kInf;
        inflated += expected < kInf;
        unknown += expected != expected;
      }
    // Each case exercises lethal, inflated and out-of-radius cells.
    EXPECT_GT(lethal, 0);
    EXPECT_GT(inflated, 0);
    if (c.radius_m < 1.0) {
      EXPECT_GT(unknown, 0);
    }
    // Windows at the borders and inside read the master around them and give the same costs.
    for (const CellWindow w : {CellWindow{0, 0, 9, 61}, CellWindow{60, 50, 73, 61}, CellWindow{20, 10, 41, 33}}) {
      InflationLayer windowed("inflation", p);
      ASSERT_TRUE(windowed.configure(g));
      windowed.update(master, w);
      for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x) ASSERT_TRUE(sameBits(windowed.costs()(x, y), layer.costs()(x, y)));
    }
  }
}

TEST(InflationLayer, NoLethalCellMeansNoInformation) {
  InflationLayer::Params p;
  p.inflationRadius_m = 0.4;
  p.inscribedRadius_m = 0.1;
  InflationLayer layer("inflation", p);
  const core::GridGeometry g{30, 20, 0.1, {0.0, 0.0}};
  ASSERT_TRUE(layer.configure(g));
  core::CostGrid master(g, 3.0f);
  master(4, 4) = kNaN;
  layer.update(master, CellWindow::all(g));
  for (float v : layer.costs().values()) EXPECT_TRUE(std::isnan(v));
}

TEST(InflationLayer, InscribedLethalBandIsLethal) {
  InflationLayer::Params p;
  p.inflationRadius_m = 0.5;
  p.inscribedRadius_m = 0.2;
  p.inscribedLethal = true;
  InflationLayer layer("inflation", p);
  const core::GridGeometry g{21, 21, 0.1, {0.0, 0.0}};
  ASSERT_TRUE(layer.configure(g));
  core::CostGrid master(g, 0.0f);
  master(10, 10) = kInf;
  layer.update(master, CellWindow::all(g));
  EXPECT_EQ(layer.costs()(12, 10), kInf);  // 0.2 m
  EXPECT_EQ(layer.costs()(11, 11), kInf);  // 0.14 m
  EXPECT_LT(layer.costs()(12, 11), kInf);  // 0.22 m
  EXPECT_NEAR(layer.costs()(15, 10), 100.0 * std::exp(-3.0 * 0.3), 1e-3);
  EXPECT_TRUE(std::isnan(layer.costs()(16, 10)));
}

TEST(InflationLayer, RejectsARadiusBeyondItsTable) {
  InflationLayer::Params p;
  p.inflationRadius_m = 200.0;
  p.inscribedRadius_m = 0.0;
  InflationLayer layer("inflation", p);
  auto s = layer.configure(core::GridGeometry{10, 10, 0.05, {0.0, 0.0}});
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("more than 1024 cells"), std::string::npos) << s.error().message;
}

}  // namespace
}  // namespace latnav::costlayers
