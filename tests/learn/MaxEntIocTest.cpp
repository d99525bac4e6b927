#include "latnav/learn/MaxEntIoc.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "../../learn/src/VectorExp.hpp"
#include "LearnTestSupport.hpp"
#include "latnav/core/Metrics.hpp"

namespace latnav::learn {
namespace {

using core::CellIndex;
using core::GridGeometry;
using testing::blobs;
using testing::featureSet;
using testing::makeStack;
using testing::sampleDemos;
using testing::smallWorld;
using testing::standardSetWorld;
using testing::World;

constexpr double kSqrt2 = 1.41421356237309504880;

TEST(VectorExp, MatchesStdExpToTheLastBits) {
  std::vector<double> x;
  for (double v = -720.0; v <= 5.0; v += 0.0137) x.push_back(v);
  x.push_back(0.0);
  x.push_back(-1e-300);
  std::vector<double> fast(x.size()), ref(x.size());
  detail::expArray(x.data(), fast.data(), x.size());
  detail::expArrayScalar(x.data(), ref.data(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) ASSERT_NEAR(fast[i], ref[i], 1e-14 * ref[i]) << "exp(" << x[i] << ")";
  EXPECT_EQ(fast[x.size() - 2], 1.0);
  std::printf("expArray: %s path\n", detail::expArrayVectorised() ? "AVX2 + FMA" : "scalar");
}

// The soft values from the sweeps equal the exact solution of the linear system in exp space,
// z(s) = sum_{s'} exp(-l c(s')) z(s'), z(goal) = 1, W = -log z (dense solve on a small grid).
TEST(SoftValues, MatchDenseLinearSolve) {
  const GridGeometry g{7, 5, 1.0, {0, 0}};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(kMinStepCost, kMinStepCost + 3.0);
  std::vector<double> cost(g.cellCount());
  for (auto& c : cost) c = uni(rng);
  core::Grid<std::uint8_t> passable(g, 1);
  passable(3, 1) = passable(3, 2) = passable(3, 3) = 0;  // a wall with gaps at y = 0 and 4
  const CellIndex goal{6, 2};
  IocWorkspace ws;
  const int sweeps = solveSoftValues(cost, passable, goal, ws, {});
  ASSERT_GT(sweeps, 0);

  const int n = static_cast<int>(g.cellCount());
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const int i = static_cast<int>(g.index(x, y));
      if (passable(x, y) == 0) continue;
      if (x == goal.x && y == goal.y) {
        b(i) = 1.0;
        continue;
      }
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx == 0 && dy == 0) || !g.contains(x + dx, y + dy) || passable(x + dx, y + dy) == 0) continue;
          const int j = static_cast<int>(g.index(x + dx, y + dy));
          a(i, j) -= std::exp(-((dx != 0 && dy != 0) ? kSqrt2 : 1.0) * cost[static_cast<std::size_t>(j)]);
        }
    }
  const Eigen::VectorXd z = a.partialPivLu().solve(b);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (passable(x, y) == 0) continue;
      const double expected = -std::log(z(static_cast<int>(g.index(x, y))));
      EXPECT_NEAR(ws.value[ws.padded(x, y)], expected, 1e-8) << x << "," << y;
    }
}

