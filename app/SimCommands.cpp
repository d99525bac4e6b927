#include "SimCommands.hpp"

#include "CliSupport.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/Metrics.hpp"
#include "latnav/core/Progress.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/sim/Demonstrator.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/learn/RewardMaps.hpp"
#include "latnav/learn/SiteFeatures.hpp"
#include "latnav/perception/CameraConfig.hpp"
#include "latnav/perception/LabelImage.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/sim/Demonstrator.hpp"
#include "latnav/sim/Drive.hpp"
#include "latnav/experiments/Experiment.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/experiments/Online.hpp"
#include "latnav/experiments/PaperSuite.hpp"
#include "latnav/sim/Sensors.hpp"
#include "latnav/sim/World.hpp"
#include "latnav/sim/WorldGen.hpp"

namespace latnav::app {

using json = nlohmann::json;
namespace fs = std::filesystem;


struct SimCommands {
  CLI::App* sim = nullptr;
  CLI::App* world = nullptr;
  // sim world
  std::string kind = "village", out, png, importMap, importTerrain, importIntel;
  std::uint64_t seed = 1;
  double size = 200.0, resolution = 0.1, pngScale = 2.0;
  int zones = 6;
  // experiment run
  CLI::App* experiment = nullptr;
  CLI::App* experimentRun = nullptr;
  std::string suite = "paper", reportOut = "out/experiments", root;
  bool quick = false;
  bool lattice = false;
  std::vector<std::string> only;
  std::uint64_t experimentSeed = 1;
  CLI::Option* experimentSeedOption = nullptr;  //!< to tell --seed given from its default
  std::string experimentSeeds;                  //!< --seeds 1,2,3
  CLI::Option* experimentSeedsOption = nullptr;
  double l2 = -1.0, trainTime = -1.0, survey = -1.0, latticeFloor = -1.0;
  // experiment run custom
  std::string customWorld, customFeatures, customBehaviour = "edge_of_road", customName = "custom";
  std::vector<std::string> customDemoPairs, customDemoFiles, customSites;
  std::vector<std::string> expProfiles;  //!< further profiles for the trials (issue 10's baselines)
  int customTrials = 4, customIterations = 150;
  CLI::Option* iterationsOption = nullptr;
  // sim drive
  CLI::App* drive = nullptr;
  std::string driveWorld, driveBehaviour, driveFrom, driveTo, driveOut, driveParams, drivePng, sensorsOut, driveRoot,
      cameraOut;
  std::uint64_t driveSeed = 1;
  double drivePngScale = 4.0;
  // compare
  CLI::App* compare = nullptr;
  std::vector<std::string> profiles;
  std::string cmpBehaviour, cmpWorld, cmpFrom, cmpTo, cmpMap, cmpStart, cmpGoal, cmpSite, cmpGt, cmpOut, cmpPng,
      cmpParams, cmpDemoBehaviour, cmpRoot;
  int cmpTrials = 1;
  double cmpTimeLimit = 0.0;  //!< 0: each profile's own planner.time_limit_s
  std::uint64_t cmpSeed = 1;
  double cmpPngScale = 4.0;
  // online
  CLI::App* online = nullptr;
  std::string onlineProfile, onlineWorld, onlineEvents, onlineWriteEvents, onlineOut = "out/online", onlineStore,
      onlineFeatures, onlineRoot;
  std::uint64_t onlineSeed = 1;
  bool onlineAsync = false;
  int onlineIterations = 30;
  double onlineBudget = 30.0;
};

std::shared_ptr<SimCommands> addSimCommands(CLI::App& app) {
  auto c = std::make_shared<SimCommands>();
  c->sim = app.add_subcommand("sim", "the simulator: procedural worlds, the demonstrator, sensors");
  c->sim->require_subcommand(1);
  c->world = c->sim->add_subcommand("world", "generate a seeded world (environment A or B) and draw it");
  c->world->add_option("--kind", c->kind, "intersection (environment A) or village (environment B)")->capture_default_str();
  c->world->add_option("--seed", c->seed, "generator seed: the same seed gives the same world")->check(app::kWholeNumber)->capture_default_str();
  c->world->add_option("--size", c->size, "side of the square world [m]")->capture_default_str();
  c->world->add_option("--resolution", c->resolution, "ground-truth cell size [m]")->capture_default_str();
  c->world->add_option("--zones", c->zones, "zones of danger to place over roads")->capture_default_str();
  c->world->add_option("--import", c->importMap, "a user's site instead: a ROS map YAML (occupied -> obstacle, free -> grass)");
  c->world->add_option("--terrain", c->importTerrain, "with --import: an 8-bit image of terrain class ids (0 grass, 1 paved, 2 gravel, 3 dirt, 4 building, 5 tree, 6 obstacle), the map's size");
  c->world->add_option("--intel", c->importIntel, "with --import: waypoints {A: [x, y]} and zones [{x, y, radius}] YAML");
  c->world->add_option("--out", c->out, "world folder to write (world.yaml + layers/)")->required();
  c->world->add_option("--png", c->png, "aerial-style picture (default: OUT/world.png)");
  c->world->add_option("--png-scale", c->pngScale, "picture pixels per metre (a picture under 600 px on its short side is enlarged by a whole factor)")->capture_default_str();
  c->drive = c->sim->add_subcommand("drive", "the demonstrator plans and drives from one point to another; writes the trajectory");
  c->drive->add_option("--world", c->driveWorld, "world folder (latnav sim world --out)")->required();
  c->drive->add_option("--behaviour", c->driveBehaviour, "edge_of_road, covert or zod")->required();
  c->drive->add_option("--from", c->driveFrom, "start: a waypoint name of the world or x,y [m]")->required();
  c->drive->add_option("--to", c->driveTo, "goal: a waypoint name of the world or x,y [m]")->required();
  c->drive->add_option("--out", c->driveOut, "trajectory CSV to write (t,x,y,theta)")->required();
  c->drive->add_option("--seed", c->driveSeed, "drive noise seed: the same seed gives the same file")->check(app::kWholeNumber)->capture_default_str();
  c->drive->add_option("--params", c->driveParams, "demonstrator parameters YAML (default: ROOT/sim/demonstrator.yaml)");
  c->drive->add_option("--png", c->drivePng, "picture of the world around the drive, the trajectory in red");
  c->drive->add_option("--png-scale", c->drivePngScale, "picture pixels per metre")->capture_default_str();
  c->drive->add_option("--sensors-out", c->sensorsOut, "the robot's laser scans along the drive as a scan CSV");
  c->drive->add_option("--camera-out", c->cameraOut,
                       "folder for the robot's label camera along the drive: camera.yaml, classes.yaml, keyframes.yaml "
                       "and images/ (16-bit class-id PNGs), the input of features build --camera --keyframes --classes");
  c->drive->add_option("--root", c->driveRoot, "latnav's folder with sim/demonstrator.yaml (default: found from the binary)");

  c->compare = app.add_subcommand(
      "compare", "two or more profiles on one task: executed in the simulator (--world) or planned on a map (--map)");
  c->compare->add_option("--profiles", c->profiles,
                         "two or more profile YAMLs (the lattice planner or a baseline each; drawn red, blue, green, "
                         "magenta, yellow, cyan, orange, grey, in order)")
      ->required();
  c->compare->add_option("--time-limit", c->cmpTimeLimit,
                         "one planning time budget [s] for every profile (replaces planner.time_limit_s; 0: each profile's own)")
      ->capture_default_str();
  c->compare->add_option("--behaviour", c->cmpBehaviour, "behaviour YAML: the weights of ioc_reward layers")->required();
  c->compare->add_option("--world", c->cmpWorld, "world folder: plans are executed in the simulator");
  c->compare->add_option("--from", c->cmpFrom, "world mode: start, a waypoint name or x,y [m]");
  c->compare->add_option("--to", c->cmpTo, "world mode: goal, a waypoint name or x,y [m]");
  c->compare->add_option("--map", c->cmpMap, "ROS map YAML: plans are compared on the map (no execution)");
  c->compare->add_option("--start", c->cmpStart, "map mode: x,y,theta");
  c->compare->add_option("--goal", c->cmpGoal, "map mode: x,y,theta");
  c->compare->add_option("--site", c->cmpSite, "map mode: the site's layer stack folder (features of ioc_reward layers)");
  c->compare->add_option("--gt", c->cmpGt, "ground-truth trajectory CSV (required with --map; world mode: "
                                           "replaces the demonstrator, one trial)");
  c->compare->add_option("--trials", c->cmpTrials, "world mode: trials (directions alternate)")->capture_default_str();
  c->compare->add_option("--seed", c->cmpSeed, "world mode: noise seed")->check(app::kWholeNumber)->capture_default_str();
  c->compare->add_option("--demonstrator-behaviour", c->cmpDemoBehaviour,
                         "world mode: the demonstrator's behaviour for the ground truth (default: the behaviour's name)");
  c->compare->add_option("--params", c->cmpParams, "world mode: demonstrator parameters YAML (default: ROOT/sim/demonstrator.yaml)");
  c->compare->add_option("--out", c->cmpOut, "folder for the trajectories and plans (CSV) and results.json");
  c->compare->add_option("--png", c->cmpPng, "picture: left the world (or cost map) with the ground truth (white) and the "
                                             "profiles (in the --profiles colours, a legend top left), right the learned cost");
  c->compare->add_option("--png-scale", c->cmpPngScale, "world mode: picture pixels per metre")->capture_default_str();
  c->compare->add_option("--root", c->cmpRoot, "latnav's folder with profiles/, sim/ (default: found from the binary)");

  c->experiment = app.add_subcommand("experiment", "the paper's experiments in the simulator");
  c->experiment->require_subcommand(1);
  c->experimentRun = c->experiment->add_subcommand("run", "run an experiment suite and write its report (tables, figures)");
  c->experimentRun->add_option("suite", c->suite, "suite: paper, or custom (your own world, demonstrations, sites)")->capture_default_str();
  c->experimentRun->add_option("--world", c->customWorld, "custom: world folder (latnav sim world)");
  c->experimentRun->add_option("--features", c->customFeatures, "custom: feature set YAML");
  c->experimentRun->add_option("--behaviour", c->customBehaviour, "custom: the demonstrator's behaviour (edge_of_road, covert, zod)")->capture_default_str();
  c->experimentRun->add_option("--demos", c->customDemoPairs, "custom: demonstrations as waypoint pairs FROM:TO (the demonstrator drives them)");
  c->experimentRun->add_option("--demo-csv", c->customDemoFiles, "custom: demonstrations as trajectory CSVs in the world's frame");
  c->experimentRun->add_option("--sites", c->customSites, "custom: test sites as waypoint pairs FROM:TO");
  c->experimentRun->add_option("--trials", c->customTrials, "custom: trials per site")->capture_default_str();
  c->iterationsOption = c->experimentRun->add_option(
      "--iterations", c->customIterations,
      "training iterations at most per behaviour (custom: default 150; paper: default 40 with --quick, else 150)");
  c->experimentRun->add_option("--name", c->customName, "custom: the experiment's name in the report")->capture_default_str();
  c->experimentRun->add_flag("--quick", c->quick, "the reduced suite (smaller worlds, fewer sites and trials)");
  c->experimentRun->add_option("--out", c->reportOut, "report folder (report.md, results.json, PNGs, CSVs)")->capture_default_str();
  c->experimentSeedOption =
      c->experimentRun->add_option("--seed", c->experimentSeed, "seed of worlds, demonstrations, noise")
          ->check(app::kWholeNumber)->capture_default_str();
  c->experimentSeedsOption = c->experimentRun->add_option(
      "--seeds", c->experimentSeeds,
      "paper: several seeds, e.g. 1,2,3: the suite per seed under OUT/seedN, and OUT/report.md "
      "and results.json pooled over them (mean, standard deviation); one seed runs as --seed N");
  c->experimentRun->add_option("--only", c->only, "experiments to run: edge_of_road_a, edge_of_road_b, covert, zod, online; keep_right (beyond the paper, issue 23: run only when named)");
  c->experimentRun->add_flag("--lattice", c->lattice,
                             "paper: train the lattice learner (issue 23) in every experiment too, warm started from "
                             "the grid learner's weights; its plans run as the profile ioc_lattice (keep_right always does)");
  c->experimentRun->add_option("--lattice-min-step-cost", c->latticeFloor,
                               "the lattice learner's cost floor c_min per cell length [nats] (default 3, the grid "
                               "learner's; lower floors flatten less, see docs/learning.md)");
  c->experimentRun->add_option("--l2", c->l2, "the learner's ridge penalty (default 0.1)");
  c->experimentRun->add_option("--survey", c->survey,
                               "lane spacing [m] of the robot's survey of each demonstration's area before it is "
                               "driven (0: none; default the suite's)");
  c->experimentRun->add_option("--train-time", c->trainTime, "training time limit per behaviour [s] (default 300; iterations bound it first: 40 quick, 150)");
  c->experimentRun->add_option("--profiles", c->expProfiles,
                               "further profiles (e.g. profiles/grid.yaml profiles/rrtstar.yaml): per trial a run of "
                               "each after the ground truth, IOC and baseline runs; rows in the tables, colours in the figures");
  c->experimentRun->add_option("--root", c->root, "latnav's folder with profiles/, features/ and sim/ (default: found from the binary)");
  c->online = app.add_subcommand("online", "the paper's on-line human-in-the-loop scenario (section 6) from an operator event stream");
  c->online->add_option("--world", c->onlineWorld, "world folder (latnav sim world --kind village)")->required();
  c->online->add_option("--events", c->onlineEvents, "operator event stream (JSON lines, format latnav_events 1; - reads stdin)");
  c->online->add_option("--write-events", c->onlineWriteEvents, "instead: write the scripted operator's stream for the scenario (- for stdout)");
  c->online->add_option("--profile", c->onlineProfile, "IOC profile the tests plan with (default ROOT/profiles/ioc.yaml)");
  c->online->add_option("--features", c->onlineFeatures, "feature set (default ROOT/features/standard.yaml)");
  c->online->add_option("--out", c->onlineOut, "report folder: step_NN_*.png, online.md, online.json")->capture_default_str();
  c->online->add_option("--store", c->onlineStore, "demonstration store folder (default OUT/demos)");
  c->online->add_option("--seed", c->onlineSeed, "seed of the scenario's choice, initial weights and noise")->check(app::kWholeNumber)->capture_default_str();
  c->online->add_option("--iterations", c->onlineIterations, "L-BFGS iterations per training run at most")->capture_default_str();
  c->online->add_option("--budget", c->onlineBudget, "time per training run at most [s]")->capture_default_str();
  c->online->add_flag("--async", c->onlineAsync, "do not wait for retraining before tests (tests use the weights deployed then)");
  c->online->add_option("--root", c->onlineRoot, "latnav's folder with profiles/, features/ and sim/ (default: found from the binary)");
  return c;
}

namespace {

//! Pictures smaller than this on their short side are enlarged by a whole factor (readable text).
constexpr int kMinPictureSide = 600;

core::Expected<std::vector<std::pair<std::string, std::string>>> parsePairs(const std::vector<std::string>& items,
                                                                           const std::string& option) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& item : items) {
    const auto colon = item.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == item.size() || item.find(':', colon + 1) != std::string::npos)
      return core::makeError(option + ": expected FROM:TO waypoint names, got '" + item + "'");
    out.push_back({item.substr(0, colon), item.substr(colon + 1)});
  }
  return out;
}

