// LogOddsLayer: exact ray casting against analytic cases and a brute-force crossing test,
// log-odds arithmetic, the opacity cost, lethal hits, windows, point clouds, the registry.
#include "latnav/costlayers/LogOddsLayer.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <utility>

#include "latnav/costlayers/LayerRegistry.hpp"
#include "latnav/io/PcdFile.hpp"

namespace latnav::costlayers {
namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

constexpr float kInf = std::numeric_limits<float>::infinity();
using Cell = std::pair<int, int>;

bool same(float a, float b) { return (a != a && b != b) || a == b; }

// Layers are not movable (CostLayer is not copyable): the tests hold them by pointer.
std::unique_ptr<LogOddsLayer> makeLayer(const core::GridGeometry& g, LogOddsLayer::Params p = {}) {
  auto layer = std::make_unique<LogOddsLayer>("obstacles", p);
  EXPECT_TRUE(layer->configure(g));
  return layer;
}

// Cells with any evidence, and the one with the hit (if any).
std::set<Cell> touchedCells(const LogOddsLayer& layer) {
  std::set<Cell> out;
  for (int y = 0; y < layer.geometry().height; ++y)
    for (int x = 0; x < layer.geometry().width; ++x)
      if (layer.hits(x, y) + layer.passes(x, y) > 0) out.insert({x, y});
  return out;
}

io::LaserScan oneBeamScan(core::Pose2 pose, float range, double rangeMax = 30.0) {
  io::LaserScan s;
  s.sensorPose = pose;
  s.angleMin_rad = 0.0;
  s.angleIncrement_rad = 0.0;
  s.rangeMax_m = rangeMax;
  s.ranges_m = {range};
  return s;
}

TEST(LogOddsLayer, WallInFrontOfTheSensorFreeBeforeHitAtUnknownBehind) {
  // 0.1 m cells; the sensor in the centre of cell (5, 20); a wall filling column 20 (x in [2.0, 2.1)).
  const core::GridGeometry g{40, 41, 0.1, {0.0, 0.0}};
  auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
  io::LaserScan scan;
  scan.sensorPose = {0.55, 2.05, 0.0};
  scan.angleMin_rad = -0.35;
  scan.angleIncrement_rad = 0.035;  // 21 beams over +-20 degrees
  scan.rangeMax_m = 30.0;
  for (int i = 0; i < 21; ++i) scan.ranges_m.push_back(static_cast<float>(1.5 / std::cos(-0.35 + 0.035 * i)));
  layer.integrateScan(scan);
  layer.update(core::CostGrid(), CellWindow::all(g));
  std::uint32_t hits = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (x < 20) {
        EXPECT_EQ(layer.hits(x, y), 0u) << "free before the wall at " << x << "," << y;
      } else if (x == 20) {
        hits += layer.hits(x, y);
      } else {
        EXPECT_EQ(layer.hits(x, y) + layer.passes(x, y), 0u) << "behind the wall at " << x << "," << y;
        EXPECT_TRUE(std::isnan(layer.costs()(x, y))) << "unknown behind the wall";
      }
    }
  EXPECT_EQ(hits, 21u);
  EXPECT_EQ(layer.counters().beams, 21u);
  // Straight ahead: cells 5..19 of row 20 are crossed by the middle beam; the wall cell is hit.
  for (int x = 5; x < 20; ++x) {
    EXPECT_GE(layer.passes(x, 20), 1u) << x;
    EXPECT_LT(layer.logOdds(x, 20), 0.0f) << x;
    EXPECT_LT(layer.costs()(x, 20), 100.0f / 3.0f + 1e-4f) << x;
  }
  EXPECT_EQ(layer.hits(20, 20), 1u);
  EXPECT_FLOAT_EQ(layer.logOdds(20, 20), 0.85f);
  EXPECT_FLOAT_EQ(layer.costs()(20, 20), 100.0f * 2.0f / 3.0f);  // (1 + 1) / (1 + 0 + 2)
}

