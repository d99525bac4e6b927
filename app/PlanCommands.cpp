// latnav plan: the lattice planner (SBPL environments, ROS maps, navigation profiles) and the
// baselines on a map, with plan CSVs, pictures and the exit codes of docs/cli.md.
#include "PlanCommands.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <string_view>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "latnav/baselines/OmplPlanner.hpp"
#include "latnav/core/Progress.hpp"
#include "latnav/core/Log.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/perception/CameraConfig.hpp"
#include "latnav/perception/FeatureSources.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/perception/Intel.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/perception/LiveFeatures.hpp"
#include "latnav/perception/MapBuild.hpp"
#include "latnav/io/PcdFile.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/lattice/PlanIO.hpp"
#include "latnav/lattice/SbplEnvironment.hpp"
#include "Bench.hpp"
#include "Demo.hpp"
#include "PlanImage.hpp"
#include "latnav/navstack/PlannerRegistry.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/primitives/CollisionChecker.hpp"
#include "latnav/primitives/Feasibility.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"
#include "latnav/primitives/Vehicle.hpp"
#include "VehicleImage.hpp"
#include "latnav/core/Gps.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/SiteFeatures.hpp"
#ifdef LATNAV_WITH_ROSBAG
#include "latnav/io/RosBag.hpp"
#endif
#include "BagCommands.hpp"
#include "CliSupport.hpp"
#include "CostmapCommands.hpp"
#include "LearnCommands.hpp"
#include "SimCommands.hpp"
#include "SweepCommands.hpp"


