// Optimality against brute force: an uninformed Dijkstra over the same lattice (LatticeDijkstra.hpp,
// written independently of the planner) gives the reference cost.
#include <gtest/gtest.h>

#include <limits>
#include <queue>

#include "LatticeDijkstra.hpp"
#include "TestPrimitives.hpp"
#include "latnav/lattice/LatticePlanner.hpp"

namespace latnav::lattice {
namespace {

// Every step of the plan is a valid action whose costs sum to the reported cost.
void expectConsistentPlan(const LatticeEnvironment& env, const LatticePlanner& planner, const PlanResult& r) {
  ASSERT_FALSE(r.plan.empty());
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < r.plan.states.size(); ++i) {
    const auto& s = r.plan.states[i];
    const auto& t = r.plan.states[i + 1];
    const auto& p = env.primitives().all()[static_cast<std::size_t>(r.plan.primitives[i])];
    EXPECT_EQ(p.startHeading, s.heading);
    EXPECT_EQ(s.x + p.dx, t.x);
    EXPECT_EQ(s.y + p.dy, t.y);
    EXPECT_EQ(p.endHeading, t.heading);
    EXPECT_TRUE(env.stateValid(t.x, t.y, t.heading)) << "state " << i + 1 << " in collision";
    sum = r.plan.cumulativeCost[i + 1];
  }
  EXPECT_NEAR(sum, r.plan.cost, 1e-9 * std::max(1.0, sum));
  const double recomputed = planner.recomputeCost(r.plan);
  EXPECT_TRUE(std::isfinite(recomputed)) << "plan contains an invalid action";
  EXPECT_NEAR(recomputed, r.plan.cost, 1e-9 * std::max(1.0, recomputed));
}

struct Case {
  CostMode mode;
  bool footprint;
};

class PlannerOptimality : public ::testing::TestWithParam<int> {};

TEST_P(PlannerOptimality, MatchesBruteForceOnRandomGrids) {
  const int variant = GetParam();
  const bool sbpl = variant % 2 == 1;
  const bool withFootprint = variant >= 2;
  const double res = 0.1;
  auto prims = latnav::testing::makeTestPrimitives(res);
  core::Polygon footprint = withFootprint ? core::Polygon::rectangle(-0.12, 0.12, -0.07, 0.07) : core::Polygon{};
  CostMode mode = sbpl ? CostMode::sbplMode({3.0f, 3.0f, 0.0f, 1.0, 2.0}) : CostMode::integralMode({1.0, 0.5});
  int solved = 0, compared = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    auto grid = latnav::testing::makeRandomGrid(18, 15, res, seed * 7919u + static_cast<unsigned>(variant), withFootprint ? 0.04 : 0.18,
                                                sbpl ? 3.0f : 4.0f, sbpl, sbpl ? 3.0f : std::numeric_limits<float>::infinity());
    auto env = LatticeEnvironment::create(grid, prims, footprint, mode);
    ASSERT_TRUE(env) << env.error().message;
    LatticePlanner planner(*env);
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 6; ++trial) {
      LatticeState s{static_cast<int>(rng() % 18), static_cast<int>(rng() % 15), static_cast<int>(rng() % 8)};
      LatticeState g{static_cast<int>(rng() % 18), static_cast<int>(rng() % 15), static_cast<int>(rng() % 8)};
      if (!env->stateValid(s.x, s.y, s.heading) || !env->stateValid(g.x, g.y, g.heading)) continue;
      std::uint64_t dijkstraExpansions = 0;
      const double reference = latnav::testing::latticeDijkstraCost(*env, s, g, &dijkstraExpansions);
      ++compared;
      PlannerParams p;
      PlanResult astar = planner.plan(s, g, p, core::StopCondition{});
      if (!std::isfinite(reference)) {
        EXPECT_EQ(astar.status, PlannerStatus::NoPath) << "seed " << seed;
        PlannerParams back;
        back.backward = true;
        EXPECT_EQ(planner.plan(s, g, back, core::StopCondition{}).status, PlannerStatus::NoPath);
        continue;
      }
      ++solved;
      ASSERT_EQ(astar.status, PlannerStatus::Solved) << astar.message;
      EXPECT_NEAR(astar.plan.cost, reference, 1e-9 * reference) << "seed " << seed << " trial " << trial;
      EXPECT_LE(astar.stats.expansions, dijkstraExpansions);
      expectConsistentPlan(*env, planner, astar);

      PlannerParams back;
      back.backward = true;
      PlanResult backward = planner.plan(s, g, back, core::StopCondition{});
      ASSERT_EQ(backward.status, PlannerStatus::Solved) << backward.message;
      EXPECT_NEAR(backward.plan.cost, reference, 1e-9 * reference) << "backward, seed " << seed;
      EXPECT_EQ(backward.plan.states.front(), s);
      EXPECT_EQ(backward.plan.states.back(), g);
      expectConsistentPlan(*env, planner, backward);

      p.algorithm = PlannerParams::Algorithm::WeightedAStar;
      p.epsilon = 2.5;
      PlanResult weighted = planner.plan(s, g, p, core::StopCondition{});
      ASSERT_EQ(weighted.status, PlannerStatus::Solved);
      EXPECT_LE(weighted.plan.cost, 2.5 * reference + 1e-9);
      EXPECT_GE(weighted.plan.cost, reference - 1e-9);
      expectConsistentPlan(*env, planner, weighted);

      p.algorithm = PlannerParams::Algorithm::ARAStar;
      p.epsilon = 3.0;
      p.epsilonStep = 0.5;
      PlanResult ara = planner.plan(s, g, p, core::StopCondition{});
      ASSERT_EQ(ara.status, PlannerStatus::Solved);
      EXPECT_NEAR(ara.plan.cost, reference, 1e-9 * reference);
      EXPECT_DOUBLE_EQ(ara.stats.epsilonReached, 1.0);
      ASSERT_FALSE(ara.stats.iterations.empty());
      for (const auto& it : ara.stats.iterations) EXPECT_LE(it.cost, it.epsilon * reference + 1e-9);
      for (std::size_t k = 1; k < ara.stats.iterations.size(); ++k)
        EXPECT_LE(ara.stats.iterations[k].cost, ara.stats.iterations[k - 1].cost + 1e-12);
      expectConsistentPlan(*env, planner, ara);
    }
  }
  EXPECT_GT(solved, 10) << "too few solvable random problems to mean anything (" << compared << " compared)";
}

