// The lattice learner (issue 23): soft values against a dense linear solve over every lattice
// state, the exact gradient against central differences (cell features and per-primitive
// terms), the projection of a trajectory onto primitive chains and its errors, and training.
#include "latnav/learn/LatticeMaxEnt.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "../lattice/TestPrimitives.hpp"
#include "LearnTestSupport.hpp"
#include "latnav/lattice/LatticeEnvironment.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/RewardLayer.hpp"

namespace latnav::learn {
namespace {

using testing::smallWorld;
using testing::World;

// A trajectory of cell centres along the grid's most likely path between two cells.
core::Trajectory gridPathTrajectory(const World& w, core::CellIndex from, core::CellIndex to) {
  const std::vector<double> theta{-1.0, 0.5, 1.0, 0.3, 0.2};
  const auto costs = cellCosts(theta, *w.stack).value();
  const auto path = mostLikelyPath(costs, core::Grid<std::uint8_t>(w.stack->geometry(), 1), from, to);
  return cellsToTrajectory(path, w.stack->geometry());
}

TEST(LatticeMaxEnt, SoftValuesMatchADenseSolveOverEveryState) {
  const World w = smallWorld(9, 5);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  auto demo = makeLatticeDemonstration("d", gridPathTrajectory(w, {1, 1}, {7, 6}), w.stack, w.lethal, prims, {});
  ASSERT_TRUE(demo) << demo.error().message;
  const std::vector<double> params{0.3, -0.4, 0.6, -0.2, 0.1, -1.0, 0.5, 0.2, 0.0};
  ASSERT_EQ(params.size(), latticeParameterCount(*w.stack));
  LatticeWorkspace ws;
  SolverOptions solver;
  solver.tolerance = 1e-12;
  solver.wholeMap = true;
  const auto ev = evaluateLatticeDemonstration(params, *demo, ws, {}, solver);
  ASSERT_EQ(ev.status, SolveStatus::Converged);

  // The same model written out independently: A z = b over all states, z = exp(-W).
  const auto& env = *demo->env;
  const auto& g = w.stack->geometry();
  const auto cell = [&](int x, int y) {  // in double (cellCosts gives floats)
    const float* phi = w.stack->features(x, y);
    double u = 0.0;
    for (std::size_t f = 0; f < 5; ++f) u += params[f] * phi[f];
    return kMinStepCost + std::exp(u);
  };
  const int nh = env.headingCount();
  const int n = static_cast<int>(g.cellCount()) * nh;
  const auto state = [&](int x, int y, int h) { return (h * g.height + y) * g.width + x; };
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  const LatticeModelOptions model;
  for (int h = 0; h < nh; ++h)
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const int s = state(x, y, h);
        if (x == demo->goalX && y == demo->goalY) {
          b(s) = 1.0;
          continue;
        }
        for (std::uint32_t ai = env.actionBegin(h); ai < env.actionBegin(h + 1); ++ai) {
          const auto& act = env.action(ai);
          if (!std::isfinite(env.actionCost(x, y, act))) continue;
          const auto& p = env.primitives().all()[act.primitive];
          double c = model.minTurnInPlaceCost * (p.length_m < 1e-9 ? p.turn_rad : 0.0);
          const auto m = primitiveMeasures(p, g.resolution_m);
          for (std::size_t j = 0; j < kPrimitiveTerms; ++j) c += std::exp(params[5 + j]) * m[j];
          const auto cells = env.centerCells(act);
          const auto lens = env.centerLengths(act);
          for (std::size_t k = 0; k < cells.size(); ++k)
            c += lens[k] / g.resolution_m * cell(x + cells[k].dx, y + cells[k].dy);
          a(s, state(x + act.dx, y + act.dy, act.endHeading)) -= std::exp(-c);
        }
      }
  const Eigen::VectorXd z = a.partialPivLu().solve(b);
  int compared = 0;
  for (int s = 0; s < n; ++s) {
    if (!std::isfinite(ws.value[static_cast<std::size_t>(s)])) {
      EXPECT_LT(z(s), 1e-300) << "state " << s << " reaches the goal in the dense solve";
      continue;
    }
    EXPECT_NEAR(ws.value[static_cast<std::size_t>(s)], -std::log(z(s)), 1e-8) << "state " << s;
    ++compared;
  }
  EXPECT_GT(compared, n / 2);
  EXPECT_NEAR(ev.absorbed, 1.0, 1e-8);
  EXPECT_LT(ev.logLikelihood, 0.0);
}

TEST(LatticeMaxEnt, GradientMatchesCentralDifferences) {
  const World w = smallWorld(20, 11);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  auto demo = makeLatticeDemonstration("d", gridPathTrajectory(w, {2, 3}, {17, 15}), w.stack, w.lethal, prims, {});
  ASSERT_TRUE(demo) << demo.error().message;
  const std::vector<double> params{0.3, -0.4, 0.6, -0.2, 0.1, -0.5, 0.4, 0.3, -0.2};
  LatticeWorkspace ws;
  SolverOptions solver;
  solver.tolerance = 1e-12;
  std::vector<double> grad(params.size(), 0.0);
  const auto ev = evaluateLatticeDemonstration(params, *demo, ws, {}, solver, &grad);
  ASSERT_EQ(ev.status, SolveStatus::Converged);
  EXPECT_NEAR(ev.absorbed, 1.0, 1e-8);
  for (std::size_t i = 0; i < params.size(); ++i) {
    const double h = 1e-5;
    auto pp = params, pm = params;
    pp[i] += h;
    pm[i] -= h;
    const double fp = evaluateLatticeDemonstration(pp, *demo, ws, {}, solver).logLikelihood;
    const double fm = evaluateLatticeDemonstration(pm, *demo, ws, {}, solver).logLikelihood;
    const double fd = (fp - fm) / (2 * h);
    EXPECT_NEAR(grad[i], fd, 1e-5 * (1.0 + std::abs(fd))) << "parameter " << i;
  }
  // The terms the test set has: turning while driving and in place; no reverse primitive, so its
  // gradient is exactly 0.
  EXPECT_NE(grad[5 + 1], 0.0);
  EXPECT_NE(grad[5 + 2], 0.0);
  EXPECT_EQ(grad[5 + 3], 0.0);
}

// A warm-started evaluation (training's: the earlier evaluation's states, W and D) gives the cold
// evaluation's LL and gradient at new parameters to the tolerance, and is
// refreshed cold every kWarmRefresh + 1-th time; a demonstration whose start is not among the
// warm states is evaluated cold.
TEST(LatticeMaxEnt, AWarmStartGivesTheColdAnswerAndIsRefreshed) {
  const World w = smallWorld(20, 11);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  auto demo = makeLatticeDemonstration("d", gridPathTrajectory(w, {2, 3}, {17, 15}), w.stack, w.lethal, prims, {});
  ASSERT_TRUE(demo) << demo.error().message;
  std::vector<double> params{0.3, -0.4, 0.6, -0.2, 0.1, -0.5, 0.4, 0.3, -0.2};
  SolverOptions solver;
  solver.tolerance = 1e-12;
  LatticeWorkspace ws, coldWs;
  LatticeWarmStart warm;
  std::vector<double> g(params.size(), 0.0);
  auto ev = evaluateLatticeDemonstration(params, *demo, ws, {}, solver, &g, &warm);
  ASSERT_EQ(ev.status, SolveStatus::Converged);
  EXPECT_FALSE(ev.warm);
  EXPECT_EQ(warm.states.size(), ev.states);
  EXPECT_TRUE(std::is_sorted(warm.value.begin(), warm.value.end()));
  for (int k = 1; k <= kWarmRefresh + 1; ++k) {
    for (std::size_t i = 0; i < params.size(); ++i) params[i] += (i % 2 ? 0.01 : -0.02);
    std::vector<double> gw(params.size(), 0.0), gc(params.size(), 0.0);
    ev = evaluateLatticeDemonstration(params, *demo, ws, {}, solver, &gw, &warm);
    const auto cold = evaluateLatticeDemonstration(params, *demo, coldWs, {}, solver, &gc);
    ASSERT_EQ(ev.status, SolveStatus::Converged);
    EXPECT_EQ(ev.warm, k <= kWarmRefresh) << "evaluation " << k;
    EXPECT_NEAR(ev.logLikelihood, cold.logLikelihood, 1e-9 * (1.0 + std::abs(cold.logLikelihood)));
    for (std::size_t i = 0; i < params.size(); ++i) EXPECT_NEAR(gw[i], gc[i], 1e-7 * (1.0 + std::abs(gc[i]))) << i;
    // Warm: the earlier states (this small map's region does not change here).
    if (ev.warm) {
      EXPECT_EQ(ev.states, warm.states.size());
    }
  }
  // The earlier states of another demonstration (this start is not among them): cold.
  auto other = makeLatticeDemonstration("e", gridPathTrajectory(w, {17, 2}, {3, 15}), w.stack, w.lethal, prims, {});
  ASSERT_TRUE(other) << other.error().message;
  LatticeWarmStart foreign = warm;
  foreign.states.assign(foreign.states.size(), foreign.states.front());  // one state, the goal's
  ev = evaluateLatticeDemonstration(params, *other, ws, {}, solver, nullptr, &foreign);
  EXPECT_EQ(ev.status, SolveStatus::Converged);
  EXPECT_FALSE(ev.warm);
  EXPECT_NEAR(ev.logLikelihood, evaluateLatticeDemonstration(params, *other, coldWs, {}, solver).logLikelihood, 1e-9);
}

// With a heading feature (the wrong side of the road), the gradient of its weight and of every
// other parameter still matches central differences.
TEST(LatticeMaxEnt, GradientWithAHeadingFeatureMatchesCentralDifferences) {
  const World w = smallWorld(20, 11);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  LatticeModelOptions model;
  model.headingFeatures = {{"wrong_side", "road"}};
  auto demo = makeLatticeDemonstration("d", gridPathTrajectory(w, {2, 3}, {17, 15}), w.stack, w.lethal, prims, {}, {},
                                       model);
  ASSERT_TRUE(demo) << demo.error().message;
  ASSERT_TRUE(demo->heading);
  EXPECT_EQ(latticeParameterCount(*w.stack, model), 5u + kPrimitiveTerms + 1u);
  // Some road cells are on the wrong side for some headings and not for others.
  std::size_t ones = 0;
  for (float v : demo->heading->values) ones += v > 0.5f;
  EXPECT_GT(ones, 0u);
  EXPECT_LT(ones, demo->heading->values.size());
  const std::vector<double> params{0.3, -0.4, 0.6, -0.2, 0.1, -0.5, 0.4, 0.3, -0.2, 0.7};
  LatticeWorkspace ws;
  SolverOptions solver;
  solver.tolerance = 1e-12;
  std::vector<double> grad(params.size(), 0.0);
  const auto ev = evaluateLatticeDemonstration(params, *demo, ws, model, solver, &grad);
  ASSERT_EQ(ev.status, SolveStatus::Converged);
  for (std::size_t i = 0; i < params.size(); ++i) {
    const double h = 1e-5;
    auto pp = params, pm = params;
    pp[i] += h;
    pm[i] -= h;
    const double fp = evaluateLatticeDemonstration(pp, *demo, ws, model, solver).logLikelihood;
    const double fm = evaluateLatticeDemonstration(pm, *demo, ws, model, solver).logLikelihood;
    const double fd = (fp - fm) / (2 * h);
    EXPECT_NEAR(grad[i], fd, 1e-5 * (1.0 + std::abs(fd))) << "parameter " << i;
  }
  EXPECT_NE(grad.back(), 0.0);
  // A vanishing heading term gives the model without heading features.
  auto plain = makeLatticeDemonstration("d", gridPathTrajectory(w, {2, 3}, {17, 15}), w.stack, w.lethal, prims, {});
  auto zero = params;
  zero.back() = -60.0;  // exp(-60) nats per cell length
  const std::vector<double> base(params.begin(), params.end() - 1);
  EXPECT_NEAR(evaluateLatticeDemonstration(zero, *demo, ws, model, solver).logLikelihood,
              evaluateLatticeDemonstration(base, *plain, ws, {}, solver).logLikelihood, 1e-9);
  // What the chain crosses of the feature and what the model expects: the gradient's heading
  // entry is exp(eta) (expected - demonstrated); a dearer wrong side is expected less.
  const auto use = headingFeatureUse(params, *demo, ws, model, solver);
  ASSERT_EQ(use.status, SolveStatus::Converged);
  ASSERT_EQ(use.demonstrated.size(), 1u);
  ASSERT_EQ(use.expected.size(), 1u);
  EXPECT_NEAR(std::exp(params.back()) * (use.expected[0] - use.demonstrated[0]), grad.back(), 1e-9);
  EXPECT_GE(use.demonstrated[0], 0.0);
  EXPECT_GT(use.expected[0], 0.0);
  auto dear = params;
  dear.back() = 3.0;  // e^3 = 20 nats per cell length
  const auto avoided = headingFeatureUse(dear, *demo, ws, model, solver);
  ASSERT_EQ(avoided.status, SolveStatus::Converged);
  EXPECT_EQ(avoided.demonstrated[0], use.demonstrated[0]);
  EXPECT_LT(avoided.expected[0], use.expected[0]);
  EXPECT_TRUE(headingFeatureUse(base, *plain, ws, {}, solver).demonstrated.empty());
}

// wrong_side:road on a straight road along x: driving east (+x) the wrong half is the northern
// one, driving west the southern one; driving north or south across the road there is no wrong
// half (cross(u, grad d) = 0 off the ends).
TEST(HeadingFeatures, WrongSideOfAStraightRoadDependsOnTheDirectionOfTravel) {
  const core::GridGeometry g{30, 12, 0.5, {0, 0}};
  perception::BinaryMaps maps;
  maps["road"] = core::Grid<std::uint8_t>(g, 0);
  for (int y = 3; y <= 8; ++y)
    for (int x = 0; x < 30; ++x) maps["road"](x, y) = 1;  // 6 cells wide: y in [3, 8]
  const auto stack = testing::makeStack(testing::featureSet("t", {{"road", {}}}), maps);
  const auto headings = primitives::HeadingSet::uniform(16);
  auto hf = computeHeadingFeatures(*stack, {{"wrong_side", "road"}}, headings);
  ASSERT_TRUE(hf) << hf.error().message;
  const int east = 0, west = 8, north = 4;
  for (int x = 5; x < 25; ++x) {
    for (int y : {3, 4, 5}) {  // southern half
      EXPECT_EQ(hf->at(0, east, g.index(x, y)), 0.0f);
      EXPECT_EQ(hf->at(0, west, g.index(x, y)), 1.0f);
      EXPECT_EQ(hf->at(0, north, g.index(x, y)), 0.0f);
    }
    for (int y : {6, 7, 8}) {  // northern half
      EXPECT_EQ(hf->at(0, east, g.index(x, y)), 1.0f);
      EXPECT_EQ(hf->at(0, west, g.index(x, y)), 0.0f);
    }
    EXPECT_EQ(hf->at(0, east, g.index(x, 1)), 0.0f);  // grass
  }
  auto bad = computeHeadingFeatures(*stack, {{"wrong_side", "gravel"}}, headings);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("no feature 'gravel' (it has: road"), std::string::npos) << bad.error().message;
  EXPECT_FALSE(HeadingFeatureSpec::parse("left_side:road"));
  EXPECT_FALSE(HeadingFeatureSpec::parse("road"));
  EXPECT_EQ(HeadingFeatureSpec::parse("wrong_side:road").value().source, "road");
}