int runCustom(const SimCommands& c, bool jsonOut) {
  if (c.customWorld.empty()) return fail("experiment run custom: --world is required");
  if (c.customFeatures.empty()) return fail("experiment run custom: --features is required");
  experiments::CustomExperimentOptions o;
  o.root = findRoot(c.root);
  o.out = c.reportOut;
  o.world = c.customWorld;
  o.featureSet = c.customFeatures;
  o.name = c.customName;
  auto b = sim::parseDemoBehaviour(c.customBehaviour);
  if (!b) return fail("--behaviour: " + b.error().message);
  o.behaviour = *b;
  auto demos = parsePairs(c.customDemoPairs, "--demos");
  if (!demos) return fail(demos.error().message);
  auto sites = parsePairs(c.customSites, "--sites");
  if (!sites) return fail(sites.error().message);
  o.demoPairs = *demos;
  o.demoFiles = c.customDemoFiles;
  o.sites = *sites;
  o.trials = c.customTrials;
  o.trainIterations = c.customIterations;
  o.seed = c.experimentSeed;
  o.extraProfiles = c.expProfiles;
  core::Progress progress(std::cerr, "experiment", core::Progress::stderrIsTerminal());
  o.progress = [&](const std::string& s) { progress.message("experiment: " + s); };
  o.progressCount = [&](std::size_t done, std::size_t total) { progress.count(done, total); };
  auto report = experiments::runCustomExperiment(o);
  progress.finish();
  if (!report) return fail(report.error().message);
  if (jsonOut)
    std::cout << "{\"report\": \"" << (fs::path(c.reportOut) / "report.md").string() << "\", \"seconds\": " << report->seconds << "}\n";
  else
    std::cout << report->markdown << "wrote " << (fs::path(c.reportOut) / "report.md").string() << "\n";
  return kExitOk;
}

