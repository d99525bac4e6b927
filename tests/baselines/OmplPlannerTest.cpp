#include "latnav/baselines/OmplPlanner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using latnav::baselines::OmplPlanner;
using latnav::baselines::OmplPlannerParams;
using latnav::core::CostGrid;
using latnav::core::GridGeometry;
using latnav::core::Polygon;
using latnav::core::Pose2;
using latnav::core::PlannerStatus;
using Algorithm = OmplPlannerParams::Algorithm;
using Space = OmplPlannerParams::Space;

namespace {

constexpr float kLethal = std::numeric_limits<float>::infinity();

//! 20 m x 12 m at 0.2 m: a lethal block in the middle, and (when `graded`) cell costs that rise
//! towards the top so the objective differs from the length.
CostGrid testMap(bool graded) {
  CostGrid g(GridGeometry{100, 60, 0.2, {0.0, 0.0}}, 0.0f);
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 100; ++x) {
      if (x >= 45 && x < 55 && y >= 15 && y < 45) g(x, y) = kLethal;
      else if (graded) g(x, y) = 0.05f * static_cast<float>(y);
    }
  return g;
}

const Polygon kFootprint = Polygon::rectangle(-0.3, 0.5, -0.25, 0.25);

OmplPlannerParams params(Algorithm a, Space s) {
  OmplPlannerParams p;
  p.algorithm = a;
  p.space = s;
  p.turningRadius_m = 1.0;
  p.timeLimit_s = 60.0;  // a safety net: the iteration cap ends these runs
  // BIT* polls its termination condition per edge, the others per sample.
  p.maxIterations = a == Algorithm::BITStar ? 8000 : a == Algorithm::PRMStar ? 1000 : 600;
  p.collisionStep_m = 0.1;
  p.outputStep_m = 0.01;
  return p;
}

//! Independent estimate of the integral of (base + cell cost) over a densely sampled path.
double denseIntegral(const CostGrid& g, const std::vector<Pose2>& poses, double base) {
  double sum = 0.0;
  auto cost = [&](const Pose2& p) {
    const auto c = g.geometry().worldToCell({p.x, p.y});
    return base + static_cast<double>(g(c->x, c->y));
  };
  for (std::size_t i = 1; i < poses.size(); ++i)
    sum += std::hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y) * 0.5 *
           (cost(poses[i - 1]) + cost(poses[i]));
  return sum;
}

struct Case {
  Algorithm algorithm;
  Space space;
};

class OmplBaseline : public ::testing::TestWithParam<Case> {};

// Reproducible runs (the iteration caps end them, not the clock). OMPL 1.5's Dubins curve code
// can fail an internal assertion on near-degenerate state pairs; this seed avoids those.
const bool kSeeded = (OmplPlanner::setRandomSeed(1), true);

}  // namespace