// Leaving out the states whose hard cost through them exceeds the demonstration's by 30 nats
// changes the likelihood and its gradient by less than the solver's tolerance.
TEST(LatticeMaxEnt, TheRelevantStatesGiveTheWholeLatticesAnswer) {
  const World w = smallWorld(40, 13);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  auto demo = makeLatticeDemonstration("d", gridPathTrajectory(w, {3, 4}, {30, 9}), w.stack, w.lethal, prims, {});
  ASSERT_TRUE(demo) << demo.error().message;
  const std::vector<double> params{0.3, -0.4, 0.6, -0.2, 0.1, -0.5, 0.4, 0.3, -0.2};
  LatticeWorkspace ws;
  SolverOptions whole;
  whole.wholeMap = true;
  std::vector<double> gWhole(params.size(), 0.0), gBand(params.size(), 0.0);
  const auto a = evaluateLatticeDemonstration(params, *demo, ws, {}, whole, &gWhole);
  const auto b = evaluateLatticeDemonstration(params, *demo, ws, {}, {}, &gBand);
  ASSERT_EQ(a.status, SolveStatus::Converged);
  ASSERT_EQ(b.status, SolveStatus::Converged);
  EXPECT_LT(b.states, a.states / 2) << "the band keeps " << b.states << " of " << a.states << " states";
  EXPECT_NEAR(a.logLikelihood, b.logLikelihood, 1e-6);
  for (std::size_t i = 0; i < params.size(); ++i) EXPECT_NEAR(gWhole[i], gBand[i], 1e-5) << "parameter " << i;
}