// One formula for a cell's cost: the cost map, the grid solver's path cost and the clamp all agree
// with modelCellCost, written out here as c = 3 + exp(min(u, 20)).
TEST(MaxEntIoc, CostMapAndSolverShareTheCostFormula) {
  const World w = smallWorld(24, 11);
  const auto& stack = *w.stack;
  ASSERT_EQ(stack.count(), 5u);  // road, road_blur2, grass, grass_blur3, bias
  EXPECT_DOUBLE_EQ(modelCellCost(0.0), 4.0);
  EXPECT_DOUBLE_EQ(modelCellCost(1.0, 2.0), 2.0 + std::exp(1.0));
  EXPECT_DOUBLE_EQ(modelCellCost(100.0), 3.0 + std::exp(20.0));  // clamped at kMaxExponent
  const std::vector<double> theta{-1.0, 0.5, 1.0, 0.3, 0.2};
  const auto expected = [&](core::CellIndex c) {
    const float* phi = stack.features(stack.geometry().index(c.x, c.y));
    double u = 0.0;
    for (std::size_t f = 0; f < theta.size(); ++f) u += theta[f] * phi[f];
    return 3.0 + std::exp(std::min(u, 20.0));
  };
  const auto costs = cellCosts(theta, stack).value();
  for (int y = 0; y < costs.height(); ++y)
    for (int x = 0; x < costs.width(); ++x)
      EXPECT_FLOAT_EQ(costs(x, y), static_cast<float>(expected({x, y}))) << x << "," << y;
  // A bias of 40 clamps every cell at 3 + e^20.
  const auto clamped = cellCosts({0.0, 0.0, 0.0, 0.0, 40.0}, stack).value();
  EXPECT_FLOAT_EQ(clamped(3, 3), static_cast<float>(3.0 + std::exp(20.0)));
  // The solver's cost of the demonstration: each step's length times the cost of the cell entered.
  const auto path = mostLikelyPath(costs, core::Grid<std::uint8_t>(stack.geometry(), 1), {2, 3}, {20, 19});
  const auto demo = makeDemonstrationFromCells("d", path, w.stack, w.lethal).value();
  double pathCost = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const bool diagonal = path[i].x != path[i - 1].x && path[i].y != path[i - 1].y;
    pathCost += (diagonal ? std::sqrt(2.0) : 1.0) * expected(path[i]);
  }
  IocWorkspace ws;
  const auto ev = evaluateDemonstration(theta, demo, ws);
  ASSERT_EQ(ev.status, SolveStatus::Converged);
  EXPECT_NEAR(ev.pathCost, pathCost, 1e-9 * pathCost);
}

TEST(MaxEntIoc, GradientMatchesFiniteDifferences) {
  const World w = smallWorld(24, 11);
  const auto& stack = *w.stack;
  ASSERT_EQ(stack.count(), 5u);  // road, road_blur2, grass, grass_blur3, bias
  const std::vector<double> thetaPath{-1.0, 0.5, 1.0, 0.3, 0.2};
  const auto costs = cellCosts(thetaPath, stack).value();
  const auto path = mostLikelyPath(costs, core::Grid<std::uint8_t>(stack.geometry(), 1), {2, 3}, {20, 19});
  ASSERT_GT(path.size(), 10u);
  const auto demo = makeDemonstrationFromCells("d", path, w.stack, w.lethal).value();

  const std::vector<double> theta{0.3, -0.4, 0.6, -0.2, 0.1};
  IocWorkspace ws;
  std::vector<double> grad(theta.size(), 0.0);
  const auto ev = evaluateDemonstration(theta, demo, ws, {}, &grad);
  ASSERT_EQ(ev.status, SolveStatus::Converged);
  EXPECT_LT(ev.logLikelihood, 0.0);
  EXPECT_NEAR(ev.absorbed, 1.0, 1e-6);
  for (std::size_t f = 0; f < theta.size(); ++f) {
    const double h = 1e-5;
    auto tp = theta, tm = theta;
    tp[f] += h;
    tm[f] -= h;
    const double fp = evaluateDemonstration(tp, demo, ws).logLikelihood;
    const double fm = evaluateDemonstration(tm, demo, ws).logLikelihood;
    const double fd = (fp - fm) / (2 * h);
    EXPECT_NEAR(grad[f], fd, 1e-4 * (1.0 + std::abs(fd))) << "feature " << stack.info()[f].name;
  }
}

double ws_max(const IocWorkspace& ws) {  // largest soft correction B - W of a solve
  double m = 0.0;
  for (std::size_t i = 0; i < ws.value.size(); ++i)
    if (std::isfinite(ws.value[i]) && std::isfinite(ws.hard[i])) m = std::max(m, ws.hard[i] - ws.value[i]);
  return m;
}

