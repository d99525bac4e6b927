// Planner conformance (as OMPL's PlannerTest): every planner of PlannerRegistry::builtins()
// answers the same requests through core::Planner with the same statuses: start or goal in
// collision, unreachable goal, off-map and NaN poses, expansion limits and cancellation; a solved
// plan is collision-free and its cost is the recomputed cost; optimal planners match a
// brute-force Dijkstra written here.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>

#include "../lattice/LatticeDijkstra.hpp"
#include "../lattice/TestPrimitives.hpp"
#include "latnav/lattice/FootprintCells.hpp"
#include "latnav/navstack/PlannerRegistry.hpp"

namespace latnav::navstack {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kRes = 0.1;

//! What the suite expects of a planner beyond the common contract. A planner registered without
//! an entry here fails EveryRegisteredPlannerHasTraits.
struct Traits {
  bool complete;   //!< proves a goal unreachable (NoPath) and counts expansions
  bool footprint;  //!< plans for the footprint (else for the cell under the pose)
};
const std::map<std::string, Traits>& traits() {
  static const std::map<std::string, Traits> t = {
      {"lattice", {true, true}}, {"astar", {true, true}},    {"wastar", {true, true}},
      {"arastar", {true, true}}, {"grid", {true, false}},    {"dijkstra", {true, false}},
      {"rrtstar", {false, true}}, {"bitstar", {false, true}}, {"prmstar", {false, true}},
  };
  return t;
}

core::Polygon footprint() { return core::Polygon::rectangle(-0.06, 0.06, -0.04, 0.04); }  // 3 x 3 cells

//! 24 x 16 cells at 0.1 m; a wall at x cell 12 from y 0 to 10 leaves a gap at the top; with
//! `enclose`, a lethal ring around cells x 18..20, y 2..4 (the goal's) makes the goal unreachable.
std::shared_ptr<core::CostGrid> wallMap(bool enclose) {
  auto grid = std::make_shared<core::CostGrid>(core::GridGeometry{24, 16, kRes, {0.0, 0.0}}, 0.0f);
  for (int y = 0; y <= 10; ++y) (*grid)(12, y) = std::numeric_limits<float>::infinity();
  if (enclose)
    for (int x = 17; x <= 21; ++x)
      for (int y = 1; y <= 5; ++y)
        if (x == 17 || x == 21 || y == 1 || y == 5) (*grid)(x, y) = std::numeric_limits<float>::infinity();
  return grid;
}

const core::Pose2 kStart{0.35, 0.35, 0.0};  // cell (3, 3)
const core::Pose2 kGoal{1.95, 0.35, 0.0};   // cell (19, 3)

PlannerConfig config() {
  PlannerConfig c;
  c.lattice.epsilon = 2.0;  // wastar inflated; arastar starts at 2 and ends at 1
  c.grid.baseCostPerMeter = 1.0;
  c.ompl.turningRadius_m = 0.3;
  c.ompl.timeLimit_s = 30.0;     // an upper bound only: the iteration cap ends every OMPL request
  c.ompl.maxIterations = 800;
  c.ompl.collisionStep_m = 0.025;
  return c;
}

//! A planner with the map it searches (kept alive here).
struct Rig {
  std::shared_ptr<core::CostGrid> grid;
  std::unique_ptr<lattice::LatticeEnvironment> env;
  std::unique_ptr<core::Planner> planner;
};

Rig makeRig(const std::string& name, std::shared_ptr<core::CostGrid> grid,
                lattice::CostMode mode = lattice::CostMode::integralMode(), const PlannerConfig& c = config()) {
  Rig s;
  s.grid = std::move(grid);
  auto env = lattice::LatticeEnvironment::create(s.grid, latnav::testing::makeTestPrimitives(kRes), footprint(), mode);
  EXPECT_TRUE(env) << env.error().message;
  s.env = std::make_unique<lattice::LatticeEnvironment>(std::move(*env));
  auto p = PlannerRegistry::builtins().create(name, {s.grid, s.env.get(), footprint()}, c);
  EXPECT_TRUE(p) << p.error().message;
  s.planner = std::move(*p);
  return s;
}

bool lethalOrOff(const core::CostGrid& g, int x, int y) {
  return !g.geometry().contains(x, y) || !std::isfinite(g(x, y));
}

//! Every pose of the plan (and every dense pose) leaves the footprint's cells, or the cell under
//! the pose, on the map and not lethal.
void expectCollisionFree(const core::CostGrid& g, const core::Plan& plan, bool withFootprint) {
  for (const auto* list : {&plan.poses, &plan.densePoses}) {
    for (const auto& p : *list) {
      const auto cell = g.geometry().worldToCell({p.x, p.y});
      ASSERT_TRUE(cell) << p.x << ", " << p.y;
      if (!withFootprint) {
        EXPECT_FALSE(lethalOrOff(g, cell->x, cell->y)) << p.x << ", " << p.y;
        continue;
      }
      const auto c = g.geometry().cellCenter(cell->x, cell->y);
      for (const auto& o : lattice::footprintCells(footprint(), {p.x - c.x, p.y - c.y, p.theta}, kRes))
        EXPECT_FALSE(lethalOrOff(g, cell->x + o.dx, cell->y + o.dy))
            << "pose (" << p.x << ", " << p.y << ", " << p.theta << ") covers cell (" << cell->x + o.dx << ", "
            << cell->y + o.dy << ")";
    }
  }
}

class PlannerConformance : public ::testing::TestWithParam<std::string> {
 protected:
  static void SetUpTestSuite() { baselines::OmplPlanner::setRandomSeed(17); }
  const Traits& trait() const { return traits().at(GetParam()); }
};

TEST(PlannerConformanceSuite, EveryRegisteredPlannerHasTraits) {
  for (const auto& name : PlannerRegistry::builtins().names()) EXPECT_TRUE(traits().count(name)) << name;
  EXPECT_EQ(PlannerRegistry::builtins().names().size(), traits().size());
}

// The one place that says which family a name belongs to (profiles, `plan --planner`, the bench).
TEST(PlannerConformanceSuite, EveryBuiltinNameHasOneFamily) {
  const std::map<std::string, PlannerKind> expected = {
      {"lattice", PlannerKind::Lattice}, {"astar", PlannerKind::Lattice}, {"wastar", PlannerKind::Lattice},
      {"arastar", PlannerKind::Lattice}, {"grid", PlannerKind::Grid},     {"dijkstra", PlannerKind::Grid},
      {"rrtstar", PlannerKind::Ompl},    {"bitstar", PlannerKind::Ompl},  {"prmstar", PlannerKind::Ompl}};
  for (const auto& name : PlannerRegistry::builtins().names()) {
    ASSERT_TRUE(expected.count(name)) << name;
    EXPECT_EQ(builtinPlannerKind(name), expected.at(name)) << name;
  }
  EXPECT_EQ(PlannerRegistry::builtins().names().size(), expected.size());
  for (const char* unknown : {"dstar", "", "Grid", "rrt"}) EXPECT_FALSE(builtinPlannerKind(unknown)) << unknown;
}

TEST(PlannerConformanceSuite, UnknownNamesAndMissingInputsAreErrors) {
  const auto& reg = PlannerRegistry::builtins();
  auto unknown = reg.create("rrt", {}, PlannerConfig{});
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("unknown planner 'rrt' (known: arastar, astar, bitstar, dijkstra, grid, "
                                         "lattice, prmstar, rrtstar, wastar)"),
            std::string::npos)
      << unknown.error().message;
  auto noEnv = reg.create("astar", {wallMap(false), nullptr, {}}, PlannerConfig{});
  ASSERT_FALSE(noEnv);
  EXPECT_EQ(noEnv.error().message, "planner 'astar': needs a lattice environment");
  auto noGrid = reg.create("bitstar", {}, PlannerConfig{});
  ASSERT_FALSE(noGrid);
  EXPECT_EQ(noGrid.error().message, "planner 'bitstar': needs a cost grid");
}

