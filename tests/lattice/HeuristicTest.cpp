// The 2D relaxed-lattice heuristic against brute force: on grids with open zero-cost space
// (where the heuristic skips reading cells, or skips edges that a chain of shorter ones
// replaces), cost patches and obstacles, its value at every cell is at most the exact lattice
// cost to the goal (from the root, backwards), it is consistent along every valid action, and it
// equals the relaxed lattice's distance computed plainly (every edge, every cell read).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <utility>
#include <queue>
#include <random>

#include "LatticeDijkstra.hpp"
#include "TestPrimitives.hpp"
#include "latnav/lattice/Heuristic.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/primitives/MprimFormat.hpp"

namespace latnav::lattice {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Open space (cost 0) with rectangles of random cost and lethal blobs.
std::shared_ptr<core::CostGrid> makePatchyGrid(int w, int h, double res, unsigned seed, bool sbpl) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1), size(1, 5);
  std::uniform_real_distribution<float> cost(0.0f, sbpl ? 3.0f : 4.0f);
  auto grid = std::make_shared<core::CostGrid>(core::GridGeometry{w, h, res, {0.0, 0.0}}, 0.0f);
  const float lethal = sbpl ? 3.0f : std::numeric_limits<float>::infinity();
  for (int r = 0; r < 10; ++r) {
    const int x0 = px(rng), y0 = py(rng), sw = size(rng), sh = size(rng);
    const bool wall = r % 3 == 0;
    for (int y = y0; y < std::min(h, y0 + sh); ++y)
      for (int x = x0; x < std::min(w, x0 + sw); ++x) {
        float c = cost(rng);
        if (sbpl) c = std::floor(c);
        (*grid)(x, y) = wall ? lethal : c;
      }
  }
  return grid;
}

// Exact cost between every state and the root cell (any heading): to it (toRoot) or from it.
std::vector<double> exactCosts(const LatticeEnvironment& env, int rootCell, bool toRoot) {
  std::vector<std::size_t> roots;
  for (int t = 0; t < env.headingCount(); ++t)
    roots.push_back(static_cast<std::size_t>(rootCell) * static_cast<std::size_t>(env.headingCount()) + static_cast<std::size_t>(t));
  return latnav::testing::latticeDijkstra(env, roots, !toRoot).dist;
}