int runExperiment(const SimCommands& c, bool jsonOut) {
  const bool seedsGiven = c.experimentSeedsOption->count() > 0;
  if (c.suite == "custom" && seedsGiven)
    return fail("--seeds: only for the paper suite; expected --seed N with experiment run custom");
  if (c.suite == "custom") return runCustom(c, jsonOut);
  if (c.suite != "paper") return fail("experiment run: unknown suite '" + c.suite + "' (expected paper or custom)");
  std::vector<std::uint64_t> seeds{c.experimentSeed};
  if (seedsGiven) {
    if (c.experimentSeedOption->count() > 0)
      return fail(
          "--seed and --seeds together: expected one of them (--seed N for one seed, --seeds N,M,... for several)");
    auto parsed = experiments::parseSeedList(c.experimentSeeds, "--seeds");
    if (!parsed) return fail(parsed.error().message);
    seeds = *parsed;
  }
  experiments::SuiteOptions o;
  o.root = findRoot(c.root);
  o.out = c.reportOut;
  o.quick = c.quick;
  o.seed = seeds.front();
  o.only = c.only;
  o.lattice = c.lattice;
  // -1: not given; a given value must be finite and in range (NaN passes CLI11's range checks).
  const std::pair<const char*, double> given[] = {{"--l2", c.l2}, {"--survey", c.survey}, {"--train-time", c.trainTime}};
  for (const auto& [flag, v] : given)
    if (v != -1.0 && !(std::isfinite(v) && v >= 0.0 && v <= 1e6))
      return fail(std::string(flag) + ": expected a finite number in [0, 1e6], got " + std::to_string(v));
  if (c.survey > 0.0 && c.survey < 1.0)
    return fail("--survey: expected 0 (no survey) or a lane spacing of at least 1 m, got " + std::to_string(c.survey));
  if (c.l2 >= 0.0) o.l2 = c.l2;
  if (c.latticeFloor != -1.0) {
    if (!(std::isfinite(c.latticeFloor) && c.latticeFloor > 0.0 && c.latticeFloor <= 1e6))
      return fail("--lattice-min-step-cost: expected nats per cell length in (0, 1e6], got " + std::to_string(c.latticeFloor));
    o.latticeMinStepCost = c.latticeFloor;
  }
  if (c.survey >= 0.0) o.surveyLaneSpacing_m = c.survey;
  if (c.iterationsOption->count() > 0) {
    if (c.customIterations < 1) return fail("--iterations: expected at least 1, got " + std::to_string(c.customIterations));
    o.trainIterations = c.customIterations;
  }
  if (c.trainTime > 0.0) o.trainTimeLimit_s = c.trainTime;
  o.extraProfiles = c.expProfiles;
  // Progress on stderr (stdout holds the report or the JSON): a bar on a terminal, lines otherwise.
  core::Progress progress(std::cerr, "experiment", core::Progress::stderrIsTerminal());
  o.progress = [&](const std::string& s) { progress.message("experiment: " + s); };
  o.progressCount = [&](std::size_t done, std::size_t total) { progress.count(done, total); };
  if (seeds.size() > 1) {
    auto pooled = experiments::runPaperSuiteSeeds(o, seeds);
    progress.finish();
    if (!pooled) return fail(pooled.error().message);
    const std::string reportFile = (fs::path(c.reportOut) / "report.md").string();
    if (jsonOut) {
      printJson(json{{"report", reportFile}, {"seeds", seeds}, {"seconds", pooled->seconds}}, -1);
    } else {
      std::cout << pooled->markdown;
      std::cout << "wrote " << reportFile << " and results.json (pooled over " << seeds.size()
                << " seeds); each seed's report and figures under " << (fs::path(c.reportOut) / "seedN").string()
                << "/\n";
    }
    return kExitOk;
  }
  auto report = experiments::runPaperSuite(o);
  progress.finish();
  if (!report) return fail(report.error().message);
  if (jsonOut) {
    std::cout << "{\"report\": \"" << (fs::path(c.reportOut) / "report.md").string() << "\", \"seconds\": " << report->seconds << "}\n";
  } else {
    std::cout << report->markdown;
    std::cout << "wrote " << (fs::path(c.reportOut) / "report.md").string() << " (and results.json, figures)\n";
  }
  return kExitOk;
}

int runOnline(const SimCommands& c, bool jsonOut) {
  const std::string root = findRoot(c.onlineRoot);
  auto world = sim::readWorld(c.onlineWorld);
  if (!world) return fail(world.error().message);
  auto setup = experiments::loadExperimentSetup(root);
  if (!setup) return fail(setup.error().message);
  experiments::ScenarioOptions so;
  so.seed = c.onlineSeed;
  if (!c.onlineWriteEvents.empty()) {
    if (!c.onlineEvents.empty()) return fail("online: give --events or --write-events, not both");
    auto events = experiments::scriptScenario(*world, *setup, so);
    if (!events) return fail(events.error().message);
    if (auto ok = experiments::writeEventStream(*events, c.onlineWriteEvents); !ok) return fail(ok.error().message);
    if (c.onlineWriteEvents != "-")
      std::cerr << "wrote " << c.onlineWriteEvents << " (" << events->events.size() << " events)\n";
    return kExitOk;
  }
  if (c.onlineEvents.empty()) return fail("online: --events E.jsonl (or --write-events E.jsonl) is required");
  auto events = experiments::readEventStream(c.onlineEvents);
  if (!events) return fail(events.error().message);
  experiments::OnlineConfig config;
  auto set = perception::FeatureSet::load(c.onlineFeatures.empty() ? (fs::path(root) / "features" / "standard.yaml").string()
                                                                   : c.onlineFeatures);
  if (!set) return fail(set.error().message);
  config.featureSet = *set;
  if (!c.onlineProfile.empty()) {
    auto profile = navstack::loadProfile(c.onlineProfile);
    if (!profile) return fail(profile.error().message);
    profile->planner.goalHeadingTolerance_rad = core::kPi;  // tests give positions
    profile->planner.goalTolerance_m = std::max(profile->planner.goalTolerance_m, 0.5);
    config.profile = *profile;
  } else {
    config.profile = setup->ioc;
  }
  config.store = c.onlineStore.empty() ? (fs::path(c.onlineOut) / "demos").string() : c.onlineStore;
  config.waitForTraining = !c.onlineAsync;
  if (c.onlineIterations < 1) return fail("--iterations: expected >= 1, got " + std::to_string(c.onlineIterations));
  if (!(c.onlineBudget > 0.0)) return fail("--budget: expected seconds > 0");
  config.maxIterations = c.onlineIterations;
  config.budgetSeconds = c.onlineBudget;
  config.seed = c.onlineSeed;
  auto result = experiments::runOnlineSession(*world, *events, *setup, config);
  if (!result) return fail(result.error().message);
  if (auto ok = experiments::writeOnlineReport(*world, *result, c.onlineOut); !ok) return fail(ok.error().message);
  const std::string md = (fs::path(c.onlineOut) / "online.md").string();
  if (jsonOut) {
    printJson(json{{"report", md}, {"json", (fs::path(c.onlineOut) / "online.json").string()}, {"store", config.store},
                      {"demonstrations", result->demos.size()}, {"steps", result->steps.size()}}, -1);
  } else {
    std::cout << experiments::onlineMarkdown(*result) << "wrote " << md << " (and online.json, figures); demonstrations in "
              << config.store << "\n";
  }
  return kExitOk;
}