// The linear (scaled) passes and the log-space passes the solver falls back to agree.
TEST(MaxEntIoc, LinearAndLogSpaceSolversAgree) {
  const World w = smallWorld(40, 17);
  std::vector<CellIndex> cells;
  for (int x = 2; x < 38; ++x) cells.push_back({x, 3 + x / 2});
  const auto demo = makeDemonstrationFromCells("d", cells, w.stack, w.lethal).value();
  const std::vector<double> theta{0.5, -1.0, 0.8, 0.2, -0.3};
  IocWorkspace a, b;
  std::vector<double> ga(theta.size(), 0.0), gb(theta.size(), 0.0);
  SolverOptions logSpace;
  logSpace.logSpace = true;
  const auto ea = evaluateDemonstration(theta, demo, a, {}, &ga);
  const auto eb = evaluateDemonstration(theta, demo, b, logSpace, &gb);
  ASSERT_EQ(ea.status, SolveStatus::Converged);
  ASSERT_EQ(eb.status, SolveStatus::Converged);
  EXPECT_NEAR(ea.logLikelihood, eb.logLikelihood, 1e-7);
  EXPECT_NEAR(eb.absorbed, 1.0, 1e-6);
  for (std::size_t f = 0; f < theta.size(); ++f) EXPECT_NEAR(ga[f], gb[f], 1e-6 * (1 + std::abs(ga[f])));
  // The overflow fallback (log-space passes, then rescaling) when exp(B - W) exceeds a limit:
  // forced here with a limit of e^2, the same answer.
  SolverOptions smallLimit;
  smallLimit.scaledLimit = std::exp(2.0);
  IocWorkspace c;
  std::vector<double> gc(theta.size(), 0.0);
  const auto ec = evaluateDemonstration(theta, demo, c, smallLimit, &gc);
  ASSERT_EQ(ec.status, SolveStatus::Converged);
  EXPECT_GT(ws_max(a), 2.0);  // the corrections B - W do exceed 2 nats on this map
  EXPECT_NEAR(ea.logLikelihood, ec.logLikelihood, 1e-7);
  for (std::size_t f = 0; f < theta.size(); ++f) EXPECT_NEAR(ga[f], gc[f], 1e-6 * (1 + std::abs(ga[f])));
}

// Over-relaxed passes (opt-in, safeguarded) converge to the plain Gauss-Seidel answer; they are
// off by default because they need more passes, not fewer (counts are deterministic).
TEST(MaxEntIoc, RelaxedPassesMatchPlainGaussSeidel) {
  const World w = smallWorld(40, 17);
  std::vector<CellIndex> cells;
  for (int x = 2; x < 38; ++x) cells.push_back({x, 3 + x / 2});
  const auto demo = makeDemonstrationFromCells("d", cells, w.stack, w.lethal).value();
  const std::vector<double> theta{0.5, -1.0, 0.8, 0.2, -0.3};
  ASSERT_EQ(SolverOptions{}.relaxation, 1.0);
  SolverOptions tight;  // a long tail: the relaxation engages
  tight.tolerance = 1e-13;
  IocWorkspace a;
  std::vector<double> ga(theta.size(), 0.0);
  const auto plain = evaluateDemonstration(theta, demo, a, tight, &ga);
  ASSERT_EQ(plain.status, SolveStatus::Converged);
  for (const double omega : {0.0, 1.2, 1.5, 1.9}) {
    SolverOptions relaxed = tight;
    relaxed.relaxation = omega;
    IocWorkspace b;
    std::vector<double> gb(theta.size(), 0.0);
    const auto ev = evaluateDemonstration(theta, demo, b, relaxed, &gb);
    ASSERT_EQ(ev.status, SolveStatus::Converged) << omega;
    EXPECT_NEAR(ev.logLikelihood, plain.logLikelihood, 1e-6 * (1 + std::abs(plain.logLikelihood))) << omega;
    EXPECT_NEAR(ev.absorbed, 1.0, 1e-6) << omega;
    for (std::size_t f = 0; f < theta.size(); ++f) EXPECT_NEAR(gb[f], ga[f], 1e-6 * (1 + std::abs(ga[f]))) << omega;
    for (std::size_t i = 0; i < a.value.size(); ++i)
      if (std::isfinite(a.value[i])) {
        ASSERT_NEAR(b.value[i], a.value[i], 1e-6) << omega;
      }
    // Counts on this fixture (plain: 22 backward, 14 forward): adaptive 22 / 13; a fixed omega of
    // 1.2-1.9 overshoots, the safeguard falls back, and the passes rise (25 / 16-17).
    if (omega > 1.0) {
      EXPECT_GT(ev.backwardSweeps, plain.backwardSweeps) << omega;
    } else {
      EXPECT_LE(ev.backwardSweeps + ev.forwardSweeps, plain.backwardSweeps + plain.forwardSweeps);
    }
  }
}