// The relaxed lattice's distance to the root (toRoot) or from it, by a plain Dijkstra over every
// offset of the environment with the edge bounds of Heuristic.hpp, reading every cell.
std::vector<double> relaxedDistances(const LatticeEnvironment& env, int rootCell, bool toRoot) {
  const int w = env.width(), h = env.height();
  const auto& g = env.grid();
  const bool sbpl = env.mode().kind == CostMode::Kind::SbplCompatible;
  const float obs = env.mode().sbpl.obstacleThreshold, insc = env.mode().sbpl.inscribedThreshold;
  // The bound on an edge from (sx, sy) by offset o; +inf: no primitive with it can be valid.
  auto edge = [&](int sx, int sy, const LatticeEnvironment::Offset& o) {
    const int ex = sx + o.dx, ey = sy + o.dy;
    if (sx < 0 || sy < 0 || sx >= w || sy >= h || ex < 0 || ey < 0 || ex >= w || ey >= h) return kInf;
    const float cs = g(sx, sy), ce = g(ex, ey);
    double m = std::max(cs, ce), sum = o.lengthCost;
    if (sbpl ? (cs >= obs || ce >= obs || ce >= insc) : (!std::isfinite(cs) || !std::isfinite(ce))) return kInf;
    for (std::uint32_t k = o.cellBegin; k < o.cellEnd; ++k) {
      const auto& c = env.offsetCells()[k];
      const int x = sx + c.dx, y = sy + c.dy;
      if (x < 0 || y < 0 || x >= w || y >= h) return kInf;
      const float v = g(x, y);
      if (sbpl && v >= insc) return kInf;
      m = std::max(m, static_cast<double>(v));
      sum += static_cast<double>(v) * c.weight;
    }
    return sbpl ? o.lengthCost * (m + 1.0) : sum;
  };
  std::vector<double> dist(static_cast<std::size_t>(w) * h, kInf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  dist[static_cast<std::size_t>(rootCell)] = 0;
  q.push({0.0, rootCell});
  while (!q.empty()) {
    auto [d, cell] = q.top();
    q.pop();
    if (d > dist[static_cast<std::size_t>(cell)]) continue;
    const int x = cell % w, y = cell / w;
    for (const auto& o : env.offsets()) {
      // To the root: (x, y) is an edge's end and its source the next cell; from it, the source.
      const int nx = toRoot ? x - o.dx : x + o.dx, ny = toRoot ? y - o.dy : y + o.dy;
      const double c = toRoot ? edge(nx, ny, o) : edge(x, y, o);
      if (!std::isfinite(c)) continue;
      const std::size_t j = static_cast<std::size_t>(ny) * w + nx;
      if (d + c < dist[j]) {
        dist[j] = d + c;
        q.push({d + c, static_cast<int>(j)});
      }
    }
  }
  return dist;
}

class RelaxedLatticeHeuristic : public ::testing::TestWithParam<int> {};

TEST_P(RelaxedLatticeHeuristic, IsAdmissibleAndConsistent) {
  const int variant = GetParam();
  const bool sbpl = variant % 2 == 1, withFootprint = (variant / 2) % 2 == 1, fromRoots = variant >= 4;
  const double res = 0.1;
  auto prims = latnav::testing::makeTestPrimitives(res);
  const core::Polygon footprint = withFootprint ? core::Polygon::rectangle(-0.12, 0.12, -0.07, 0.07) : core::Polygon{};
  const CostMode mode = sbpl ? CostMode::sbplMode({3.0f, 3.0f, 0.0f, 1.0, 2.0}) : CostMode::integralMode({1.0, 0.5});
  int checkedCells = 0, finiteCells = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const int w = 40, h = 30;
    auto grid = makePatchyGrid(w, h, res, seed * 131u + static_cast<unsigned>(variant), sbpl);
    auto env = LatticeEnvironment::create(grid, prims, footprint, mode);
    ASSERT_TRUE(env) << env.error().message;
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 3; ++trial) {
      const int rx = static_cast<int>(rng() % w), ry = static_cast<int>(rng() % h);
      if (!std::isfinite((*grid)(rx, ry)) || (sbpl && (*grid)(rx, ry) >= 3.0f)) continue;
      const int root = ry * w + rx;
      LatticeHeuristic heuristic(*env, {static_cast<std::uint32_t>(root)}, {(rx + 0.5) * res, (ry + 0.5) * res}, 0.0,
                                 true, fromRoots);
      const std::vector<double> exact = exactCosts(*env, root, !fromRoots);
      const std::vector<double> relaxed = relaxedDistances(*env, root, !fromRoots);
      const int nh = env->headingCount();
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const double hv = heuristic.value(x, y);
          double best = kInf;
          for (int t = 0; t < nh; ++t) best = std::min(best, exact[(static_cast<std::size_t>(y) * w + x) * nh + t]);
          ++checkedCells;
          finiteCells += std::isfinite(best);
          // The shortcuts change nothing but the float rounding (float sums, rounded down).
          const double r = relaxed[static_cast<std::size_t>(y) * w + x];
          ASSERT_EQ(std::isfinite(hv), std::isfinite(r)) << "cell " << x << "," << y << " seed " << seed;
          if (std::isfinite(r)) {
            ASSERT_LE(hv, r * (1 + 1e-6) + 1e-9) << "cell " << x << "," << y << " seed " << seed;
            ASSERT_GE(hv, r * (1 - 1e-5) - 1e-9) << "cell " << x << "," << y << " seed " << seed;
          }
          // Admissible: never above the exact cost (a few ulps of slack for the float sum order).
          if (std::isfinite(best)) {
            ASSERT_LE(hv, best * (1 + 1e-6)) << "cell " << x << "," << y << " seed " << seed;
          }
          // Consistent along every valid action (forward: h(s) <= c + h(s'); from the roots: h(s') <= h(s) + c).
          for (const Action& a : env->actions()) {
            const double c = env->actionCost(x, y, a);
            if (!std::isfinite(c)) continue;
            const double he = heuristic.value(x + a.dx, y + a.dy);
            if (fromRoots) {
              if (std::isfinite(hv)) {
                ASSERT_LE(he, hv + c * (1 + 1e-6)) << "cell " << x << "," << y;
              }
            } else if (std::isfinite(he)) {
              ASSERT_LE(hv, c + he * (1 + 1e-6)) << "cell " << x << "," << y;
            }
          }
        }
    }
  }
  EXPECT_GT(finiteCells, checkedCells / 4) << "most cells reach the root";
}

