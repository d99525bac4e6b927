// latnav train and latnav behaviour map, end to end through the command-line tool.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "CliRun.hpp"
#include "../learn/LearnTestSupport.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/MaxEntIoc.hpp"

namespace latnav::learn {
namespace {

namespace fs = std::filesystem;
using latnav::testing::runLatnav;

struct Site {
  fs::path dir, stack, features;
  std::vector<std::string> demos;
};


// A site with road, grass and obstacle maps; demonstrations sampled from known weights.
const Site& site() {
  static const Site s = [] {
    Site out;
    // One folder per process: ctest runs the tests of this file in parallel processes.
    out.dir = fs::temp_directory_path() / ("latnav_train_cli_" + std::to_string(::getpid()));
    fs::remove_all(out.dir);
    fs::create_directories(out.dir);
    const core::GridGeometry g{36, 30, 0.5, {10.0, 20.0}};
    perception::BinaryMaps maps;
    maps["road"] = testing::blobs(g, 41, 0.4, 3.0);
    maps["grass"] = testing::blobs(g, 42, 0.4, 2.0);
    maps["obstacle"] = core::Grid<std::uint8_t>(g, 0);
    for (int y = 12; y < 18; ++y) maps["obstacle"](18, y) = 1;
    out.stack = out.dir / "site";
    EXPECT_TRUE(testing::writeBinaryMapsStack(maps, g, out.stack.string()));
    out.features = out.dir / "set.yaml";
    EXPECT_TRUE(core::writeFileAtomic(out.features.string(),
                                      "name: cli_test\nmaps:\n  - source: road\n    radii: [3]\n  - source: grass\n"));
    const auto set = perception::FeatureSet::load(out.features.string()).value();
    out.demos = testing::writeSampledDemos(set, maps, {-1.2, 0.6, 1.0, 0.3},
                                           {{{1, 1}, {34, 28}}, {{2, 27}, {33, 3}}, {{1, 15}, {34, 15}},
                                            {{30, 1}, {3, 26}}, {{17, 1}, {17, 28}}, {{34, 20}, {1, 5}}},
                                           out.dir.string(), 5);
    EXPECT_EQ(out.demos.size(), 6u);
    return out;
  }();
  return s;
}

// A feature that is 0 everywhere on the training sites (here an empty tree map) has no gradient:
// training says its weight is not learned, by name, on the log and in the JSON.
TEST(TrainCli, AFeatureZeroOnEverySiteIsReportedAsNotLearned) {
  const Site& s = site();
  const core::GridGeometry g{36, 30, 0.5, {10.0, 20.0}};
  perception::BinaryMaps maps;
  maps["road"] = testing::blobs(g, 41, 0.4, 3.0);
  maps["tree"] = core::Grid<std::uint8_t>(g, 0);
  const fs::path stack = s.dir / "site_no_trees";
  ASSERT_TRUE(testing::writeBinaryMapsStack(maps, g, stack.string()));
  const fs::path features = s.dir / "set_trees.yaml";
  ASSERT_TRUE(core::writeFileAtomic(features.string(), "name: trees\nmaps:\n  - source: road\n  - source: tree\n"));
  const auto r = runLatnav("--json train --demos " + s.demos[0] + " " + s.demos[1] + " --site " + stack.string() +
                           " --features " + features.string() + " --init zeros --max-iterations 5 --out " +
                           (s.dir / "trees.yaml").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("train: feature 'tree' is 0 on every cell of the training sites: its weight (0) is not learned"),
            std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find("{\n")));
  EXPECT_EQ(j["unlearned_features"], nlohmann::json::array({"tree"})) << r.out;
}

TEST(TrainCli, LearnsWritesABehaviourAndReportsWeightsAndHeldOutLikelihood) {
  const Site& s = site();
  const std::string out = (s.dir / "b.yaml").string();
  std::string demos;
  for (int i = 0; i < 5; ++i) demos += " " + s.demos[static_cast<std::size_t>(i)];
  const auto r = runLatnav("--json train --demos" + demos + " --held-out " + s.demos[5] + " --site " + s.stack.string() +
                           " --features " + s.features.string() + " --init zeros --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto jsonStart = r.out.find("{\n");
  ASSERT_NE(jsonStart, std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(jsonStart));
  EXPECT_EQ(j["status"], "converged") << r.out;
  EXPECT_GT(j["log_likelihood"].get<double>(), j["initial_log_likelihood"].get<double>());
  EXPECT_LT(j["held_out_log_likelihood"].get<double>(), 0.0);
  ASSERT_EQ(j["weights"].size(), 4u);
  EXPECT_EQ(j["weights"][0]["feature"], "road");
  double share = 0.0;
  for (const auto& w : j["weights"]) share += w["share"].get<double>();
  EXPECT_NEAR(share, 1.0, 1e-9);
  // Progress per iteration went to the terminal.
  EXPECT_NE(r.out.find("iteration   1  log-likelihood"), std::string::npos) << r.out;
  const auto b = Behaviour::load(out).value();
  EXPECT_EQ(b.featureNames(), (std::vector<std::string>{"road", "road_blur3", "grass", "bias"}));
  EXPECT_EQ(b.training->demonstrations.size(), 5u);
  EXPECT_TRUE(b.training->heldOutLogLikelihood.has_value());
  // Road is cheaper than grass in the learned costs, as in the weights that made the demonstrations.
  EXPECT_LT(b.weights[0], b.weights[2]);

  // Warm start from it: already converged, so the likelihood starts where it ended.
  const auto warm = runLatnav("--json train --demos" + demos + " --site " + s.stack.string() + " --features " +
                              s.features.string() + " --init " + out + " --out " + (s.dir / "b2.yaml").string());
  ASSERT_EQ(warm.code, 0) << warm.out;
  const auto jw = nlohmann::json::parse(warm.out.substr(warm.out.find("{\n")));
  EXPECT_NEAR(jw["initial_log_likelihood"].get<double>(), j["log_likelihood"].get<double>(), 1e-6);

  // The behaviour on the site: cost picture, most likely path, visitation heat map.
  const std::string png = (s.dir / "visits.png").string(), costPng = (s.dir / "cost.png").string(),
                    pathCsv = (s.dir / "path.csv").string();
  const auto m = runLatnav("behaviour map --behaviour " + out + " --site " + s.stack.string() +
                           " --start 10.75,20.75 --goal 27.25,34.25 --png " + png + " --cost-png " + costPng +
                           " --out " + pathCsv);
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_GT(fs::file_size(png), 1000u);
  EXPECT_GT(fs::file_size(costPng), 500u);
  const auto path = core::readTrajectoryCsv(pathCsv).value();
  EXPECT_NEAR(path.poses.front().x, 10.75, 1e-9);
  EXPECT_NEAR(path.poses.back().y, 34.25, 1e-9);
  const auto blocked = runLatnav("behaviour map --behaviour " + out + " --site " + s.stack.string() +
                                 " --start 19.25,27.25 --goal 27.25,34.25 --out " + pathCsv);
  EXPECT_EQ(blocked.code, 4);
  EXPECT_NE(blocked.out.find("--start 19.25,27.25 is on a lethal cell (start in collision)"), std::string::npos)
      << blocked.out;
  // Nothing to write is an error, not a silent exit 0 (issue 19).
  const auto nothing = runLatnav("behaviour map --behaviour " + out + " --site " + s.stack.string() +
                                 " --start 10.75,20.75 --goal 27.25,34.25");
  EXPECT_EQ(nothing.code, 2) << nothing.out;
  EXPECT_NE(nothing.out.find("expected --png and/or --out"), std::string::npos) << nothing.out;
}

// The learned behaviour in a navigation profile: the IOC planner is the lattice planner over the
// ioc_reward layer beside the obstacle layer.
TEST(TrainCli, IocProfilePlansOverTheRewardLayer) {
  const Site& s = site();
  const std::string behaviour = (s.dir / "ioc_b.yaml").string();
  const auto t = runLatnav("train --demos " + s.demos[0] + " " + s.demos[1] + " " + s.demos[2] + " --site " +
                           s.stack.string() + " --features " + s.features.string() + " --init zeros --out " + behaviour);
  ASSERT_EQ(t.code, 0) << t.out;
  // The site's obstacles as a ROS map for the static layer.
  const auto stack = io::readLayerStack(s.stack.string()).value();
  ASSERT_TRUE(io::writeRosMap(*stack.find("obstacle"), (s.dir / "site_map.yaml").string()));
  const std::string profile = (s.dir / "ioc.yaml").string();
  ASSERT_TRUE(core::writeFileAtomic(profile, R"(format_version: 1
name: ioc
vehicle: {footprint_box: [0.6, 0.4]}
primitives:
  generate: {model: diff, headings: 16, turning_radius: 0.6, turn_in_place_cost: 2.0}
layers:
  - {name: static, type: static, file: site_map.yaml}
  - {name: obstacles, type: log_odds, lethal_opacity: 0.8, min_hits_lethal: 3, max_cost: 100}
  - {name: reward, type: ioc_reward, behaviour: ioc_b.yaml, site: site}
cost: {mode: integral, base_cost_per_m: 0.01, turn_in_place_cost_per_rad: 0.5, unknown_cost: 20}
planner: {algorithm: astar, time_limit_s: 20.0}
)"));
  const auto check = runLatnav("profile check " + profile);
  ASSERT_EQ(check.code, 0) << check.out;
  const auto plan = runLatnav("--json plan --profile " + profile + " --start 11.25,21.25,0 --goal 26.75,33.75,0");
  ASSERT_EQ(plan.code, 0) << plan.out;
  const auto j = nlohmann::json::parse(plan.out.substr(plan.out.find('{')));
  EXPECT_EQ(j["status"], "solved");
  // Every metre costs at least c_min / resolution = 6 in the reward layer: the plan's cost says the
  // layer was there (the straight-line distance is 19.3 m).
  EXPECT_GT(j["cost"].get<double>(), 6.0 * 19.3);
  // A behaviour with other features than the layer's site is refused by name.
  ASSERT_TRUE(core::writeFileAtomic((s.dir / "other_set.yaml").string(), "name: other\nmaps:\n  - source: water\n"));
  const auto bad = runLatnav("train --demos " + s.demos[0] + " --site " + s.stack.string() + " --features " +
                             (s.dir / "other_set.yaml").string() + " --out " + (s.dir / "never2.yaml").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("water"), std::string::npos) << bad.out;
}

// train --model lattice (issue 23): the demonstrations projected onto the profile's primitives, the
// per-primitive terms learned and reported with units, and the planner charging them.
TEST(TrainCli, LatticeModelLearnsPrimitiveTermsThatThePlannerCharges) {
  const Site& s = site();
  const auto stack = io::readLayerStack(s.stack.string()).value();
  ASSERT_TRUE(io::writeRosMap(*stack.find("obstacle"), (s.dir / "lat_map.yaml").string()));
  const auto writeProfile = [&](const std::string& name, const std::string& behaviour) {
    const std::string path = (s.dir / name).string();
    EXPECT_TRUE(core::writeFileAtomic(path, R"(format_version: 1
name: ioc
vehicle: {footprint_box: [0.6, 0.4]}
primitives:
  generate: {model: diff, headings: 16, turning_radius: 0.6, turn_in_place_cost: 2.0}
layers:
  - {name: static, type: static, file: lat_map.yaml}
)" + (behaviour.empty() ? std::string() : "  - {name: reward, type: ioc_reward, behaviour: " + behaviour + ", site: site}\n") +
                                                R"(cost: {mode: integral, base_cost_per_m: 0.01, turn_in_place_cost_per_rad: 0.5, unknown_cost: 20}
planner: {algorithm: astar, time_limit_s: 20.0}
)"));
    return path;
  };
  const std::string behaviour = (s.dir / "lat_b.yaml").string();
  // Training reads the profile's primitives and footprint.
  const std::string trainProfile = writeProfile("lat_train.yaml", "");
  const auto t = runLatnav("--json train --model lattice --profile " + trainProfile + " --demos " + s.demos[0] + " " +
                           s.demos[1] + " --site " + s.stack.string() + " --features " + s.features.string() +
                           " --init zeros --max-iterations 15 --out " + behaviour);
  ASSERT_EQ(t.code, 0) << t.out;
  const auto j = nlohmann::json::parse(t.out.substr(t.out.find('{')));
  EXPECT_EQ(j["model"], "lattice");
  ASSERT_EQ(j["primitive_terms"].size(), 4u);
  EXPECT_EQ(j["primitive_terms"][1]["term"], "turn");
  EXPECT_EQ(j["primitive_terms"][1]["unit"], "nats per rad");
  ASSERT_EQ(j["fits"].size(), 2u);
  EXPECT_LT(j["fits"][0]["fit_mhd_m"].get<double>(), 0.75);
  EXPECT_GT(j["log_likelihood"].get<double>(), j["initial_log_likelihood"].get<double>());
  auto b = Behaviour::load(behaviour);
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->model, "lattice");
  ASSERT_EQ(b->primitiveTerms.size(), 4u);
  // The same cell weights without the terms, as a grid behaviour: the planner's optimal cost
  // with the terms is higher (each primitive costs more; ε = 1, A*).
  Behaviour grid = *b;
  grid.model = "grid";
  grid.primitiveTerms.clear();
  ASSERT_TRUE(grid.save((s.dir / "lat_grid_b.yaml").string()));
  const std::string profile = writeProfile("lat.yaml", "lat_b.yaml");
  const std::string gridProfile = writeProfile("lat_grid.yaml", "lat_grid_b.yaml");
  const std::string args = " --start 11.25,21.25,0 --goal 26.75,33.75,0";
  const auto withTerms = runLatnav("--json plan --profile " + profile + args);
  const auto without = runLatnav("--json plan --profile " + gridProfile + args);
  ASSERT_EQ(withTerms.code, 0) << withTerms.out;
  ASSERT_EQ(without.code, 0) << without.out;
  const auto a = nlohmann::json::parse(withTerms.out.substr(withTerms.out.find('{')));
  const auto g = nlohmann::json::parse(without.out.substr(without.out.find('{')));
  EXPECT_GT(a["cost"].get<double>(), g["cost"].get<double>() + 1.0);
  // Errors: no profile; a fit bound no chain meets.
  const auto noProfile = runLatnav("train --model lattice --demos " + s.demos[0] + " --site " + s.stack.string() +
                                   " --features " + s.features.string() + " --out " + (s.dir / "never3.yaml").string());
  EXPECT_EQ(noProfile.code, 2);
  EXPECT_NE(noProfile.out.find("train --model lattice: expected --profile"), std::string::npos) << noProfile.out;
  const auto tight = runLatnav("train --model lattice --profile " + trainProfile + " --max-fit-error 1e-9 --demos " +
                               s.demos[0] + " --site " + s.stack.string() + " --features " + s.features.string() +
                               " --out " + (s.dir / "never4.yaml").string());
  EXPECT_EQ(tight.code, 2);
  EXPECT_NE(tight.out.find("its primitive chain fits the trajectory to"), std::string::npos) << tight.out;
  EXPECT_FALSE(fs::exists(s.dir / "never4.yaml"));
  // A lower cost floor is the behaviour's own and is written with it; one that leaves the model ill
  // posed is refused with the sum it gives.
  const std::string low = (s.dir / "lat_low.yaml").string();
  const auto lowFloor = runLatnav("train --model lattice --profile " + trainProfile + " --min-step-cost 1.5 --demos " +
                                  s.demos[0] + " --site " + s.stack.string() + " --features " + s.features.string() +
                                  " --init zeros --max-iterations 3 --out " + low);
  ASSERT_EQ(lowFloor.code, 0) << lowFloor.out;
  EXPECT_NE(lowFloor.out.find("length x (1.5 + exp(weights . features))"), std::string::npos) << lowFloor.out;
  auto lb = Behaviour::load(low);
  ASSERT_TRUE(lb) << lb.error().message;
  EXPECT_EQ(lb->minStepCost, 1.5);
  const auto illPosed = runLatnav("train --model lattice --profile " + trainProfile + " --min-step-cost 0.1 --demos " +
                                  s.demos[0] + " --site " + s.stack.string() + " --features " + s.features.string() +
                                  " --out " + (s.dir / "never5.yaml").string());
  EXPECT_EQ(illPosed.code, 2);
  EXPECT_NE(illPosed.out.find("with min step cost 0.1 and min turn-in-place cost 4 nats/rad the primitives' floor costs sum to"),
            std::string::npos)
      << illPosed.out;
  EXPECT_FALSE(fs::exists(s.dir / "never5.yaml"));
}

// The main job's learning experiment (scripts/learn-demo.sh): on the example site, the IOC plan
// from four hand-driven edge-of-road demonstrations follows the held-out demonstration much more
// closely than the baseline plan.
TEST(TrainCli, EdgeOfRoadExperimentOnTheExampleSite) {
  const char* bin = std::getenv("LATNAV_BIN");
  const fs::path out = fs::temp_directory_path() / ("latnav_learn_demo_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string("bash ") + LATNAV_SOURCE_DIR + "/scripts/learn-demo.sh " +
                          (bin ? bin : LATNAV_BIN_DEFAULT) + " " + out.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto r = runLatnav("--json evaluate mhd --reference " + std::string(LATNAV_SOURCE_DIR) +
                           "/examples/site/demos/heldout.csv --trajectories baseline=" + (out / "baseline.csv").string() +
                           " ioc=" + (out / "ioc.csv").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const double baseline = j["results"][0]["mhd_m"], ioc = j["results"][1]["mhd_m"];
  std::printf("edge of road on the example site: MHD baseline %.3f m, IOC %.3f m\n", baseline, ioc);
  EXPECT_GT(baseline, 0.5);  // the baseline cuts across the grass
  EXPECT_LT(ioc, 0.5 * baseline);
  EXPECT_LT(ioc, 0.3);  // the IOC plan keeps to the road edge like the demonstration
  EXPECT_TRUE(fs::exists(out / "mhd.md"));
  EXPECT_TRUE(fs::exists(out / "heldout_visits.png"));
}

TEST(TrainCli, EvaluateMhdRejectsBadTrajectories) {
  const Site& s = site();
  const fs::path empty = s.dir / "mhd_empty.csv";
  ASSERT_TRUE(core::writeFileAtomic(empty.string(), "x,y\n"));
  const auto r = runLatnav("evaluate mhd --reference " + s.demos[0] + " --trajectories a=" + empty.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(empty.string()), std::string::npos) << r.out;
  const auto ok = runLatnav("--json evaluate mhd --reference " + s.demos[0] + " --trajectories same=" + s.demos[0]);
  ASSERT_EQ(ok.code, 0) << ok.out;
  EXPECT_NEAR(nlohmann::json::parse(ok.out)["results"][0]["mhd_m"].get<double>(), 0.0, 1e-12);
  // A pose at 1e308 m: refused (resampling at 0.1 m would never end), naming the file.
  const fs::path far = s.dir / "mhd_far.csv";
  ASSERT_TRUE(core::writeFileAtomic(far.string(), "x,y\n0,0\n1e308,0\n2,0\n"));
  const auto huge = runLatnav("evaluate mhd --spacing 0.1 --reference " + s.demos[0] + " --trajectories a=" + far.string());
  EXPECT_EQ(huge.code, 2) << huge.out;
  EXPECT_NE(huge.out.find(far.string() + ": the trajectory is "), std::string::npos) << huge.out;
  EXPECT_NE(huge.out.find("more than 1e7 points"), std::string::npos) << huge.out;
}

TEST(TrainCli, TimeBudgetReturnsTheBestWeightsSoFar) {
  const Site& s = site();
  const std::string out = (s.dir / "budget.yaml").string();
  const auto r = runLatnav("train --demos " + s.demos[0] + " " + s.demos[1] + " --site " + s.stack.string() +
                           " --features " + s.features.string() + " --max-iterations 2 --l2 0 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("status: max_iterations"), std::string::npos) << r.out;
  const auto b = Behaviour::load(out).value();
  EXPECT_GE(b.training->logLikelihood, b.training->initialLogLikelihood);
  EXPECT_EQ(b.training->iterations, 2);
}

TEST(TrainCli, BadDemonstrationsAreRejectedWithTheirMessage) {
  const Site& s = site();
  const fs::path off = s.dir / "off.csv", empty = s.dir / "empty.csv", nan = s.dir / "nan.csv";
  ASSERT_TRUE(core::writeFileAtomic(off.string(), "x,y\n11,21\n11,60\n"));
  ASSERT_TRUE(core::writeFileAtomic(empty.string(), "x,y\n"));
  ASSERT_TRUE(core::writeFileAtomic(nan.string(), "x,y\n11,21\nnan,22\n"));
  const std::string common = " --site " + s.stack.string() + " --features " + s.features.string() + " --out " +
                             (s.dir / "never.yaml").string();
  const auto a = runLatnav("train --demos " + off.string() + common);
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.out.find("demonstration " + off.string() + ": pose 1 at (11, 60) m is off the map (extent [10, 28] x [20, 35] m)"),
            std::string::npos)
      << a.out;
  const auto e = runLatnav("train --demos " + empty.string() + common);
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.out.find(empty.string() + ": trajectory has a header but no poses"), std::string::npos) << e.out;
  const auto n = runLatnav("train --demos " + nan.string() + common);
  EXPECT_EQ(n.code, 2);
  EXPECT_NE(n.out.find(nan.string() + ":3"), std::string::npos) << n.out;
  const auto noSite = runLatnav("train --demos " + s.demos[0] + " --features " + s.features.string() + " --out x.yaml");
  EXPECT_EQ(noSite.code, 2);
  EXPECT_NE(noSite.out.find("no site for this demonstration"), std::string::npos) << noSite.out;
  const auto badInit = runLatnav("train --demos " + s.demos[0] + common + " --init " + s.features.string());
  EXPECT_EQ(badInit.code, 2);
  EXPECT_NE(badInit.out.find("--init: "), std::string::npos) << badInit.out;
  EXPECT_FALSE(fs::exists(s.dir / "never.yaml"));
}

}  // namespace
}  // namespace latnav::learn
