#include "latnav/experiments/Experiment.hpp"
#include "latnav/experiments/SiteRobot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latnav/experiments/PaperSuite.hpp"
#include "latnav/sim/WorldGen.hpp"

namespace latnav::experiments {
namespace {

TEST(ExperimentTest, TrialProtocolIsThePapersRunOrder) {
  const auto steps = trialProtocol(4);
  ASSERT_EQ(steps.size(), 12u);
  // trial 1: GT (i->g), IOC (g->i), baseline (i->g); trial 2 the reverse; 3 and 4 swap the planners.
  const std::vector<std::tuple<int, Driver, bool>> expected = {
      {1, Driver::GroundTruth, true},  {1, Driver::Ioc, false},      {1, Driver::Baseline, true},
      {2, Driver::GroundTruth, false}, {2, Driver::Ioc, true},       {2, Driver::Baseline, false},
      {3, Driver::GroundTruth, true},  {3, Driver::Baseline, false}, {3, Driver::Ioc, true},
      {4, Driver::GroundTruth, false}, {4, Driver::Baseline, true},  {4, Driver::Ioc, false}};
  for (std::size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(steps[i].trial, std::get<0>(expected[i])) << i;
    EXPECT_EQ(steps[i].driver, std::get<1>(expected[i])) << i;
    EXPECT_EQ(steps[i].forward, std::get<2>(expected[i])) << i;
  }
  // Every run starts where the previous one ended (the robot drives back and forth), and every
  // trial begins with its ground truth.
  for (int trials : {1, 4, 7}) {
    const auto s = trialProtocol(trials);
    ASSERT_EQ(s.size(), static_cast<std::size_t>(3 * trials));
    for (std::size_t i = 1; i < s.size(); ++i) EXPECT_NE(s[i].forward, s[i - 1].forward) << trials << " " << i;
    for (std::size_t i = 0; i < s.size(); i += 3) EXPECT_EQ(s[i].driver, Driver::GroundTruth);
  }
}

// A 90 m world at 0.2 m without zones (seed 4): small enough for the tests' trials.
sim::World smallWorld(sim::WorldKind kind) {
  sim::WorldGenParams p;
  p.kind = kind;
  p.seed = 4;
  p.size_m = 90.0;
  p.resolution_m = 0.2;
  p.zoneCount = 0;
  return generateWorld(p).value();
}

sim::World corridorWorld() {
  sim::World w;
  w.terrain = core::Grid<std::uint8_t>(core::GridGeometry{400, 200, 0.1, {0.0, 0.0}}, static_cast<std::uint8_t>(sim::Terrain::Grass));
  for (int y = 80; y < 120; ++y)
    for (int x = 0; x < 400; ++x) w.terrain(x, y) = static_cast<std::uint8_t>(sim::Terrain::Paved);
  for (int y = 150; y < 170; ++y)
    for (int x = 150; x < 250; ++x) w.terrain(x, y) = static_cast<std::uint8_t>(sim::Terrain::Building);
  return w;
}

TEST(ExperimentTest, SiteRobotBuildsTheFeatureMapsFromItsSensorsAsItDrives) {
  const sim::World w = corridorWorld();
  auto setup = loadExperimentSetup(LATNAV_SOURCE_DIR);
  ASSERT_TRUE(setup.hasValue()) << setup.error().message;
  learn::Behaviour learned;
  learned.featureSet = perception::FeatureSet::load(std::string(LATNAV_SOURCE_DIR) + "/features/standard.yaml").value();
  learned.name = learned.featureSet.name;
  learned.weights.assign(learned.featureSet.featureCount(), 0.0);
  SiteRobot::Options ro;
  ro.geometry = areaAround(w, {{2.0, 10.0}, {38.0, 10.0}}, 10.0, 0.25);
  ro.rig = setup->rig;
  ro.zones = {sim::ZoneOfDanger{{30.0, 10.0}, 2.0}};
  auto robot = SiteRobot::create(w, ro, {setup->baseline, setup->ioc}, &learned);
  ASSERT_TRUE(robot.hasValue()) << robot.error().message;
  std::vector<core::Pose2> path;
  for (int i = 0; i <= 360; ++i) path.push_back({2.0 + 0.1 * i, 10.0, 0.0});
  auto d = robot->driveAlong(path, setup->demonstrator.drive, 5);
  ASSERT_TRUE(d.hasValue()) << d.error().message;
  EXPECT_TRUE(d->reachedGoal) << d->status;
  // The IOC navigator keeps the features; the baseline has none.
  EXPECT_EQ(robot->navigator(0).features(), nullptr);
  ASSERT_NE(robot->features(), nullptr);
  ASSERT_TRUE(robot->navigator(1).refresh().hasValue());
  const auto& maps = robot->features()->maps();
  for (const char* name : {"obstacle", "road", "grass", "avoidance"}) EXPECT_TRUE(maps.count(name)) << name;
  const auto& g = robot->geometry();
  auto at = [&](const char* name, double x, double y) {
    const auto c = g.worldToCell({x, y}).value();
    return maps.at(name)(c.x, c.y);
  };
  EXPECT_EQ(at("road", 20.0, 10.0), 1);
  EXPECT_EQ(at("grass", 20.0, 10.0), 0);
  EXPECT_EQ(at("grass", 20.0, 13.0), 1);
  // The building's face toward the road is an obstacle (LiDAR), and so is the part of it the
  // camera saw (a solid class); the road is not.
  int faceHits = 0;
  for (double x = 15.5; x < 24.5; x += 0.25) faceHits += at("obstacle", x, 15.05) || at("obstacle", x, 14.9);
  EXPECT_GT(faceHits, 20);
  EXPECT_EQ(at("obstacle", 20.0, 15.6), 1);
  EXPECT_EQ(at("obstacle", 20.0, 10.0), 0);
  EXPECT_EQ(at("avoidance", 30.0, 10.0), 1);
  EXPECT_EQ(at("avoidance", 33.0, 10.0), 0);
  // The features equal a full rebuild from the maps (the dirty-window updates lost nothing).
  auto full = perception::buildFeatureStack(learned.featureSet, maps, {.missingMapsEmpty = true});
  ASSERT_TRUE(full.hasValue()) << full.error().message;
  const auto live = robot->features()->stack()->values();
  const auto ref = full->values();
  ASSERT_EQ(live.size(), ref.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) worst = std::max(worst, std::abs(double(live[i]) - double(ref[i])));
  EXPECT_LT(worst, 1e-6);
  // The solid cells are lethal in the IOC navigator's map (the reward layer's lethal mask).
  const auto master = robot->navigator(1).master();
  const auto c = g.worldToCell({20.0, 15.6}).value();
  EXPECT_TRUE(std::isinf((*master)(c.x, c.y)));
}

TEST(ExperimentTest, NavigatorDriveReplansWhenAWallAppearsAndReachesItsGoal) {
  // A road with a wall across most of it at x = 24 m: the robot's map starts empty, its first
  // plan runs straight through the wall; the LiDAR sees the wall as it drives, the path's cells
  // become lethal, the navigator replans through the gap and the robot arrives without touching it.
  sim::World w = corridorWorld();
  for (int y = 80; y < 112; ++y)
    for (int x = 240; x < 244; ++x) w.terrain(x, y) = static_cast<std::uint8_t>(sim::Terrain::Obstacle);
  auto setup = loadExperimentSetup(LATNAV_SOURCE_DIR);
  ASSERT_TRUE(setup.hasValue()) << setup.error().message;
  SiteRobot::Options ro;
  ro.geometry = areaAround(w, {{2.0, 10.0}, {38.0, 10.0}}, 6.0, 0.25);
  ro.rig = setup->rig;
  ro.navigator.tracker = setup->demonstrator.drive.tracker;
  ro.navigator.mapUpdatePeriod_s = 0.5;
  auto robot = SiteRobot::create(w, ro, {setup->baseline}, nullptr);
  ASSERT_TRUE(robot.hasValue()) << robot.error().message;
  auto run = robot->navigate(0, {2.0, 10.0, 0.0}, {38.0, 10.0, 0.0}, setup->demonstrator.drive, 3);
  ASSERT_TRUE(run.hasValue()) << run.error().message;
  ASSERT_FALSE(run->plan.empty()) << run->status;
  // The first plan (on the empty map) crosses the wall.
  bool throughWall = false;
  for (const auto& p : run->plan) throughWall = throughWall || (p.x > 24.0 && p.x < 24.4 && p.y < 11.2);
  EXPECT_TRUE(throughWall);
  ASSERT_TRUE(run->drive.has_value());
  EXPECT_TRUE(run->drive->reachedGoal) << run->status;
  EXPECT_GE(run->replans, 1u) << run->status;
  EXPECT_EQ(run->drive->collisionSamples, 0u) << run->status;
}

// The training survey (covert, issue 16): without it the learner's terrain maps cover only the
// camera's swath along the demonstrated route, which tells where the demonstrator drove; with it
// they cover the demonstration's whole area.
TEST(ExperimentTest, TheSurveyLabelsTheDemonstrationsArea) {
  const sim::World w = smallWorld(sim::WorldKind::Village);
  auto setup = loadExperimentSetup(LATNAV_SOURCE_DIR);
  ASSERT_TRUE(setup.hasValue()) << setup.error().message;
  setup->trainMaxIterations = 3;
  auto set = perception::FeatureSet::load(std::string(LATNAV_SOURCE_DIR) + "/features/covert.yaml").value();
  auto labelledShare = [&](double survey) {
    ExperimentSetup s = *setup;
    s.surveyLaneSpacing_m = survey;
    auto t = trainBehaviour(w, sim::DemoBehaviour::Covert, set, {{"T1", "T2"}}, s, 5);
    EXPECT_TRUE(t.hasValue()) << t.error().message;
    if (!t) return 0.0;
    // A cell is labelled when the camera gave it a terrain class (road, grass or building).
    std::size_t labelled = 0, cells = 0;
    const auto& m = t->firstDemoMaps;
    for (std::size_t i = 0; i < m.at("road").size(); ++i, ++cells)
      labelled += m.at("road")[i] || m.at("grass")[i] || m.at("building")[i];
    return static_cast<double>(labelled) / static_cast<double>(cells);
  };
  const double swath = labelledShare(0.0), surveyed = labelledShare(8.0);
  std::printf("labelled share of the demonstration's maps: %.3f without the survey, %.3f with it\n", swath, surveyed);
  EXPECT_LT(swath, 0.7) << "the camera's swath along the route";
  EXPECT_GT(surveyed, 0.95) << "the surveyed area";
}

TEST(ExperimentTest, BadInputIsNamed) {
  const sim::World w = corridorWorld();
  auto setup = loadExperimentSetup(LATNAV_SOURCE_DIR);
  ASSERT_TRUE(setup.hasValue()) << setup.error().message;
  auto set = perception::FeatureSet::load(std::string(LATNAV_SOURCE_DIR) + "/features/edge_of_road.yaml").value();
  auto none = trainBehaviour(w, sim::DemoBehaviour::EdgeOfRoad, set, {}, *setup, 1);
  ASSERT_FALSE(none.hasValue());
  EXPECT_NE(none.error().message.find("no demonstrations"), std::string::npos) << none.error().message;
  auto unknown = trainBehaviour(w, sim::DemoBehaviour::EdgeOfRoad, set, {{"A", "Nowhere"}}, *setup, 1);
  ASSERT_FALSE(unknown.hasValue());
  EXPECT_NE(unknown.error().message.find("'A'"), std::string::npos) << unknown.error().message;
  learn::Behaviour b;
  b.featureSet = set;
  b.weights.assign(set.featureCount(), 0.0);
  auto site = runSite(w, "A", "B", sim::DemoBehaviour::EdgeOfRoad, b, *setup, 1, 1);
  ASSERT_FALSE(site.hasValue());
  EXPECT_NE(site.error().message.find("unknown waypoint 'A'"), std::string::npos) << site.error().message;
  EXPECT_FALSE(loadExperimentSetup("/nonexistent").hasValue());
}

// Extra profiles (issue 10's baselines) in the trials: per trial one run each after the paper's
// three, scored against that trial's ground truth; the paper's runs are the same without them.
TEST(ExperimentTest, ExtraProfilesRunAfterEachTrialsThreeRuns) {
  const sim::World w = smallWorld(sim::WorldKind::Intersection);
  auto setup = loadExperimentSetup(LATNAV_SOURCE_DIR);
  ASSERT_TRUE(setup.hasValue()) << setup.error().message;
  // No time limits: ARA* runs to its final epsilon, so both runs below plan the same (no clock in the result).
  setup->baseline.planner.timeLimit_s = 0.0;
  setup->ioc.planner.timeLimit_s = 0.0;
  auto set = perception::FeatureSet::load(std::string(LATNAV_SOURCE_DIR) + "/features/edge_of_road.yaml").value();
  learn::Behaviour b;
  b.name = "edge_of_road";
  b.featureSet = set;
  b.weights.assign(set.featureCount(), 0.5);
  auto plain = runSite(w, "A", "B", sim::DemoBehaviour::EdgeOfRoad, b, *setup, 2, 3);
  ASSERT_TRUE(plain.hasValue()) << plain.error().message;
  auto grid = loadTrialProfile(std::string(LATNAV_SOURCE_DIR) + "/profiles/grid.yaml");
  ASSERT_TRUE(grid.hasValue()) << grid.error().message;
  setup->extraProfiles = {*grid};
  auto site = runSite(w, "A", "B", sim::DemoBehaviour::EdgeOfRoad, b, *setup, 2, 3);
  ASSERT_TRUE(site.hasValue()) << site.error().message;
  ASSERT_EQ(site->runs.size(), 8u);
  ASSERT_EQ(site->extraNames, std::vector<std::string>{"grid"});
  ASSERT_EQ(site->extras.size(), 1u);
  EXPECT_EQ(site->extras[0].runs, 2);
  EXPECT_EQ(site->extras[0].failures, 0);
  EXPECT_TRUE(std::isfinite(site->extras[0].mean));
  const auto protocol = trialProtocol(2);
  std::size_t paper = 0;
  for (std::size_t i = 0; i < site->runs.size(); ++i) {
    const auto& r = site->runs[i];
    if (i % 4 == 3) {  // after each trial's three
      EXPECT_EQ(r.step.driver, Driver::Extra);
      EXPECT_EQ(r.step.trial, static_cast<int>(i / 4) + 1);
      EXPECT_EQ(r.profile, "grid");
      EXPECT_EQ(r.extra, 0);
      EXPECT_TRUE(r.ok) << r.status;
      EXPECT_TRUE(std::isfinite(r.mhd_m)) << r.status;
      EXPECT_TRUE(std::isfinite(r.cost)) << r.status;
      EXPECT_EQ(r.step.forward, site->runs[i - 3].step.forward) << "the ground truth's direction";
      continue;
    }
    ASSERT_LT(paper, protocol.size());
    EXPECT_EQ(r.step.driver, protocol[paper].driver);
    EXPECT_EQ(r.step.trial, protocol[paper].trial);
    EXPECT_EQ(r.step.forward, protocol[paper].forward);
    EXPECT_EQ(r.profile, r.step.driver == Driver::GroundTruth ? "gt" : r.step.driver == Driver::Ioc ? setup->ioc.name
                                                                                                    : setup->baseline.name);
    // The same run as without the extra profile.
    const auto& q = plain->runs[paper];
    EXPECT_EQ(r.step.driver, q.step.driver);
    EXPECT_EQ(r.trajectory.poses.size(), q.trajectory.poses.size());
    if (std::isfinite(q.mhd_m)) {
      EXPECT_DOUBLE_EQ(r.mhd_m, q.mhd_m);
    }
    ++paper;
  }
  EXPECT_EQ(paper, protocol.size());
  EXPECT_DOUBLE_EQ(site->baseline.mean, plain->baseline.mean);
  EXPECT_DOUBLE_EQ(site->ioc.mean, plain->ioc.mean);
}

// The reduced paper suite: the headline results the issue asks the tests to hold. Nothing in the
// worlds or the demonstrator is chosen per result (sim/demonstrator.yaml, seeded worlds).
TEST(ExperimentTest, ReducedSuiteHoldsTheHeadlineResults) {
  SuiteOptions o;
  o.root = LATNAV_SOURCE_DIR;
  o.quick = true;
  o.seed = 1;
  o.only = {"edge_of_road_a", "edge_of_road_b", "covert", "zod"};  // online: OnlineTest's scenario
  auto report = runPaperSuite(o);
  ASSERT_TRUE(report.hasValue()) << report.error().message;
  double iocEdge = 0.0, baselineEdge = 0.0;
  int nEdge = 0;
  for (const auto& x : report->experiments) {
    SCOPED_TRACE(x.name);
    ASSERT_FALSE(x.sites.empty());
    for (const auto& s : x.sites)
      for (const auto& r : s.runs)
        if (r.step.driver != Driver::GroundTruth) {
          EXPECT_TRUE(r.ok) << s.from << "-" << s.to << " " << r.status;
          // Safety: no executed run of any profile touches a solid cell.
          EXPECT_EQ(r.collisionSamples, 0u) << s.from << "-" << s.to << " " << r.profile << " trial " << r.step.trial;
        }
    // The learned behaviour drives more like the demonstrator than the baseline, in every experiment.
    EXPECT_TRUE(x.iocBetter) << "IOC " << x.iocMeanAll << " baseline " << x.baselineMeanAll;
    if (x.name == "edge_of_road_a" || x.name == "edge_of_road_b") {
      for (const auto& s : x.sites)
        for (const auto& r : s.runs) {
          if (r.step.driver == Driver::Ioc) iocEdge += r.mhd_m, ++nEdge;
          if (r.step.driver == Driver::Baseline) baselineEdge += r.mhd_m;
        }
    }
    if (x.name == "zod") {
      EXPECT_TRUE(x.iocAvoidsZones);
    }
    if (x.name == "covert") {
      // The learned covert cost makes open ground dearer than cover (the report prints the ratio).
      for (const auto& s : x.sites) EXPECT_GT(s.farFromSolidCost, s.nearSolidCost) << s.from << "-" << s.to;
      EXPECT_NE(report->markdown.find("Learned contrast at"), std::string::npos);
    }
  }
  ASSERT_GT(nEdge, 0);
  EXPECT_LT(iocEdge, baselineEdge) << "edge of road, all sites: IOC " << iocEdge / nEdge << " baseline " << baselineEdge / nEdge;
  EXPECT_NE(report->markdown.find("Table 2"), std::string::npos);
  EXPECT_NE(report->markdown.find("4.114"), std::string::npos);  // the paper's number beside ours
}

}  // namespace
}  // namespace latnav::experiments