std::string modeName(const ::testing::TestParamInfo<int>& info) {
  static const char* const kNames[] = {"IntegralPoint", "SbplPoint", "IntegralFootprint", "SbplFootprint"};
  return kNames[info.param];
}
INSTANTIATE_TEST_SUITE_P(Modes, PlannerOptimality, ::testing::Values(0, 1, 2, 3), modeName);

class PlannerStatuses : public ::testing::Test {
 protected:
  void SetUp() override {
    prims_ = latnav::testing::makeTestPrimitives(0.1);
    grid_ = std::make_shared<core::CostGrid>(core::GridGeometry{20, 10, 0.1, {-1.0, -0.5}}, 0.0f);
    for (int y = 0; y < 10; ++y) (*grid_)(10, y) = std::numeric_limits<float>::infinity();  // a wall
    auto env = LatticeEnvironment::create(grid_, prims_, {}, CostMode::integralMode());
    ASSERT_TRUE(env);
    env_ = std::make_unique<LatticeEnvironment>(std::move(*env));
  }
  primitives::MotionPrimitiveSetPtr prims_;
  std::shared_ptr<core::CostGrid> grid_;
  std::unique_ptr<LatticeEnvironment> env_;
};

TEST_F(PlannerStatuses, UnreachableGoalIsNoPath) {
  LatticePlanner planner(*env_);
  PlanResult r = planner.plan(core::Pose2{-0.75, 0.0, 0.0}, core::Pose2{0.75, 0.0, 0.0}, PlannerParams{});
  EXPECT_EQ(r.status, PlannerStatus::NoPath);
  EXPECT_NE(r.message.find("no path"), std::string::npos);
  EXPECT_TRUE(r.plan.empty());
  EXPECT_EQ(exitCode(r.status), 6);
}

TEST_F(PlannerStatuses, ApproximateEndsClosestToGoal) {
  LatticePlanner planner(*env_);
  PlannerParams p;
  p.allowApproximate = true;
  PlanResult r = planner.plan(core::Pose2{-0.75, 0.0, 0.0}, core::Pose2{0.75, 0.0, 0.0}, p);
  ASSERT_EQ(r.status, PlannerStatus::Approximate);
  ASSERT_FALSE(r.plan.empty());
  EXPECT_EQ(r.plan.states.back().x, 9);  // right before the wall
}

