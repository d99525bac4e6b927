#include "latnav/navstack/Profile.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace latnav::navstack {
namespace {

namespace fs = std::filesystem;
const std::string kProfiles = std::string(LATNAV_SOURCE_DIR) + "/profiles/";

std::string writeProfile(const std::string& name, const std::string& text) {
  // One folder per process: ctest runs these tests in parallel, and a map copied over while another
  // test reads it would be torn.
  const fs::path dir = fs::temp_directory_path() / ("latnav_profile_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The example map, so that static layers resolve.
  fs::copy_file(std::string(LATNAV_SOURCE_DIR) + "/examples/maps/campus.yaml", dir / "campus.yaml",
                fs::copy_options::overwrite_existing);
  fs::copy_file(std::string(LATNAV_SOURCE_DIR) + "/examples/maps/campus.pgm", dir / "campus.pgm",
                fs::copy_options::overwrite_existing);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

const char* kGood = R"(format_version: 1
name: t
vehicle: {footprint_box: [0.6, 0.4]}
primitives: {generate: {model: car, turning_radius: 0.5}}
layers:
  - {name: static, type: static, file: campus.yaml}
  - {name: inflation, type: inflation, inflation_radius_m: 0.5}
cost: {unknown_cost: 30}
planner: {algorithm: astar, time_limit_s: 10}
)";

TEST(Profile, BaselineLoadsAndPlansOnItsMap) {
  auto p = loadProfile(kProfiles + "baseline.yaml");
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->name, "baseline");
  ASSERT_EQ(p->layers.size(), 4u);
  EXPECT_EQ(p->layers[1].type, "log_odds");
  EXPECT_EQ(p->layers[2].type, "inflation");
  EXPECT_EQ(p->planner.algorithm, lattice::PlannerParams::Algorithm::ARAStar);
  p->planner.timeLimit_s = 0;  // tests never depend on the clock
  auto stack = buildStack(*p, {});
  ASSERT_TRUE(stack) << stack.error().message;
  auto r = stack->plan({3.0, 3.0, 0.0}, {57.0, 37.0, 1.5708});
  ASSERT_EQ(r.status, lattice::PlannerStatus::Solved) << r.message;
  // Inflation keeps the plan off the lethal cells and their inscribed band.
  const auto& grid = stack->environment().grid();
  for (const auto& s : r.plan.states) EXPECT_TRUE(std::isfinite(grid(s.x, s.y)));
  EXPECT_GT(r.plan.cost, std::hypot(54.0, 34.0));  // at least the straight-line base cost
}

TEST(Profile, MapFillsTheStaticLayer) {
  const char* d = std::getenv("LATNAV_DATA");
  if (!d) GTEST_SKIP() << "LATNAV_DATA is unset";
  auto p = loadProfile(kProfiles + "baseline.yaml");
  ASSERT_TRUE(p);
  p->planner.timeLimit_s = 0;  // tests never depend on the clock
  auto stack = buildStack(*p, {std::string(d) + "/maps/depot.yaml"});
  ASSERT_TRUE(stack) << stack.error().message;
  EXPECT_EQ(stack->environment().geometry().width, 604);
  EXPECT_DOUBLE_EQ(stack->environment().geometry().resolution_m, 0.05);
  auto r = stack->plan({2.0, 2.0, 0.0}, {25.0, 12.0, 1.5708});
  ASSERT_EQ(r.status, lattice::PlannerStatus::Solved) << r.message;
  EXPECT_DOUBLE_EQ(r.stats.epsilonReached, 1.0);
}

TEST(Profile, ScansFeedTheBaselinesLogOddsLayer) {
  auto p = loadProfile(kProfiles + "baseline.yaml");
  ASSERT_TRUE(p) << p.error().message;
  // The campus map (60 m x 40 m at 0.1 m) is free along its top; ten scans from (10, 38.5) of a wall 3 m east.
  costlayers::ScanLogData log;
  log.source = "wall";
  for (int s = 0; s < 10; ++s) {
    costlayers::LaserScan scan;
    scan.sensorPose = {10.0, 38.5, 0.0};
    scan.angleMin_rad = -0.3;
    scan.angleIncrement_rad = 0.01;
    scan.rangeMax_m = 20.0;
    for (int i = 0; i <= 60; ++i) scan.ranges_m.push_back(static_cast<float>(3.05 / std::cos(scan.beamAngle(i))));
    log.scans.push_back(scan);
  }
  auto stack = buildStack(*p, {});
  ASSERT_TRUE(stack) << stack.error().message;
  const auto& before = stack->environment().grid();
  const auto wall = before.geometry().worldToCell({13.05, 38.5}).value();
  const auto front = before.geometry().worldToCell({11.5, 38.5}).value();
  ASSERT_TRUE(std::isfinite(before(wall.x, wall.y)));
  const float frontBefore = before(front.x, front.y);
  auto fed = stack->integrateScans(log);
  ASSERT_TRUE(fed) << fed.error().message;
  EXPECT_EQ(*fed, 1u);  // the baseline has one log_odds layer
  const auto& after = stack->environment().grid();
  EXPECT_TRUE(std::isinf(after(wall.x, wall.y)));  // lethal: every beam stopped there
  EXPECT_TRUE(std::isfinite(after(front.x, front.y)));
  EXPECT_GE(after(front.x, front.y), frontBefore);  // seen through: a little evidence cost, never less

  auto noLogOdds = loadProfile(writeProfile("no_log_odds.yaml", kGood));
  ASSERT_TRUE(noLogOdds);
  auto plain = buildStack(*noLogOdds, {});
  ASSERT_TRUE(plain);
  auto none = plain->integrateScans(log);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no_log_odds.yaml: profile 't' has no log_odds layer to feed wall into"),
            std::string::npos)
      << none.error().message;
}