TEST(LatticeMaxEnt, ProjectionFollowsTheTrajectoryAndReportsTheFit) {
  const World w = smallWorld(24, 3);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  const auto traj = gridPathTrajectory(w, {2, 2}, {21, 18});
  auto demo = makeLatticeDemonstration("d", traj, w.stack, w.lethal, prims, {});
  ASSERT_TRUE(demo) << demo.error().message;
  ASSERT_FALSE(demo->steps.empty());
  EXPECT_EQ(demo->steps.front().x, 2);
  EXPECT_EQ(demo->steps.front().y, 2);
  const auto chain = demo->poses();
  const auto end = w.stack->geometry().worldToCell({chain.back().x, chain.back().y}).value();
  EXPECT_EQ(end.x, 21);
  EXPECT_EQ(end.y, 18);
  EXPECT_LE(demo->fitMhd_m, 0.75 * 0.5);  // the default bound is 1.5 cells
  EXPECT_GE(demo->fitMax_m, demo->fitMhd_m);
  EXPECT_LE(demo->fitMax_m, 3.0 * 0.5 + 1e-9);  // within the band
  // Consecutive steps chain: each starts where the last ended, in its end heading.
  for (std::size_t i = 1; i < demo->steps.size(); ++i) {
    const auto& prev = demo->env->action(demo->steps[i - 1].action);
    EXPECT_EQ(demo->steps[i].x, demo->steps[i - 1].x + prev.dx);
    EXPECT_EQ(demo->steps[i].y, demo->steps[i - 1].y + prev.dy);
    EXPECT_EQ(demo->env->action(demo->steps[i].action).startHeading, prev.endHeading);
  }
}