// The solve leaves out the cells more than 30 nats above the start and the demonstration: the
// same LL, gradient and visits as the whole map's solve, on fewer cells.
TEST(MaxEntIoc, RelevantCellsOnlyMatchWholeMap) {
  const World w = smallWorld(40, 17);
  std::vector<CellIndex> cells;
  for (int x = 2; x < 9; ++x) cells.push_back({x, 3});
  const auto demo = makeDemonstrationFromCells("d", cells, w.stack, w.lethal).value();
  const std::vector<double> theta{0.5, -1.0, 0.8, 0.2, -0.3};
  SolverOptions whole;
  whole.wholeMap = true;
  IocWorkspace a, b;
  std::vector<double> ga(theta.size(), 0.0), gb(theta.size(), 0.0);
  const auto ea = evaluateDemonstration(theta, demo, a, {}, &ga);
  const auto eb = evaluateDemonstration(theta, demo, b, whole, &gb);
  ASSERT_EQ(ea.status, SolveStatus::Converged);
  ASSERT_EQ(eb.status, SolveStatus::Converged);
  EXPECT_LT(a.order.size() * 2, b.order.size());  // at most half the cells solved for
  EXPECT_NEAR(ea.logLikelihood, eb.logLikelihood, 1e-6 * (1 + std::abs(eb.logLikelihood)));
  EXPECT_NEAR(ea.absorbed, 1.0, 1e-6);
  for (std::size_t f = 0; f < theta.size(); ++f) EXPECT_NEAR(ga[f], gb[f], 1e-6 * (1 + std::abs(gb[f])));
  for (std::size_t i = 0; i < a.visits.size(); ++i) ASSERT_NEAR(a.visits[i], b.visits[i], 1e-8);
  // Warm-started from its own earlier solve, still the whole map's answer.
  std::vector<double> warm;
  ASSERT_EQ(evaluateDemonstration(theta, demo, a, {}, nullptr, &warm).status, SolveStatus::Converged);
  std::vector<double> gc(theta.size(), 0.0);
  const auto ec = evaluateDemonstration(theta, demo, a, {}, &gc, &warm);
  ASSERT_EQ(ec.status, SolveStatus::Converged);
  EXPECT_NEAR(ec.logLikelihood, eb.logLikelihood, 1e-6 * (1 + std::abs(eb.logLikelihood)));
  for (std::size_t f = 0; f < theta.size(); ++f) EXPECT_NEAR(gc[f], gb[f], 1e-5 * (1 + std::abs(gb[f])));
}