// Issue 19: a sensor 1e308 m away crashed the ray casting (the cell arithmetic overflowed), and
// a return longer than any distance to the grid is a pass through it, not a hit beyond it.
TEST(LogOddsLayer, FarSensorsAndHugeRangesLeaveTheGridAsTheyShould) {
  const core::GridGeometry g{20, 20, 0.5, {0.0, 0.0}};
  LogOddsLayer::Params p;
  p.maxRange_m = std::numeric_limits<double>::infinity();
  auto layer = makeLayer(g, p);
  for (double far : {1e308, -1e308, 1e12})
    for (const core::Pose2& pose : {core::Pose2{far, 5.0, 0.0}, core::Pose2{5.0, far, 0.0}}) {
      layer->integrateScan(oneBeamScan(pose, 1.0f, std::numeric_limits<double>::infinity()));
      layer->integrateScan(oneBeamScan(pose, 1e30f, std::numeric_limits<double>::infinity()));
    }
  EXPECT_TRUE(touchedCells(*layer).empty());
  // From inside the grid, a 1e30 m return crosses row 10 to the border and hits nothing.
  layer->integrateScan(oneBeamScan({0.25, 5.25, 0.0}, 1e30f, std::numeric_limits<double>::infinity()));
  const auto touched = touchedCells(*layer);
  EXPECT_EQ(touched.size(), 20u);
  for (int x = 0; x < 20; ++x) {
    EXPECT_EQ(layer->hits(x, 10), 0u) << x;
    EXPECT_EQ(layer->passes(x, 10), 1u) << x;
  }
}

TEST(LogOddsLayer, DiagonalBeamVisitsExactlyTheCellsItCrosses) {
  const core::GridGeometry g{10, 10, 1.0, {0.0, 0.0}};
  {  // 45 degrees through cell corners: the diagonal cells only, never the side cells.
    auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
    layer.integrateBeam({0.5, 0.5}, {5.5, 5.5}, true);
    EXPECT_EQ(touchedCells(layer), (std::set<Cell>{{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}, {5, 5}}));
    for (int k = 0; k < 5; ++k) EXPECT_EQ(layer.passes(k, k), 1u);
    EXPECT_EQ(layer.hits(5, 5), 1u);
    EXPECT_EQ(layer.passes(5, 5), 0u);
    EXPECT_EQ(layer.counters().cellVisits, 6u);
  }
  {  // The same backwards.
    auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
    layer.integrateBeam({5.5, 5.5}, {0.5, 0.5}, true);
    EXPECT_EQ(touchedCells(layer), (std::set<Cell>{{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}, {5, 5}}));
    EXPECT_EQ(layer.hits(0, 0), 1u);
  }
  {  // Slope 1/2: y = 0.5 + (x - 0.5) / 2 crosses 4 + 2 borders, 7 cells.
    auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
    layer.integrateBeam({0.5, 0.5}, {4.5, 2.5}, true);
    EXPECT_EQ(touchedCells(layer), (std::set<Cell>{{0, 0}, {1, 0}, {1, 1}, {2, 1}, {3, 1}, {3, 2}, {4, 2}}));
    EXPECT_EQ(layer.hits(4, 2), 1u);
  }
  {  // Steep (y-major), downwards and to the left: slope -3.
    auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
    layer.integrateBeam({3.5, 8.5}, {2.5, 5.5}, true);
    // x = 3.5 - (8.5 - y) / 3 passes the corner (3, 7) exactly: rows 8 and 7 in column 3, rows 6
    // and 5 in column 2, and neither (2, 7) nor (3, 6).
    EXPECT_EQ(touchedCells(layer), (std::set<Cell>{{3, 8}, {3, 7}, {2, 6}, {2, 5}}));
    EXPECT_EQ(layer.hits(2, 5), 1u);
  }
}

// Length of the part of segment a-b (grid units) inside the closed cell box.
double crossing(double ax, double ay, double bx, double by, int cx, int cy) {
  double t0 = 0, t1 = 1;
  const double d[2] = {bx - ax, by - ay};
  const double a[2] = {ax, ay};
  const int c[2] = {cx, cy};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (a[k] < c[k] || a[k] > c[k] + 1) return -1;
      continue;
    }
    double lo = (c[k] - a[k]) / d[k], hi = (c[k] + 1 - a[k]) / d[k];
    if (lo > hi) std::swap(lo, hi);
    t0 = std::max(t0, lo);
    t1 = std::min(t1, hi);
  }
  return t1 < t0 ? -1 : (t1 - t0) * std::hypot(d[0], d[1]);
}