TEST(LatticeMaxEnt, ProjectionAndModelErrorsNameTheProblem) {
  const World w = smallWorld(16, 3);
  const auto traj = gridPathTrajectory(w, {2, 2}, {13, 12});
  // Primitives for another resolution.
  auto other = makeLatticeDemonstration("d7", traj, w.stack, w.lethal, latnav::testing::makeTestPrimitives(0.25), {});
  ASSERT_FALSE(other);
  EXPECT_NE(other.error().message.find("demonstration d7: the motion primitives are for 0.25 m cells, the feature stack has 0.5 m"),
            std::string::npos)
      << other.error().message;
  // Floors under which the soft values diverge: the in-place turns are (almost) free.
  LatticeModelOptions loose;
  loose.minTurnInPlaceCost = 0.01;
  auto diverging = makeLatticeDemonstration("d", traj, w.stack, w.lethal, latnav::testing::makeTestPrimitives(0.5), {},
                                            {}, loose);
  ASSERT_FALSE(diverging);
  EXPECT_NE(diverging.error().message.find("expected < 1, or the soft values diverge"), std::string::npos)
      << diverging.error().message;
  // A fit bound no chain can meet.
  LatticeProjectionOptions strict;
  strict.maxFitError_m = 1e-6;
  auto tight = makeLatticeDemonstration("d9", traj, w.stack, w.lethal, latnav::testing::makeTestPrimitives(0.5), {},
                                        strict);
  if (!tight) {
    EXPECT_NE(tight.error().message.find("demonstration d9: its primitive chain fits the trajectory to"), std::string::npos)
        << tight.error().message;
  }
  // A band too narrow for the primitives to follow a trajectory with a sharp corner.
  core::Trajectory corner;
  corner.poses = {{1.25, 1.25, 0.0}, {6.25, 1.25, 0.0}, {6.25, 6.25, M_PI / 2}};
  LatticeProjectionOptions narrow;
  narrow.band_m = 0.01;
  auto none = makeLatticeDemonstration("d3", corner, w.stack, w.lethal,
                                       latnav::testing::makeTestPrimitives(0.5, /*turnInPlace=*/false), {}, narrow);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("demonstration d3: no chain of the motion primitives"), std::string::npos)
      << none.error().message;
  // An empty trajectory is the grid demonstration's error.
  auto empty = makeLatticeDemonstration("d0", core::Trajectory{}, w.stack, w.lethal,
                                        latnav::testing::makeTestPrimitives(0.5), {});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("d0"), std::string::npos) << empty.error().message;
}

