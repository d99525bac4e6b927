#include "SimCommands.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "latnav/core/Version.hpp"
#include "latnav/costlayers/FeatureStack.hpp"
#include "latnav/sim/Online.hpp"
#include "latnav/sim/PaperSuite.hpp"
#include "latnav/sim/World.hpp"
#include "latnav/sim/WorldGen.hpp"

namespace latnav::app {

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {
constexpr int kExitOk = 0;
constexpr int kExitInvalid = 2;

int fail(const std::string& message) {
  std::cerr << "latnav: error: " << message << "\n";
  return kExitInvalid;
}
}  // namespace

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
  std::vector<std::string> only;
  std::uint64_t experimentSeed = 1;
  double l2 = -1.0, trainTime = -1.0;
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
  c->world->add_option("--seed", c->seed, "generator seed: the same seed gives the same world")->capture_default_str();
  c->world->add_option("--size", c->size, "side of the square world [m]")->capture_default_str();
  c->world->add_option("--resolution", c->resolution, "ground-truth cell size [m]")->capture_default_str();
  c->world->add_option("--zones", c->zones, "zones of danger to place over roads")->capture_default_str();
  c->world->add_option("--import", c->importMap, "a user's site instead: a ROS map YAML (occupied -> obstacle, free -> grass)");
  c->world->add_option("--terrain", c->importTerrain, "with --import: an 8-bit image of terrain class ids (0 grass, 1 paved, 2 gravel, 3 dirt, 4 building, 5 tree, 6 obstacle), the map's size");
  c->world->add_option("--intel", c->importIntel, "with --import: waypoints {A: [x, y]} and zones [{x, y, radius}] YAML");
  c->world->add_option("--out", c->out, "world folder to write (world.yaml + layers/)")->required();
  c->world->add_option("--png", c->png, "aerial-style picture (default: OUT/world.png)");
  c->world->add_option("--png-scale", c->pngScale, "picture pixels per metre")->capture_default_str();
  c->experiment = app.add_subcommand("experiment", "the paper's experiments in the simulator");
  c->experiment->require_subcommand(1);
  c->experimentRun = c->experiment->add_subcommand("run", "run an experiment suite and write its report (tables, figures)");
  c->experimentRun->add_option("suite", c->suite, "suite: paper")->capture_default_str();
  c->experimentRun->add_flag("--quick", c->quick, "the reduced suite (smaller worlds, fewer sites and trials)");
  c->experimentRun->add_option("--out", c->reportOut, "report folder (report.md, results.json, PNGs, CSVs)")->capture_default_str();
  c->experimentRun->add_option("--seed", c->experimentSeed, "seed of worlds, demonstrations, noise")->capture_default_str();
  c->experimentRun->add_option("--only", c->only, "experiments to run: edge_of_road_a, edge_of_road_b, covert, zod");
  c->experimentRun->add_option("--l2", c->l2, "the learner's ridge penalty (default 0.1)");
  c->experimentRun->add_option("--train-time", c->trainTime, "training time limit per behaviour [s] (default 300; iterations bound it first: 40 quick, 150)");
  c->experimentRun->add_option("--root", c->root, "latnav's folder with profiles/, features/ and sim/ (default: found from the binary)");
  c->online = app.add_subcommand("online", "the paper's on-line human-in-the-loop scenario (section 6) from an operator event stream");
  c->online->add_option("--world", c->onlineWorld, "world folder (latnav sim world --kind village)")->required();
  c->online->add_option("--events", c->onlineEvents, "operator event stream (JSON lines, format latnav_events 1; - reads stdin)");
  c->online->add_option("--write-events", c->onlineWriteEvents, "instead: write the scripted operator's stream for the scenario (- for stdout)");
  c->online->add_option("--profile", c->onlineProfile, "IOC profile the tests plan with (default ROOT/profiles/ioc.yaml)");
  c->online->add_option("--features", c->onlineFeatures, "feature set (default ROOT/features/standard.yaml)");
  c->online->add_option("--out", c->onlineOut, "report folder: step_NN_*.png, online.md, online.json")->capture_default_str();
  c->online->add_option("--store", c->onlineStore, "demonstration store folder (default OUT/demos)");
  c->online->add_option("--seed", c->onlineSeed, "seed of the scenario's choice, initial weights and noise")->capture_default_str();
  c->online->add_option("--iterations", c->onlineIterations, "L-BFGS iterations per training run at most")->capture_default_str();
  c->online->add_option("--budget", c->onlineBudget, "time per training run at most [s]")->capture_default_str();
  c->online->add_flag("--async", c->onlineAsync, "do not wait for retraining before tests (tests use the weights deployed then)");
  c->online->add_option("--root", c->onlineRoot, "latnav's folder with profiles/, features/ and sim/ (default: found from the binary)");
  return c;
}