int runWorld(const SimCommands& c, bool jsonOut) {
  if (c.importMap.empty() && (!c.importTerrain.empty() || !c.importIntel.empty()))
    return fail("--terrain and --intel need --import MAP.yaml");
  core::Expected<sim::World> world = core::makeError("no world");
  if (!c.importMap.empty()) {
    world = sim::importWorld(c.importMap, c.importTerrain, c.importIntel);
  } else {
    auto kind = sim::parseWorldKind(c.kind);
    if (!kind) return fail("--kind: " + kind.error().message);
    sim::WorldGenParams p;
    p.kind = *kind;
    p.seed = c.seed;
    p.size_m = c.size;
    p.resolution_m = c.resolution;
    p.zoneCount = c.zones;
    world = sim::generateWorld(p);
  }
  if (!world) return fail(world.error().message);
  if (auto ok = sim::writeWorld(*world, c.out); !ok) return fail(ok.error().message);
  const std::string png = c.png.empty() ? (fs::path(c.out) / "world.png").string() : c.png;
  if (!(c.pngScale > 0.0)) return fail("--png-scale: expected pixels per metre > 0");
  // A small world's picture is enlarged by a whole factor to at least 600 px on its short side,
  // so the legend and the waypoint names stay readable.
  auto picture = sim::enlargedTo(sim::renderWorld(*world, c.pngScale), kMinPictureSide);
  sim::annotateMap(picture, std::string(sim::toString(world->kind)) + " world, seed " + std::to_string(world->seed),
                   sim::worldLegend(*world));
  if (auto ok = sim::writeWorldImage(picture, png); !ok) return fail(ok.error().message);
  const auto& g = world->geometry();
  if (jsonOut) {
    json j{{"latnav_version", kVersion}, {"kind", sim::toString(world->kind)}, {"seed", world->seed},
           {"width", g.width}, {"height", g.height}, {"resolution", g.resolution_m}, {"out", c.out}, {"png", png}};
    for (const auto& w : world->waypoints) j["waypoints"][w.name] = {w.position.x, w.position.y};
    j["zones"] = json::array();
    for (const auto& z : world->zones) j["zones"].push_back({{"x", z.centre.x}, {"y", z.centre.y}, {"radius", z.radius_m}});
    printJson(j);
  } else {
    std::cout << "world: " << sim::toString(world->kind) << " seed " << world->seed << ", " << g.width << " x " << g.height
              << " cells at " << g.resolution_m << " m, " << world->waypoints.size() << " waypoints, " << world->zones.size()
              << " zones of danger\n";
    std::cout << "waypoints:";
    for (const auto& w : world->waypoints) std::cout << " " << w.name << "=(" << w.position.x << ", " << w.position.y << ")";
    std::cout << "\nwrote " << c.out << " and " << png << "\n";
  }
  return kExitOk;
}

//! Comma-separated numbers; nullopt when the text is not exactly `count` finite numbers.
std::optional<std::vector<double>> parseNumbers(const std::string& text, std::size_t minCount, std::size_t maxCount) {
  auto v = numberList(text);
  if (!v || v->size() < minCount || v->size() > maxCount) return std::nullopt;
  for (const double x : *v)
    if (!std::isfinite(x)) return std::nullopt;
  return v;
}

//! A waypoint name of the world or "x,y" in metres.
core::Expected<core::Point2> parsePlace(const sim::World& world, const std::string& option, const std::string& text) {
  if (text.find(',') != std::string::npos) {
    auto v = parseNumbers(text, 2, 2);
    if (!v) return core::makeError(option + ": expected a waypoint name or x,y in metres, got '" + text + "'");
    return core::Point2{(*v)[0], (*v)[1]};
  }
  if (const sim::Waypoint* w = world.waypoint(text)) return w->position;
  std::string known;
  for (const auto& w : world.waypoints) known += (known.empty() ? "" : ", ") + w.name;
  return core::makeError(option + ": unknown waypoint '" + text + "' (known: " + (known.empty() ? "none" : known) + ")");
}

core::Expected<core::Pose2> parsePoseOption(const std::string& option, const std::string& text) {
  auto v = parseNumbers(text, 2, 3);
  if (!v) return core::makeError(option + ": expected x,y[,theta] numbers, got '" + text + "'");
  return core::Pose2{(*v)[0], (*v)[1], v->size() == 3 ? (*v)[2] : 0.0};
}

//! Exit code for a demonstrator error, by its kind: start / goal on a lethal cell 4 / 5, no path
//! 6, anything else (off the map, bad parameters) 2.
int demonstratorExitCode(const core::Error& error) {
  switch (error.kind) {
    case core::ErrorKind::StartInCollision: return kExitStartInCollision;
    case core::ErrorKind::GoalInCollision: return kExitGoalInCollision;
    case core::ErrorKind::NoPath: return kExitNoPath;
    case core::ErrorKind::InvalidInput: break;
  }
  return kExitInvalid;
}

std::vector<core::Point2> pointsOf(const std::vector<core::Pose2>& poses) {
  std::vector<core::Point2> out;
  out.reserve(poses.size());
  for (const auto& p : poses) out.push_back({p.x, p.y});
  return out;
}

double mhdResampled(const std::vector<core::Pose2>& test, const std::vector<core::Pose2>& gt) {
  return core::resampledModifiedHausdorff(test, gt);
}

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

core::Expected<sim::DemonstratorParams> demonstratorParams(const std::string& given, const std::string& root) {
  const std::string path = given.empty() ? (fs::path(findRoot(root)) / "sim" / "demonstrator.yaml").string() : given;
  auto p = sim::readDemonstratorParams(path);
  if (!p) return core::makeError("--params: " + p.error().message);
  return p;
}

core::Expected<sim::World> loadWorld(const std::string& folder) {
  if (!fs::exists(folder)) return core::makeError("--world: cannot read '" + folder + "': no such folder or file");
  auto w = sim::readWorld(folder);
  if (!w) return core::makeError("--world: " + w.error().message);
  return w;
}