TEST_P(PlannerConformance, SolvesAroundTheWallWithAValidPlanOfTheRecomputedCost) {
  Rig s = makeRig(GetParam(), wallMap(false));
  const core::PlanResult r = s.planner->plan(kStart, kGoal, core::StopCondition{});
  ASSERT_EQ(r.status, core::PlannerStatus::Solved) << r.message;
  EXPECT_EQ(s.planner->name(), GetParam());
  ASSERT_FALSE(r.plan.empty());
  EXPECT_NEAR(r.plan.poses.front().x, kStart.x, 0.051);
  EXPECT_NEAR(r.plan.poses.front().y, kStart.y, 0.051);
  EXPECT_NEAR(r.plan.poses.back().x, kGoal.x, 0.051);
  EXPECT_NEAR(r.plan.poses.back().y, kGoal.y, 0.051);
  expectCollisionFree(*s.grid, r.plan, trait().footprint);
  // Over the wall's top (x 1.2 .. 1.3 m, y 1.1 m): at least hypot(0.85, 0.75) + 0.1 + hypot(0.65, 0.75)
  // = 2.226 m, where the straight line is 1.6 m.
  EXPECT_GT(r.plan.length_m, 2.22);
  EXPECT_GE(r.plan.cost, r.plan.length_m * 0.999);  // base 1 per metre, free cells cost 0
  const double recomputed = s.planner->recomputeCost(r.plan);
  EXPECT_NEAR(recomputed, r.plan.cost, 1e-6 * r.plan.cost);
}