TEST_P(OmplBaseline, PathIsValidAndHasTheObjectiveCost) {
  for (bool graded : {false, true}) {
    const CostGrid g = testMap(graded);
    OmplPlanner planner(g, kFootprint);
    const OmplPlannerParams p = params(GetParam().algorithm, GetParam().space);
    const Pose2 start{2.0, 6.0, 0.0}, goal{18.0, 6.0, 0.0};
    const auto r = planner.plan(start, goal, p);
    ASSERT_EQ(r.status, PlannerStatus::Solved) << r.message;
    ASSERT_GE(r.poses.size(), 2u);
    EXPECT_NEAR(r.poses.front().x, start.x, 1e-9);
    EXPECT_NEAR(r.poses.front().y, start.y, 1e-9);
    EXPECT_NEAR(r.poses.back().x, goal.x, 1e-3);
    EXPECT_NEAR(r.poses.back().y, goal.y, 1e-3);
    // The block is 2 m wide and spans y 3..9: the path goes around it.
    EXPECT_GT(r.length_m, 16.0);
    // Valid under the plain footprint checker, sampled every centimetre along the curves.
    ASSERT_GT(r.densePoses.size(), static_cast<std::size_t>(r.length_m / 0.01));
    for (std::size_t i = 0; i < r.densePoses.size(); ++i)
      ASSERT_TRUE(planner.isValid(r.densePoses[i])) << "dense pose " << i << " of " << r.densePoses.size();
    // The reported cost is the objective's value on the returned path.
    EXPECT_NEAR(planner.objectiveCost(r.poses, p), r.cost, 1e-9 * (1.0 + r.cost));
    EXPECT_NEAR(planner.pathLength(r.poses, p), r.length_m, 1e-9 * (1.0 + r.length_m));
    if (!graded) {
      // Every state costs the base (1 per metre): the integral is the length.
      EXPECT_NEAR(r.cost, r.length_m, 1e-6 * r.length_m);
    } else {
      EXPECT_GT(r.cost, r.length_m);
      EXPECT_NEAR(r.cost, denseIntegral(g, r.densePoses, p.baseCostPerMeter), 0.02 * r.cost);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, OmplBaseline,
                         ::testing::Values(Case{Algorithm::RRTStar, Space::Dubins},
                                           Case{Algorithm::RRTStar, Space::ReedsShepp},
                                           Case{Algorithm::BITStar, Space::Dubins},
                                           Case{Algorithm::BITStar, Space::ReedsShepp},
                                           Case{Algorithm::PRMStar, Space::ReedsShepp}),
                         [](const ::testing::TestParamInfo<Case>& caseInfo) {
                           return std::string(latnav::baselines::toString(caseInfo.param.algorithm)) + "_" +
                                  latnav::baselines::toString(caseInfo.param.space);
                         });

TEST(OmplPlanner, StartOrGoalInCollision) {
  const CostGrid g = testMap(false);
  OmplPlanner planner(g, kFootprint);
  const auto p = params(Algorithm::RRTStar, Space::ReedsShepp);
  // The footprint's front reaches 0.5 m ahead: at x = 8.6 it overlaps the block from x = 9.
  auto r = planner.plan({8.6, 6.0, 0.0}, {18.0, 6.0, 0.0}, p);
  EXPECT_EQ(r.status, PlannerStatus::StartInCollision);
  EXPECT_EQ(r.message, "OMPL planner: the footprint at the start (8.6, 6, 0) covers a lethal or off-map cell");
  EXPECT_TRUE(r.empty());
  r = planner.plan({2.0, 6.0, 0.0}, {10.0, 6.0, 0.0}, p);
  EXPECT_EQ(r.status, PlannerStatus::GoalInCollision);
  EXPECT_EQ(r.message, "OMPL planner: the footprint at the goal (10, 6, 0) covers a lethal or off-map cell");
  // The footprint leaves the map at the edge.
  r = planner.plan({2.0, 6.0, 0.0}, {0.1, 6.0, 0.0}, p);
  EXPECT_EQ(r.status, PlannerStatus::GoalInCollision);
  r = planner.plan({2.0, 6.0, 0.0}, {25.0, 6.0, 0.0}, p);
  EXPECT_EQ(r.status, PlannerStatus::InvalidInput);
  EXPECT_EQ(r.message, "OMPL planner: goal (25, 6, 0) is off the map or not finite");
  EXPECT_TRUE(planner.isValid({8.4, 6.0, 0.0}));
  // Turned across, the 0.5 m half-length no longer reaches the block... but 0.3 m does not either.
  EXPECT_TRUE(planner.isValid({8.6, 6.0, latnav::core::kPi / 2}));
}

TEST(OmplPlanner, RejectsAFootprintLargerThanTheMap) {
  const CostGrid g = testMap(false);
  // A 1e6 m box (a footprint given in millimetres, say) would take hours per state check.
  OmplPlanner planner(g, latnav::core::Polygon::rectangle(-5e5, 5e5, -5e5, 5e5));
  const auto r = planner.plan({2.0, 6.0, 0.0}, {18.0, 6.0, 0.0}, params(Algorithm::RRTStar, Space::ReedsShepp));
  EXPECT_EQ(r.status, PlannerStatus::InvalidInput);
  EXPECT_NE(r.message.find("OMPL planner: the footprint reaches 707106.781187 m from the vehicle's origin"),
            std::string::npos)
      << r.message;
  EXPECT_TRUE(r.empty());
}

TEST(OmplPlanner, RejectsBadParameters) {
  const CostGrid g = testMap(false);
  OmplPlanner planner(g, kFootprint);
  auto p = params(Algorithm::PRMStar, Space::Dubins);
  auto r = planner.plan({2.0, 6.0, 0.0}, {18.0, 6.0, 0.0}, p);
  EXPECT_EQ(r.status, PlannerStatus::InvalidInput);
  EXPECT_NE(r.message.find("prmstar needs the reeds_shepp space"), std::string::npos) << r.message;
  p = params(Algorithm::RRTStar, Space::Dubins);
  p.turningRadius_m = 0.0;
  r = planner.plan({2.0, 6.0, 0.0}, {18.0, 6.0, 0.0}, p);
  EXPECT_EQ(r.status, PlannerStatus::InvalidInput);
  EXPECT_EQ(r.message, "OMPL planner: turning radius must be > 0 m, got 0");
  EXPECT_FALSE(latnav::baselines::parseOmplAlgorithm("rrt"));
  EXPECT_EQ(latnav::baselines::parseOmplAlgorithm("rrt").error().message,
            "unknown OMPL planner 'rrt' (expected rrtstar, bitstar or prmstar)");
  EXPECT_EQ(*latnav::baselines::parseOmplSpace("dubins"), Space::Dubins);
}

TEST(OmplPlanner, UnreachableGoalIsNotSolved) {
  CostGrid g = testMap(false);
  for (int y = 0; y < 60; ++y) g(50, y) = kLethal;  // a wall across the map
  OmplPlanner planner(g, kFootprint);
  auto p = params(Algorithm::RRTStar, Space::ReedsShepp);
  p.maxIterations = 300;
  const auto r = planner.plan({2.0, 6.0, 0.0}, {18.0, 6.0, 0.0}, p);
  EXPECT_TRUE(r.status == PlannerStatus::Approximate || r.status == PlannerStatus::Timeout) << r.message;
  for (const auto& pose : r.densePoses) ASSERT_TRUE(planner.isValid(pose));
  if (!r.empty()) {
    EXPECT_LT(r.poses.back().x, 10.0);
  }
}