TEST(LatticeMaxEnt, TrainingRaisesTheLikelihoodAndLearnsThatStraightDemonstrationsDoNotTurn) {
  const World w = smallWorld(20, 7);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  // Straight demonstrations along rows and columns: turning is what they never do.
  std::vector<LatticeDemonstration> demos;
  for (int k = 0; k < 3; ++k) {
    core::Trajectory t;
    for (int i = 0; i <= 14; ++i) {
      if (k == 1)
        t.poses.push_back({(3 + k * 5) * 0.5 + 0.25, (2 + i) * 0.5 + 0.25, M_PI / 2});
      else
        t.poses.push_back({(2 + i) * 0.5 + 0.25, (3 + k * 5) * 0.5 + 0.25, 0.0});
    }
    auto d = makeLatticeDemonstration("s" + std::to_string(k), t, w.stack, w.lethal, prims, {});
    ASSERT_TRUE(d) << d.error().message;
    demos.push_back(std::move(*d));
  }
  std::vector<double> params0(latticeParameterCount(*w.stack), 0.0);
  TrainOptions options;
  options.maxIterations = 60;
  auto result = trainLatticeMaxEnt(demos, params0, {}, options, core::StopCondition::never());
  ASSERT_TRUE(result) << result.error().message;
  EXPECT_EQ(result->status, TrainStatus::Converged) << result->message;
  // Under the floor c_min = 3 per cell the straight paths are already likely at zero weights (LL
  // -19.27 over the three), and learning adds little (-19.24): what c_min does to expressiveness.
  EXPECT_GT(result->logLikelihood, result->initialLogLikelihood + 0.02);
  // Turning, driving or in place, is what the demonstrations never do: both weights rise from
  // exp(0) = 1 nat per rad (to 3.5 and 7.9 when this was written); reversing has no primitive.
  EXPECT_GT(std::exp(result->theta[5 + 1]), 2.5) << "nats per rad of turning while driving";
  EXPECT_GT(std::exp(result->theta[5 + 2]), 2.5) << "nats per rad of turning in place";
  EXPECT_EQ(result->theta[5 + 3], 0.0);
  // Errors.
  auto wrong = trainLatticeMaxEnt(demos, std::vector<double>(3, 0.0), {}, options, core::StopCondition::never());
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("expected 9 (5 features and 4 primitive terms), got 3"), std::string::npos)
      << wrong.error().message;
  auto none = trainLatticeMaxEnt({}, params0, {}, options, core::StopCondition::never());
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no demonstrations"), std::string::npos);
}