TEST_P(PlannerConformance, StartInCollisionIsAStatus) {
  Rig s = makeRig(GetParam(), wallMap(false));
  const core::PlanResult r = s.planner->plan({1.25, 0.35, 0.0}, kGoal, core::StopCondition{});
  EXPECT_EQ(r.status, core::PlannerStatus::StartInCollision) << r.message;
  EXPECT_NE(r.message.find("start"), std::string::npos) << r.message;
  EXPECT_TRUE(r.plan.empty());
}

TEST_P(PlannerConformance, GoalInCollisionIsAStatus) {
  Rig s = makeRig(GetParam(), wallMap(false));
  const core::PlanResult r = s.planner->plan(kStart, {1.25, 0.55, 0.0}, core::StopCondition{});
  EXPECT_EQ(r.status, core::PlannerStatus::GoalInCollision) << r.message;
  EXPECT_NE(r.message.find("goal"), std::string::npos) << r.message;
  EXPECT_TRUE(r.plan.empty());
}

TEST_P(PlannerConformance, AnUnreachableGoalIsNoPathOrNeverSolved) {
  Rig s = makeRig(GetParam(), wallMap(true));
  const core::PlanResult r = s.planner->plan(kStart, kGoal, core::StopCondition{});
  if (trait().complete) {
    EXPECT_EQ(r.status, core::PlannerStatus::NoPath) << r.message;
    EXPECT_TRUE(r.message.find("no path") != std::string::npos || r.message.find("unreachable") != std::string::npos)
        << r.message;
    EXPECT_TRUE(r.plan.empty());
  } else {  // a sampling planner cannot prove it: it spends its budget
    EXPECT_TRUE(r.status == core::PlannerStatus::Timeout || r.status == core::PlannerStatus::Approximate)
        << core::toString(r.status) << ": " << r.message;
  }
}