TEST(LogOddsLayer, RandomBeamsVisitTheCellsABruteForceCrossingTestFinds) {
  // 30 x 20 cells of 0.1 m; segments start and end anywhere in a box 50 % larger than the grid,
  // so many are clipped at the border or start off the grid.
  const core::GridGeometry g{30, 20, 0.1, {-0.7, 0.3}};
  auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
  std::mt19937 rng(20240607);
  std::uniform_real_distribution<double> ux(-0.7 - 0.75, -0.7 + 3.75), uy(0.3 - 0.5, 0.3 + 2.5);
  int withHit = 0, clipped = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    layer.clearEvidence();
    const core::Point2 a{ux(rng), uy(rng)}, b{ux(rng), uy(rng)};
    layer.integrateBeam(a, b, true);
    const double ax = (a.x - g.origin.x) / g.resolution_m, ay = (a.y - g.origin.y) / g.resolution_m;
    const double bx = (b.x - g.origin.x) / g.resolution_m, by = (b.y - g.origin.y) / g.resolution_m;
    const auto endCell = g.worldToCell(b);
    std::uint32_t hits = 0;
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const double len = crossing(ax, ay, bx, by, x, y);
        const std::uint32_t n = layer.hits(x, y) + layer.passes(x, y);
        hits += layer.hits(x, y);
        ASSERT_LE(n, 1u) << "a beam visits a cell at most once (trial " << trial << ")";
        if (len > 1e-9) {
          ASSERT_EQ(n, 1u) << "missed a crossed cell " << x << "," << y << " in trial " << trial;
        }
        if (n == 1) {
          ASSERT_GE(len, -1e-9) << "visited a cell it does not touch " << x << "," << y << " trial " << trial;
        }
      }
    if (endCell) {
      ++withHit;
      ASSERT_EQ(hits, 1u) << trial;
      EXPECT_EQ(layer.hits(endCell->x, endCell->y), 1u) << trial;
    } else {
      ++clipped;
      ASSERT_EQ(hits, 0u) << "a beam ending off the grid hits nothing (trial " << trial << ")";
    }
  }
  EXPECT_GT(withHit, 500);
  EXPECT_GT(clipped, 500);
}

// The column walk also updates the cell beside each one (with nothing added where the beam does
// not reach it): along the last column and the top row that neighbour is the next row's first
// cell or storage past the grid. Those beams must still touch exactly their own cells, and the
// evidence grid must agree with the per-cell accessors.
TEST(LogOddsLayer, BeamsAlongTheTopRowAndTheLastColumnTouchOnlyTheirCells) {
  const core::GridGeometry g{7, 5, 1.0, {0.0, 0.0}};
  auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
  layer.integrateBeam({6.5, 0.5}, {6.5, 4.5}, true);  // up the last column
  EXPECT_EQ(touchedCells(layer), (std::set<Cell>{{6, 0}, {6, 1}, {6, 2}, {6, 3}, {6, 4}}));
  layer.integrateBeam({0.5, 4.5}, {6.5, 4.5}, false);  // along the top row
  layer.integrateBeam({6.9, 0.2}, {6.2, 4.9}, true);   // steep, inside the last column
  layer.integrateBeam({0.2, 4.9}, {6.9, 4.1}, true);   // shallow, inside the top row
  std::set<Cell> expected;
  for (int y = 0; y < 5; ++y) expected.insert({6, y});
  for (int x = 0; x < 7; ++x) expected.insert({x, 4});
  EXPECT_EQ(touchedCells(layer), expected);
  EXPECT_EQ(layer.hits(6, 4), 3u);
  EXPECT_EQ(layer.passes(6, 4), 1u);
  EXPECT_EQ(layer.counters().cellVisits, 5u + 7u + 5u + 7u);
  const core::Grid<CellEvidence> all = layer.evidence();
  EXPECT_EQ(all.geometry(), g);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      EXPECT_EQ(all(x, y).hits, layer.hits(x, y));
      EXPECT_EQ(all(x, y).passes, layer.passes(x, y));
      EXPECT_EQ(all(x, y).logOdds, layer.logOdds(x, y));
      EXPECT_EQ(layer.cell(g.index(x, y)).passes, layer.passes(x, y));
    }
}

TEST(LogOddsLayer, BeamsAreClippedAtTheBorder) {
  const core::GridGeometry g{10, 5, 1.0, {0.0, 0.0}};
  auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
  layer.integrateBeam({-3.5, 2.5}, {4.5, 2.5}, true);  // sensor off the grid
  EXPECT_EQ(touchedCells(layer), (std::set<Cell>{{0, 2}, {1, 2}, {2, 2}, {3, 2}, {4, 2}}));
  EXPECT_EQ(layer.hits(4, 2), 1u);
  layer.clearEvidence();
  layer.integrateBeam({6.5, 1.5}, {16.5, 1.5}, true);  // end off the grid: passes to the border, no hit
  EXPECT_EQ(touchedCells(layer), (std::set<Cell>{{6, 1}, {7, 1}, {8, 1}, {9, 1}}));
  EXPECT_EQ(layer.hits(9, 1), 0u);
  layer.clearEvidence();
  layer.integrateBeam({-1.0, 7.0}, {20.0, 9.0}, true);  // never on the grid
  EXPECT_TRUE(touchedCells(layer).empty());
  EXPECT_EQ(layer.counters().beams, 0u);
}