// SBPL's pr2 primitives at 0.025 m (16 headings, straight and curved moves up to 8 cells, most
// of them replaced by chains of short ones in open space): the heuristic equals the plain
// relaxed-lattice distance everywhere, from the goal and from the start, in both cost modes.
TEST(RelaxedLatticeHeuristicPr2, EqualsThePlainRelaxedDistance) {
  const char* data = std::getenv("LATNAV_DATA");
  if (!data || !*data) GTEST_SKIP() << "LATNAV_DATA is unset: pr2.mprim lives in ../shared/data";
  auto prims = primitives::readMprimFile(std::string(data) + "/sbpl/mprim/pr2.mprim");
  ASSERT_TRUE(prims) << prims.error().message;
  for (int variant = 0; variant < 4; ++variant) {
    const bool sbpl = variant % 2 == 1, fromRoots = variant >= 2;
    const int w = 90, h = 70;
    auto grid = makePatchyGrid(w, h, 0.025, 17u + static_cast<unsigned>(variant), sbpl);
    const CostMode mode = sbpl ? CostMode::sbplMode({3.0f, 3.0f, 0.0f, 1.0, 2.0}) : CostMode::integralMode({1.0, 0.5});
    auto env = LatticeEnvironment::create(grid, *prims, {}, mode);
    ASSERT_TRUE(env) << env.error().message;
    for (const auto& [rx, ry] : {std::pair{45, 35}, std::pair{3, 66}}) {
      if (!std::isfinite((*grid)(rx, ry)) || (sbpl && (*grid)(rx, ry) >= 3.0f)) continue;
      const int root = ry * w + rx;
      LatticeHeuristic heuristic(*env, {static_cast<std::uint32_t>(root)}, {(rx + 0.5) * 0.025, (ry + 0.5) * 0.025}, 0.0,
                                 true, fromRoots);
      const std::vector<double> relaxed = relaxedDistances(*env, root, !fromRoots);
      int finite = 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const double hv = heuristic.value(x, y), r = relaxed[static_cast<std::size_t>(y) * w + x];
          ASSERT_EQ(std::isfinite(hv), std::isfinite(r)) << "variant " << variant << " cell " << x << "," << y;
          if (!std::isfinite(r)) continue;
          ++finite;
          ASSERT_LE(hv, r * (1 + 1e-6) + 1e-9) << "variant " << variant << " cell " << x << "," << y;
          ASSERT_GE(hv, r * (1 - 1e-5) - 1e-9) << "variant " << variant << " cell " << x << "," << y;
        }
      EXPECT_GT(finite, w * h / 2) << "variant " << variant;
    }
  }
}

// Issue 19: the relaxed-lattice Dijkstra grows inside the planner's budget. With the stop
// condition already holding (a cancel flag), the growth settles at most one check interval of
// cells, the unsettled cells get the Euclidean bound (still a lower bound), and the planner
// reports the stop instead of finishing the heuristic first.
TEST(RelaxedLatticeHeuristicStop, GrowthStopsWithTheCondition) {
  const int w = 400, h = 400;
  const double res = 0.1;
  auto grid = std::make_shared<core::CostGrid>(core::GridGeometry{w, h, res, {0.0, 0.0}}, 0.0f);
  auto env = LatticeEnvironment::create(grid, latnav::testing::makeTestPrimitives(res), {}, CostMode::integralMode({1.0, 0.5}));
  ASSERT_TRUE(env) << env.error().message;
  const std::uint32_t goal = static_cast<std::uint32_t>(5 * w + 5);
  std::atomic<bool> cancel{true};
  core::StopCondition stop = core::StopCondition{}.withCancel(&cancel);
  LatticeHeuristic stopped(*env, {goal}, {0.55, 0.55}, 0.0, true);
  stopped.stopWith(&stop);
  const double far = stopped.value(w - 5, h - 5);
  EXPECT_TRUE(stopped.stopped());
  EXPECT_LE(stopped.settledCells(), 4096u);
  EXPECT_DOUBLE_EQ(far, stopped.euclidean(w - 5, h - 5));
  // The same cell without a stop: the full relaxed distance, not below the Euclidean bound.
  LatticeHeuristic full(*env, {goal}, {0.55, 0.55}, 0.0, true);
  const double exact = full.value(w - 5, h - 5);
  EXPECT_FALSE(full.stopped());
  EXPECT_GT(full.settledCells(), 100000u);
  EXPECT_GE(exact, far * (1 - 1e-4));  // floats rounded down

  LatticePlanner planner(*env);
  PlannerParams params;  // optimal A*, the Dijkstra heuristic
  auto r = planner.plan(LatticeState{w - 5, h - 5, 0}, LatticeState{5, 5, 0}, params, stop);
  EXPECT_EQ(r.status, PlannerStatus::Timeout) << r.message;
  EXPECT_NE(r.message.find("cancellation"), std::string::npos) << r.message;
  EXPECT_LE(r.stats.heuristicCells, 4096u);
  cancel = false;
  core::StopCondition never;
  auto solved = planner.plan(LatticeState{w - 5, h - 5, 0}, LatticeState{5, 5, 0}, params, never);
  EXPECT_EQ(solved.status, PlannerStatus::Solved) << solved.message;
  EXPECT_GT(solved.stats.heuristicCells, 100000u);
}

INSTANTIATE_TEST_SUITE_P(Modes, RelaxedLatticeHeuristic, ::testing::Range(0, 8),
                         [](const ::testing::TestParamInfo<int>& i) {
                           const int v = i.param;
                           return std::string(v % 2 ? "sbpl" : "integral") + ((v / 2) % 2 ? "_footprint" : "_point") +
                                  (v >= 4 ? "_from_root" : "_to_root");
                         });

}  // namespace
}  // namespace latnav::lattice
