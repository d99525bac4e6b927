#include "latnav/baselines/GridPlanner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "latnav/baselines/MovingAi.hpp"

using latnav::baselines::GridPlanner;
using latnav::baselines::GridPlannerParams;
using latnav::core::CellIndex;
using latnav::core::CostGrid;
using latnav::core::GridGeometry;
using latnav::core::PlannerStatus;

namespace {

constexpr float kLethal = std::numeric_limits<float>::infinity();

CostGrid randomGrid(std::mt19937& rng, int w, int h, double obstacleFraction, double resolution) {
  CostGrid g(GridGeometry{w, h, resolution, {-1.0, 2.0}}, 0.0f);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t i = 0; i < g.size(); ++i)
    g[i] = u(rng) < obstacleFraction ? kLethal : static_cast<float>(5.0 * u(rng));
  return g;
}

//! Textbook O(V^2) Dijkstra written from the documented cost model, independent of the planner.
double bruteForceCost(const CostGrid& g, CellIndex s, CellIndex t, double base) {
  const int w = g.width(), h = g.height();
  const std::size_t n = g.size();
  std::vector<double> d(n, std::numeric_limits<double>::infinity());
  std::vector<bool> done(n, false);
  d[static_cast<std::size_t>(s.y * w + s.x)] = 0.0;
  for (;;) {
    std::size_t best = n;
    for (std::size_t i = 0; i < n; ++i)
      if (!done[i] && std::isfinite(d[i]) && (best == n || d[i] < d[best])) best = i;
    if (best == n) break;
    done[best] = true;
    const int x = static_cast<int>(best) % w, y = static_cast<int>(best) / w;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        if (!std::isfinite(g(nx, ny)) || !std::isfinite(g(x, y))) continue;
        if (dx != 0 && dy != 0 && (!std::isfinite(g(nx, y)) || !std::isfinite(g(x, ny)))) continue;
        const double len = (dx != 0 && dy != 0 ? std::sqrt(2.0) : 1.0) * g.resolution();
        const double c = d[best] + len * (base + 0.5 * (double{g(x, y)} + double{g(nx, ny)}));
        const std::size_t ni = static_cast<std::size_t>(ny * w + nx);
        if (c < d[ni]) d[ni] = c;
      }
  }
  return d[static_cast<std::size_t>(t.y * w + t.x)];
}

std::filesystem::path dataDir() {
  const char* d = std::getenv("LATNAV_DATA");
  return d == nullptr ? std::filesystem::path{} : std::filesystem::path(d);
}

}  // namespace

TEST(GridPlanner, AgreesWithBruteForceDijkstraOnRandomGrids) {
  std::mt19937 rng(1234);
  int solved = 0, noPath = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 5 + static_cast<int>(rng() % 20), h = 5 + static_cast<int>(rng() % 20);
    const double base = (trial % 3) * 0.5;
    CostGrid g = randomGrid(rng, w, h, 0.3, trial % 2 == 0 ? 1.0 : 0.05);
    CellIndex s{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    CellIndex t{static_cast<int>(rng() % w), static_cast<int>(rng() % h)};
    g(s.x, s.y) = 1.0f;  // keep the endpoints free
    g(t.x, t.y) = 2.0f;
    GridPlanner fresh(g);
    const double expected = bruteForceCost(g, s, t, base);
    for (bool heuristic : {true, false}) {
      GridPlannerParams p;
      p.useHeuristic = heuristic;
      p.baseCostPerMeter = base;
      const auto r = fresh.plan(s, t, p);
      if (!std::isfinite(expected)) {
        EXPECT_EQ(r.status, PlannerStatus::NoPath) << "trial " << trial;
        EXPECT_NE(r.message.find("unreachable"), std::string::npos);
        if (heuristic) ++noPath;
        continue;
      }
      ASSERT_EQ(r.status, PlannerStatus::Solved) << "trial " << trial << ": " << r.message;
      EXPECT_NEAR(r.path.cost, expected, 1e-9 * (1.0 + expected)) << "trial " << trial << " heuristic " << heuristic;
      EXPECT_NEAR(fresh.pathCost(r.path.cells, base), r.path.cost, 1e-9 * (1.0 + expected));
      EXPECT_EQ(r.path.cells.front(), s);
      EXPECT_EQ(r.path.cells.back(), t);
      ASSERT_EQ(r.path.cumulativeCost.size(), r.path.cells.size());
      EXPECT_DOUBLE_EQ(r.path.cumulativeCost.back(), r.path.cost);
      if (heuristic) ++solved;
    }
  }
  // The seed gives both outcomes.
  EXPECT_GT(solved, 20);
  EXPECT_GT(noPath, 0);
}