TEST(LogOddsLayer, MaxRangeReadingsClearOnlyUpToTheClearingRange) {
  LogOddsLayer::Params p;
  p.maxRange_m = 5.0;
  p.clearingRange_m = 2.0;
  const core::GridGeometry g{100, 3, 0.1, {0.0, 0.0}};
  const core::Pose2 sensor{0.05, 0.15, 0.0};  // centre of cell (0, 1), looking along +x
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (float r : {5.0f, 7.5f, kInf, nan}) {
    auto layerOwner = makeLayer(g, p);
  LogOddsLayer& layer = *layerOwner;
    layer.integrateScan(oneBeamScan(sensor, r));
    for (int x = 0; x < 100; ++x) {
      EXPECT_EQ(layer.hits(x, 1), 0u) << "no return: no hit (r = " << r << ")";
      // The beam ends at x = 2.05 m, in cell 20.
      EXPECT_EQ(layer.passes(x, 1), x <= 20 ? 1u : 0u) << "r = " << r << ", cell " << x;
    }
  }
  {  // Just under the maximum: a return.
    auto layerOwner = makeLayer(g, p);
  LogOddsLayer& layer = *layerOwner;
    layer.integrateScan(oneBeamScan(sensor, 4.9f));
    EXPECT_EQ(layer.hits(49, 1), 1u);
    EXPECT_EQ(layer.passes(48, 1), 1u);
  }
  {  // The scan's own maximum applies when it is smaller than the layer's.
    auto layerOwner = makeLayer(g, p);
  LogOddsLayer& layer = *layerOwner;
    layer.integrateScan(oneBeamScan(sensor, 4.0f, 4.0));
    EXPECT_EQ(layer.hits(40, 1), 0u);
    EXPECT_EQ(layer.passes(20, 1), 1u);
    EXPECT_EQ(layer.passes(21, 1), 0u);
  }
  {  // Readings <= 0 carry no information.
    auto layerOwner = makeLayer(g, p);
  LogOddsLayer& layer = *layerOwner;
    layer.integrateScan(oneBeamScan(sensor, 0.0f));
    layer.integrateScan(oneBeamScan(sensor, -1.0f));
    EXPECT_TRUE(touchedCells(layer).empty());
  }
}

TEST(LogOddsLayer, LogOddsAddAndClamp) {
  const core::GridGeometry g{20, 1, 1.0, {0.0, 0.0}};
  auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
  auto hitCell5 = [&] { layer.integrateBeam({0.5, 0.5}, {5.5, 0.5}, true); };
  auto passCell5 = [&] { layer.integrateBeam({0.5, 0.5}, {8.5, 0.5}, true); };
  hitCell5();
  EXPECT_FLOAT_EQ(layer.logOdds(5, 0), 0.85f);
  passCell5();
  EXPECT_FLOAT_EQ(layer.logOdds(5, 0), 0.45f);
  for (int i = 0; i < 10; ++i) hitCell5();
  EXPECT_FLOAT_EQ(layer.logOdds(5, 0), 3.5f) << "clamped at l_max";
  passCell5();
  EXPECT_FLOAT_EQ(layer.logOdds(5, 0), 3.1f) << "clamping forgets the excess";
  EXPECT_EQ(layer.hits(5, 0), 11u);
  EXPECT_EQ(layer.passes(5, 0), 2u);
  // Cells 1..4 saw 13 passes: clamped at l_min.
  EXPECT_FLOAT_EQ(layer.logOdds(3, 0), -2.0f);
  EXPECT_EQ(layer.passes(3, 0), 13u);
  passCell5();  // the third beam to cell 8: three hits there
  EXPECT_FLOAT_EQ(layer.logOdds(8, 0), 2.55f);
  const auto grid = layer.logOddsGrid();
  EXPECT_FLOAT_EQ(grid(5, 0), 2.7f);
  const auto occ = layer.occupancy();
  EXPECT_EQ(occ(5, 0), 1);   // 2.7 >= 0.619
  EXPECT_EQ(occ(3, 0), 0);   // free
  EXPECT_EQ(occ(15, 0), 0);  // never observed
}