TEST_P(PlannerConformance, OffMapAndNonFinitePosesAreInvalidInput) {
  Rig s = makeRig(GetParam(), wallMap(false));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const core::Pose2& bad : {core::Pose2{-1.0, 0.35, 0.0}, core::Pose2{0.35, 7.0, 0.0}, core::Pose2{nan, 0.35, 0.0},
                                 core::Pose2{0.35, 0.35, nan}, core::Pose2{kInf, 0.35, 0.0}}) {
    if (!trait().footprint && std::isnan(bad.theta)) continue;  // grid plans have no heading
    const core::PlanResult r = s.planner->plan(bad, kGoal, core::StopCondition{});
    EXPECT_EQ(r.status, core::PlannerStatus::InvalidInput) << bad.x << ", " << bad.y << ", " << bad.theta;
    EXPECT_NE(r.message.find("start"), std::string::npos) << r.message;
    const core::PlanResult g = s.planner->plan(kStart, bad, core::StopCondition{});
    EXPECT_EQ(g.status, core::PlannerStatus::InvalidInput) << bad.x << ", " << bad.y << ", " << bad.theta;
    EXPECT_NE(g.message.find("goal"), std::string::npos) << g.message;
  }
}

TEST_P(PlannerConformance, AnIterationLimitStopsTheSearchWithTimeout) {
  Rig s = makeRig(GetParam(), wallMap(false));
  const core::PlanResult r = s.planner->plan(kStart, kGoal, core::StopCondition{}.withMaxIterations(5));
  if (trait().complete) {
    EXPECT_EQ(r.status, core::PlannerStatus::Timeout) << r.message;
    EXPECT_LE(r.stats.expansions, 5u);
    EXPECT_NE(r.message.find("stopped"), std::string::npos) << r.message;
    EXPECT_TRUE(r.plan.empty());  // 5 expansions find no plan around the wall
  } else {
    EXPECT_TRUE(r.status == core::PlannerStatus::Timeout || r.status == core::PlannerStatus::Approximate)
        << core::toString(r.status) << ": " << r.message;
  }
}

TEST_P(PlannerConformance, ACancelledRequestStopsWithTimeout) {
  Rig s = makeRig(GetParam(), wallMap(false));
  std::atomic<bool> cancel{true};
  const core::PlanResult r = s.planner->plan(kStart, kGoal, core::StopCondition{}.withCancel(&cancel));
  if (trait().complete) {
    EXPECT_EQ(r.status, core::PlannerStatus::Timeout) << r.message;
    EXPECT_EQ(r.stats.expansions, 0u);
    EXPECT_TRUE(r.plan.empty());
  } else {
    EXPECT_TRUE(r.status == core::PlannerStatus::Timeout || r.status == core::PlannerStatus::Approximate)
        << core::toString(r.status) << ": " << r.message;
  }
}

TEST_P(PlannerConformance, TheConfiguredBudgetHoldsWithoutAStopCondition) {
  if (!trait().complete) GTEST_SKIP() << "OMPL's budget is iterations of sampling, checked by the tests above";
  PlannerConfig c = config();
  c.lattice.maxExpansions = 7;
  c.grid.maxExpansions = 7;
  Rig s = makeRig(GetParam(), wallMap(false), lattice::CostMode::integralMode(), c);
  const core::PlanResult r = s.planner->plan(kStart, kGoal, core::StopCondition{});
  EXPECT_EQ(r.status, core::PlannerStatus::Timeout) << r.message;
  EXPECT_LE(r.stats.expansions, 7u);
  // The tighter of the budget and the request's limit wins.
  const core::PlanResult tighter = s.planner->plan(kStart, kGoal, core::StopCondition{}.withMaxIterations(3));
  EXPECT_EQ(tighter.status, core::PlannerStatus::Timeout);
  EXPECT_LE(tighter.stats.expansions, 3u);
  EXPECT_LT(tighter.stats.expansions, r.stats.expansions);
}

// ---- Brute force: plain Dijkstra, written independently of the planners (the lattice one is
// ../lattice/LatticeDijkstra.hpp).