namespace {

//! The folder with profiles/, features/ and sim/demonstrator.yaml: --root, else the source tree
//! the binary was built in, else the installed share folder, else the working directory.
std::string findRoot(const std::string& given) {
  if (!given.empty()) return given;
  for (const fs::path& p : {fs::path(LATNAV_SOURCE_ROOT), fs::path(LATNAV_SHARE_ROOT), fs::current_path()})
    if (fs::exists(p / "sim" / "demonstrator.yaml") && fs::exists(p / "profiles" / "ioc.yaml")) return p.string();
  return ".";
}

int runExperiment(const SimCommands& c, bool jsonOut) {
  if (c.suite != "paper") return fail("experiment run: unknown suite '" + c.suite + "' (expected paper)");
  sim::SuiteOptions o;
  o.root = findRoot(c.root);
  o.out = c.reportOut;
  o.quick = c.quick;
  o.seed = c.experimentSeed;
  o.only = c.only;
  if (c.l2 >= 0.0) o.l2 = c.l2;
  if (c.trainTime > 0.0) o.trainTimeLimit_s = c.trainTime;
  o.progress = [](const std::string& s) { std::cerr << "experiment: " << s << "\n"; };
  auto report = sim::runPaperSuite(o);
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
  auto setup = sim::loadExperimentSetup(root);
  if (!setup) return fail(setup.error().message);
  sim::ScenarioOptions so;
  so.seed = c.onlineSeed;
  if (!c.onlineWriteEvents.empty()) {
    if (!c.onlineEvents.empty()) return fail("online: give --events or --write-events, not both");
    auto events = sim::scriptScenario(*world, *setup, so);
    if (!events) return fail(events.error().message);
    if (auto ok = sim::writeEventStream(*events, c.onlineWriteEvents); !ok) return fail(ok.error().message);
    if (c.onlineWriteEvents != "-")
      std::cerr << "wrote " << c.onlineWriteEvents << " (" << events->events.size() << " events)\n";
    return kExitOk;
  }
  if (c.onlineEvents.empty()) return fail("online: --events E.jsonl (or --write-events E.jsonl) is required");
  auto events = sim::readEventStream(c.onlineEvents);
  if (!events) return fail(events.error().message);
  sim::OnlineConfig config;
  auto set = costlayers::FeatureSet::load(c.onlineFeatures.empty() ? (fs::path(root) / "features" / "standard.yaml").string()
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
  auto result = sim::runOnlineSession(*world, *events, *setup, config);
  if (!result) return fail(result.error().message);
  if (auto ok = sim::writeOnlineReport(*world, *result, c.onlineOut); !ok) return fail(ok.error().message);
  const std::string md = (fs::path(c.onlineOut) / "online.md").string();
  if (jsonOut) {
    std::cout << json{{"report", md}, {"json", (fs::path(c.onlineOut) / "online.json").string()}, {"store", config.store},
                      {"demonstrations", result->demos.size()}, {"steps", result->steps.size()}}.dump() << "\n";
  } else {
    std::cout << sim::onlineMarkdown(*result) << "wrote " << md << " (and online.json, figures); demonstrations in "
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
  if (auto ok = sim::writeWorldImage(sim::renderWorld(*world, c.pngScale), png); !ok) return fail(ok.error().message);
  const auto& g = world->geometry();
  if (jsonOut) {
    json j{{"latnav_version", kVersion}, {"kind", sim::toString(world->kind)}, {"seed", world->seed},
           {"width", g.width}, {"height", g.height}, {"resolution", g.resolution_m}, {"out", c.out}, {"png", png}};
    for (const auto& w : world->waypoints) j["waypoints"][w.name] = {w.position.x, w.position.y};
    j["zones"] = json::array();
    for (const auto& z : world->zones) j["zones"].push_back({{"x", z.centre.x}, {"y", z.centre.y}, {"radius", z.radius_m}});
    std::cout << j.dump(2) << "\n";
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

}  // namespace

int runSimCommands(const SimCommands& c, bool jsonOut) {
  if (*c.world) return runWorld(c, jsonOut);
  if (*c.experimentRun) return runExperiment(c, jsonOut);
  if (*c.online) return runOnline(c, jsonOut);
  return -1;
}

}  // namespace latnav::app