TEST_F(PlannerStatuses, CollisionAndOffMapAndNaN) {
  LatticePlanner planner(*env_);
  EXPECT_EQ(planner.plan(core::Pose2{0.05, 0.0, 0.0}, core::Pose2{-0.5, 0.0, 0.0}, {}).status, PlannerStatus::StartInCollision);
  EXPECT_EQ(planner.plan(core::Pose2{-0.5, 0.0, 0.0}, core::Pose2{0.05, 0.2, 0.0}, {}).status, PlannerStatus::GoalInCollision);
  PlanResult off = planner.plan(core::Pose2{-0.5, 0.0, 0.0}, core::Pose2{5.0, 0.0, 0.0}, {});
  EXPECT_EQ(off.status, PlannerStatus::InvalidInput);
  EXPECT_NE(off.message.find("goal (5, 0, 0) is off the map"), std::string::npos) << off.message;
  EXPECT_NE(off.message.find("x [-1, 1)"), std::string::npos) << off.message;
  PlanResult nan = planner.plan(core::Pose2{std::nan(""), 0.0, 0.0}, core::Pose2{-0.5, 0.0, 0.0}, {});
  EXPECT_EQ(nan.status, PlannerStatus::InvalidInput);
  EXPECT_NE(nan.message.find("not finite"), std::string::npos);
}

TEST_F(PlannerStatuses, ExpansionBudgetGivesTimeoutWithBestSoFar) {
  // Open the wall so a path exists, then cap expansions.
  for (int y = 0; y < 10; ++y) (*grid_)(10, y) = 0.0f;
  ASSERT_TRUE(env_->setCostGrid(grid_));
  LatticePlanner planner(*env_);
  PlannerParams p;
  p.maxExpansions = 3;
  PlanResult r = planner.plan(core::Pose2{-0.95, -0.45, 0.0}, core::Pose2{0.95, 0.45, 0.0}, p);
  EXPECT_EQ(r.status, PlannerStatus::Timeout);
  EXPECT_EQ(r.stats.expansions, 3u);
  EXPECT_TRUE(r.plan.empty());

  // ARA*: a budget large enough for the first solution but not for epsilon 1.
  p.algorithm = PlannerParams::Algorithm::ARAStar;
  p.epsilon = 5.0;
  p.epsilonStep = 0.1;
  p.maxExpansions = 0;
  PlanResult full = planner.plan(core::Pose2{-0.95, -0.45, 0.0}, core::Pose2{0.95, 0.45, 0.0}, p);
  ASSERT_EQ(full.status, PlannerStatus::Solved);
  ASSERT_GE(full.stats.iterations.size(), 2u);
  p.maxExpansions = full.stats.iterations.front().expansions + 1;
  PlanResult partial = planner.plan(core::Pose2{-0.95, -0.45, 0.0}, core::Pose2{0.95, 0.45, 0.0}, p);
  EXPECT_EQ(partial.status, PlannerStatus::Timeout);
  ASSERT_FALSE(partial.plan.empty());
  EXPECT_GT(partial.stats.epsilonReached, 1.0);
  EXPECT_LE(partial.plan.cost, partial.stats.epsilonReached * full.plan.cost + 1e-9);
}

TEST_F(PlannerStatuses, CancelFlagStopsImmediately) {
  LatticePlanner planner(*env_);
  std::atomic<bool> cancel{true};
  PlanResult r = planner.plan(core::Pose2{-0.95, -0.45, 0.0}, core::Pose2{-0.15, 0.45, 0.0}, PlannerParams{}, &cancel);
  EXPECT_EQ(r.status, PlannerStatus::Timeout);
  EXPECT_NE(r.message.find("cancellation"), std::string::npos);
}

TEST_F(PlannerStatuses, GoalToleranceAcceptsNearbyStates) {
  LatticePlanner planner(*env_);
  PlannerParams exact;
  PlannerParams loose;
  loose.goalTolerance_m = 0.25;
  loose.goalHeadingTolerance_rad = 3.2;
  const core::Pose2 s{-0.95, -0.45, 0.0}, g{-0.15, 0.45, 0.0};
  PlanResult a = planner.plan(s, g, exact);
  PlanResult b = planner.plan(s, g, loose);
  ASSERT_EQ(a.status, PlannerStatus::Solved);
  ASSERT_EQ(b.status, PlannerStatus::Solved);
  EXPECT_LT(b.plan.cost, a.plan.cost);
  const auto& last = b.plan.states.back();
  const auto goalCell = env_->geometry().worldToCell({g.x, g.y});
  EXPECT_LE(std::hypot(last.x - goalCell->x, last.y - goalCell->y), 2.5 + 1e-9);
}

}  // namespace
}  // namespace latnav::lattice