// A solve warm-started from an earlier evaluation's soft values (other weights) gives the cold
// answer, in fewer passes; one whose values rose by more than exp can hold (y would underflow)
// falls back to log space and still does.
// A demonstration across a map with the standard set, at the paper's random start and at mild
// weights: the band of cells solved for (hard cost through a cell within the margin) gives the
// whole map's likelihood and gradient, from a fraction of its cells.
TEST(MaxEntIoc, RelevantBandMatchesWholeMapAcrossAMap) {
  const World w = standardSetWorld(96, 80, true);
  const auto sampled = sampleDemos(w, randomWeights(21, 7, 1.0), 3, 99);
  SolverOptions whole;
  whole.wholeMap = true;
  for (const double range : {5.0, 1.0}) {
    const auto theta = randomWeights(21, 13, range);
    for (const auto& demo : sampled.demos) {
      SCOPED_TRACE(demo.name + " range " + std::to_string(range));
      IocWorkspace a, b;
      std::vector<double> ga(21, 0.0), gb(21, 0.0);
      const auto ea = evaluateDemonstration(theta, demo, a, {}, &ga);
      const auto eb = evaluateDemonstration(theta, demo, b, whole, &gb);
      ASSERT_EQ(ea.status, SolveStatus::Converged);
      ASSERT_EQ(eb.status, SolveStatus::Converged);
      EXPECT_LT(a.order.size(), b.order.size());
      EXPECT_NEAR(ea.logLikelihood, eb.logLikelihood, 1e-6 * (1 + std::abs(eb.logLikelihood)));
      EXPECT_NEAR(ea.absorbed, 1.0, 1e-6);
      for (std::size_t f = 0; f < 21; ++f) EXPECT_NEAR(ga[f], gb[f], 1e-6 * (1 + std::abs(gb[f])));
      std::printf("%s range %.0f: %zu of %zu cells solved for\n", demo.name.c_str(), range, a.order.size(), b.order.size());
    }
  }
}

TEST(MaxEntIoc, WarmStartedSolvesMatchColdOnes) {
  const World w = smallWorld(40, 17);
  std::vector<CellIndex> cells;
  for (int x = 2; x < 38; ++x) cells.push_back({x, 3 + x / 2});
  const auto demo = makeDemonstrationFromCells("d", cells, w.stack, w.lethal).value();
  const std::vector<double> theta0{0.5, -1.0, 0.8, 0.2, -0.3};
  for (const double shift : {0.05, 4.0}) {
    std::vector<double> theta = theta0;
    for (auto& t : theta) t += shift;
    IocWorkspace a, b;
    std::vector<double> warm, ga(theta.size(), 0.0), gb(theta.size(), 0.0);
    ASSERT_EQ(evaluateDemonstration(theta0, demo, a, {}, nullptr, &warm).status, SolveStatus::Converged);
    ASSERT_FALSE(warm.empty());
    const auto cold = evaluateDemonstration(theta, demo, b, {}, &gb);
    const auto hot = evaluateDemonstration(theta, demo, a, {}, &ga, &warm);
    ASSERT_EQ(hot.status, SolveStatus::Converged) << shift;
    EXPECT_NEAR(hot.logLikelihood, cold.logLikelihood, 1e-6 * (1 + std::abs(cold.logLikelihood))) << shift;
    for (std::size_t f = 0; f < theta.size(); ++f) EXPECT_NEAR(ga[f], gb[f], 1e-5 * (1 + std::abs(gb[f]))) << shift;
    if (shift < 1.0) {
      EXPECT_LT(hot.backwardSweeps, cold.backwardSweeps);
    }
    EXPECT_NEAR(warm[a.padded(5, 5)], a.value[a.padded(5, 5)], 0.0);  // updated to this solve's W
  }
}

TEST(MaxEntIoc, UnreachableGoalIsReported) {
  const World w = smallWorld(16, 5);
  const auto g = w.stack->geometry();
  core::Grid<std::uint8_t> lethal(g, 0);
  for (int y = 0; y < g.height; ++y) lethal(8, y) = 1;  // a wall across the map
  // The path crosses the wall in one cell (1 of 16 cells: a rejected demonstration) ...
  std::vector<CellIndex> cells;
  for (int x = 0; x < 16; ++x) cells.push_back({x, 4});
  const auto rejected = makeDemonstrationFromCells("crossing", cells, w.stack, lethal);
  ASSERT_FALSE(rejected);
  EXPECT_NE(rejected.error().message.find("demonstration crossing: 1 of its 16 cells"), std::string::npos)
      << rejected.error().message;
  // ... and the learner reports a goal it cannot reach instead of looping.
  DemonstrationOptions lenient;
  lenient.maxLethalFraction = 0.5;
  auto demo = makeDemonstrationFromCells("crossing", cells, w.stack, lethal, lenient).value();
  demo.passable(8, 4) = 0;  // as if the map changed under it
  IocWorkspace ws;
  std::vector<double> grad(w.stack->count(), 0.0);
  const auto ev = evaluateDemonstration(std::vector<double>(w.stack->count(), 0.0), demo, ws, {}, &grad);
  EXPECT_EQ(ev.status, SolveStatus::Unreachable);
}