namespace latnav::experiments {
namespace {

// A user's own experiment: a world from a folder, demonstrations as waypoint pairs and as a CSV,
// a site; the same protocol and report.
TEST(ExperimentTest, CustomExperimentRunsOnAUsersWorld) {
  const sim::World w = smallWorld(sim::WorldKind::Intersection);
  const auto dir = std::filesystem::temp_directory_path() / "latnav_custom_experiment";
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(sim::writeWorld(w, (dir / "world").string()).hasValue());
  // A recorded demonstration of the user's: the demonstrator's drive T2 -> T1, saved as CSV.
  const auto params = sim::readDemonstratorParams(std::string(LATNAV_SOURCE_DIR) + "/sim/demonstrator.yaml").value();
  auto demo = sim::demonstrate(w, sim::DemoBehaviour::EdgeOfRoad, w.waypoint("T2")->position, w.waypoint("T1")->position, params, 9);
  ASSERT_TRUE(demo.hasValue()) << demo.error().message;
  ASSERT_TRUE(sim::writeTrajectoryCsv(demo->trajectory, (dir / "mine.csv").string()).hasValue());
  CustomExperimentOptions o;
  o.root = LATNAV_SOURCE_DIR;
  o.out = (dir / "report").string();
  o.world = (dir / "world").string();
  o.featureSet = std::string(LATNAV_SOURCE_DIR) + "/features/edge_of_road.yaml";
  o.demoPairs = {{"T1", "T2"}};
  o.demoFiles = {(dir / "mine.csv").string()};
  o.sites = {{"A", "B"}};
  o.trials = 1;
  o.trainIterations = 25;
  o.extraProfiles = {std::string(LATNAV_SOURCE_DIR) + "/profiles/grid.yaml"};
  std::vector<std::pair<std::size_t, std::size_t>> counts;  // the progress steps: training, then the site
  o.progressCount = [&](std::size_t done, std::size_t total) { counts.push_back({done, total}); };
  auto report = runCustomExperiment(o);
  ASSERT_TRUE(report.hasValue()) << report.error().message;
  EXPECT_EQ(counts, (std::vector<std::pair<std::size_t, std::size_t>>{{1, 2}, {2, 2}}));
  ASSERT_EQ(report->experiments.size(), 1u);
  const auto& x = report->experiments.front();
  ASSERT_EQ(x.trained.demos.size(), 2u);
  EXPECT_EQ(x.trained.demos[1].name, "mine");
  ASSERT_EQ(x.sites.size(), 1u);
  ASSERT_EQ(x.sites[0].runs.size(), 4u);  // GT, IOC, baseline, then the extra profile
  EXPECT_TRUE(std::isfinite(x.sites[0].ioc.mean));
  EXPECT_TRUE(std::isfinite(x.sites[0].baseline.mean));
  ASSERT_EQ(x.extraNames, std::vector<std::string>{"grid"});
  EXPECT_TRUE(std::isfinite(x.extraMeanAll[0]));
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "report.md"));
  {
    std::ifstream md(dir / "report" / "report.md");
    const std::string text{std::istreambuf_iterator<char>(md), std::istreambuf_iterator<char>()};
    EXPECT_NE(text.find("| (A,B) | grid |"), std::string::npos) << text;
    EXPECT_NE(text.find("grid mean MHD"), std::string::npos) << text;
    EXPECT_NE(text.find("grid green"), std::string::npos) << text;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "custom_site1_trial1_extra1-grid.csv"));
  {
    std::ifstream in(dir / "report" / "results.json");
    const auto j = nlohmann::json::parse(in);
    const auto& e = j["experiments"][0];
    ASSERT_EQ(e["extra_profiles"].size(), 1u);
    EXPECT_EQ(e["extra_profiles"][0]["profile"], "grid");
    EXPECT_TRUE(e["extra_profiles"][0]["mean_all"].is_number());
    EXPECT_FALSE(e["ioc_better"].is_null());  // the headline still compares IOC with the paper's baseline
    int extraRuns = 0;
    for (const auto& run : e["sites"][0]["runs"])
      if (run["driver"] == "extra") {
        ++extraRuns;
        EXPECT_EQ(run["profile"], "grid");
        EXPECT_TRUE(run["mhd_m"].is_number());
        EXPECT_TRUE(run["cost"].is_number());
      }
    EXPECT_EQ(extraRuns, 1);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "custom_site1.png"));
  // Bad input: an unknown site waypoint, an empty demonstration file.
  o.sites = {{"A", "Nowhere"}};
  auto bad = runCustomExperiment(o);
  ASSERT_FALSE(bad.hasValue());
  EXPECT_NE(bad.error().message.find("'Nowhere'"), std::string::npos) << bad.error().message;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace latnav::experiments
