// SBPL's own planning problems in SBPL-compatible mode: at epsilon 1 the optimal costs equal
// the ones SBPL itself reports (../shared/data/README.md), and the pairs without a solution
// report "no path".
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/lattice/SbplEnvironment.hpp"
#include "latnav/primitives/MprimFormat.hpp"

namespace latnav::lattice {
namespace {

std::string dataDir() {
  const char* d = std::getenv("LATNAV_DATA");
  return d ? std::string(d) : std::string();
}

struct Problem {
  const char* env;
  const char* mprim;
  double expectedCost;  // < 0: solvable, cost not published; 0: no solution
};

PlanResult solve(const Problem& pr, PlannerParams params, const core::Polygon& footprint = {}) {
  const std::string d = dataDir();
  auto env = readSbplEnvironment(d + "/sbpl/nav3d/" + pr.env);
  EXPECT_TRUE(env) << env.error().message;
  auto prims = primitives::readMprimFile(d + "/sbpl/mprim/" + pr.mprim);
  EXPECT_TRUE(prims) << prims.error().message;
  auto lattice = LatticeEnvironment::create(env->costs, *prims, footprint, CostMode::sbplMode(env->params));
  EXPECT_TRUE(lattice) << lattice.error().message;
  LatticePlanner planner(*lattice);
  PlanResult r = planner.plan(env->start, env->goal, params);
  if (r.status == PlannerStatus::Solved) {
    EXPECT_DOUBLE_EQ(planner.recomputeCost(r.plan), r.plan.cost);
  }
  return r;
}

std::string problemName(const ::testing::TestParamInfo<Problem>& p) {
  std::string n = std::string(p.param.env).substr(0, 4) + "_" + p.param.mprim;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

class SbplProblems : public ::testing::TestWithParam<Problem> {
 protected:
  void SetUp() override {
    if (dataDir().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: SBPL's problems live in ../shared/data";
  }
};

TEST_P(SbplProblems, OptimalCostMatchesSbpl) {
  const Problem pr = GetParam();
  PlannerParams p;  // A*, epsilon 1
  PlanResult r = solve(pr, p);
  if (pr.expectedCost == 0.0) {
    EXPECT_EQ(r.status, PlannerStatus::NoPath) << r.message;
    EXPECT_TRUE(r.plan.empty());
    return;
  }
  ASSERT_EQ(r.status, PlannerStatus::Solved) << r.message;
  if (pr.expectedCost > 0) {
    EXPECT_DOUBLE_EQ(r.plan.cost, pr.expectedCost);
  }
  EXPECT_GT(r.stats.expansions, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    Sbpl, SbplProblems,
    ::testing::Values(Problem{"env1.cfg", "pr2.mprim", 8348}, Problem{"env1.cfg", "unicycle_noturninplace.mprim", 0},
                      Problem{"env2.cfg", "pr2_10cm.mprim", 184564}, Problem{"env2.cfg", "pr2_unicycle_10cm.mprim", 0},
                      Problem{"env2.cfg", "non_uniform_res01_rad3_err005.mprim", -1},
                      Problem{"cubicle-25mm-inflated-env.cfg", "pr2.mprim", 119407},
                      Problem{"cubicle-25mm-inflated-env.cfg", "unicycle_noturninplace.mprim", -1}),
    problemName);

TEST(SbplAnytime, AraStarReachesTheOptimumOnCubicle) {
  if (dataDir().empty()) GTEST_SKIP() << "LATNAV_DATA is unset";
  PlannerParams p;
  p.algorithm = PlannerParams::Algorithm::ARAStar;
  p.epsilon = 3.0;
  p.epsilonStep = 0.5;
  PlanResult r = solve({"cubicle-25mm-inflated-env.cfg", "pr2.mprim", 119407}, p);
  ASSERT_EQ(r.status, PlannerStatus::Solved);
  EXPECT_DOUBLE_EQ(r.plan.cost, 119407);
  ASSERT_GE(r.stats.iterations.size(), 2u);
  EXPECT_DOUBLE_EQ(r.stats.iterations.front().epsilon, 3.0);
  EXPECT_LE(r.stats.iterations.front().cost, 3.0 * 119407);
  EXPECT_DOUBLE_EQ(r.stats.iterations.back().epsilon, 1.0);
}

TEST(SbplBackward, BackwardSearchFindsTheSameOptimum) {
  if (dataDir().empty()) GTEST_SKIP() << "LATNAV_DATA is unset";
  PlannerParams p;
  p.backward = true;
  EXPECT_DOUBLE_EQ(solve({"env1.cfg", "pr2.mprim", 8348}, p).plan.cost, 8348);
  EXPECT_DOUBLE_EQ(solve({"cubicle-25mm-inflated-env.cfg", "pr2.mprim", 119407}, p).plan.cost, 119407);
  EXPECT_EQ(solve({"env1.cfg", "unicycle_noturninplace.mprim", 0}, p).status, PlannerStatus::NoPath);
}

TEST(SbplAnytime, WeightedAStarStaysWithinItsBound) {
  if (dataDir().empty()) GTEST_SKIP() << "LATNAV_DATA is unset";
  PlannerParams p;
  p.algorithm = PlannerParams::Algorithm::WeightedAStar;
  p.epsilon = 2.0;
  PlanResult r = solve({"env2.cfg", "pr2_10cm.mprim", 184564}, p);
  ASSERT_EQ(r.status, PlannerStatus::Solved);
  EXPECT_GE(r.plan.cost, 184564);
  EXPECT_LE(r.plan.cost, 2.0 * 184564);
}

TEST(SbplFootprint, FootprintPlanIsNoCheaperThanPointRobot) {
  if (dataDir().empty()) GTEST_SKIP() << "LATNAV_DATA is unset";
  // A 0.1 x 0.06 m box at 0.025 m cells on the inflated cubicle map.
  PlanResult r = solve({"cubicle-25mm-inflated-env.cfg", "pr2.mprim", 119407}, PlannerParams{},
                       core::Polygon::rectangle(-0.05, 0.05, -0.03, 0.03));
  ASSERT_EQ(r.status, PlannerStatus::Solved) << r.message;
  EXPECT_GE(r.plan.cost, 119407);
}

TEST(SbplEnvironmentFile, ErrorsNameLineAndKey) {
  auto bad = parseSbplEnvironment("discretization(cells): 2 2\ncellsize(meters): 0.1\nobsthresh: abc\n", "e.cfg");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "e.cfg:3: 'obsthresh:' value 1: expected a finite number, got 'abc'");
  auto shortEnv = parseSbplEnvironment(
      "discretization(cells): 2 2\ncellsize(meters): 0.1\nstart(meters,rads): 0 0 0\nend(meters,rads): 0.1 0.1 0\n"
      "environment:\n0 0\n0\n",
      "e.cfg");
  ASSERT_FALSE(shortEnv);
  EXPECT_NE(shortEnv.error().message.find("expected 2 x 2 = 4 cell values, the file ends after 3"), std::string::npos)
      << shortEnv.error().message;
  auto unknown = parseSbplEnvironment("discretisation: 2 2\n", "e.cfg");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("e.cfg:1: unknown key 'discretisation:'"), std::string::npos);
  auto badCell = parseSbplEnvironment(
      "discretization(cells): 2 1\ncellsize(meters): 0.1\nstart(meters,rads): 0 0 0\nend(meters,rads): 0.1 0 0\n"
      "environment:\n0 300\n",
      "e.cfg");
  ASSERT_FALSE(badCell);
  EXPECT_NE(badCell.error().message.find("e.cfg:6: environment: cell (1, 0): expected an integer 0..255, got '300'"),
            std::string::npos)
      << badCell.error().message;
  auto ok = parseSbplEnvironment(
      "discretization(cells): 2 1\ncellsize(meters): 0.1\nstart(meters,rads): 0 0 0\nend(meters,rads): 0.1 0 0\n"
      "environment:\n0 7\n",
      "e.cfg");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ((*ok->costs)(1, 0), 7.0f);
}

// Issue 19 (fuzzing): a cell count or heading count beyond long's / int's range was converted
// before it was checked (undefined behaviour); now it is an error naming the line and the key.
TEST(SbplEnvironmentFile, HugeCountsAreErrorsNotConversions) {
  auto wide = parseSbplEnvironment("discretization(cells): 15 3e94\n", "e.cfg");
  ASSERT_FALSE(wide);
  EXPECT_EQ(wide.error().message,
            "e.cfg:1: discretization(cells): 15 x 3e+94 cells, more than the limit of 200000000")
      << wide.error().message;
  // Issue 19: the one limit of every grid read from a file (core::kMaxGridCells), no longer 400 M.
  auto tooMany = parseSbplEnvironment("discretization(cells): 30000 30000\n", "e.cfg");
  ASSERT_FALSE(tooMany);
  EXPECT_EQ(tooMany.error().message,
            "e.cfg:1: discretization(cells): 30000 x 30000 cells, more than the limit of 200000000")
      << tooMany.error().message;
  auto half = parseSbplEnvironment("discretization(cells): 2.5 2\n", "e.cfg");
  ASSERT_FALSE(half);
  EXPECT_NE(half.error().message.find("e.cfg:1: discretization(cells): expected two positive integers"),
            std::string::npos);
  auto headings = parseSbplEnvironment("NumThetaDirs: 1e12\n", "e.cfg");
  ASSERT_FALSE(headings);
  EXPECT_EQ(headings.error().message,
            "e.cfg:1: NumThetaDirs: expected an integer in [1, 65536], got 1000000000000.000000");
}

}  // namespace
}  // namespace latnav::lattice