TEST(MaxEntIoc, SweepLimitIsReportedNotUsed) {
  const World w = smallWorld(32, 7);
  std::vector<CellIndex> cells;
  for (int x = 0; x < 30; ++x) cells.push_back({x, x / 2});
  const auto demo = makeDemonstrationFromCells("d", cells, w.stack, w.lethal).value();
  IocWorkspace ws;
  SolverOptions tight;
  tight.maxSweeps = 4;
  tight.tolerance = 1e-14;
  const auto ev = evaluateDemonstration(std::vector<double>(w.stack->count(), 0.0), demo, ws, tight);
  EXPECT_EQ(ev.status, SolveStatus::NotConverged);
  EXPECT_TRUE(std::isnan(ev.logLikelihood));
}

double cosine(const std::vector<double>& a, const std::vector<double>& b) {
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += a[i] * b[i];
    aa += a[i] * a[i];
    bb += b[i] * b[i];
  }
  return ab / std::sqrt(aa * bb);
}

TEST(MaxEntIoc, RecoversKnownWeightsFromSampledDemonstrations) {
  // Well identified: two independent maps, one blurred copy each (radii far apart), and a bias.
  const GridGeometry g{40, 40, 0.5, {0, 0}};
  perception::BinaryMaps maps;
  maps["road"] = blobs(g, 21, 0.4, 3.0);
  maps["grass"] = blobs(g, 22, 0.4, 2.0);
  World w;
  w.stack = makeStack(featureSet("rec", {{"road", {4.0}}, {"grass", {}}}), maps);
  w.lethal = core::Grid<std::uint8_t>(g, 0);
  ASSERT_EQ(w.stack->names(), (std::vector<std::string>{"road", "road_blur4", "grass", "bias"}));
  const std::vector<double> thetaStar{-1.5, 0.8, 1.2, 0.4};
  const auto sampled = sampleDemos(w, thetaStar, 50, 99);

  TrainOptions options;
  options.maxIterations = 100;
  options.threads = 2;
  const auto result = trainMaxEnt(sampled.demos, randomWeights(4, 7, 1.0), options, core::StopCondition::never()).value();
  ASSERT_GE(result.history.size(), 3u);
  for (std::size_t i = 1; i < result.history.size(); ++i)
    EXPECT_GE(result.history[i].logLikelihood, result.history[i - 1].logLikelihood) << "iteration " << i;
  std::vector<IocWorkspace> ws;
  const double llStar = evaluateAll(thetaStar, sampled.demos, ws, {}, nullptr, 1).logLikelihood;
  EXPECT_GE(result.logLikelihood, llStar);
  EXPECT_GE(cosine(result.theta, thetaStar), 0.95) << result.message;
  std::printf("recovered: cosine %.4f, LL %.3f vs LL* %.3f, %zu iterations, %d evaluations, %s; theta",
              cosine(result.theta, thetaStar), result.logLikelihood, llStar, result.history.size() - 1,
              result.evaluations, toString(result.status));
  for (double t : result.theta) std::printf(" %.3f", t);
  std::printf("\n");
}