// The planner side: a lattice behaviour's per-primitive costs reach the planner's actions exactly,
// through the reward layer, and replace (not add to) what was set before.
TEST(LatticeMaxEnt, TheRewardLayersPrimitiveCostsReachThePlannersActions) {
  const World w = smallWorld(12, 3);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  Behaviour b;
  b.name = "lat";
  b.featureSet = testing::featureSet("t", {{"road", {2.0}}, {"grass", {3.0}}});
  b.weights = {0.1, 0.2, 0.3, 0.4, 0.5};
  b.model = "lattice";
  b.primitiveTerms = {0.5, 2.0, 3.0, 10.0};
  b.minTurnInPlaceCost = 4.0;
  IocRewardLayer layer("reward", costlayers::CombineRule::Sum, 2.0);
  ASSERT_TRUE(layer.setFeatures(w.stack));
  ASSERT_TRUE(layer.setBehaviour(b));
  const auto costs = layer.primitiveCosts(*prims);
  ASSERT_EQ(costs.size(), prims->size());
  for (std::size_t i = 0; i < prims->size(); ++i) {
    const auto& p = prims->all()[i];
    const double inPlace = p.length_m < 1e-9 ? p.turn_rad : 0.0;
    const double expected =
        2.0 * (4.0 * inPlace + 0.5 * p.length_m / 0.5 + 2.0 * (p.turn_rad - inPlace) + 3.0 * inPlace);
    EXPECT_NEAR(costs[i], expected, 1e-12) << "primitive " << i;
  }
  auto grid = std::make_shared<core::CostGrid>(w.stack->geometry(), 1.0f);
  auto env = lattice::LatticeEnvironment::create(grid, prims, {}, lattice::CostMode::integralMode()).value();
  std::vector<double> before;
  for (const auto& a : env.actions()) before.push_back(env.actionCost(5, 5, a));
  ASSERT_TRUE(env.setLearnedActionCosts(costs));
  ASSERT_TRUE(env.setLearnedActionCosts(costs));  // replaces
  for (std::size_t i = 0; i < env.actions().size(); ++i)
    EXPECT_NEAR(env.actionCost(5, 5, env.actions()[i]), before[i] + costs[env.actions()[i].primitive], 1e-12);
  ASSERT_TRUE(env.setLearnedActionCosts({}));
  for (std::size_t i = 0; i < env.actions().size(); ++i) EXPECT_EQ(env.actionCost(5, 5, env.actions()[i]), before[i]);
  auto wrong = env.setLearnedActionCosts({1.0, 2.0});
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("expected " + std::to_string(prims->size()) + " (one per primitive), got 2"),
            std::string::npos);
  std::vector<double> negative(prims->size(), 0.0);
  negative[3] = -1.0;
  EXPECT_FALSE(env.setLearnedActionCosts(negative));
  // A grid behaviour has none.
  b.model = "grid";
  b.primitiveTerms.clear();
  ASSERT_TRUE(layer.setBehaviour(b));
  EXPECT_TRUE(layer.primitiveCosts(*prims).empty());
}

}  // namespace
}  // namespace latnav::learn