//! The default rig's label camera along a drive into `dir`: camera.yaml (intrinsics, range,
//! mounting), classes.yaml (the simulator's terrain ids -> latnav's terrain classes),
//! keyframes.yaml (camera world poses and times) and images/kfNNNN.png, one keyframe per
//! keyframeTravel_m of travel. The camera draws from its own noise stream, so the scans of
//! --sensors-out are the same with or without it. Returns the number of keyframes.
core::Expected<std::size_t> writeDriveCamera(const sim::World& world, const std::vector<core::Pose2>& poses,
                                             const std::vector<double>& times, std::uint64_t seed,
                                             const std::string& dir) {
  if (poses.empty()) return core::makeError("the drive has no pose on drivable ground to take pictures from");
  sim::SensorRig rig;
  rig.lidarRate_hz = 1e-9;  // one scan at the first pose, not written: the camera is what is wanted
  std::mt19937_64 rng(seed ^ 0xCA3E4Aull);
  auto sensed = sim::senseAlong(world, poses, times, rig, rng);
  if (!sensed) return sensed.error();
  if (sensed->keyframes.empty()) return core::makeError("the camera took no keyframe along the drive");
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "images", ec);
  if (ec) return core::makeError(dir + "/images: cannot create the folder: " + ec.message());
  perception::KeyframeList list;
  list.description = "label camera of latnav sim drive, seed " + std::to_string(seed) + ": " +
                     std::to_string(sensed->keyframes.size()) + " keyframes, one per " +
                     core::formatG(rig.keyframeTravel_m, 6) + " m of travel";
  for (std::size_t i = 0; i < sensed->keyframes.size(); ++i) {
    std::ostringstream name;
    name << "images/kf" << std::setw(4) << std::setfill('0') << i << ".png";
    const auto& [image, pose] = sensed->keyframes[i];
    if (auto s = perception::writeClassIdImage(image, (fs::path(dir) / name.str()).string()); !s) return s.error();
    perception::KeyframeEntry e;
    e.image = name.str();
    e.pose = pose;
    e.timestamp_s = sensed->keyframeTimes_s[i];
    list.keyframes.push_back(std::move(e));
  }
  perception::CameraConfig camera;
  camera.intrinsics = rig.camera.intrinsics;
  camera.maxRange_m = rig.camera.maxRange_m;
  camera.mounting = rig.cameraMount;
  const std::string by = "Written by latnav " + std::string(kVersion) + " sim drive --camera-out.";
  const std::pair<std::string, std::string> files[] = {
      {"camera.yaml", perception::formatCameraConfig(camera, by + "\nThe simulator's label camera (pinhole, no distortion).")},
      {"classes.yaml", perception::formatTerrainClassTable(
                           sim::simTerrainClasses(),
                           by + "\nThe simulator's label ids: 0 grass, 1 paved, 2 gravel, 3 dirt, 4 building, 5 tree, "
                                "6 obstacle; 65535: no ground in view.")},
      {"keyframes.yaml", perception::formatKeyframeList(list, by)}};
  for (const auto& [file, text] : files)
    if (auto s = core::writeFileAtomic((fs::path(dir) / file).string(), text); !s) return s.error();
  return sensed->keyframes.size();
}

int runDrive(const SimCommands& c, bool jsonOut) {
  auto world = loadWorld(c.driveWorld);
  if (!world) return fail(world.error().message);
  auto behaviour = sim::parseDemoBehaviour(c.driveBehaviour);
  if (!behaviour) return fail("--behaviour: " + behaviour.error().message);
  auto from = parsePlace(*world, "--from", c.driveFrom);
  if (!from) return fail(from.error().message);
  auto to = parsePlace(*world, "--to", c.driveTo);
  if (!to) return fail(to.error().message);
  auto params = demonstratorParams(c.driveParams, c.driveRoot);
  if (!params) return fail(params.error().message);
  if (!c.drivePng.empty() && !(c.drivePngScale > 0.0 && std::isfinite(c.drivePngScale)))
    return fail("--png-scale: expected pixels per metre > 0, got " + std::to_string(c.drivePngScale));
  auto result = sim::demonstrate(*world, *behaviour, *from, *to, *params, c.driveSeed);
  if (!result) {
    return fail(result.error().message, demonstratorExitCode(result.error()));
  }
  if (auto s = sim::writeTrajectoryCsv(result->trajectory, c.driveOut); !s) return fail("--out: " + s.error().message);
  std::size_t scans = 0, keyframes = 0;
  std::vector<core::Pose2> poses;  // where the sensors sense: the drivable samples of the drive
  std::vector<double> times;
  {
    const auto& t = result->trajectory;
    for (std::size_t i = 0; i < t.poses.size(); ++i) {
      const auto terrain = world->terrainAt({t.poses[i].x, t.poses[i].y});
      if (!terrain || !sim::isDrivable(*terrain)) continue;  // a sensor never sits inside a wall
      poses.push_back(t.poses[i]);
      times.push_back(i < t.times.size() ? t.times[i] : static_cast<double>(i));
    }
  }
  if (!c.cameraOut.empty()) {
    auto written = writeDriveCamera(*world, poses, times, c.driveSeed, c.cameraOut);
    if (!written) return fail("--camera-out: " + written.error().message);
    keyframes = *written;
  }
  if (!c.sensorsOut.empty()) {
    sim::SensorRig rig;
    rig.keyframeTravel_m = 1e9;  // only laser scans are written: one camera keyframe at most
    std::mt19937_64 rng(c.driveSeed ^ 0x5E50F5ull);
    sim::SensorLog log;
    if (!poses.empty()) {
      auto sensed = sim::senseAlong(*world, poses, times, rig, rng);
      if (!sensed) return fail("--sensors-out: " + sensed.error().message);
      log = std::move(*sensed);
    }
    if (auto s = io::writeScanCsv(log.scans, c.sensorsOut); !s) return fail("--sensors-out: " + s.error().message);
    scans = log.scans.scans.size();
  }
  if (!c.drivePng.empty()) {
    const auto full = sim::renderWorld(*world, c.drivePngScale);
    std::vector<core::Point2> extent = pointsOf(result->trajectory.poses);
    extent.push_back(*from);
    extent.push_back(*to);
    auto img = sim::enlargedTo(
        sim::cropImage(full, experiments::areaAround(*world, extent, 10.0, world->geometry().resolution_m)),
        kMinPictureSide);
    sim::drawPolyline(img, result->trajectory.poses, 40, 40, 230, 2);
    std::vector<sim::LegendEntry> legend{{"drive (" + std::string(sim::toString(*behaviour)) + ")", 40, 40, 230}};
    for (auto& e : sim::worldLegend(*world)) legend.push_back(std::move(e));
    sim::annotateMap(img, "", legend);
    if (auto s = sim::writeWorldImage(img, c.drivePng); !s) return fail("--png: " + s.error().message);
  }
  const auto& r = *result;
  if (jsonOut) {
    json j{{"latnav_version", kVersion}, {"behaviour", sim::toString(*behaviour)},
           {"from", {from->x, from->y}}, {"to", {to->x, to->y}}, {"seed", c.driveSeed},
           {"reached_goal", r.reachedGoal}, {"status", r.status}, {"length_m", r.length_m},
           {"duration_s", r.duration_s}, {"samples", r.trajectory.poses.size()}, {"zone_samples", r.zoneSamples},
           {"collision_samples", r.collisionSamples}, {"out", c.driveOut}};
    if (!c.drivePng.empty()) j["png"] = c.drivePng;
    if (!c.sensorsOut.empty()) j["sensors_out"] = c.sensorsOut, j["scans"] = scans;
    if (!c.cameraOut.empty()) j["camera_out"] = c.cameraOut, j["keyframes"] = keyframes;
    printJson(j);
  } else {
    std::cout << "drive: " << sim::toString(*behaviour) << " from (" << from->x << ", " << from->y << ") to (" << to->x
              << ", " << to->y << "): " << r.status << "\n"
              << "length: " << r.length_m << " m\nduration: " << r.duration_s << " s\nsamples: "
              << r.trajectory.poses.size() << "\nzone samples: " << r.zoneSamples
              << "\ncollision samples: " << r.collisionSamples << "\nwrote " << c.driveOut;
    if (!c.sensorsOut.empty()) std::cout << ", " << c.sensorsOut << " (" << scans << " scans)";
    if (!c.cameraOut.empty()) std::cout << ", " << c.cameraOut << "/ (" << keyframes << " camera keyframes)";
    if (!c.drivePng.empty()) std::cout << ", " << c.drivePng;
    std::cout << "\n";
  }
  return r.reachedGoal ? kExitOk : kExitTimeout;
}