namespace latnav::app {
namespace {

//! One plan, with the seconds it takes against its time limit as a bar on a terminal (a plan
//! reports nothing itself while it runs; the bar stays off for plans under 2 s and off a terminal).
template <typename Plan>
lattice::PlanResult timedPlan(Plan plan, double timeLimit_s) {
  return core::runTimed(std::move(plan), std::cerr, "plan (s)", core::Progress::stderrIsTerminal(), timeLimit_s);
}

using json = nlohmann::json;

// "x1,y1;x2,y2;..." polygon or "length,width" box centred on the origin.
core::Expected<core::Polygon> parseFootprint(const std::string& polygon, const std::string& box) {
  if (!box.empty()) {
    auto p = parsePose("--footprint-box", box);
    if (!p) return p.error();
    if (!(p->x > 0 && p->y > 0)) return core::makeError("--footprint-box: expected length,width > 0, got '" + box + "'");
    return core::Polygon::rectangle(-p->x / 2, p->x / 2, -p->y / 2, p->y / 2);
  }
  if (polygon.empty()) return core::Polygon{};
  std::vector<core::Point2> pts;
  std::stringstream ss(polygon);
  std::string vertex;
  while (std::getline(ss, vertex, ';')) {
    auto p = parsePose("--footprint", vertex);
    if (!p)
      return core::makeError("--footprint: expected 'x1,y1;x2,y2;...' with at least 3 finite vertices, got '" + polygon +
                             "' (vertex '" + vertex + "')");
    pts.push_back({p->x, p->y});
  }
  if (pts.size() < 3) return core::makeError("--footprint: expected at least 3 vertices, got " + std::to_string(pts.size()));
  return core::Polygon(std::move(pts));
}

json resultJson(const lattice::PlanResult& r) {
  json its = json::array();
  for (const auto& it : r.stats.iterations)
    its.push_back({{"epsilon", it.epsilon}, {"cost", it.cost}, {"expansions", it.expansions}, {"seconds", it.seconds}});
  // The path: a pose per lattice state (or per baseline pose), and its length along the dense poses.
  json poses = json::array();
  for (const auto& p : r.plan.poses) poses.push_back({p.x, p.y, p.theta});
  const auto& dense = r.plan.densePoses.empty() ? r.plan.poses : r.plan.densePoses;
  double length = 0.0;
  for (std::size_t i = 1; i < dense.size(); ++i) length += std::hypot(dense[i].x - dense[i - 1].x, dense[i].y - dense[i - 1].y);
  return {{"latnav_version", kVersion},
          {"poses", poses},
          {"length_m", r.plan.empty() ? json(nullptr) : json(length)},
          {"format_version", kFormatVersion},
          {"status", lattice::toString(r.status)},
          {"message", r.message},
          {"cost", r.plan.empty() ? json(nullptr) : json(r.plan.cost)},
          {"states", r.plan.states.size()},
          {"expansions", r.stats.expansions},
          {"generated", r.stats.generated},
          {"seconds", r.stats.seconds},
          {"first_solution_seconds", r.stats.firstSolutionSeconds},
          {"epsilon", r.stats.epsilonReached},
          {"iterations", its}};
}

struct PlanOptions {
  std::string profile;
  std::string behaviour, site, gpsOrigin;
  std::string sbplEnv, mprim, map, primitives, start, goal, footprint, footprintBox, algorithm = "astar", out, png;
  std::vector<std::string> scans;  // laser logs, fused in order
  std::vector<std::string> clouds;  // PCD files, with --profile
  std::string planner = "lattice", space = "reeds_shepp";
  double turningRadius = 1.0;
  double epsilon = 1.0, finalEpsilon = 1.0, epsilonStep = 0.2, timeLimit = 0.0, goalTolerance = 0.0,
         goalHeadingTolerance = 0.0, unknownCost = 50.0, baseCost = 1.0, turnCost = 1.0;
  std::uint64_t maxExpansions = 0;
  bool unknownLethal = false, approximate = false, backward = false;
  std::set<std::string> given;  //!< the options given on the command line (e.g. "--epsilon")
};

//! `plan --profile`: options the profile sets in its own keys are refused, naming the key, rather
//! than silently ignored; the lattice search's options override the profile's planner section.
int checkProfileOptions(const PlanOptions& o, const navstack::Profile& profile, lattice::PlannerParams& pp) {
  static const std::pair<const char*, const char*> kProfileKeys[] = {
      {"--footprint", "vehicle.footprint"},
      {"--footprint-box", "vehicle.footprint_box"},
      {"--unknown-cost", "cost.unknown_cost and the unknown layer's cost"},
      {"--unknown-lethal", "cost.unknown_cost: .inf"},
      {"--base-cost", "cost.base_cost_per_m"},
      {"--turn-cost", "cost.turn_in_place_cost_per_rad"},
      {"--primitives", "primitives"},
      {"--mprim", "primitives"},
      {"--planner", "planner.algorithm"},
      {"--space", "planner.space"},
      {"--turning-radius", "planner.turning_radius"}};
  for (const auto& [option, key] : kProfileKeys)
    if (o.given.count(option))
      return fail(std::string(option) + ": the profile sets this (" + key + " in " + o.profile +
                  "); change it there, or plan without --profile");
  static const char* kSearchOptions[] = {"--algorithm",    "--epsilon",        "--final-epsilon",
                                         "--epsilon-step", "--max-expansions", "--goal-tolerance",
                                         "--goal-heading-tolerance", "--approximate", "--backward"};
  const bool lattice = profile.plannerKind == navstack::Profile::PlannerKind::Lattice;
  for (const char* option : kSearchOptions) {
    if (!o.given.count(option)) continue;
    if (!lattice)
      return fail(std::string(option) + ": applies to the lattice planner; " + o.profile + " plans with '" +
                  profile.plannerName + "' (its planner section sets that planner's options)");
  }
  if (o.given.count("--algorithm")) {
    auto a = lattice::parseAlgorithm(o.algorithm);
    if (!a) return fail("--algorithm: " + a.error().message);
    pp.algorithm = *a;
  }
  if (o.given.count("--epsilon")) pp.epsilon = o.epsilon;
  if (o.given.count("--final-epsilon")) pp.finalEpsilon = o.finalEpsilon;
  if (o.given.count("--epsilon-step")) pp.epsilonStep = o.epsilonStep;
  if (o.given.count("--max-expansions")) pp.maxExpansions = o.maxExpansions;
  if (o.given.count("--goal-tolerance")) pp.goalTolerance_m = o.goalTolerance;
  if (o.given.count("--goal-heading-tolerance")) pp.goalHeadingTolerance_rad = o.goalHeadingTolerance;
  if (o.given.count("--approximate")) pp.allowApproximate = o.approximate;
  if (o.given.count("--backward")) pp.backward = o.backward;
  if (pp.epsilon < 1.0 || pp.finalEpsilon < 1.0 || !(pp.epsilonStep > 0))
    return fail("--epsilon, --final-epsilon: expected >= 1, --epsilon-step > 0");
  return -1;
}

int reportPlan(const lattice::PlanResult& r, const PlanOptions& o, bool jsonOut, const core::CostGrid& grid,
               const core::Polygon& footprint) {
  if (jsonOut) {
    printJson(resultJson(r));
  } else {
    // The message only where it says more than the status ("solved (solved)" said nothing twice).
    const std::string status = lattice::toString(r.status);
    std::cout << "status: " << status << (r.message.empty() || r.message == status ? "" : " (" + r.message + ")") << "\n";
    if (!r.plan.empty())
      std::cout << "cost: " << r.plan.cost << "\n" << (r.plan.states.empty() ? "poses: " : "states: ")
                << (r.plan.states.empty() ? r.plan.poses.size() : r.plan.states.size()) << "\n";
    std::cout << "expansions: " << r.stats.expansions << "\ntime: " << r.stats.seconds << " s\n";
    if (r.stats.epsilonReached > 0) std::cout << "epsilon: " << r.stats.epsilonReached << "\n";
    for (const auto& it : r.stats.iterations)
      std::cout << "  iteration eps " << it.epsilon << ": cost " << it.cost << " after " << it.expansions
                << " expansions, " << it.seconds << " s\n";
  }
  if (!o.out.empty() && !r.plan.empty())
    if (auto s = lattice::writePlanCsv(r.plan, o.out); !s) return fail(s.error().message);
  if (!o.png.empty()) {
    PlanImageOptions img;
    img.footprint = footprint;
    for (const auto& e : r.expanded) img.expanded.push_back(grid.geometry().cellCenter(e.x, e.y));
    img.title = std::string("latnav plan: ") + lattice::toString(r.status);
    if (auto s = writePlanImage(o.png, grid, {&r.plan}, img); !s) return fail(s.error().message);
  }
  return lattice::exitCode(r.status);
}

// --planner grid|rrtstar|bitstar|prmstar: a baseline over the --map master grid.
int runBaselinePlan(const PlanOptions& o, bool jsonOut, const core::Polygon& footprint) {
  if (o.map.empty() || !o.profile.empty() || !o.sbplEnv.empty())
    return fail("--planner " + o.planner + " plans on --map M.yaml (not with --profile or --sbpl-env)");
  if (o.start.empty() || o.goal.empty()) return fail("--planner " + o.planner + " needs --start and --goal");
  auto map = io::readRosMap(o.map);
  if (!map) return fail(map.error().message);
  io::RosMap::CostParams cp;
  cp.unknownCost = o.unknownLethal ? std::numeric_limits<float>::infinity() : static_cast<float>(o.unknownCost);
  const auto costs = std::make_shared<const core::CostGrid>(map->toCostGrid(cp));
  auto s = parsePose("--start", o.start);
  if (!s) return fail(s.error().message);
  auto g = parsePose("--goal", o.goal);
  if (!g) return fail(g.error().message);
  const auto kind = navstack::builtinPlannerKind(o.planner);
  if (!kind || *kind == navstack::PlannerKind::Lattice)
    return fail("--planner: unknown planner '" + o.planner +
                "' (expected lattice, grid, dijkstra, rrtstar, bitstar or prmstar)");
  navstack::PlannerConfig config;
  config.grid.baseCostPerMeter = o.baseCost;
  config.grid.timeLimit_s = o.timeLimit;
  config.grid.maxExpansions = o.maxExpansions;
  if (*kind == navstack::PlannerKind::Ompl) {
    auto space = baselines::parseOmplSpace(o.space);
    if (!space) return fail("--space: " + space.error().message);
    config.ompl.space = *space;
    config.ompl.turningRadius_m = o.turningRadius;
    config.ompl.timeLimit_s = o.timeLimit > 0 ? o.timeLimit : 1.0;
    config.ompl.baseCostPerMeter = o.baseCost;
  }
  auto planner = navstack::PlannerRegistry::builtins().create(o.planner, {costs, nullptr, footprint}, config);
  if (!planner) return fail("--planner: " + planner.error().message);
  const lattice::PlanResult r =
      timedPlan([&] { return (*planner)->plan(*s, *g, core::StopCondition{}); }, o.timeLimit);
  const lattice::PlannerStatus status = r.status;
  const std::string& message = r.message;
  const double cost = r.plan.cost, length = r.plan.length_m;
  const std::vector<core::Pose2>& poses = *kind == navstack::PlannerKind::Grid ? r.plan.poses : r.plan.densePoses;
  const bool havePath = !poses.empty();
  if (jsonOut) {
    json j = {{"latnav_version", kVersion}, {"planner", o.planner}, {"status", lattice::toString(status)},
              {"message", message}, {"cost", havePath ? json(cost) : json(nullptr)},
              {"length_m", havePath ? json(length) : json(nullptr)}, {"poses", poses.size()}};
    printJson(j);
  } else {
    std::cout << "planner: " << o.planner << "\nstatus: " << lattice::toString(status) << "\n";
    if (!message.empty()) std::cout << "message: " << message << "\n";
    if (havePath) std::cout << "cost: " << cost << "\nlength_m: " << length << "\nposes: " << poses.size() << "\n";
  }
  if (!o.out.empty() && havePath) {
    std::ofstream f(o.out);
    if (!f) return fail("--out: cannot write '" + o.out + "'");
    f << "x,y,theta\n";
    f.precision(10);
    for (const auto& p : poses) f << p.x << "," << p.y << "," << p.theta << "\n";
    if (!f) return fail("--out: cannot write '" + o.out + "'");
  }
  return lattice::exitCode(status);
}

//! --gps-origin LAT,LON: --start and --goal are lat,lon[,theta] (degrees, radians), converted to
//! metres in that point's UTM zone relative to it (core/Gps.hpp), as the trajectories are.
core::Expected<std::string> gpsPoseToLocal(const std::string& option, const std::string& text, const core::UtmFrame& frame) {
  auto p = parsePose(option, text);
  if (!p) return p.error();
  auto local = core::latLonToLocal(core::LatLon{p->x, p->y}, frame);
  if (!local) return core::makeError(option + ": " + local.error().message);
  std::ostringstream out;
  out.precision(17);
  out << local->x << "," << local->y << "," << p->theta;
  return out.str();
}

int runPlanLocal(const PlanOptions& o, bool jsonOut);

int runPlan(const PlanOptions& given, bool jsonOut) {
  if (given.gpsOrigin.empty()) return runPlanLocal(given, jsonOut);
  auto origin = core::parseLatLon(given.gpsOrigin, "--gps-origin");
  if (!origin) return fail(origin.error().message);
  core::GpsOptions go;
  go.origin = core::GpsOptions::Origin::LatLon;
  go.originLatLon = *origin;
  auto frame = core::makeUtmFrame(*origin, go);
  if (!frame) return fail("--gps-origin: " + frame.error().message);
  PlanOptions o = given;
  for (auto [option, value] : {std::pair{"--start", &o.start}, std::pair{"--goal", &o.goal}}) {
    if (value->empty()) continue;
    auto local = gpsPoseToLocal(option, *value, *frame);
    if (!local) return fail(local.error().message);
    *value = *local;
  }
  return runPlanLocal(o, jsonOut);
}

int runPlanLocal(const PlanOptions& o, bool jsonOut) {
  auto footprint = parseFootprint(o.footprint, o.footprintBox);
  if (!footprint) return fail(footprint.error().message);
  if (o.planner != "lattice") return runBaselinePlan(o, jsonOut, *footprint);
  auto algorithm = lattice::parseAlgorithm(o.algorithm);
  if (!algorithm) return fail("--algorithm: " + algorithm.error().message);
  lattice::PlannerParams params;
  params.algorithm = *algorithm;
  params.epsilon = o.epsilon;
  params.finalEpsilon = o.finalEpsilon;
  params.epsilonStep = o.epsilonStep;
  params.timeLimit_s = o.timeLimit;
  params.maxExpansions = o.maxExpansions;
  params.goalTolerance_m = o.goalTolerance;
  params.goalHeadingTolerance_rad = o.goalHeadingTolerance;
  params.allowApproximate = o.approximate;
  params.backward = o.backward;
  params.recordExpansions = !o.png.empty();
  if (params.algorithm == lattice::PlannerParams::Algorithm::ARAStar && o.epsilon == 1.0) params.epsilon = 3.0;

  if (!o.scans.empty() && o.profile.empty())
    return fail("--scans feeds the log_odds layer of a profile: give --profile P.yaml");
  if (!o.clouds.empty() && o.profile.empty())
    return fail("--clouds feeds the log_odds layer of a profile: give --profile P.yaml");
  if (!o.profile.empty()) {
    if (!o.sbplEnv.empty()) return fail("--profile plans on maps: --sbpl-env is for SBPL's own problems");
    if (o.start.empty() || o.goal.empty()) return fail("--profile needs --start x,y,theta and --goal x,y,theta");
    auto profile = navstack::loadProfile(o.profile);
    if (!profile) return fail(profile.error().message);
    lattice::PlannerParams pp = profile->planner;
    if (const int rc = checkProfileOptions(o, *profile, pp); rc >= 0) return rc;
    auto s = parsePose("--start", o.start);
    if (!s) return fail(s.error().message);
    auto g = parsePose("--goal", o.goal);
    if (!g) return fail(g.error().message);
    navstack::StackOptions so{o.map, o.scans};
    so.cloudFiles = o.clouds;
    if (!o.site.empty() && o.behaviour.empty()) return fail("--site needs --behaviour (its feature set)");
    if (!o.behaviour.empty()) {
      auto b = learn::Behaviour::load(o.behaviour);
      if (!b) return fail("--behaviour: " + b.error().message);
      so.behaviour = std::make_shared<const learn::Behaviour>(*b);
      if (!o.site.empty()) {
        auto site = learn::loadSiteFeatures(b->featureSet, o.site, {.lethalMap = ""});
        if (!site) return fail("--site: " + site.error().message);
        so.features = site->stack;
      }
    }
    if (o.timeLimit > 0) {  // --time-limit overrides the profile's budget, whichever planner it names
      profile->planner.timeLimit_s = o.timeLimit;
      profile->grid.timeLimit_s = o.timeLimit;
      profile->ompl.timeLimit_s = o.timeLimit;
    }
    auto stack = navstack::buildStack(*profile, so);
    if (!stack) return fail(stack.error().message);
    core::logInfo("profile '" + profile->name + "': " + std::to_string(stack->costMap().layerCount()) + " layers, " +
                  std::to_string(stack->primitives()->size()) + " primitives");
    if (profile->plannerKind != navstack::Profile::PlannerKind::Lattice) {
      // A baseline profile (grid search or OMPL) over the same layers.
      if (!jsonOut) std::cout << "planner: " << profile->plannerName << "\n";
      return reportPlan(timedPlan([&] { return stack->plan(*s, *g); }, o.timeLimit), o, jsonOut,
                        stack->environment().grid(), profile->footprint);
    }
    pp.recordExpansions = !o.png.empty();
    if (o.timeLimit > 0) pp.timeLimit_s = o.timeLimit;
    return reportPlan(timedPlan([&] { return stack->plan(*s, *g, pp); }, pp.timeLimit_s), o, jsonOut,
                      stack->environment().grid(), profile->footprint);
  }
  std::shared_ptr<core::CostGrid> grid;
  primitives::MotionPrimitiveSetPtr prims;
  lattice::CostMode mode;
  core::Pose2 start, goal;
  if (!o.sbplEnv.empty()) {
    if (!o.map.empty()) return fail("give either --sbpl-env or --map, not both");
    if (o.mprim.empty()) return fail("--sbpl-env needs --mprim M.mprim");
    auto env = lattice::readSbplEnvironment(o.sbplEnv);
    if (!env) return fail(env.error().message);
    auto p = primitives::readPrimitiveFile(o.mprim);
    if (!p) return fail(p.error().message);
    grid = env->costs;
    prims = *p;
    mode = lattice::CostMode::sbplMode(env->params);
    start = env->start;
    goal = env->goal;
    if (!o.start.empty()) {
      auto s = parsePose("--start", o.start);
      if (!s) return fail(s.error().message);
      start = *s;
    }
    if (!o.goal.empty()) {
      auto g = parsePose("--goal", o.goal);
      if (!g) return fail(g.error().message);
      goal = *g;
    }
  } else if (!o.map.empty()) {
    if (o.primitives.empty() && o.mprim.empty()) return fail("--map needs --primitives P (.mprim or .json)");
    if (o.start.empty() || o.goal.empty()) return fail("--map needs --start x,y,theta and --goal x,y,theta");
    auto map = io::readRosMap(o.map);
    if (!map) return fail(map.error().message);
    io::RosMap::CostParams cp;
    cp.unknownCost = o.unknownLethal ? std::numeric_limits<float>::infinity() : static_cast<float>(o.unknownCost);
    if (!o.unknownLethal) {
      // A map whose walls are drawn grey (unknown) is planned through at a finite unknown cost.
      std::size_t occupied = 0, freeCells = 0, unknown = 0;
      map->countTrinary(occupied, freeCells, unknown);
      const double fraction = static_cast<double>(unknown) / static_cast<double>(std::max<std::size_t>(1, map->occupancy.size()));
      if (fraction > 0.5)
        core::logWarn(o.map + ": " + std::to_string(static_cast<int>(std::lround(100.0 * fraction))) +
                      " % of the cells are unknown and cost " + core::formatG(o.unknownCost) +
                      " each (--unknown-cost); plans may cross unmapped space: give --unknown-lethal to forbid it");
    }
    grid = std::make_shared<core::CostGrid>(map->toCostGrid(cp));
    auto p = primitives::readPrimitiveFile(o.primitives.empty() ? o.mprim : o.primitives);
    if (!p) return fail(p.error().message);
    prims = *p;
    mode = lattice::CostMode::integralMode({o.baseCost, o.turnCost});
    auto s = parsePose("--start", o.start);
    if (!s) return fail(s.error().message);
    auto g = parsePose("--goal", o.goal);
    if (!g) return fail(g.error().message);
    start = *s;
    goal = *g;
  } else {
    return fail("plan: give --sbpl-env E.cfg --mprim M.mprim, or --map M.yaml --primitives P --start --goal");
  }
  core::logInfo("map " + std::to_string(grid->width()) + " x " + std::to_string(grid->height()) + " cells at " +
                std::to_string(grid->resolution()) + " m; " + std::to_string(prims->size()) + " primitives, " +
                std::to_string(prims->headingCount()) + " headings; " +
                (mode.kind == lattice::CostMode::Kind::SbplCompatible ? "SBPL-compatible" : "integral") + " cost mode");
  auto env = lattice::LatticeEnvironment::create(grid, prims, *footprint, mode);
  if (!env) return fail(env.error().message);
  core::logDebug("lattice environment: " + std::to_string(env->actions().size()) + " actions, " +
                 std::to_string(env->offsets().size()) + " heuristic offsets");
  navstack::PlannerConfig config;
  config.lattice = params;
  auto planner = navstack::PlannerRegistry::builtins().create("lattice", {grid, &*env, *footprint}, config);
  if (!planner) return fail(planner.error().message);
  return reportPlan(timedPlan([&] { return (*planner)->plan(start, goal, core::StopCondition{}); }, params.timeLimit_s),
                    o, jsonOut, *grid, *footprint);
}

}  // namespace

struct PlanCommands {
  PlanOptions po;
  CLI::App* plan = nullptr;
};

std::shared_ptr<PlanCommands> addPlanCommands(CLI::App& app) {
  auto c = std::make_shared<PlanCommands>();
  auto& po = c->po;
  auto* plan = app.add_subcommand("plan", "plan with the x-y-theta lattice planner");
  plan->add_option("--profile", po.profile, "navigation profile YAML (layers, primitives, planner); with --map");
  plan->add_option("--sbpl-env", po.sbplEnv, "SBPL x-y-theta environment .cfg (SBPL-compatible cost mode)");
  plan->add_option("--mprim", po.mprim, "SBPL .mprim primitives (with --sbpl-env)");
  plan->add_option("--map", po.map, "ROS map_server YAML (integral cost mode)");
  plan->add_option("--gps-origin", po.gpsOrigin,
                   "LAT,LON: --start and --goal are lat,lon[,theta] (WGS84 degrees), in metres from this point (UTM)");
  plan->add_option("--behaviour", po.behaviour, "with --profile: the weights of its ioc_reward layers (latnav train --out)");
  plan->add_option("--site", po.site, "with --behaviour: the feature maps (layer stack) the weights apply to");
  plan->add_option("--scans", po.scans,
                   "--profile: laser logs (CARMEN .log[.gz] or scan CSV) fed into the profile's log_odds layer, in "
                   "the order given (--scans A B, or --scans A --scans B)");
  plan->add_option("--clouds", po.clouds,
                   "--profile: point clouds (PCD files) fed into the profile's log_odds layer after --scans");
  plan->add_option("--primitives", po.primitives, "primitives (.mprim or Nav2 .json) for --map");
  plan->add_option("--start", po.start, "start x,y,theta [m, rad] (default: the .cfg's)");
  plan->add_option("--goal", po.goal, "goal x,y,theta [m, rad] (default: the .cfg's)");
  plan->add_option("--footprint", po.footprint, "footprint polygon 'x1,y1;x2,y2;...' [m] (default: point)");
  plan->add_option("--footprint-box", po.footprintBox, "footprint box 'length,width' [m] centred on the origin");
  plan->add_option("--algorithm", po.algorithm, "astar, wastar or arastar")->capture_default_str();
  plan->add_option("--planner", po.planner,
                   "lattice, or a baseline on --map: grid (8-connected A*), dijkstra (the same without "
                   "heuristic), rrtstar, bitstar, prmstar (OMPL)")
      ->capture_default_str();
  plan->add_option("--space", po.space, "OMPL baselines: dubins or reeds_shepp")->capture_default_str();
  plan->add_option("--turning-radius", po.turningRadius, "OMPL baselines: turning radius [m]")->capture_default_str();
  plan->add_option("--epsilon", po.epsilon, "weighted A*: weight; ARA*: initial epsilon (default 3)");
  plan->add_option("--final-epsilon", po.finalEpsilon, "ARA*: final epsilon")->capture_default_str();
  plan->add_option("--epsilon-step", po.epsilonStep, "ARA*: decrease per iteration")->capture_default_str();
  plan->add_option("--time-limit", po.timeLimit, "seconds; 0: none (returns the best plan so far)");
  plan->add_option("--max-expansions", po.maxExpansions, "0: none")->check(app::kWholeNumber);
  plan->add_option("--goal-tolerance", po.goalTolerance, "goal radius [m] (default: the goal cell)");
  plan->add_option("--goal-heading-tolerance", po.goalHeadingTolerance, "[rad] (default: the goal bin)");
  plan->add_option("--unknown-cost", po.unknownCost, "--map: cost of unknown cells")->capture_default_str();
  plan->add_flag("--unknown-lethal", po.unknownLethal, "--map: unknown cells are lethal");
  plan->add_option("--base-cost", po.baseCost, "integral mode: cost per metre on free ground")->capture_default_str();
  plan->add_option("--turn-cost", po.turnCost, "integral mode: cost per radian turned in place")->capture_default_str();
  plan->add_flag("--approximate", po.approximate, "without a path, plan to the state closest to the goal");
  plan->add_flag("--backward", po.backward, "search from the goal to the start (exact goal only)");
  plan->add_option("--out", po.out, "write the plan as CSV");
  plan->add_option("--png", po.png, "write a picture: costs, expanded states, plan, footprints");
  c->plan = plan;
  return c;
}

int runPlanCommands(const PlanCommands& c, bool jsonOut) {
  if (!*c.plan) return -1;
  PlanOptions po = c.po;
  for (const CLI::Option* opt : c.plan->get_options())
    if (opt->count() > 0) po.given.insert(opt->get_name());
  return runPlan(po, jsonOut);
}

}  // namespace latnav::app