namespace latnav::learn {
namespace {

// A lattice behaviour with the heading feature wrong_side:road reaches the planner: on a straight
// road the plan east keeps to the southern half and the plan west to the northern half, and a
// straight action's cost differs between the halves by exactly the learned term.
TEST(LatticeMaxEnt, HeadingFeatureCostsMakeThePlannerKeepRight) {
  const core::GridGeometry g{60, 16, 0.5, {0, 0}};
  perception::BinaryMaps maps;
  maps["road"] = core::Grid<std::uint8_t>(g, 0);
  for (int y = 4; y <= 11; ++y)
    for (int x = 0; x < 60; ++x) maps["road"](x, y) = 1;  // 4 m wide, y in [2, 6] m; centre 4 m
  const auto stack = testing::makeStack(testing::featureSet("t", {{"road", {}}}), maps);
  const auto prims = latnav::testing::makeTestPrimitives(0.5);
  Behaviour b;
  b.name = "keep_right";
  b.featureSet = testing::featureSet("t", {{"road", {}}});
  b.weights.assign(b.featureSet.featureCount(), 0.0);
  b.model = "lattice";
  b.primitiveTerms = {0.5, 0.5, 0.5, 0.5};
  b.minTurnInPlaceCost = 4.0;
  b.headingFeatures = {{"wrong_side", "road"}};
  b.headingTerms = {2.0};
  ASSERT_TRUE(b.validate());
  // The YAML round trip keeps them.
  auto back = Behaviour::parse(b.toYaml(), "b.yaml");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->headingFeatures.size(), 1u);
  EXPECT_EQ(back->headingFeatures[0].name(), "wrong_side:road");
  EXPECT_EQ(back->headingTerms[0], 2.0);