// ---------------------------------------------------------------------------------------------
// compare

//! A picture of a grid's values as a WorldImage (so trajectories draw on it in metres).
sim::WorldImage asWorldImage(const learn::Picture& p, const core::GridGeometry& g) {
  sim::WorldImage img;
  img.width = p.width;
  img.height = p.height;
  img.bgr = p.bgr;
  img.pixelsPerMeter = static_cast<double>(p.width) / g.widthMeters();
  img.origin = g.origin;
  return img;
}

//! The cost map in grey: white free, darker costlier, black lethal.
sim::WorldImage costMapImage(const core::CostGrid& grid, int scale) {
  const auto& g = grid.geometry();
  float top = 0.0f;
  for (float v : grid.values())
    if (std::isfinite(v)) top = std::max(top, v);
  learn::Picture p;
  p.width = g.width * scale;
  p.height = g.height * scale;
  p.bgr.assign(static_cast<std::size_t>(p.width) * static_cast<std::size_t>(p.height) * 3, 255);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const float v = grid(x, y);
      const auto grey = static_cast<std::uint8_t>(
          std::isfinite(v) ? 255.0f - 200.0f * (top > 0.0f ? std::clamp(v / top, 0.0f, 1.0f) : 0.0f) : 0.0f);
      for (int dy = 0; dy < scale; ++dy)
        for (int dx = 0; dx < scale; ++dx) {
          const std::size_t i = (static_cast<std::size_t>((g.height - 1 - y) * scale + dy) * static_cast<std::size_t>(p.width) +
                                 static_cast<std::size_t>(x * scale + dx)) * 3;
          p.bgr[i] = p.bgr[i + 1] = p.bgr[i + 2] = grey;
        }
    }
  return asWorldImage(p, g);
}

//! costMapImage's ramp: white at no cost to dark grey at the largest finite cost (black: lethal).
perception::ColourBar costMapColourBar(const core::CostGrid& grid) {
  float top = 0.0f;
  for (float v : grid.values())
    if (std::isfinite(v)) top = std::max(top, v);
  std::vector<perception::Bgr> ramp;
  for (int i = 0; i <= 200; ++i) {
    const auto grey = static_cast<std::uint8_t>(255 - i);
    ramp.push_back({grey, grey, grey});
  }
  return {ramp, "0", perception::formatLabelValue(top), "cost per cell (black: lethal)"};
}

//! Pixels per cell that draw a grid's picture as tall as the panel beside it (1 to 64).
int panelScale(const sim::WorldImage& left, const core::GridGeometry& g) {
  return std::clamp(static_cast<int>(std::lround(static_cast<double>(left.height) / std::max(1, g.height))), 1, 64);
}

//! Left and right side by side, the right scaled (nearest) to the left's height, 8 px apart.
sim::WorldImage sideBySide(const sim::WorldImage& left, const sim::WorldImage& right) {
  const int h = std::max(1, left.height);
  const int rw = right.height > 0 ? std::max(1, static_cast<int>(std::lround(static_cast<double>(right.width) * h / right.height))) : 0;
  const int gap = rw > 0 ? 8 : 0;
  sim::WorldImage out;
  out.width = left.width + gap + rw;
  out.height = h;
  out.pixelsPerMeter = left.pixelsPerMeter;
  out.origin = left.origin;
  out.bgr.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(h) * 3, 255);
  auto px = [&](int x, int y) { return (static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) + static_cast<std::size_t>(x)) * 3; };
  for (int y = 0; y < left.height; ++y)
    std::copy_n(&left.bgr[static_cast<std::size_t>(y) * static_cast<std::size_t>(left.width) * 3],
                static_cast<std::size_t>(left.width) * 3, &out.bgr[px(0, y)]);
  for (int y = 0; y < h && rw > 0; ++y) {
    const int sy = std::min(right.height - 1, y * right.height / h);
    for (int x = 0; x < rw; ++x) {
      const int sx = std::min(right.width - 1, x * right.width / rw);
      std::copy_n(&right.bgr[(static_cast<std::size_t>(sy) * static_cast<std::size_t>(right.width) + static_cast<std::size_t>(sx)) * 3], 3,
                  &out.bgr[px(left.width + gap + x, y)]);
    }
  }
  return out;
}

struct CompareRow {
  int trial = 1;
  std::size_t index = 0;  //!< the profile's position in --profiles
  std::string profile;
  lattice::PlannerStatus status = lattice::PlannerStatus::InvalidInput;
  std::string message;
  bool planned = false, reached = false;
  double length_m = std::nan(""), mhd_m = std::nan(""), planSeconds = 0.0;
  double cost = std::nan("");  //!< the plan's cost under its planner's objective
  std::size_t zoneSamples = 0, collisionSamples = 0;
  bool executed = false;
  std::string file;
};

//! The drawing colours (BGR) of the profiles in order: red, blue, green, magenta, yellow, cyan,
//! orange, grey, then again from red.
void profileColour(std::size_t k, std::uint8_t& b, std::uint8_t& g, std::uint8_t& r) {
  static const std::uint8_t colours[][3] = {{40, 40, 230},  {230, 120, 20}, {40, 180, 40},  {200, 40, 200},
                                            {0, 200, 230},  {230, 200, 0},  {0, 120, 255},  {140, 140, 140}};
  const auto& c = colours[k % 8];
  b = c[0], g = c[1], r = c[2];
}

//! The picture's legend: the ground truth and each profile (numbered as in --profiles) in its colour.
std::vector<sim::LegendEntry> compareLegend(const std::vector<navstack::Profile>& profiles) {
  std::vector<sim::LegendEntry> legend{sim::groundTruthLegend()};
  for (std::size_t k = 0; k < profiles.size(); ++k) {
    sim::LegendEntry e{std::to_string(k + 1) + " " + profiles[k].name + " (" + profiles[k].plannerName + ")", 0, 0, 0};
    profileColour(k, e.b, e.g, e.r);
    legend.push_back(e);
  }
  return legend;
}