TEST(LogOddsLayer, HalfTransparentCellCostsTheMiddleForAnyBeamCount) {
  for (float alpha : {1.0f, 0.5f, 4.0f}) {
    for (int beams : {10, 1000}) {
      LogOddsLayer::Params p;
      p.alpha = alpha;
      const core::GridGeometry g{30, 1, 0.1, {0.0, 0.0}};
      auto layerOwner = makeLayer(g, p);
  LogOddsLayer& layer = *layerOwner;
      for (int i = 0; i < beams; ++i)  // half end in cell 10, half pass it and end in cell 20
        layer.integrateBeam({0.05, 0.05}, {i % 2 == 0 ? 1.05 : 2.05, 0.05}, true);
      layer.update(core::CostGrid(), CellWindow::all(g));
      EXPECT_EQ(layer.hits(10, 0), static_cast<std::uint32_t>(beams / 2));
      EXPECT_EQ(layer.passes(10, 0), static_cast<std::uint32_t>(beams / 2));
      EXPECT_EQ(layer.opacity(10, 0), 0.5f);
      EXPECT_EQ(layer.costs()(10, 0), 50.0f) << beams << " beams, alpha " << alpha;
      // A cell crossed by every beam: cost maxCost * alpha / (n + 2 alpha), falling with evidence.
      EXPECT_NEAR(layer.costs()(5, 0), 100.0 * alpha / (beams + 2.0 * alpha), 1e-4);
      // Cell 20 stops every beam that reaches it: lethal once (h + alpha) / (h + 2 alpha) >= 0.8.
      EXPECT_EQ(layer.costs()(20, 0), layer.costFor(static_cast<std::uint32_t>(beams / 2), 0));
      if (alpha <= 1.0f) {
        EXPECT_EQ(layer.costs()(20, 0), kInf);
      }
    }
  }
}

TEST(LogOddsLayer, LethalNeedsOpacityAndMinHits) {
  LogOddsLayer::Params p;
  p.lethalOpacity = 0.6f;
  p.minHitsLethal = 3;
  const core::GridGeometry g{10, 1, 1.0, {0.0, 0.0}};
  auto layerOwner = makeLayer(g, p);
  LogOddsLayer& layer = *layerOwner;
  EXPECT_FLOAT_EQ(layer.costFor(2, 0), 75.0f) << "opacity 3/4 but only 2 hits";
  EXPECT_EQ(layer.costFor(3, 0), kInf);
  EXPECT_FLOAT_EQ(layer.costFor(3, 3), 50.0f) << "3 hits but opacity 1/2 < 0.6";
  EXPECT_EQ(layer.costFor(6, 3), kInf) << "opacity 7/11 >= 0.6";
  EXPECT_TRUE(std::isnan(layer.costFor(0, 0)));
  for (int i = 0; i < 2; ++i) layer.integrateBeam({0.5, 0.5}, {4.5, 0.5}, true);
  layer.update(core::CostGrid(), CellWindow::all(g));
  EXPECT_FLOAT_EQ(layer.costs()(4, 0), 75.0f);
  layer.integrateBeam({0.5, 0.5}, {4.5, 0.5}, true);
  layer.update(core::CostGrid(), CellWindow::all(g));
  EXPECT_EQ(layer.costs()(4, 0), kInf);
  p.minHitsLethal = 0;
  auto eagerOwner = makeLayer(g, p);
  LogOddsLayer& eager = *eagerOwner;
  EXPECT_EQ(eager.costFor(1, 0), kInf) << "without minHits one hit (opacity 2/3) is lethal";
}

TEST(LogOddsLayer, UpdateWritesOnlyInsideItsWindowAndIsIdempotent) {
  const core::GridGeometry g{60, 50, 0.1, {-3.0, -2.5}};
  auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-core::kPi, core::kPi), len(0.2, 4.0);
  auto spray = [&](int n) {
    for (int i = 0; i < n; ++i) {
      const double a = ang(rng), r = len(rng);
      layer.integrateBeam({0.0, 0.0}, {r * std::cos(a), r * std::sin(a)}, i % 3 != 0);
    }
  };
  spray(400);
  layer.update(core::CostGrid(), CellWindow::all(g));
  const core::CostGrid before = layer.costs();
  for (float v : before.values()) EXPECT_TRUE(v != v || v >= 0.0f);
  spray(400);
  const CellWindow w{12, 9, 41, 33};
  layer.update(core::CostGrid(), w);
  const core::CostGrid after = layer.costs();
  int changedInside = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (w.contains(x, y)) {
        EXPECT_TRUE(same(after(x, y), layer.costFor(layer.hits(x, y), layer.passes(x, y)))) << x << "," << y;
        changedInside += same(after(x, y), before(x, y)) ? 0 : 1;
      } else {
        EXPECT_TRUE(same(after(x, y), before(x, y))) << "wrote outside the window at " << x << "," << y;
      }
    }
  EXPECT_GT(changedInside, 100);
  layer.update(core::CostGrid(), w);
  for (std::size_t i = 0; i < after.size(); ++i) EXPECT_TRUE(same(layer.costs()[i], after[i])) << "idempotent at " << i;
  // Windows partly or wholly off the grid are clipped.
  layer.update(core::CostGrid(), CellWindow{-10, -10, 5, 5});
  layer.update(core::CostGrid(), CellWindow{100, 100, 120, 130});
}