// The paper's standard set (21 features, near-collinear blurred copies, so the weights are not
// identified): 10 sampled demonstrations give plans as close to held-out sampled paths as the
// plans of the weights that generated them (MHD within 10 %).
TEST(MaxEntIoc, StandardSetPlansMatchHeldOutPathsAsWellAsTheTrueWeights) {
  const World w = standardSetWorld(80, 60, false);
  const GridGeometry& g = w.stack->geometry();
  ASSERT_EQ(w.stack->count(), 21u);
  // Obstacles and zones of danger expensive, road cheap, grass in between; blurred copies add a margin.
  std::vector<double> thetaStar(21, 0.0);
  const auto idx = [&](const std::string& n) { return w.stack->indexOf(n).value(); };
  thetaStar[idx("obstacle")] = 3.0;
  thetaStar[idx("obstacle_blur2")] = 1.5;
  thetaStar[idx("road")] = -1.5;
  thetaStar[idx("road_blur3")] = -0.5;
  thetaStar[idx("grass")] = 0.5;
  thetaStar[idx("avoidance")] = 2.0;
  thetaStar[idx("avoidance_blur4")] = 1.0;
  thetaStar[idx("bias")] = 0.5;
  const auto train = sampleDemos(w, thetaStar, 10, 1234);
  const auto heldOut = sampleDemos(w, thetaStar, 20, 4321);

  TrainOptions options;
  options.threads = 2;
  options.maxIterations = 150;
  options.l2 = 1.0;  // a little ridge: 21 weights, several near-collinear, from 10 demonstrations
  const auto result = trainMaxEnt(train.demos, randomWeights(21, 3, 1.0), options, core::StopCondition::never()).value();
  EXPECT_GT(result.logLikelihood, result.initialLogLikelihood);

  const auto learned = cellCosts(result.theta, *w.stack).value();
  const auto truth = cellCosts(thetaStar, *w.stack).value();
  const core::Grid<std::uint8_t> passable(g, 1);
  auto points = [&](const std::vector<CellIndex>& cells) {
    std::vector<core::Point2> p;
    for (const auto& c : cells) p.push_back(g.cellCenter(c.x, c.y));
    return p;
  };
  double mhdLearned = 0.0, mhdTruth = 0.0;
  for (const auto& d : heldOut.demos) {
    const auto gt = points(d.cells);
    mhdLearned += core::modifiedHausdorff(points(mostLikelyPath(learned, passable, d.start(), d.goal())), gt);
    mhdTruth += core::modifiedHausdorff(points(mostLikelyPath(truth, passable, d.start(), d.goal())), gt);
  }
  mhdLearned /= static_cast<double>(heldOut.demos.size());
  mhdTruth /= static_cast<double>(heldOut.demos.size());
  std::vector<IocWorkspace> wsAll;
  const double heldLearned = evaluateAll(result.theta, heldOut.demos, wsAll, {}, nullptr, 1).logLikelihood;
  const double heldTruth = evaluateAll(thetaStar, heldOut.demos, wsAll, {}, nullptr, 1).logLikelihood;
  std::printf("held-out LL: learned %.2f, true weights %.2f\n", heldLearned, heldTruth);
  EXPECT_GE(heldLearned, 1.05 * heldTruth);  // both negative: within 5 %
  std::printf("standard set: mean MHD to held-out paths: learned %.3f m, true weights %.3f m (%s, %zu iterations)\n",
              mhdLearned, mhdTruth, toString(result.status), result.history.size() - 1);
  EXPECT_LE(mhdLearned, 1.10 * mhdTruth);
}

// The paper's random start on the standard set: the search on whitened weights converges, in
// fewer likelihood evaluations than plain L-BFGS on theta needs to get as far, and its result
// is in weight space (the likelihood re-evaluated at result.theta is the one reported).
TEST(MaxEntIoc, WhitenedSearchConvergesInFewerEvaluationsThanPlainLbfgs) {
  const World w = standardSetWorld(64, 70, false);
  const auto sampled = sampleDemos(w, randomWeights(21, 5, 1.0), 8, 77);
  TrainOptions options;
  options.threads = 2;
  options.maxIterations = 400;
  auto run = [&](bool whiten) {
    TrainOptions o = options;
    o.whiten = whiten;
    return trainMaxEnt(sampled.demos, randomWeights(21, 11), o, core::StopCondition::never()).value();
  };
  const auto whitened = run(true);
  const auto plain = run(false);
  std::printf("whitened: %s, %d evaluations, LL %.4f; plain: %s, %d evaluations, LL %.4f\n", toString(whitened.status),
              whitened.evaluations, whitened.logLikelihood, toString(plain.status), plain.evaluations, plain.logLikelihood);
  EXPECT_EQ(whitened.status, TrainStatus::Converged) << whitened.message;
  EXPECT_GE(whitened.logLikelihood, plain.logLikelihood - 1e-4 * std::abs(plain.logLikelihood));
  // The evaluations plain L-BFGS needed to come within 0.01 % of the whitened search's likelihood.
  int plainEvaluations = plain.evaluations + 1;
  for (const auto& h : plain.history)
    if (h.logLikelihood >= whitened.logLikelihood - 1e-4 * std::abs(whitened.logLikelihood)) {
      plainEvaluations = h.evaluations;
      break;
    }
  EXPECT_LT(whitened.evaluations, plainEvaluations);
  std::vector<IocWorkspace> ws;
  const double again = evaluateAll(whitened.theta, sampled.demos, ws, {}, nullptr, 1).logLikelihood;
  EXPECT_NEAR(again, whitened.logLikelihood, 1e-6 * std::abs(again));
}