int reportCompare(const std::string& mode, const std::vector<std::string>& names, const std::vector<CompareRow>& rows,
                  const std::string& out, const std::string& png, bool jsonOut, double timeLimit_s) {
  int code = kExitOk;
  for (const auto& r : rows)
    if (!r.planned && code == kExitOk) {
      const int e = lattice::exitCode(r.status);
      code = (e == kExitInvalid || e == kExitTimeout || e == kExitStartInCollision || e == kExitGoalInCollision) ? e : kExitNoPath;
    }
  json j{{"latnav_version", kVersion}, {"mode", mode}, {"profiles", names}, {"runs", json::array()}};
  if (timeLimit_s > 0.0) j["time_limit_s"] = timeLimit_s;  // one budget for every profile
  for (const auto& r : rows) {
    json run{{"trial", r.trial}, {"profile", r.profile}, {"status", lattice::toString(r.status)}, {"message", r.message},
             {"planned", r.planned}, {"cost", number(r.cost)}, {"length_m", number(r.length_m)}, {"mhd_m", number(r.mhd_m)},
             {"plan_seconds", r.planSeconds}};
    if (r.executed)
      run["reached_goal"] = r.reached, run["zone_samples"] = r.zoneSamples, run["collision_samples"] = r.collisionSamples;
    if (!r.file.empty()) run["file"] = r.file;
    j["runs"].push_back(run);
  }
  j["summary"] = json::array();
  for (std::size_t k = 0; k < names.size(); ++k) {
    double sum = 0.0;
    int count = 0, failures = 0;
    for (const auto& r : rows)
      if (r.index == k) {
        if (r.planned && std::isfinite(r.mhd_m) && (!r.executed || r.reached)) sum += r.mhd_m, ++count;
        else ++failures;
      }
    j["summary"].push_back({{"profile", names[k]}, {"mean_mhd_m", count ? json(sum / count) : json(nullptr)},
                            {"runs", count + failures}, {"failures", failures}});
  }
  if (!png.empty()) j["png"] = png;
  if (!out.empty()) {
    if (auto s = core::writeFileAtomic((fs::path(out) / "results.json").string(), j.dump(2) + "\n"); !s)
      return fail("--out: " + s.error().message);
  }
  if (jsonOut) {
    printJson(j);
    return code;
  }
  std::ostringstream t;
  t << std::fixed << std::setprecision(2);
  std::size_t nameWidth = 16;
  for (const auto& r : rows) nameWidth = std::max(nameWidth, r.profile.size() + 2);
  const int nw = static_cast<int>(nameWidth);
  t << std::left << std::setw(6) << "trial" << std::setw(nw) << "profile" << std::setw(22) << "status" << std::right
    << std::setw(12) << "cost" << std::setw(12) << "length [m]" << std::setw(10) << "MHD [m]" << std::setw(14)
    << "plan time [s]" << "\n";
  auto num = [](double v) { return core::formatFixed(v, 2, "-"); };
  for (const auto& r : rows) {
    std::string status = lattice::toString(r.status);
    if (r.executed && r.planned && !r.reached) status += ", not reached";
    if (r.executed && r.collisionSamples > 0) status += ", collided";
    t << std::left << std::setw(6) << r.trial << std::setw(nw) << r.profile << std::setw(22) << status << std::right
      << std::setw(12) << num(r.cost) << std::setw(12) << num(r.length_m) << std::setw(10) << num(r.mhd_m) << std::setw(14) << r.planSeconds << "\n";
  }
  for (const auto& s : j["summary"]) {
    t << s["profile"].get<std::string>() << ": mean MHD " << (s["mean_mhd_m"].is_null() ? std::string("-") : num(s["mean_mhd_m"].get<double>()))
      << " m over " << s["runs"].get<int>() - s["failures"].get<int>() << " of " << s["runs"].get<int>() << " runs\n";
  }
  std::cout << t.str();
  if (!out.empty()) std::cout << "wrote " << out << "/ (CSVs, results.json)\n";
  if (!png.empty()) std::cout << "wrote " << png << "\n";
  return code;
}

std::string fileTag(std::size_t k, const std::string& name) { return std::to_string(k + 1) + "-" + name; }

core::Trajectory asTrajectory(const std::vector<core::Pose2>& poses) {
  core::Trajectory t;
  t.poses = poses;
  t.hasTheta = true;
  return t;
}

int runCompareWorld(const SimCommands& c, const std::vector<navstack::Profile>& profiles, const learn::Behaviour& learned,
                    bool jsonOut) {
  if (!c.cmpMap.empty() || !c.cmpStart.empty() || !c.cmpGoal.empty() || !c.cmpSite.empty())
    return fail("compare: --world executes plans between --from and --to; --map, --start, --goal and --site are for map mode");
  if (c.cmpFrom.empty() || c.cmpTo.empty()) return fail("compare: --world needs --from and --to (waypoint names or x,y)");
  if (c.cmpTrials < 1) return fail("--trials: expected >= 1, got " + std::to_string(c.cmpTrials));
  auto world = loadWorld(c.cmpWorld);
  if (!world) return fail(world.error().message);
  auto from = parsePlace(*world, "--from", c.cmpFrom);
  if (!from) return fail(from.error().message);
  auto to = parsePlace(*world, "--to", c.cmpTo);
  if (!to) return fail(to.error().message);
  if (!c.cmpPng.empty() && !(c.cmpPngScale > 0.0 && std::isfinite(c.cmpPngScale)))
    return fail("--png-scale: expected pixels per metre > 0, got " + std::to_string(c.cmpPngScale));
  const std::string root = findRoot(c.cmpRoot);
  auto setup = experiments::loadExperimentSetup(root);
  if (!setup) return fail("--root: " + setup.error().message);
  if (!c.cmpParams.empty()) {
    auto p = demonstratorParams(c.cmpParams, root);
    if (!p) return fail(p.error().message);
    setup->demonstrator = *p;
  }
  std::optional<core::Trajectory> gt;
  sim::DemoBehaviour demo = sim::DemoBehaviour::EdgeOfRoad;
  if (!c.cmpGt.empty()) {
    auto t = core::readTrajectoryCsv(c.cmpGt);
    if (!t) return fail("--gt: " + t.error().message);
    if (t->poses.empty()) return fail("--gt: " + c.cmpGt + " has no poses");
    gt = std::move(*t);
  } else {
    const std::string name = c.cmpDemoBehaviour.empty() ? learned.name : c.cmpDemoBehaviour;
    auto b = sim::parseDemoBehaviour(name);
    if (!b)
      return fail(c.cmpDemoBehaviour.empty()
                      ? "--demonstrator-behaviour: the behaviour's name '" + name +
                            "' is no demonstrator behaviour (expected edge_of_road, covert or zod): give "
                            "--demonstrator-behaviour or --gt"
                      : "--demonstrator-behaviour: " + b.error().message);
    demo = *b;
  }
  auto cmp = experiments::compareProfiles(*world, *from, *to, profiles, learned, demo, gt, *setup, c.cmpTrials, c.cmpSeed);
  if (!cmp) {
    return fail("compare: " + cmp.error().message, demonstratorExitCode(cmp.error()));
  }
  std::vector<std::string> names;
  for (const auto& p : profiles) names.push_back(p.name);
  if (!c.cmpOut.empty()) {
    std::error_code ec;
    fs::create_directories(c.cmpOut, ec);
    if (ec) return fail("--out: cannot create '" + c.cmpOut + "': " + ec.message());
    for (std::size_t i = 0; i < cmp->groundTruths.size(); ++i)
      if (auto s = sim::writeTrajectoryCsv(cmp->groundTruths[i], (fs::path(c.cmpOut) / ("gt_trial" + std::to_string(i + 1) + ".csv")).string()); !s)
        return fail("--out: " + s.error().message);
  }
  std::vector<CompareRow> rows;
  for (const auto& run : cmp->runs) {
    CompareRow r;
    r.trial = run.trial;
    r.index = run.profile;
    r.profile = profiles[run.profile].name;
    r.status = run.plannerStatus;
    r.message = run.status;
    r.planned = !run.plan.empty();
    r.executed = true;
    r.reached = run.ok;
    if (r.planned) r.length_m = run.length_m, r.mhd_m = run.mhd_m, r.cost = run.cost;
    r.planSeconds = run.planSeconds;
    r.zoneSamples = run.zoneSamples;
    r.collisionSamples = run.collisionSamples;
    if (!c.cmpOut.empty() && r.planned) {
      const std::string base = fileTag(run.profile, r.profile) + "_trial" + std::to_string(run.trial);
      r.file = (fs::path(c.cmpOut) / (base + ".csv")).string();
      if (auto s = sim::writeTrajectoryCsv(run.trajectory, r.file); !s) return fail("--out: " + s.error().message);
      if (auto s = sim::writeTrajectoryCsv(asTrajectory(run.plan), (fs::path(c.cmpOut) / (base + "_plan.csv")).string()); !s)
        return fail("--out: " + s.error().message);
    }
    rows.push_back(std::move(r));
  }
  if (!c.cmpPng.empty()) {
    auto left = sim::cropImage(sim::renderWorld(*world, c.cmpPngScale), cmp->geometry);
    sim::WorldImage right;
    if (cmp->rewardCost.size() > 0)
      if (auto pic = learn::renderCostPicture(cmp->rewardCost, panelScale(left, cmp->rewardCost.geometry())))
        right = asWorldImage(*pic, cmp->rewardCost.geometry());
    for (sim::WorldImage* img : {&left, &right}) {
      if (img->width == 0) continue;
      for (const auto& g : cmp->groundTruths) sim::drawGroundTruth(*img, g.poses, 2);
      for (const auto& run : cmp->runs) {
        std::uint8_t b, g, r;
        profileColour(run.profile, b, g, r);
        sim::drawPolyline(*img, run.trajectory.poses, b, g, r, 2);
      }
    }
    auto legend = compareLegend(profiles);
    for (auto& e : sim::worldLegend(*world)) legend.push_back(std::move(e));
    sim::annotateMap(left, "the world", legend);
    if (right.width > 0) {
      sim::annotateMap(right, "learned cost", {});
      perception::drawColourBar(right.view(), learn::costColourBar(cmp->rewardCost));
    }
    if (auto s = sim::writeWorldImage(sideBySide(left, right), c.cmpPng); !s) return fail("--png: " + s.error().message);
  }
  return reportCompare("world", names, rows, c.cmpOut, c.cmpPng, jsonOut, c.cmpTimeLimit);
}