TEST(LogOddsLayer, DirtyWindowBoundsTheTouchedCells) {
  const core::GridGeometry g{40, 30, 0.1, {0.0, 0.0}};
  auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
  EXPECT_TRUE(layer.dirtyWindow().empty());
  layer.integrateBeam({0.55, 0.55}, {2.05, 1.25}, true);
  layer.integrateBeam({0.55, 0.55}, {0.25, 2.45}, true);
  const std::set<Cell> cells = touchedCells(layer);
  CellWindow bbox{1000, 1000, -1, -1};
  for (auto [x, y] : cells) bbox = {std::min(bbox.x0, x), std::min(bbox.y0, y), std::max(bbox.x1, x + 1), std::max(bbox.y1, y + 1)};
  EXPECT_EQ(layer.dirtyWindow(), bbox);
  EXPECT_EQ(bbox, (CellWindow{2, 5, 21, 25}));
  layer.update(core::CostGrid(), CellWindow{0, 0, 10, 10});
  EXPECT_EQ(layer.dirtyWindow(), bbox) << "a window that does not cover it leaves it dirty";
  layer.update(core::CostGrid(), layer.dirtyWindow());
  EXPECT_TRUE(layer.dirtyWindow().empty());
}

TEST(LogOddsLayer, PointCloudsUseTheHeightBandAndTheSensorFrame) {
  LogOddsLayer::Params p;
  p.minZ_m = 0.1;
  p.maxZ_m = 1.5;
  p.maxRange_m = 5.0;
  p.clearingRange_m = 1.0;
  const core::GridGeometry g{100, 100, 0.1, {0.0, 0.0}};
  auto layerOwner = makeLayer(g, p);
  LogOddsLayer& layer = *layerOwner;
  io::PointCloud world;
  world.sensorPose = {2.05, 2.05, 0.3};
  world.points = {{3.05f, 2.05f, 0.05f},   // below the band: ignored
                  {3.05f, 2.05f, 1.0f},    // in the band: hit at cell (30, 20)
                  {2.05f, 3.05f, 1.6f},    // above the band: ignored
                  {8.05f, 2.05f, 0.5f}};   // 6 m away: beyond max range, clears 1 m
  layer.integratePointCloud(world);
  EXPECT_EQ(layer.hits(30, 20), 1u);
  EXPECT_EQ(layer.passes(20, 30) + layer.hits(20, 30), 0u);
  EXPECT_EQ(layer.passes(25, 20), 2u) << "crossed by the hit beam and the clearing beam";
  EXPECT_EQ(layer.passes(31, 20) + layer.hits(31, 20), 0u) << "the clearing beam stops at 1 m";
  EXPECT_EQ(layer.counters().beams, 2u);

  layer.clearEvidence();
  io::PointCloud sensor;
  sensor.frame = io::PointCloud::Frame::Sensor;
  sensor.sensorPose = {2.05, 2.05, core::kPi / 2};  // facing +y
  sensor.sensorHeight_m = 0.5;
  sensor.points = {{1.0f, 0.0f, 0.0f},    // 1 m ahead, 0.5 m up: world (2.05, 3.05)
                   {0.0f, 1.0f, -0.45f},  // 1 m to the left at 0.05 m: below the band
                   {1.0f, -0.5f, 0.2f}};  // world (2.55, 3.05)
  layer.integratePointCloud(sensor);
  EXPECT_EQ(layer.hits(20, 30), 1u);
  EXPECT_EQ(layer.hits(25, 30), 1u);
  EXPECT_EQ(layer.passes(10, 20) + layer.hits(10, 20), 0u);
  EXPECT_EQ(layer.counters().beams, 2u);
}