TEST(GridPlanner, AStarExpandsNoMoreThanDijkstra) {
  CostGrid g(GridGeometry{60, 40, 0.1, {0.0, 0.0}}, 0.0f);
  GridPlanner planner(g);
  GridPlannerParams astar, dijkstra;
  dijkstra.useHeuristic = false;
  const auto a = planner.plan(CellIndex{2, 2}, CellIndex{50, 30}, astar);
  const auto d = planner.plan(CellIndex{2, 2}, CellIndex{50, 30}, dijkstra);
  ASSERT_EQ(a.status, PlannerStatus::Solved);
  ASSERT_EQ(d.status, PlannerStatus::Solved);
  // Octile: 28 diagonal + 20 straight cells at 0.1 m.
  EXPECT_NEAR(a.path.length_m, (20 + 28 * std::sqrt(2.0)) * 0.1, 1e-12);
  EXPECT_NEAR(a.path.cost, d.path.cost, 1e-12);
  EXPECT_LT(a.expansions, d.expansions);
}

TEST(GridPlanner, NoCornerCutting) {
  // Free cells (0,0) and (1,1), with (1,0) and (0,1) lethal: the diagonal is cut off.
  CostGrid g(GridGeometry{2, 2, 1.0, {0.0, 0.0}}, 0.0f);
  g(1, 0) = kLethal;
  GridPlanner planner(g);
  EXPECT_TRUE(std::isinf(planner.moveCost({0, 0}, {1, 1}, 1.0)));
  const auto r = planner.plan(CellIndex{0, 0}, CellIndex{1, 1}, GridPlannerParams{});
  ASSERT_EQ(r.status, PlannerStatus::Solved);
  EXPECT_EQ(r.path.cells.size(), 3u);  // around through (0, 1)
  EXPECT_DOUBLE_EQ(r.path.length_m, 2.0);
}

TEST(GridPlanner, CostIsHalfOfEachEndpointCellPerMove) {
  CostGrid g(GridGeometry{3, 1, 0.5, {0.0, 0.0}}, 0.0f);
  g(0, 0) = 2.0f;
  g(1, 0) = 4.0f;
  g(2, 0) = 6.0f;
  GridPlanner planner(g);
  GridPlannerParams p;
  p.baseCostPerMeter = 1.0;
  const auto r = planner.plan(CellIndex{0, 0}, CellIndex{2, 0}, p);
  ASSERT_EQ(r.status, PlannerStatus::Solved);
  // 0.5 * (1 + 3) + 0.5 * (1 + 5)
  EXPECT_DOUBLE_EQ(r.path.cost, 5.0);
  EXPECT_DOUBLE_EQ(r.path.length_m, 1.0);
}

TEST(GridPlanner, Statuses) {
  CostGrid g(GridGeometry{10, 10, 0.1, {1.0, 1.0}}, 0.0f);
  for (int y = 0; y < 10; ++y) g(5, y) = kLethal;  // a wall
  g(0, 0) = kLethal;
  GridPlanner planner(g);
  const GridPlannerParams p;
  auto r = planner.plan(CellIndex{0, 0}, CellIndex{2, 2}, p);
  EXPECT_EQ(r.status, PlannerStatus::StartInCollision);
  EXPECT_EQ(r.message, "grid planner: start cell (0, 0) is lethal");
  r = planner.plan(CellIndex{2, 2}, CellIndex{5, 3}, p);
  EXPECT_EQ(r.status, PlannerStatus::GoalInCollision);
  EXPECT_EQ(r.message, "grid planner: goal cell (5, 3) is lethal");
  r = planner.plan(CellIndex{2, 2}, CellIndex{8, 3}, p);
  EXPECT_EQ(r.status, PlannerStatus::NoPath);
  EXPECT_TRUE(r.path.empty());
  r = planner.plan(CellIndex{2, 2}, CellIndex{10, 3}, p);
  EXPECT_EQ(r.status, PlannerStatus::InvalidInput);
  EXPECT_EQ(r.message, "grid planner: goal cell (10, 3) is off the 10 x 10 grid");
  r = planner.plan(latnav::core::Point2{0.5, 1.5}, latnav::core::Point2{1.2, 1.2}, p);
  EXPECT_EQ(r.status, PlannerStatus::InvalidInput);
  EXPECT_NE(r.message.find("start (0.5, 1.5) m is off the map"), std::string::npos) << r.message;
  // World points: the cells containing them.
  r = planner.plan(latnav::core::Point2{1.25, 1.35}, latnav::core::Point2{1.45, 1.35}, p);
  ASSERT_EQ(r.status, PlannerStatus::Solved) << r.message;
  EXPECT_EQ(r.path.cells.front(), (CellIndex{2, 3}));
  EXPECT_EQ(r.path.cells.back(), (CellIndex{4, 3}));
  GridPlannerParams bad;
  bad.baseCostPerMeter = -1.0;
  r = planner.plan(CellIndex{2, 2}, CellIndex{3, 3}, bad);
  EXPECT_EQ(r.status, PlannerStatus::InvalidInput);
  EXPECT_NE(r.message.find("baseCostPerMeter must be finite and >= 0"), std::string::npos);
}