int runCompareMap(const SimCommands& c, const std::vector<navstack::Profile>& profiles, const learn::Behaviour& learned,
                  bool jsonOut) {
  if (!c.cmpFrom.empty() || !c.cmpTo.empty())
    return fail("compare: --from and --to are for world mode (--world); with --map give --start and --goal");
  if (c.cmpStart.empty() || c.cmpGoal.empty()) return fail("compare: --map needs --start x,y,theta and --goal x,y,theta");
  auto start = parsePoseOption("--start", c.cmpStart);
  if (!start) return fail(start.error().message);
  auto goal = parsePoseOption("--goal", c.cmpGoal);
  if (!goal) return fail(goal.error().message);
  auto gt = core::readTrajectoryCsv(c.cmpGt);
  if (!gt) return fail("--gt: " + gt.error().message);
  if (gt->poses.empty()) return fail("--gt: " + c.cmpGt + " has no poses");
  const auto behaviourPtr = std::make_shared<const learn::Behaviour>(learned);
  std::shared_ptr<const perception::FeatureStack> features;
  if (!c.cmpSite.empty()) {
    auto site = learn::loadSiteFeatures(learned.featureSet, c.cmpSite, {.lethalMap = ""});
    if (!site) return fail("--site: " + site.error().message);
    features = site->stack;
  }
  std::vector<std::string> names;
  std::vector<CompareRow> rows;
  std::vector<std::vector<core::Pose2>> plans;
  std::optional<core::CostGrid> firstGrid, lastGrid;
  if (!c.cmpOut.empty()) {
    std::error_code ec;
    fs::create_directories(c.cmpOut, ec);
    if (ec) return fail("--out: cannot create '" + c.cmpOut + "': " + ec.message());
  }
  for (std::size_t k = 0; k < profiles.size(); ++k) {
    const auto& profile = profiles[k];
    names.push_back(profile.name);
    navstack::StackOptions so{c.cmpMap};
    so.behaviour = behaviourPtr;
    so.features = features;
    auto stack = navstack::buildStack(profile, so);
    if (!stack) return fail(stack.error().message);
    const auto t0 = std::chrono::steady_clock::now();
    const auto planned = stack->plan(*start, *goal);
    CompareRow r;
    r.index = k;
    r.profile = profile.name;
    r.planSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.status = planned.status;
    r.message = planned.message;
    r.planned = !planned.plan.empty();
    std::vector<core::Pose2> poses = planned.plan.densePoses.empty() ? planned.plan.poses : planned.plan.densePoses;
    if (r.planned) {
      r.length_m = core::polylineLength(poses);
      r.cost = planned.plan.cost;
      r.mhd_m = mhdResampled(poses, gt->poses);
      if (!c.cmpOut.empty()) {
        r.file = (fs::path(c.cmpOut) / (fileTag(k, profile.name) + "_plan.csv")).string();
        if (auto s = sim::writeTrajectoryCsv(asTrajectory(poses), r.file); !s) return fail("--out: " + s.error().message);
      }
    }
    if (k == 0) firstGrid = stack->environment().grid();
    lastGrid = stack->environment().grid();
    plans.push_back(std::move(poses));
    rows.push_back(std::move(r));
  }
  if (!c.cmpPng.empty()) {
    auto left = costMapImage(*firstGrid, std::max(1, static_cast<int>(std::lround(1600.0 / std::max(firstGrid->width(), firstGrid->height())))));
    core::Grid<float> reward;
    if (features)
      if (auto cc = learn::cellCosts(learned.weights, *features)) reward = std::move(*cc);
    sim::WorldImage right;
    const core::Grid<float>& shown = reward.size() > 0 ? reward : *lastGrid;
    if (auto pic = learn::renderCostPicture(shown, panelScale(left, shown.geometry()))) right = asWorldImage(*pic, shown.geometry());
    for (sim::WorldImage* img : {&left, &right}) {
      if (img->width == 0) continue;
      sim::drawGroundTruth(*img, gt->poses, 2);
      for (std::size_t k = 0; k < plans.size(); ++k) {
        std::uint8_t b, g, r;
        profileColour(k, b, g, r);
        sim::drawPolyline(*img, plans[k], b, g, r, 2);
      }
    }
    sim::annotateMap(left, "cost map of " + profiles.front().name, compareLegend(profiles));
    perception::drawColourBar(left.view(), costMapColourBar(*firstGrid));
    if (right.width > 0) {
      sim::annotateMap(right, reward.size() > 0 ? "learned cost" : "cost map of " + profiles.back().name, {});
      perception::drawColourBar(right.view(), learn::costColourBar(shown));
    }
    if (auto s = sim::writeWorldImage(sideBySide(left, right), c.cmpPng); !s) return fail("--png: " + s.error().message);
  }
  return reportCompare("map", names, rows, c.cmpOut, c.cmpPng, jsonOut, c.cmpTimeLimit);
}

int runCompare(const SimCommands& c, bool jsonOut) {
  if (c.cmpWorld.empty() == c.cmpMap.empty())
    return fail("compare: give --world W (execute in the simulator) or --map M.yaml (compare plans), exactly one");
  if (!c.cmpMap.empty() && c.cmpGt.empty())
    return fail("compare: --gt gt.csv is required with --map (the plans are scored against it)");
  if (c.profiles.size() < 2)
    return fail("--profiles: expected two or more profile YAMLs, got " + std::to_string(c.profiles.size()));
  if (!(c.cmpTimeLimit >= 0.0 && std::isfinite(c.cmpTimeLimit)))
    return fail("--time-limit: expected seconds >= 0 (0: each profile's own), got " + std::to_string(c.cmpTimeLimit));
  auto learned = learn::Behaviour::load(c.cmpBehaviour);
  if (!learned) return fail("--behaviour: " + learned.error().message);
  std::vector<navstack::Profile> profiles;
  for (const auto& file : c.profiles) {
    auto p = navstack::loadProfile(file);
    if (!p) return fail("--profiles: " + p.error().message);
    if (!c.cmpWorld.empty()) {  // the simulator's trials give positions: any goal heading
      p->planner.goalHeadingTolerance_rad = core::kPi;
      p->planner.goalTolerance_m = std::max(p->planner.goalTolerance_m, 0.5);
    }
    if (c.cmpTimeLimit > 0.0) {  // one budget for every planner
      p->planner.timeLimit_s = c.cmpTimeLimit;
      p->grid.timeLimit_s = c.cmpTimeLimit;
      p->ompl.timeLimit_s = c.cmpTimeLimit;
    }
    profiles.push_back(std::move(*p));
  }
  return c.cmpWorld.empty() ? runCompareMap(c, profiles, *learned, jsonOut)
                            : runCompareWorld(c, profiles, *learned, jsonOut);
}

}  // namespace

int runSimCommands(const SimCommands& c, bool jsonOut) {
  if (*c.world) return runWorld(c, jsonOut);
  if (*c.experimentRun) return runExperiment(c, jsonOut);
  if (*c.drive) return runDrive(c, jsonOut);
  if (*c.compare) return runCompare(c, jsonOut);
  if (*c.online) return runOnline(c, jsonOut);
  return -1;
}

}  // namespace latnav::app