TEST(LogOddsLayer, ConfigureValidatesAndResets) {
  LogOddsLayer::Params bad;
  bad.hitLogOdds = -1.0f;
  LogOddsLayer b("obstacles", bad);
  auto s = b.configure({10, 10, 0.1, {0, 0}});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "log_odds parameter 'l_hit': expected a finite log-odds > 0, got -1");
  LogOddsLayer::Params z;
  z.minZ_m = 1.0;
  z.maxZ_m = 0.5;
  auto sz = LogOddsLayer("o", z).configure({10, 10, 0.1, {0, 0}});
  ASSERT_FALSE(sz);
  EXPECT_EQ(sz.error().message, "log_odds parameter 'max_z_m': expected a finite height in metres >= min_z_m (1), got 0.5");
  auto sg = LogOddsLayer("o", {}).configure({0, 10, 0.1, {0, 0}});
  ASSERT_FALSE(sg);
  EXPECT_NE(sg.error().message.find("at least 1 x 1 cells, got 0 x 10"), std::string::npos);

  const core::GridGeometry g{10, 10, 0.1, {0, 0}};
  auto layerOwner = makeLayer(g);
  LogOddsLayer& layer = *layerOwner;
  EXPECT_EQ(layer.type(), "log_odds");
  EXPECT_EQ(layer.combineRule(), CombineRule::Max);
  layer.integrateBeam({0.05, 0.05}, {0.55, 0.55}, true);
  EXPECT_FALSE(touchedCells(layer).empty());
  ASSERT_TRUE(layer.configure(g));
  EXPECT_TRUE(touchedCells(layer).empty());
  EXPECT_TRUE(layer.dirtyWindow().empty());
  for (float v : layer.costs().values()) EXPECT_TRUE(std::isnan(v));
}

TEST(LogOddsLayer, RegistryCreatesItFromYaml) {
  const LayerRegistry reg = LayerRegistry::withBuiltins();
  EXPECT_TRUE(reg.has("log_odds"));
  const LayerContext ctx{core::Polygon{}, "", "p.yaml"};
  auto ok = reg.create(YAML::Load("{name: lidar, type: log_odds, l_hit: 1.2, max_range_m: 12, min_hits_lethal: 5}"), ctx,
                       "layers[1]");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ((*ok)->type(), "log_odds");
  const auto& p = static_cast<LogOddsLayer&>(**ok).params();
  EXPECT_FLOAT_EQ(p.hitLogOdds, 1.2f);
  EXPECT_DOUBLE_EQ(p.maxRange_m, 12.0);
  EXPECT_EQ(p.minHitsLethal, 5u);
  EXPECT_FLOAT_EQ(p.missLogOdds, -0.4f) << "defaults stay";
  auto badKey = reg.create(YAML::Load("{name: lidar, type: log_odds, l_hits: 1}"), ctx, "layers[1]");
  ASSERT_FALSE(badKey);
  EXPECT_NE(badKey.error().message.find("layers[1] (lidar).l_hits: unknown key 'l_hits'"), std::string::npos)
      << badKey.error().message;
  auto badValue = reg.create(YAML::Load("{name: lidar, type: log_odds, l_miss: 0.4}"), ctx, "layers[1]");
  ASSERT_FALSE(badValue);
  EXPECT_NE(badValue.error().message.find("l_miss: expected a log-odds increment < 0, got '0.4'"), std::string::npos)
      << badValue.error().message;
  auto infinite = reg.create(YAML::Load("{name: lidar, type: log_odds, l_hit: .inf}"), ctx, "layers[1]");
  ASSERT_FALSE(infinite);
  EXPECT_NE(infinite.error().message.find("l_hit: expected a log-odds increment > 0, got '.inf'"), std::string::npos)
      << infinite.error().message;
  auto badBand = reg.create(YAML::Load("{name: lidar, type: log_odds, min_z_m: 2, max_z_m: 1}"), ctx, "layers[1]");
  ASSERT_FALSE(badBand);
  EXPECT_NE(badBand.error().message.find("'max_z_m': expected a finite height in metres >= min_z_m (2), got 1"),
            std::string::npos)
      << badBand.error().message;
}

}  // namespace
}  // namespace latnav::costlayers