TEST(GridPlanner, StopConditionGivesTimeout) {
  CostGrid g(GridGeometry{100, 100, 1.0, {0.0, 0.0}}, 0.0f);
  GridPlanner planner(g);
  GridPlannerParams p;
  p.maxExpansions = 10;
  const auto r = planner.plan(CellIndex{0, 0}, CellIndex{99, 99}, p);
  EXPECT_EQ(r.status, PlannerStatus::Timeout);
  EXPECT_EQ(r.expansions, 10u);
  std::atomic<bool> cancel{true};
  const auto c = planner.plan(latnav::core::Point2{0.5, 0.5}, latnav::core::Point2{99.5, 99.5}, GridPlannerParams{}, &cancel);
  EXPECT_EQ(c.status, PlannerStatus::Timeout);
  EXPECT_EQ(c.expansions, 0u);
}

TEST(GridPlanner, RejectsNegativeCosts) {
  CostGrid g(GridGeometry{4, 4, 1.0, {0.0, 0.0}}, 0.0f);
  g(2, 1) = -0.5f;
  GridPlanner planner(g);
  const auto r = planner.plan(CellIndex{0, 0}, CellIndex{3, 3}, GridPlannerParams{});
  EXPECT_EQ(r.status, PlannerStatus::InvalidInput);
  EXPECT_EQ(r.message, "grid planner: cell (2, 1) has cost -0.5; costs must be >= 0 or +inf");
}

TEST(MovingAi, ReaderErrorsNameFileAndLine) {
  const auto dir = std::filesystem::temp_directory_path() / "latnav_movingai_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "bad.map");
    f << "type octile\nheight 2\nwidth 3\nmap\n...\n..\n";
  }
  const auto m = latnav::baselines::readMovingAiMap(dir / "bad.map");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message, (dir / "bad.map").string() + ":6: expected a row of 3 characters, got 2");
  {
    std::ofstream f(dir / "ok.map");
    f << "type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n";
    std::ofstream s(dir / "ok.scen");
    s << "version 1\n0\tok.map\t3\t2\t0\t0\t2\t0\t2.82842712\n0\tok.map\t3\t2\t0\t0\t5\t0\t1\n";
  }
  const auto ok = latnav::baselines::readMovingAiMap(dir / "ok.map");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_TRUE(std::isinf((*ok)(1, 1)));  // first file row is the top (y = 1)
  EXPECT_EQ((*ok)(1, 0), 0.0f);
  const auto sc = latnav::baselines::readMovingAiScenarios(dir / "ok.scen", ok->geometry());
  ASSERT_FALSE(sc);
  EXPECT_EQ(sc.error().message, (dir / "ok.scen").string() + ":3: start or goal lies off the map");
  std::filesystem::remove_all(dir);
}

// Issue 19: a header past core::kMaxGridCells is refused before the grid is allocated.
TEST(MovingAi, AHeaderPastTheCellLimitIsAnError) {
  const auto dir = std::filesystem::temp_directory_path() / "latnav_movingai_limit_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "big.map") << "type octile\nheight 30000\nwidth 30000\nmap\n...\n";
  const auto m = latnav::baselines::readMovingAiMap(dir / "big.map");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().message,
            (dir / "big.map").string() + ":4: the map is 30000 x 30000 cells, more than the limit of 200000000");
  std::filesystem::remove_all(dir);
}

TEST(MovingAi, BostonScenariosReproduceOptimalLengths) {
  if (dataDir().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the movingai benchmark is not available";
  const auto dir = dataDir() / "movingai";
  const auto grid = latnav::baselines::readMovingAiMap(dir / "Boston_2_256.map");
  ASSERT_TRUE(grid) << grid.error().message;
  const auto scen = latnav::baselines::readMovingAiScenarios(dir / "Boston_2_256.map.scen", grid->geometry());
  ASSERT_TRUE(scen) << scen.error().message;
  ASSERT_EQ(scen->size(), 860u);
  GridPlanner planner(*grid);
  GridPlannerParams p;  // uniform: base 1 per metre, cells cost 0, 1 m per cell
  double worst = 0.0;
  for (std::size_t i = 0; i < scen->size(); ++i) {
    const auto& s = (*scen)[i];
    const auto r = planner.plan(s.start, s.goal, p);
    ASSERT_EQ(r.status, PlannerStatus::Solved) << "scenario " << i << ": " << r.message;
    EXPECT_NEAR(r.path.length_m, s.optimalLength, 1e-6) << "scenario " << i;
    EXPECT_NEAR(r.path.cost, r.path.length_m, 1e-9);
    worst = std::max(worst, std::fabs(r.path.length_m - s.optimalLength));
    if (i % 97 == 0) {  // Dijkstra agrees on a sample
      GridPlannerParams d;
      d.useHeuristic = false;
      EXPECT_NEAR(planner.plan(s.start, s.goal, d).path.length_m, s.optimalLength, 1e-6) << "scenario " << i;
    }
  }
  std::cout << "movingai Boston_2_256: 860 scenarios, worst |length - optimal| = " << worst << "\n";
}