  IocRewardLayer layer("reward", costlayers::CombineRule::Sum, 1.0);
  ASSERT_TRUE(layer.configure(g));
  ASSERT_TRUE(layer.setFeatures(stack));
  ASSERT_TRUE(layer.setBehaviour(b));
  const core::CostGrid master(g, 0.0f);
  layer.update(master, costlayers::CellWindow::all(g));
  auto grid = std::make_shared<core::CostGrid>(layer.costs());
  auto env = lattice::LatticeEnvironment::create(grid, prims, {}, lattice::CostMode::integralMode()).value();
  const auto extra = layer.headingCosts(prims->headings());
  ASSERT_TRUE(extra);
  // The heading features are computed once and reused until the stack changes.
  EXPECT_EQ(layer.headingFeatureComputations(), 1u);
  EXPECT_EQ(*layer.headingCosts(prims->headings()), *extra);
  EXPECT_EQ(layer.headingFeatureComputations(), 1u);
  layer.markFeaturesChanged(costlayers::CellWindow::all(g));
  EXPECT_EQ(*layer.headingCosts(prims->headings()), *extra);
  EXPECT_EQ(layer.headingFeatureComputations(), 2u);
  ASSERT_TRUE(env.setHeadingCosts(extra));
  // The straight east action (heading 0, one cell): south half vs north half.
  const lattice::Action* east = nullptr;
  for (std::uint32_t i = env.actionBegin(0); i < env.actionBegin(1); ++i)
    if (env.action(i).dx == 1 && env.action(i).dy == 0 && env.action(i).endHeading == 0) east = &env.action(i);
  ASSERT_NE(east, nullptr);
  const double south = env.actionCost(30, 6, *east), north = env.actionCost(30, 9, *east);
  const double len = prims->all()[east->primitive].length_m;
  EXPECT_NEAR(north - south, 2.0 / 0.5 * len, 1e-4);
  lattice::LatticePlanner planner(env);
  const lattice::PlannerParams params;
  for (bool toEast : {true, false}) {
    const core::Pose2 a{toEast ? 1.25 : 28.75, 4.25, toEast ? 0.0 : M_PI}, z{toEast ? 28.75 : 1.25, 4.25, toEast ? 0.0 : M_PI};
    const auto r = planner.plan(a, z, params);
    ASSERT_EQ(r.status, lattice::PlannerStatus::Solved) << r.message;
    std::size_t n = 0, right = 0;
    for (const auto& q : r.plan.densePoses)
      if (q.x > 8.0 && q.x < 22.0) ++n, right += toEast ? q.y < 4.0 : q.y > 4.0;
    ASSERT_GT(n, 10u);
    EXPECT_EQ(right, n) << (toEast ? "east" : "west");
  }
  // Without the heading costs the two halves cost the same.
  ASSERT_TRUE(env.setHeadingCosts(nullptr));
  EXPECT_EQ(env.actionCost(30, 6, *east), env.actionCost(30, 9, *east));
  std::vector<float> bad(extra->size(), 0.0f);
  bad[7] = -1.0f;
  EXPECT_FALSE(env.setHeadingCosts(std::make_shared<const std::vector<float>>(bad)));
  // A grid behaviour cannot have heading features.
  b.model = "grid";
  b.primitiveTerms.clear();
  auto v = b.validate();
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("a grid behaviour has no heading features"), std::string::npos);
}

}  // namespace
}  // namespace latnav::learn