//! Over the 8-connected cells: a move of length L costs L * (base + (c(a) + c(b)) / 2); lethal
//! cells are blocked and a diagonal needs both cells it passes free.
double gridDijkstra(const core::CostGrid& grid, core::CellIndex s, core::CellIndex g, double base) {
  const int w = grid.width(), h = grid.height();
  auto blocked = [&](int x, int y) { return x < 0 || y < 0 || x >= w || y >= h || !std::isfinite(grid(x, y)); };
  std::vector<double> dist(static_cast<std::size_t>(w) * h, kInf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  dist[static_cast<std::size_t>(s.y * w + s.x)] = 0.0;
  q.push({0.0, s.y * w + s.x});
  while (!q.empty()) {
    const auto [d, i] = q.top();
    q.pop();
    if (d > dist[static_cast<std::size_t>(i)]) continue;
    const int x = i % w, y = i / w;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) {
        if ((dx == 0 && dy == 0) || blocked(x + dx, y + dy)) continue;
        if (dx != 0 && dy != 0 && (blocked(x + dx, y) || blocked(x, y + dy))) continue;
        const double len = (dx != 0 && dy != 0 ? std::sqrt(2.0) : 1.0) * grid.resolution();
        const double c = d + len * (base + 0.5 * (static_cast<double>(grid(x, y)) + grid(x + dx, y + dy)));
        const int j = (y + dy) * w + x + dx;
        if (c < dist[static_cast<std::size_t>(j)]) q.push({dist[static_cast<std::size_t>(j)] = c, j});
      }
  }
  return dist[static_cast<std::size_t>(g.y * w + g.x)];
}

TEST_P(PlannerConformance, OptimalPlannersMatchBruteForceDijkstraOnSmallRandomGrids) {
  std::mt19937 rng(1234);
  int compared = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    auto grid = latnav::testing::makeRandomGrid(14, 11, kRes, seed, 0.03, 20.0f, false,
                                                std::numeric_limits<float>::infinity());
    Rig s = makeRig(GetParam(), grid);
    if (!s.planner->optimal()) GTEST_SKIP() << GetParam() << " does not promise least-cost plans";
    std::uniform_int_distribution<int> ux(0, 13), uy(0, 10), uh(0, 7);
    for (int trial = 0; trial < 4; ++trial) {
      const lattice::LatticeState a{ux(rng), uy(rng), uh(rng)}, b{ux(rng), uy(rng), uh(rng)};
      const lattice::LatticePlanner snapper(*s.env);
      const core::Pose2 start = snapper.statePose(a), goal = snapper.statePose(b);
      const core::PlanResult r = s.planner->plan(start, goal, core::StopCondition{});
      const double reference = trait().footprint ? (s.env->stateValid(a.x, a.y, a.heading) && s.env->stateValid(b.x, b.y, b.heading)
                                                        ? latnav::testing::latticeDijkstraCost(*s.env, a, b)
                                                        : kInf)
                                                 : (std::isfinite((*grid)(a.x, a.y)) && std::isfinite((*grid)(b.x, b.y))
                                                        ? gridDijkstra(*grid, {a.x, a.y}, {b.x, b.y}, 1.0)
                                                        : kInf);
      if (!std::isfinite(reference)) {
        EXPECT_NE(r.status, core::PlannerStatus::Solved) << "seed " << seed << " trial " << trial;
        continue;
      }
      ASSERT_EQ(r.status, core::PlannerStatus::Solved) << "seed " << seed << " trial " << trial << ": " << r.message;
      EXPECT_NEAR(r.plan.cost, reference, 1e-9 * std::max(1.0, reference)) << "seed " << seed << " trial " << trial;
      EXPECT_NEAR(s.planner->recomputeCost(r.plan), r.plan.cost, 1e-9 * std::max(1.0, reference));
      ++compared;
    }
  }
  EXPECT_GT(compared, 8);
}

INSTANTIATE_TEST_SUITE_P(EveryRegisteredPlanner, PlannerConformance,
                         ::testing::ValuesIn(PlannerRegistry::builtins().names()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace latnav::navstack