TEST(MaxEntIoc, TrainingRespectsItsTimeBudgetAndReturnsTheBestSoFar) {
  const World w = smallWorld(48, 31);
  const auto sampled = sampleDemos(w, {-1.0, 0.5, 1.0, 0.3, 0.2}, 6, 5);
  TrainOptions options;
  options.maxIterations = 1000;
  options.tolerance = 0.0;
  options.gradientTolerance = 0.0;
  const auto result =
      trainMaxEnt(sampled.demos, randomWeights(5, 1), options, core::StopCondition::never().withMaxIterations(3)).value();
  EXPECT_EQ(result.status, TrainStatus::MaxIterations);  // the iteration cap of the stop condition
  EXPECT_LE(result.history.size(), 4u);
  EXPECT_EQ(result.logLikelihood, result.history.back().logLikelihood);
  EXPECT_GE(result.logLikelihood, result.initialLogLikelihood);
}

TEST(MaxEntIoc, AnExpiredBudgetReturnsTheInitialWeightsWithAStatus) {
  const World w = smallWorld(48, 31);
  const auto sampled = sampleDemos(w, {-1.0, 0.5, 1.0, 0.3, 0.2}, 4, 8);
  const auto theta0 = randomWeights(5, 2);
  const auto result = trainMaxEnt(sampled.demos, theta0, {}, core::StopCondition::afterSeconds(0.0)).value();
  EXPECT_EQ(result.status, TrainStatus::Deadline) << result.message;
  EXPECT_EQ(result.theta, theta0);
  EXPECT_FALSE(result.message.empty());
}

TEST(MaxEntIoc, RejectsMismatchedWeightsAndNoDemonstrations) {
  const World w = smallWorld(16, 2);
  auto noDemos = trainMaxEnt({}, {}, {}, core::StopCondition::never());
  ASSERT_FALSE(noDemos);
  EXPECT_NE(noDemos.error().message.find("no demonstrations"), std::string::npos);
  std::vector<CellIndex> cells{{1, 1}, {2, 2}, {3, 3}};
  std::vector<Demonstration> demos{makeDemonstrationFromCells("d", cells, w.stack, w.lethal).value()};
  auto wrong = trainMaxEnt(demos, {1.0, 2.0}, {}, core::StopCondition::never());
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("expected 5 (one per feature), got 2"), std::string::npos)
      << wrong.error().message;
  auto nan = trainMaxEnt(demos, {1.0, 2.0, NAN, 0, 0}, {}, core::StopCondition::never());
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("not finite"), std::string::npos);
  // The ridge penalty: negative or NaN was accepted (weights near -5000, or solver_failed, exit 0).
  for (double l2 : {-1.0, static_cast<double>(NAN), 1e300}) {
    TrainOptions o;
    o.l2 = l2;
    auto bad = trainMaxEnt(demos, {0, 0, 0, 0, 0}, o, core::StopCondition::never());
    ASSERT_FALSE(bad) << l2;
    EXPECT_NE(bad.error().message.find("l2 (the ridge penalty): expected a finite number in [0, 1e6]"),
              std::string::npos)
        << bad.error().message;
  }
}

}  // namespace
}  // namespace latnav::learn