namespace latnav::costlayers {
namespace {

// update() computes only the dirty part of its window: after any sequence of scans and partial
// or covering updates, every cell an update covered holds the documented cost of its counts.
TEST(LogOddsLayer, PartialUpdatesKeepEveryUpdatedCellEqualToItsCounts) {
  LogOddsLayer::Params p;
  p.minHitsLethal = 2;
  LogOddsLayer layer("obstacles", p);
  const core::GridGeometry g{60, 45, 0.1, {0.0, 0.0}};
  ASSERT_TRUE(layer.configure(g));
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> px(0, g.width - 1), py(0, g.height - 1);
  core::Grid<std::uint8_t> covered(g, 0);  // cells some update covered after their last change
  auto expectMatchesCounts = [&](const char* when) {
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const float want = layer.costFor(layer.hits(x, y), layer.passes(x, y));
        const float got = layer.costs()(x, y);
        if (covered(x, y)) {
          ASSERT_TRUE((want != want && got != got) || want == got) << when << " at " << x << "," << y;
        }
      }
  };
  for (int step = 0; step < 30; ++step) {
    for (int b = 0; b < 8; ++b) {
      const core::Point2 from{6 * u(rng), 4.5 * u(rng)};
      const core::Point2 to{from.x + 3 * (u(rng) - 0.5), from.y + 3 * (u(rng) - 0.5)};
      layer.integrateBeam(from, to, u(rng) < 0.7);
    }
    const CellWindow d = layer.dirtyWindow();
    for (int y = d.y0; y < d.y1; ++y)
      for (int x = d.x0; x < d.x1; ++x) covered(x, y) = 0;
    // A random window, a covering one every third step.
    CellWindow w{px(rng), py(rng), 0, 0};
    w.x1 = std::min(g.width, w.x0 + 1 + px(rng) / 2);
    w.y1 = std::min(g.height, w.y0 + 1 + py(rng) / 2);
    if (step % 3 == 2) w = CellWindow::all(g);
    layer.update(core::CostGrid(), w);
    for (int y = w.y0; y < w.y1; ++y)
      for (int x = w.x0; x < w.x1; ++x) covered(x, y) = 1;
    expectMatchesCounts("after a partial update");
    if (step % 3 == 2) {
      EXPECT_TRUE(layer.dirtyWindow().empty());
    }
  }
  layer.update(core::CostGrid(), CellWindow::all(g));
  covered.fill(1);
  expectMatchesCounts("after a full update");
}

// A cloud written to PCD (ASCII and binary, with the NaN points of an organised cloud) and read
// back marks the same cells as the cloud itself.
TEST(LogOddsLayer, AWallReadFromAPcdFileGivesTheSameLayerAsTheCloud) {
  // A wall 3 m in front of a sensor at 0.6 m, facing 30 degrees; points from 0 to 1.2 m high
  // (some outside the height band), plus NaN points of an organised cloud.
  io::PointCloud wall;
  wall.frame = io::PointCloud::Frame::Sensor;
  wall.sensorPose = {5.02, 4.97, core::kPi / 6};
  wall.sensorHeight_m = 0.6;
  for (int i = -40; i <= 40; ++i)
    for (int k = 0; k <= 12; ++k) wall.points.push_back({3.0f, 0.05f * i, 0.1f * k - 0.6f});
  io::PointCloud withNaN = wall;
  withNaN.points.push_back({kNaNf, kNaNf, kNaNf});
  withNaN.points.push_back({1.0f, kNaNf, 0.0f});
  const core::GridGeometry g{200, 200, 0.05, {0.0, 0.0}};
  for (io::PcdData data : {io::PcdData::Ascii, io::PcdData::Binary}) {
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("latnav_logodds_" + std::to_string(::getpid()) +
                               (data == io::PcdData::Ascii ? "_wall_ascii.pcd" : "_wall_binary.pcd")))
                                 .string();
    ASSERT_TRUE(io::writePcd(withNaN, path, data));
    auto read = io::readPcd(path);
    ASSERT_TRUE(read) << read.error().message;
    EXPECT_EQ(read->skippedPoints, 2u);
    EXPECT_EQ(read->points, wall.points.size() + 2);
    LogOddsLayer direct("direct", {}), fromFile("file", {});
    ASSERT_TRUE(direct.configure(g));
    ASSERT_TRUE(fromFile.configure(g));
    direct.integratePointCloud(wall);
    fromFile.integratePointCloud(read->cloud);
    ASSERT_GT(direct.counters().beams, 0u);
    EXPECT_EQ(fromFile.counters().beams, direct.counters().beams);
    EXPECT_EQ(fromFile.counters().cellVisits, direct.counters().cellVisits);
    std::size_t hitCells = 0;
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        ASSERT_EQ(fromFile.hits(x, y), direct.hits(x, y)) << x << "," << y;
        ASSERT_EQ(fromFile.passes(x, y), direct.passes(x, y)) << x << "," << y;
        ASSERT_EQ(fromFile.logOdds(x, y), direct.logOdds(x, y)) << x << "," << y;
        hitCells += direct.hits(x, y) > 0;
      }
    EXPECT_GT(hitCells, 40u) << "a wall, not a point";
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace latnav::costlayers