TEST(Profile, ErrorsNameFileLineAndKey) {
  auto good = loadProfile(writeProfile("good.yaml", kGood));
  ASSERT_TRUE(good) << good.error().message;
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {"name: t\n", "name: t\ncolour: blue\n", "bad.yaml:3: colour: unknown key 'colour'"},
      {"footprint_box: [0.6, 0.4]", "footprint_box: [0.6]", "vehicle.footprint_box: expected [length, width]"},
      {"type: inflation,", "type: inflate,", "unknown layer type 'inflate'"},
      {"inflation_radius_m: 0.5", "inflation_radius_m: -1", "layers[1] (inflation).inflation_radius_m: expected"},
      {"file: campus.yaml", "file: nowhere.yaml", "nowhere.yaml: cannot open map YAML"},
      {"model: car", "model: tank", "bad.yaml:4: primitives.generate.model: unknown drive model 'tank'"},
      {"algorithm: astar", "algorithm: dstar", "planner.algorithm: expected astar, wastar, arastar, grid"},
      {"format_version: 1", "format_version: 9", "format_version: expected a profile format version (1), got '9'"},
      {"unknown_cost: 30", "unknown_cost: lots", "cost.unknown_cost: expected a cost >= 0"},
      // The baselines' planner keys (issue 10).
      {"algorithm: astar", "algorithm: foo",
       "bad.yaml:9: planner.algorithm: expected astar, wastar, arastar, grid, dijkstra, rrtstar, bitstar or prmstar, got 'foo'"},
      {"algorithm: astar", "algorithm: prmstar, space: dubins", "bad.yaml:9: planner.space: prmstar needs reeds_shepp"},
      {"algorithm: astar", "algorithm: rrtstar, space: se2", "planner.space: "},
      {"algorithm: astar", "algorithm: rrtstar, turning_radius: -1", "planner.turning_radius: expected a radius in (0, 1000] m"},
      // Issue 19: 1e308 and inf passed `profile check` and failed only when planning.
      {"footprint_box: [0.6, 0.4]", "footprint_box: [1e308, 0.4]",
       "vehicle.footprint_box: expected [length, width] in metres in (0, 1000], got '[1e308, 0.4]'"},
      {"inflation_radius_m: 0.5", "inflation_radius_m: 1e308",
       "layers[1] (inflation).inflation_radius_m: expected a radius in metres in [0, 1000] (default: circumscribed), got '1e308'"},
      {"inflation_radius_m: 0.5", "inflation_radius_m: inf", "inflation_radius_m: expected a radius in metres in [0, 1000]"},
      {"algorithm: astar", "algorithm: rrtstar, turning_radius: 1e308", "planner.turning_radius: expected a radius in (0, 1000] m"},
  };
  for (const auto& c : cases) {
    std::string text = kGood;
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    auto p = loadProfile(writeProfile("bad.yaml", text));
    ASSERT_FALSE(p) << "accepted: " << c.to;
    EXPECT_NE(p.error().message.find(c.expected), std::string::npos) << p.error().message;
  }
}

}  // namespace
}  // namespace latnav::navstack
