// latnav: the command-line tool. Subcommands: plan, primitives (generate, check, convert),
// feasibility, bench, demo. Exit codes are documented in docs/cli.md.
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

using namespace latnav;
using json = nlohmann::json;

namespace {

using app::fail;
using app::kExitInfeasible;
using app::kExitInvalid;
using app::kExitOk;

//! A number for messages, six significant digits ("50", "0.25").
std::string shortNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}


// "x,y,theta" -> Pose2; error names the option and the text.
core::Expected<core::Pose2> parsePose(const std::string& option, const std::string& text) {
  const auto numbers = app::numberList(text);
  if (!numbers) return core::makeError(option + ": expected x,y[,theta] numbers, got '" + text + "'");
  const std::vector<double>& v = *numbers;
  if (v.size() < 2 || v.size() > 3) return core::makeError(option + ": expected x,y[,theta], got '" + text + "'");
  for (const double x : v)
    if (!std::isfinite(x)) return core::makeError(option + ": expected finite numbers, got '" + text + "'");
  return core::Pose2{v[0], v[1], v.size() == 3 ? v[2] : 0.0};
}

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
    std::cout << resultJson(r).dump(2) << "\n";
  } else {
    std::cout << "status: " << lattice::toString(r.status) << " (" << r.message << ")\n";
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
    navstack::PlanImageOptions img;
    img.footprint = footprint;
    for (const auto& e : r.expanded) img.expanded.push_back(grid.geometry().cellCenter(e.x, e.y));
    img.title = std::string("latnav plan: ") + lattice::toString(r.status);
    if (auto s = navstack::writePlanImage(o.png, grid, {&r.plan}, img); !s) return fail(s.error().message);
  }
  return lattice::exitCode(r.status);
}

// --planner grid|rrtstar|bitstar|prmstar: a baseline over the --map master grid.
int runBaselinePlan(const PlanOptions& o, bool jsonOut, const core::Polygon& footprint) {
  if (o.map.empty() || !o.profile.empty() || !o.sbplEnv.empty())
    return fail("--planner " + o.planner + " plans on --map M.yaml (not with --profile or --sbpl-env)");
  if (o.start.empty() || o.goal.empty()) return fail("--planner " + o.planner + " needs --start and --goal");
  auto map = costlayers::readRosMap(o.map);
  if (!map) return fail(map.error().message);
  costlayers::RosMap::CostParams cp;
  cp.unknownCost = o.unknownLethal ? std::numeric_limits<float>::infinity() : static_cast<float>(o.unknownCost);
  const auto costs = std::make_shared<const core::CostGrid>(map->toCostGrid(cp));
  auto s = parsePose("--start", o.start);
  if (!s) return fail(s.error().message);
  auto g = parsePose("--goal", o.goal);
  if (!g) return fail(g.error().message);
  if (o.planner != "grid" && !baselines::parseOmplAlgorithm(o.planner))
    return fail("--planner: unknown planner '" + o.planner + "' (expected lattice, grid, rrtstar, bitstar or prmstar)");
  navstack::PlannerConfig config;
  config.grid.baseCostPerMeter = o.baseCost;
  config.grid.timeLimit_s = o.timeLimit;
  config.grid.maxExpansions = o.maxExpansions;
  if (o.planner != "grid") {
    auto space = baselines::parseOmplSpace(o.space);
    if (!space) return fail("--space: " + space.error().message);
    config.ompl.space = *space;
    config.ompl.turningRadius_m = o.turningRadius;
    config.ompl.timeLimit_s = o.timeLimit > 0 ? o.timeLimit : 1.0;
    config.ompl.baseCostPerMeter = o.baseCost;
  }
  auto planner = navstack::PlannerRegistry::builtins().create(o.planner, {costs, nullptr, footprint}, config);
  if (!planner) return fail("--planner: " + planner.error().message);
  const lattice::PlanResult r = (*planner)->plan(*s, *g, core::StopCondition{});
  const lattice::PlannerStatus status = r.status;
  const std::string& message = r.message;
  const double cost = r.plan.cost, length = r.plan.length_m;
  const std::vector<core::Pose2>& poses = o.planner == "grid" ? r.plan.poses : r.plan.densePoses;
  const bool havePath = !poses.empty();
  if (jsonOut) {
    json j = {{"latnav_version", kVersion}, {"planner", o.planner}, {"status", lattice::toString(status)},
              {"message", message}, {"cost", havePath ? json(cost) : json(nullptr)},
              {"length_m", havePath ? json(length) : json(nullptr)}, {"poses", poses.size()}};
    std::cout << j.dump(2) << "\n";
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
      return reportPlan(stack->plan(*s, *g), o, jsonOut, stack->environment().grid(), profile->footprint);
    }
    pp.recordExpansions = !o.png.empty();
    if (o.timeLimit > 0) pp.timeLimit_s = o.timeLimit;
    return reportPlan(stack->plan(*s, *g, pp), o, jsonOut, stack->environment().grid(), profile->footprint);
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
    auto map = costlayers::readRosMap(o.map);
    if (!map) return fail(map.error().message);
    costlayers::RosMap::CostParams cp;
    cp.unknownCost = o.unknownLethal ? std::numeric_limits<float>::infinity() : static_cast<float>(o.unknownCost);
    if (!o.unknownLethal) {
      // A map whose walls are drawn grey (unknown) is planned through at a finite unknown cost.
      std::size_t occupied = 0, freeCells = 0, unknown = 0;
      map->countTrinary(occupied, freeCells, unknown);
      const double fraction = static_cast<double>(unknown) / static_cast<double>(std::max<std::size_t>(1, map->occupancy.size()));
      if (fraction > 0.5)
        core::logWarn(o.map + ": " + std::to_string(static_cast<int>(std::lround(100.0 * fraction))) +
                      " % of the cells are unknown and cost " + shortNumber(o.unknownCost) +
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
  return reportPlan((*planner)->plan(start, goal, core::StopCondition{}), o, jsonOut, *grid, *footprint);
}


struct GenerateOptions {
  std::string model = "diff", out, vehicle, limits;
  double resolution = 0.05, turningRadius = 1.0, maxLength = 0.0, reverseCost = 2.0, turnInPlaceCost = 1.0;
  int headings = 16;
  bool uniform = false;
};

void printSetSummary(const primitives::MotionPrimitiveSet& set, bool jsonOut) {
  std::size_t kinds[5] = {0, 0, 0, 0, 0};
  double maxLen = 0;
  for (const auto& p : set.all()) {
    ++kinds[static_cast<int>(p.kind)];
    maxLen = std::max(maxLen, p.length_m);
  }
  if (jsonOut) {
    std::cout << json{{"latnav_version", kVersion},
                      {"source", set.source},
                      {"resolution_m", set.resolution()},
                      {"headings", set.headingCount()},
                      {"uniform_headings", set.headings().isUniform()},
                      {"primitives", set.size()},
                      {"straight", kinds[0]},
                      {"turn", kinds[1]},
                      {"turn_in_place", kinds[2]},
                      {"reverse", kinds[3]},
                      {"sideways", kinds[4]},
                      {"max_length_m", maxLen},
                      {"min_turning_radius_m", set.minTurningRadius_m.value_or(0.0)}}
                     .dump(2)
              << "\n";
    return;
  }
  std::cout << set.source << ": " << set.size() << " primitives, " << set.headingCount() << " headings ("
            << (set.headings().isUniform() ? "uniform" : "non-uniform") << "), resolution " << set.resolution()
            << " m\n  straight " << kinds[0] << ", turn " << kinds[1] << ", turn in place " << kinds[2] << ", reverse "
            << kinds[3] << ", sideways " << kinds[4] << "; longest " << maxLen << " m\n";
}

// Loads a vehicle and prints its warnings (mesh not read, drive inferred) to standard error.
core::Expected<primitives::Vehicle> loadVehicleWarn(const std::string& urdf, const std::string& limits) {
  auto v = primitives::loadVehicle(urdf, limits);
  if (v)
    for (const auto& w : v->warnings) core::logWarn(urdf + ": " + w);
  return v;
}

json poseJson(const primitives::Pose3& p) {
  return {{"x", p.x}, {"y", p.y}, {"z", p.z}, {"roll", p.roll}, {"pitch", p.pitch}, {"yaw", p.yaw}};
}

// latnav vehicle show: footprint, dimensions, wheels, drive, limits and sensors of a URDF vehicle.
int runVehicleShow(const std::string& urdf, const std::string& limitsFile, const std::string& png, bool jsonOut) {
  auto v = loadVehicleWarn(urdf, limitsFile);
  if (!v) return fail(v.error().message);
  if (!png.empty())
    if (auto s = navstack::writeVehicleImage(png, *v); !s) return fail(s.error().message);
  double x0, x1, y0, y1;
  v->footprint.bounds(x0, x1, y0, y1);
  const auto& l = v->limits;
  if (jsonOut) {
    json fp = json::array(), wheels = json::array(), sensors = json::array();
    for (const auto& p : v->footprint.vertices()) fp.push_back({p.x, p.y});
    for (const auto& w : v->wheels)
      wheels.push_back({{"joint", w.joint}, {"x", w.position.x}, {"y", w.position.y}, {"radius_m", w.radius_m},
                        {"steered", w.steered}});
    for (const auto& s : v->sensors)
      sensors.push_back({{"name", s.name}, {"type", primitives::toString(s.type)}, {"frame", s.frame}, {"pose", poseJson(s.pose)}});
    std::cout << json{{"latnav_version", kVersion},
                      {"name", v->name},
                      {"urdf", v->urdfPath},
                      {"limits_file", v->limitsPath.empty() ? json(nullptr) : json(v->limitsPath)},
                      {"base_frame", v->baseFrame},
                      {"drive", primitives::toString(v->drive)},
                      {"footprint", fp},
                      {"length_m", v->length_m()},
                      {"width_m", v->width_m()},
                      {"footprint_area_m2", v->footprint.area()},
                      {"wheelbase_m", v->wheelbase_m},
                      {"track_m", v->track_m},
                      {"wheel_radius_m", v->wheelRadius_m},
                      {"wheels", wheels},
                      {"limits",
                       {{"min_turning_radius_m", l.minTurningRadius_m},
                        {"max_steering_angle_rad", l.maxSteeringAngle_rad},
                        {"max_speed_mps", l.maxSpeed_mps},
                        {"reverse_allowed", l.reverseAllowed},
                        {"turn_in_place_allowed", l.turnInPlaceAllowed}}},
                      {"sensors", sensors},
                      {"warnings", v->warnings}}
                     .dump(2)
              << "\n";
    return kExitOk;
  }
  std::cout << v->name << " (" << urdf << "; limits: " << (v->limitsPath.empty() ? "none, defaults" : v->limitsPath) << ")\n"
            << "  base frame " << v->baseFrame << ", drive " << primitives::toString(v->drive) << "\n"
            << "  footprint: " << v->footprint.size() << " vertices, " << v->length_m() << " x " << v->width_m()
            << " m (x " << x0 << " .. " << x1 << ", y " << y0 << " .. " << y1 << "), area " << v->footprint.area()
            << " m^2\n"
            << "  wheels: " << v->wheels.size() << ", wheelbase " << v->wheelbase_m << " m, track " << v->track_m
            << " m, wheel radius " << v->wheelRadius_m << " m\n"
            << "  limits: min turning radius " << l.minTurningRadius_m << " m";
  if (v->drive == primitives::DriveType::Ackermann) std::cout << " (steering +-" << l.maxSteeringAngle_rad << " rad)";
  std::cout << ", max speed " << l.maxSpeed_mps << " m/s, reverse " << (l.reverseAllowed ? "yes" : "no")
            << ", turn in place " << (l.turnInPlaceAllowed ? "yes" : "no") << "\n";
  if (v->sensors.empty()) std::cout << "  sensors: none\n";
  for (const auto& s : v->sensors)
    std::cout << "  sensor " << s.name << " (" << primitives::toString(s.type) << ", frame " << s.frame << "): x " << s.pose.x
              << " y " << s.pose.y << " z " << s.pose.z << ", roll " << s.pose.roll << " pitch " << s.pose.pitch << " yaw "
              << s.pose.yaw << "\n";
  if (!png.empty()) std::cout << "  picture: " << png << "\n";
  return kExitOk;
}

// A laser log given as a file (--scans) or as a ROS 1 bag's LaserScan and Odometry topics (--bag).
struct ScanSource {
  std::vector<std::string> scans;  //!< laser logs, fused in the order given
  std::string bag, scanTopic = "/scan", odomTopic = "/odom", sensorOffset = "0,0,0";
  std::string cloudTopic;      //!< map build --bag: a PointCloud2 topic as well ("" none)
  double sensorHeight = 0.0;   //!< the cloud sensor's height [m]
  bool given() const { return !scans.empty() || !bag.empty(); }
  //! What messages and metadata call it.
  std::string label() const {
    std::string files;
    for (const std::string& f : scans) files += (files.empty() ? "" : " + ") + f;
    return !scans.empty() ? files : bag + " (" + scanTopic + ", " + odomTopic + ")";
  }
};

void addBagOptions(CLI::App* cmd, ScanSource& s) {
  cmd->add_option("--bag", s.bag,
                  "ROS 1 bag instead of --scans: its LaserScan topic, each scan at the odometry pose interpolated to "
                  "its time (as latnav bag scans)");
  cmd->add_option("--scan-topic", s.scanTopic, "with --bag: sensor_msgs/LaserScan topic")->capture_default_str();
  cmd->add_option("--odom-topic", s.odomTopic, "with --bag: nav_msgs/Odometry or sensor_msgs/NavSatFix topic")
      ->capture_default_str();
  cmd->add_option("--sensor-offset", s.sensorOffset, "with --bag: laser pose in the robot frame: x,y,theta [m, m, rad]")
      ->capture_default_str();
}

core::Expected<costlayers::ScanLogData> readScanSource(const ScanSource& s, const costlayers::CarmenReadOptions& options) {
  if (!s.scans.empty() && !s.bag.empty())
    return core::makeError("--scans and --bag: expected one laser source, got both");
  if (s.bag.empty()) return costlayers::readScanLogs(s.scans, options);
#ifdef LATNAV_WITH_ROSBAG
  auto offset = parsePose("--sensor-offset", s.sensorOffset);
  if (!offset) return offset.error();
  io::BagScanOptions bo;
  bo.scanTopic = s.scanTopic;
  bo.odomTopic = s.odomTopic;
  bo.sensorOffset = *offset;
  auto log = io::readBagScans(s.bag, bo);
  if (!log) return log.error();
  if (options.maxRange_m > 0)
    for (auto& scan : log->scans) scan.rangeMax_m = options.maxRange_m;
  return log;
#else
  return core::makeError("--bag: this latnav was built without ROS bag support (LATNAV_WITH_ROSBAG off)");
#endif
}

struct MapBuildOptions {
  ScanSource source;
  std::string out, png;
  std::vector<std::string> clouds;  // PCD files
  double resolution = 0.05, maxRange = 0.0, clearingRange = 10.0, padding = 1.0;
};

// latnav map build: a laser log and/or point clouds into a log-odds map, written as ROS YAML +
// PGM (and a PNG).
int runMapBuild(const MapBuildOptions& o, bool jsonOut) {
  if (!o.source.given() && o.clouds.empty())
    return fail("map build: expected a laser log (--scans LOG or --bag B.bag) and/or point clouds (--clouds A.pcd ...)");
  if (!(o.resolution > 0) || !std::isfinite(o.resolution))
    return fail("--resolution: expected a cell size in metres > 0, got " + std::to_string(o.resolution));
  if (!(o.maxRange >= 0) || !std::isfinite(o.maxRange))
    return fail("--max-range: expected a range in metres > 0 (0: the log's), got " + std::to_string(o.maxRange));
  if (!(o.clearingRange >= 0) || !std::isfinite(o.clearingRange))
    return fail("--clearing-range: expected a range in metres >= 0, got " + std::to_string(o.clearingRange));
  if (!(o.padding >= 0) || !std::isfinite(o.padding))
    return fail("--padding: expected a margin in metres >= 0, got " + std::to_string(o.padding));
  costlayers::CarmenReadOptions readOptions;
  readOptions.maxRange_m = o.maxRange;
  costlayers::ScanLogData noScans;
  const bool scanTopic = o.source.bag.empty() || !o.source.scanTopic.empty();
  auto log = !o.source.given() || !scanTopic ? core::Expected<costlayers::ScanLogData>(noScans)
                                             : readScanSource(o.source, readOptions);
  if (!log) return fail(log.error().message);
  std::vector<costlayers::PcdCloud> clouds;
  std::size_t cloudPoints = 0, skippedPoints = 0;
  if (!o.source.cloudTopic.empty()) {
    if (o.source.bag.empty()) return fail("--cloud-topic needs --bag B.bag");
#ifdef LATNAV_WITH_ROSBAG
    auto offset = parsePose("--sensor-offset", o.source.sensorOffset);
    if (!offset) return fail(offset.error().message);
    io::BagCloudOptions bo;
    bo.cloudTopic = o.source.cloudTopic;
    bo.odomTopic = o.source.odomTopic;
    bo.sensorOffset = *offset;
    bo.sensorHeight_m = o.source.sensorHeight;
    auto bagClouds = io::readBagClouds(o.source.bag, bo);
    if (!bagClouds) return fail(bagClouds.error().message);
    for (auto& c : *bagClouds) {
      cloudPoints += c.cloud.points.size();
      skippedPoints += c.skippedPoints;
      clouds.push_back(std::move(c));
    }
#else
    return fail("--cloud-topic: this latnav was built without ROS bag support (LATNAV_WITH_ROSBAG off)");
#endif
  }
  for (const std::string& file : o.clouds) {
    auto cloud = costlayers::readPcd(file);
    if (!cloud) return fail("--clouds: " + cloud.error().message);
    cloudPoints += cloud->cloud.points.size();
    skippedPoints += cloud->skippedPoints;
    clouds.push_back(std::move(*cloud));
  }
  const std::string source =
      o.source.given() && scanTopic
          ? log->source
          : (clouds.size() == 1 ? clouds[0].source
                                : std::to_string(clouds.size()) + " point clouds" +
                                      (o.source.cloudTopic.empty() ? "" : " (" + o.source.bag + ", " + o.source.cloudTopic + ")"));
  costlayers::MapBuildParams params;
  params.resolution_m = o.resolution;
  params.padding_m = o.padding;
  params.layer.clearingRange_m = o.clearingRange;
  if (o.maxRange > 0) params.layer.maxRange_m = o.maxRange;
  const auto t0 = std::chrono::steady_clock::now();
  auto layer = costlayers::buildMap(*log, clouds, params);
  if (!layer) return fail(layer.error().message);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (auto s = costlayers::writeMapYaml(**layer, o.out, params); !s) return fail(s.error().message);
  if (!o.png.empty())
    if (auto s = costlayers::writeMapPng(**layer, o.png, params); !s) return fail(s.error().message);
  const costlayers::MapStats st = costlayers::computeMapStats(**layer, params.freeLogOdds);
  const auto& g = (*layer)->geometry();
  const std::string pgm = std::filesystem::path(o.out).replace_extension(".pgm").string();
  if (jsonOut) {
    std::cout << json{{"latnav_version", kVersion},
                      {"source", source},
                      {"scans", log->scans.size()},
                      {"clouds", clouds.size()},
                      {"cloud_points", cloudPoints},
                      {"cloud_points_skipped", skippedPoints},
                      {"beams", (*layer)->counters().beams},
                      {"cell_visits", (*layer)->counters().cellVisits},
                      {"width", g.width},
                      {"height", g.height},
                      {"resolution_m", g.resolution_m},
                      {"origin", {g.origin.x, g.origin.y}},
                      {"occupied", st.occupied},
                      {"free", st.free},
                      {"unknown", st.unknown},
                      {"hit_cells", st.hitCells},
                      {"contradicted_hit_cells", st.contradictedHitCells},
                      {"largest_free_component", st.largestFreeComponent},
                      {"seconds", seconds},
                      {"yaml", o.out},
                      {"pgm", pgm},
                      {"png", o.png}}
                     .dump(2)
              << "\n";
    return kExitOk;
  }
  std::cout << source << ": " << log->scans.size() << " scans";
  if (!clouds.empty())
    std::cout << ", " << clouds.size() << " point clouds (" << cloudPoints << " points, " << skippedPoints
              << " NaN points skipped)";
  std::cout << ", " << (*layer)->counters().beams << " beams -> "
            << g.width << " x " << g.height << " cells at " << g.resolution_m << " m, origin (" << g.origin.x << ", "
            << g.origin.y << ")\n  occupied " << st.occupied << ", free " << st.free << ", unknown " << st.unknown
            << "; largest free region " << 100.0 * st.largestFreeComponentFraction() << " % of the free cells; "
            << 100.0 * st.contradictedFraction() << " % of the hit cells seen through\n  integrated in " << seconds
            << " s; wrote " << o.out << " + " << pgm << (o.png.empty() ? "" : ", " + o.png) << "\n";
  return kExitOk;
}

//! features build warns when at least this share of the labelled ground pixels lies beyond the
//! camera's range (TerrainMaps::beyondRangeShare): the range, not the images, bounds the view.
constexpr double kRangeCutWarnShare = 0.1;

//! The layer `features build` writes beside the features: the winning terrain class per cell.
constexpr const char* kTerrainLabelLayer = "terrain_label";

struct FeaturesBuildOptions {
  std::string set, stack, intel, out, png;
  std::vector<std::string> maps;   // "map.yaml[:name]"
  std::vector<std::string> masks;  // "mask.png[:name]"
  std::string grid;                // "width,height,resolution,origin_x,origin_y"
  // Obstacle from a laser log.
  ScanSource source;
  double resolution = 0.25, maxRange = 0.0, clearingRange = 10.0, padding = 1.0;
  double obstacleLogOdds = costlayers::LogOddsLayer::Params{}.occupiedLogOdds;
  // Terrain from label images: files (--camera, --keyframes) or a bag's topics (--bag --image-topic).
  std::string camera, classes, colours;
  std::vector<std::string> keyframes;  // keyframe lists, projected in order (one camera)
  std::string imageTopic, cameraInfoTopic = "/camera_info", cameraMount = "0,0,0,0,0,0";
  double cameraMaxRange = 0.0;  // [m] with --image-topic; 0: GroundProjection's default
  bool scanTopicGiven = false;  // --scan-topic on the command line (with --image-topic: read scans too)
  // Camera classes fused into `obstacle` (the navigator's rule, costlayers::LiveFeatures).
  std::vector<std::string> solidClasses = costlayers::LiveFeaturesOptions{}.solidClasses;
  bool noSolidFusion = false;
  bool missingEmpty = false;
  int threads = 0;
  int pngScale = 1;
};

// "path[:name]" (a colon followed by no '/' names the map); name defaults to the file's stem.
core::Expected<std::pair<std::string, std::string>> splitNamedPath(const std::string& option, const std::string& spec,
                                                                   const char* form) {
  std::string path = spec, name;
  if (const auto colon = spec.rfind(':'); colon != std::string::npos && spec.find('/', colon) == std::string::npos) {
    path = spec.substr(0, colon);
    name = spec.substr(colon + 1);
  }
  if (path.empty()) return core::makeError(option + ": expected " + form + ", got '" + spec + "'");
  if (name.empty()) name = std::filesystem::path(path).stem().string();
  return std::make_pair(path, name);
}

// "width,height,resolution,origin_x,origin_y" -> a grid geometry.
core::Expected<core::GridGeometry> parseGrid(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  const std::string expected = "--grid: expected width,height,resolution,origin_x,origin_y (cells, cells, m/cell, m, m)";
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      return core::makeError(expected + ", got '" + text + "'");
    }
  }
  if (v.size() != 5) return core::makeError(expected + ", got '" + text + "'");
  for (double x : v)
    if (!std::isfinite(x)) return core::makeError(expected + " (finite numbers), got '" + text + "'");
  if (v[0] < 1 || v[1] < 1 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] > 100000 || v[1] > 100000)
    return core::makeError(expected + ": width and height whole numbers of cells in [1, 100000], got '" + text + "'");
  if (!(v[2] > 0)) return core::makeError(expected + ": resolution > 0, got '" + text + "'");
  return core::GridGeometry{static_cast<int>(v[0]), static_cast<int>(v[1]), v[2], {v[3], v[4]}};
}

// "x,y,z,roll,pitch,yaw" [m, rad] -> the camera body's pose in the robot frame (camera.yaml's mounting).
core::Expected<costlayers::CameraPose> parseCameraMount(const std::string& text) {
  const std::string expected =
      "--camera-mount: expected x,y,z,roll,pitch,yaw (the camera body in the robot frame, m and rad, as camera.yaml's "
      "mounting)";
  const auto numbers = app::numberList(text);
  if (!numbers || numbers->size() != 6) return core::makeError(expected + ", got '" + text + "'");
  const std::vector<double>& v = *numbers;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || (i < 3 && std::abs(v[i]) > 1000.0))
      return core::makeError(expected + " (finite; x, y, z within 1000 m), got '" + text + "'");
  const char* angleNames[] = {"roll", "pitch", "yaw"};
  for (std::size_t i = 3; i < 6; ++i)
    if (std::abs(v[i]) > 2.0 * core::kPi + 1e-9)
      return core::makeError("--camera-mount: " + std::string(angleNames[i - 3]) +
                             ": expected an angle in radians within +-2 pi (6.283), got " + shortNumber(v[i]) +
                             " in '" + text + "': it looks like degrees (" + shortNumber(v[i]) + " deg = " +
                             shortNumber(v[i] * core::kPi / 180.0) + " rad)");
  return costlayers::CameraPose{v[0], v[1], v[2], v[3], v[4], v[5]};
}

// latnav features build: binary maps from their sources (ROS maps, a layer stack's layers, a laser
// log, label images through a camera and keyframes, mask images, intel) into a feature stack of a
// behaviour's feature set, written as a layer stack (and a colour picture).
int runFeaturesBuild(const FeaturesBuildOptions& o, bool jsonOut) {
  const bool bagImages = !o.imageTopic.empty();
  // The laser log: --scans, or the bag's scan topic (with --image-topic only when --scan-topic is
  // given; --scan-topic '' reads no scans).
  ScanSource laser = o.source;
  if (!laser.bag.empty() && (laser.scanTopic.empty() || (bagImages && !o.scanTopicGiven))) laser.bag.clear();
  if (o.maps.empty() && o.stack.empty() && !laser.given() && o.keyframes.empty() && !bagImages && o.masks.empty() &&
      o.intel.empty())
    return fail("features build: give the sources of the binary maps: --maps map.yaml[:name], --stack folder, "
                "--scans LOG (or --bag B), --camera C --keyframes K --classes T (or --bag B --image-topic I "
                "--classes T), --masks mask.png[:name] and/or --intel zones.yaml");
  if (o.threads < 0)
    return fail("--threads: expected a number of threads >= 0 (0: all cores), got " + std::to_string(o.threads));
  if (bagImages && o.source.bag.empty())
    return fail("--image-topic needs --bag B.bag (the bag holding the label images, their CameraInfo and the "
                "trajectory topic --odom-topic)");
  if (bagImages && (!o.keyframes.empty() || !o.camera.empty()))
    return fail("--image-topic reads the label images and the camera from the bag: --camera and --keyframes are for "
                "label images as files; give one or the other");
  if (bagImages && o.classes.empty())
    return fail("--image-topic needs --classes terrain_classes.yaml (segmenter labels -> terrain classes)");
  if (!bagImages && (o.cameraInfoTopic != "/camera_info" || o.cameraMount != "0,0,0,0,0,0" || o.cameraMaxRange != 0.0))
    return fail("--camera-info-topic, --camera-mount and --camera-max-range go with --bag B --image-topic I");
  if (!(o.cameraMaxRange >= 0) || !std::isfinite(o.cameraMaxRange))
    return fail("--camera-max-range: expected a range in metres > 0 (0: the default, " +
                shortNumber(costlayers::GroundProjectionParams{}.maxRange_m) + " m), got " +
                std::to_string(o.cameraMaxRange));
  if (!o.keyframes.empty() && (o.camera.empty() || o.classes.empty()))
    return fail("--keyframes needs --camera camera.yaml and --classes terrain_classes.yaml");
  if (o.keyframes.empty() && !bagImages && (!o.camera.empty() || !o.classes.empty() || !o.colours.empty()))
    return fail("--camera, --classes and --colours go with --keyframes K (the label images to project) or with "
                "--bag B --image-topic I");
  if (!(o.resolution > 0) || !std::isfinite(o.resolution))
    return fail("--resolution: expected a cell size in metres > 0, got " + std::to_string(o.resolution));
  if (!(o.maxRange >= 0) || !std::isfinite(o.maxRange))
    return fail("--max-range: expected a range in metres > 0 (0: the log's), got " + std::to_string(o.maxRange));
  if (!(o.clearingRange >= 0) || !std::isfinite(o.clearingRange))
    return fail("--clearing-range: expected a range in metres >= 0, got " + std::to_string(o.clearingRange));
  if (!(o.padding >= 0) || !std::isfinite(o.padding))
    return fail("--padding: expected a margin in metres >= 0, got " + std::to_string(o.padding));
  if (!std::isfinite(o.obstacleLogOdds))
    return fail("--obstacle-log-odds: expected a finite log-odds threshold, got " + std::to_string(o.obstacleLogOdds));
  // "built in" counts everything from here: reading the sources, the scans' integration, the
  // label images' projection and the stack's blur.
  const auto t0 = std::chrono::steady_clock::now();
  auto set = costlayers::FeatureSet::load(o.set);
  if (!set) return fail(set.error().message);

  costlayers::BinaryMaps maps;
  std::map<std::string, std::string> origin;  // map name -> where it came from
  std::optional<core::GridGeometry> geometry;
  std::string geometryFrom;
  const auto describe = [](const core::GridGeometry& g) {
    std::ostringstream ss;
    ss << g.width << " x " << g.height << " cells at " << g.resolution_m << " m/cell, origin (" << g.origin.x << ", "
       << g.origin.y << ")";
    return ss.str();
  };
  const auto add = [&](const std::string& name, core::Grid<std::uint8_t> grid, const std::string& from) -> std::string {
    if (origin.count(name)) return "map '" + name + "' is given twice: by " + origin[name] + " and by " + from;
    if (!geometry) {
      geometry = grid.geometry();
      geometryFrom = from;
    } else if (!(grid.geometry() == *geometry)) {
      return from + " is " + describe(grid.geometry()) + " but " + geometryFrom + " is " + describe(*geometry) +
             ": all maps need one geometry";
    }
    origin[name] = from;
    maps.emplace(name, std::move(grid));
    return "";
  };
  if (!o.grid.empty()) {
    auto g = parseGrid(o.grid);
    if (!g) return fail(g.error().message);
    geometry = *g;
    geometryFrom = "--grid " + o.grid;
  }
  if (!o.stack.empty()) {
    auto in = costlayers::readLayerStack(o.stack);
    if (!in) return fail(in.error().message);
    for (const auto& l : in->layers())  // every layer: value >= 0.5 is present
      if (auto e = add(l.name, costlayers::binaryFromLayer(*in->find(l.name)), o.stack + " layer '" + l.name + "'");
          !e.empty())
        return fail(e);
  }
  for (const std::string& spec : o.maps) {
    auto named = splitNamedPath("--maps", spec, "map.yaml[:name]");
    if (!named) return fail(named.error().message);
    const auto& [path, name] = *named;
    auto ros = costlayers::readRosMap(path);
    if (!ros) return fail(ros.error().message);
    core::Grid<std::uint8_t> grid(ros->occupancy.geometry(), 0);
    for (std::size_t i = 0; i < grid.size(); ++i)  // occupied = 1; free and unknown (NaN) = 0
      grid[i] = ros->occupancy[i] >= ros->occupiedThreshold ? 1 : 0;
    if (auto e = add(name, std::move(grid), path); !e.empty()) return fail("--maps: " + e);
  }
  std::size_t scanCount = 0;
  if (laser.given()) {  // obstacle: the log-odds layer's thresholded occupancy
    costlayers::CarmenReadOptions readOptions;
    readOptions.maxRange_m = o.maxRange;
    auto log = readScanSource(laser, readOptions);
    if (!log) return fail(log.error().message);
    if (log->scans.empty())
      return fail("--scans " + laser.label() + ": no laser scans in the log (expected at least one scan)");
    scanCount = log->scans.size();
    costlayers::ObstacleFromScansParams sp;
    sp.layer.clearingRange_m = o.clearingRange;
    if (o.maxRange > 0) sp.layer.maxRange_m = o.maxRange;
    sp.layer.occupiedLogOdds = static_cast<float>(o.obstacleLogOdds);
    if (!geometry) {
      costlayers::MapBuildParams bp;
      bp.resolution_m = o.resolution;
      bp.padding_m = o.padding;
      bp.layer = sp.layer;
      auto bounds = costlayers::mapBounds(*log, bp);
      if (!bounds) return fail(bounds.error().message);
      geometry = *bounds;
      geometryFrom = laser.label() + " (the poses and beam ends)";
    }
    auto obstacle = costlayers::obstacleFromScans(*log, *geometry, sp);
    if (!obstacle) return fail(obstacle.error().message);
    if (auto e = add("obstacle", std::move(*obstacle), laser.label()); !e.empty()) return fail("--scans: " + e);
  }
  const auto needGeometry = [&](const std::string& what) -> std::string {
    return geometry ? "" : what + " needs a grid: give --grid width,height,resolution,origin_x,origin_y, or a map "
                                  "(--maps, --stack) or a laser log (--scans) to take it from";
  };
  std::size_t labelledCells = 0, unknownPixels = 0, imagesOutside = 0;
  std::optional<core::Grid<std::int16_t>> terrainLabels;  // the winning terrain class per cell
  std::size_t keyframesOffGrid = 0;
  std::vector<std::string> terrainClassNames;
  // What the terrain maps' sources are called in messages and metadata.
  std::string keyframeFiles;
  for (const std::string& k : o.keyframes) keyframeFiles += (keyframeFiles.empty() ? "" : " + ") + k;
  const std::string terrainFrom = bagImages ? o.source.bag + " (" + o.imageTopic + ")" : keyframeFiles;
  std::vector<std::string> unusedClasses;  // terrain classes in no map of the set (warned about below)
  double beyondRangeShare = 0.0;            // of the labelled ground pixels, beyond the camera's range
  if (!o.keyframes.empty() || bagImages) {  // terrain: label images projected to the ground
    const std::string what = bagImages ? "--image-topic" : "--keyframes";
    if (auto e = needGeometry(what); !e.empty()) return fail(e);
    std::optional<costlayers::ColourTable> colours;
    if (!o.colours.empty()) {
      auto t = costlayers::readColourTable(o.colours);
      if (!t) return fail(t.error().message);
      colours = std::move(*t);
    }
    auto classes = costlayers::readTerrainClassTable(o.classes, colours ? &*colours : nullptr);
    if (!classes) return fail(classes.error().message);
    std::optional<double> cameraRange;
    std::size_t keyframeCount = 0;
    std::string rangeHint;
    core::Expected<costlayers::TerrainMaps> terrain = core::makeError("no label images");
    if (bagImages) {
#ifdef LATNAV_WITH_ROSBAG
      auto mount = parseCameraMount(o.cameraMount);
      if (!mount) return fail(mount.error().message);
      io::BagLabelImageOptions bo;
      bo.imageTopic = o.imageTopic;
      bo.cameraInfoTopic = o.cameraInfoTopic;
      bo.odomTopic = o.source.odomTopic;
      bo.cameraMount = *mount;
      bo.colours = colours ? &*colours : nullptr;
      auto images = io::readBagLabelImages(o.source.bag, bo);
      if (!images) return fail(images.error().message);
      imagesOutside = images->outsideTrajectory;
      if (images->keyframes.empty())
        return fail("--image-topic: none of the " + std::to_string(images->images) + " images on " + o.imageTopic +
                    " in " + o.source.bag + " lies within the trajectory's time span (" + o.source.odomTopic + ", " +
                    shortNumber(images->trajectoryStart_s) + " to " + shortNumber(images->trajectoryEnd_s) + " s)");
      if (imagesOutside > 0)
        core::logWarn("--image-topic: " + std::to_string(imagesOutside) + " of " + std::to_string(images->images) +
                      " images skipped: their stamps lie outside the trajectory's time span (" + o.source.odomTopic +
                      ", " + shortNumber(images->trajectoryStart_s) + " to " + shortNumber(images->trajectoryEnd_s) +
                      " s)");
      if (mount->z <= 0.0)
        core::logWarn("--camera-mount: the camera is at height " + shortNumber(mount->z) +
                      " m, not above the ground: it labels no cell; give its mounting in the robot frame, "
                      "x,y,z,roll,pitch,yaw");
      if (o.cameraMaxRange > 0) images->camera.maxRange_m = o.cameraMaxRange;
      cameraRange = images->camera.maxRange_m;
      keyframeCount = images->keyframes.size();
      unknownPixels = images->unknownPixels;
      rangeHint = "--camera-max-range";
      terrain = costlayers::terrainFromLabelImages(*geometry, images->camera, images->keyframes, *classes);
#else
      return fail("--image-topic: this latnav was built without ROS bag support (LATNAV_WITH_ROSBAG off)");
#endif
    } else {
      auto camera = costlayers::loadCameraConfig(o.camera);
      if (!camera) return fail(camera.error().message);
      // Several lists: one, their keyframes in the order given (each entry keeps its file:line).
      core::Expected<costlayers::KeyframeList> keyframes = core::makeError("no keyframe list");
      for (const std::string& file : o.keyframes) {
        auto list = costlayers::loadKeyframeList(file, *camera);
        if (!list) return fail(list.error().message);
        for (const std::string& w : list->warnings) core::logWarn(w);
        if (!keyframes) {
          keyframes = std::move(*list);
          continue;
        }
        for (auto& k : list->keyframes) keyframes->keyframes.push_back(std::move(k));
      }
      cameraRange = camera->maxRange_m;
      keyframeCount = keyframes->keyframes.size();
      rangeHint = "max_range_m in " + o.camera;
      terrain =
          costlayers::terrainFromKeyframes(*geometry, *camera, *keyframes, *classes, colours ? &*colours : nullptr);
      if (terrain) unknownPixels = terrain->unknownPixels;
    }
    if (!terrain) return fail(terrain.error().message);
    {
      std::string warning;
      if (auto s = costlayers::checkUnlistedLabels(*terrain, *classes, warning); !s) return fail(s.error().message);
      if (!warning.empty()) core::logWarn(warning);
    }
    labelledCells = terrain->labelledCells;
    terrainLabels = terrain->labels;
    keyframesOffGrid = terrain->keyframesOffGrid;
    terrainClassNames = classes->classNames();
    const double range = cameraRange ? *cameraRange : costlayers::GroundProjectionParams{}.maxRange_m;
    core::logInfo(what + ": " + std::to_string(keyframeCount) + " keyframes, camera range " + shortNumber(range) +
                  " m" + (cameraRange ? "" : " (the default: give " + rangeHint + ")") + ", " +
                  std::to_string(labelledCells) + " of " + std::to_string(geometry->cellCount()) + " cells labelled");
    beyondRangeShare = terrain->beyondRangeShare();
    if (const double cut = beyondRangeShare; cut >= kRangeCutWarnShare)
      core::logWarn(what + ": " + shortNumber(std::round(100.0 * cut)) +
                    " % of the labelled ground pixels see the ground beyond the camera's range of " +
                    shortNumber(range) + " m" + (cameraRange ? "" : " (the default)") +
                    " and vote for no cell: the range cuts the view; to use them, raise it with " + rangeHint);
    const auto& gg = *geometry;
    const std::string extent = "[" + shortNumber(gg.origin.x) + ", " +
                               shortNumber(gg.origin.x + gg.width * gg.resolution_m) + "] x [" +
                               shortNumber(gg.origin.y) + ", " +
                               shortNumber(gg.origin.y + gg.height * gg.resolution_m) + "] m";
    if (terrain->keyframes > 0 && terrain->keyframesOffGrid == terrain->keyframes)
      core::logWarn(what + ": the grid misses the camera's view: no pixel of any of the " +
                    std::to_string(terrain->keyframes) + " keyframes lands on a cell of the grid (" + extent +
                    ", camera range " + shortNumber(range) + " m); check the keyframes' poses and the camera's "
                    "pitch (> 0 looks down) against the grid's origin and extent (--grid)");
    else if (terrain->keyframesOffGrid > 0)
      core::logWarn(what + ": " + std::to_string(terrain->keyframesOffGrid) + " of " +
                    std::to_string(terrain->keyframes) + " keyframes put no pixel on the grid (" + extent +
                    "), first " + terrain->firstOffGrid + "; their views lie outside it or above the horizon");
    else if (labelledCells == 0)
      core::logWarn(what + ": no cell of the grid got a label: the pixels in view vote for no class (every label "
                    "in view is ignored or unlabelled)");
    const std::vector<std::string> solid = o.noSolidFusion ? std::vector<std::string>{} : o.solidClasses;
    const auto isSolid = [&](const std::string& n) { return std::find(solid.begin(), solid.end(), n) != solid.end(); };
    for (auto& [name, grid] : terrain->maps) {
      if (name == "obstacle" && isSolid(name) && maps.count("obstacle")) {
        // The camera's obstacle class joins the LiDAR's obstacle map (fused below with the rest).
        costlayers::BinaryMaps one{{"obstacle_camera", std::move(grid)}};
        one.emplace("obstacle", std::move(maps.at("obstacle")));
        costlayers::fuseSolidClasses(one, {"obstacle_camera"});
        maps.at("obstacle") = std::move(one.at("obstacle"));
        origin["obstacle"] += " + " + terrainFrom + " (terrain class 'obstacle')";
        continue;
      }
      if (auto e = add(name, std::move(grid), terrainFrom + " (terrain class '" + name + "')"); !e.empty())
        return fail(what + ": " + e);
    }
    const bool hadObstacle = maps.count("obstacle") > 0;
    const auto sources = set->sources();
    if (hadObstacle || std::find(sources.begin(), sources.end(), "obstacle") != sources.end()) {
      if (!hadObstacle && geometry) maps.emplace("obstacle", core::Grid<std::uint8_t>(*geometry, 0));
      const auto fused = costlayers::fuseSolidClasses(maps, solid);
      if (!fused.empty()) {
        std::string names;
        for (const auto& n : fused) names += (names.empty() ? "" : ", ") + n;
        origin["obstacle"] = (hadObstacle ? origin["obstacle"] + " + " : std::string()) + terrainFrom +
                             " (solid terrain classes " + names + ")";
      } else if (!hadObstacle) {
        maps.erase("obstacle");
      }
    }
    // Classes the set uses nowhere (as a map, or fused into its obstacle map) vanish from the
    // features: say which, since the images may have been labelled for them on purpose.
    const bool obstacleUsed = std::find(sources.begin(), sources.end(), "obstacle") != sources.end();
    for (const std::string& name : terrainClassNames)
      if (std::find(sources.begin(), sources.end(), name) == sources.end() && !(obstacleUsed && isSolid(name)))
        unusedClasses.push_back(name);
    if (!unusedClasses.empty()) {
      std::string names, used;
      for (const auto& n : unusedClasses) names += (names.empty() ? "" : ", ") + n;
      for (const auto& n : sources) used += (used.empty() ? "" : ", ") + n;
      core::logWarn(what + ": terrain " + (unusedClasses.size() == 1 ? "class " : "classes ") + names + " of " +
                    o.classes + " " + (unusedClasses.size() == 1 ? "is" : "are") + " in no map of the feature set " +
                    o.set + " (its maps: " + used + "), so no feature sees " +
                    (unusedClasses.size() == 1 ? "it" : "them") + " (the " + kTerrainLabelLayer +
                    " layer keeps them); add them to the set's maps to use them");
    }
  }
  std::vector<std::string> maskNames;
  for (const std::string& spec : o.masks) {
    auto named = splitNamedPath("--masks", spec, "mask.png[:name]");
    if (!named) return fail(named.error().message);
    const auto& [path, name] = *named;
    if (auto e = needGeometry("--masks " + spec); !e.empty()) return fail(e);
    auto mask = costlayers::readMaskImage(path, *geometry);
    if (!mask) return fail("--masks: " + mask.error().message);
    if (auto e = add(name, std::move(*mask), path); !e.empty()) return fail("--masks: " + e);
    maskNames.push_back(name);
  }
  std::vector<std::string> intelFeatures;
  if (!o.intel.empty()) {
    if (auto e = needGeometry("--intel"); !e.empty()) return fail(e);
    auto intel = costlayers::loadIntel(o.intel);
    if (!intel) return fail(intel.error().message);
    intelFeatures = intel->features();
    if (auto s = costlayers::addIntel(*intel, *geometry, maps); !s) return fail(o.intel + ": " + s.error().message);
    for (const auto& f : intelFeatures) origin[f] = origin.count(f) ? origin[f] + " + " + o.intel : o.intel;
  }
  if (maps.empty()) {
    if (!o.stack.empty()) return fail("features build: " + o.stack + " has no layers to use as binary maps");
    return fail("features build: no binary maps: the sources given (" +
                std::string(o.intel.empty() ? "" : "--intel " + o.intel + " holds no zones or shapes; ") +
                "expected at least one map from --stack, --scans, --camera, --masks or --intel)");
  }

  costlayers::BuildOptions bo;
  bo.missingMapsEmpty = o.missingEmpty;
  bo.threads = o.threads;
  auto stack = costlayers::buildFeatureStack(*set, maps, bo);
  if (!stack)
    return fail(stack.error().message + (o.missingEmpty ? "" : " (--missing-empty: treat missing maps as all zeros)"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto layers = stack->toLayerStack();
  if (!layers) return fail(layers.error().message);
  if (terrainLabels && !layers->has(kTerrainLabelLayer)) {
    // The winning terrain class index per cell (NaN where no pixel voted), beside the features.
    core::Grid<float> label(terrainLabels->geometry(), std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < label.size(); ++i)
      if ((*terrainLabels)[i] >= 0) label[i] = static_cast<float>((*terrainLabels)[i]);
    if (auto s = layers->add({kTerrainLabelLayer, "label", "1"}, std::move(label)); !s) return fail(s.error().message);
    std::string names;
    for (std::size_t i = 0; i < terrainClassNames.size(); ++i)
      names += (i ? "," : "") + std::to_string(i) + ":" + terrainClassNames[i];
    layers->metadata[std::string(kTerrainLabelLayer) + ".classes"] = names;
  }
  layers->metadata["feature_set_file"] = o.set;
  if (!o.stack.empty()) layers->metadata["source_stack"] = o.stack;
  if (!o.intel.empty()) layers->metadata["intel"] = o.intel;
  if (laser.given()) layers->metadata["scans"] = laser.label();
  if (!o.keyframes.empty()) {
    layers->metadata["camera"] = o.camera;
    layers->metadata["keyframes"] = keyframeFiles;
    layers->metadata["terrain_classes"] = o.classes;
  }
  if (bagImages) {
    layers->metadata["label_images"] = terrainFrom;
    layers->metadata["camera"] = o.source.bag + " (" + o.cameraInfoTopic + ", mount " + o.cameraMount + ")";
    layers->metadata["trajectory"] = o.source.bag + " (" + o.source.odomTopic + ")";
    layers->metadata["terrain_classes"] = o.classes;
  }
  for (const auto& [name, from] : origin) layers->metadata["map." + name + ".source"] = from;
  if (auto s = costlayers::writeLayerStack(*layers, o.out); !s) return fail(s.error().message);
  if (!o.png.empty()) {
    costlayers::BinaryMaps drawn;  // the set's maps, the intel's and the masks
    const std::vector<std::string> sources = set->sources();
    const auto listed = [](const std::vector<std::string>& v, const std::string& n) {
      return std::find(v.begin(), v.end(), n) != v.end();
    };
    for (const auto& [name, grid] : maps)
      if (listed(sources, name) || listed(intelFeatures, name) || listed(maskNames, name)) drawn.emplace(name, grid);
    if (auto s = costlayers::writeFeatureMapPng(drawn, o.png, o.pngScale); !s) return fail(s.error().message);
  }
  const auto& g = stack->geometry();
  json mapsJson = json::object();
  for (const auto& [name, grid] : maps) {
    std::size_t cells = 0;
    for (const std::uint8_t v : grid.values()) cells += v != 0;
    mapsJson[name] = {{"source", origin[name]}, {"cells", cells}};
  }
  if (jsonOut) {
    std::cout << json{{"latnav_version", kVersion},
                      {"feature_set", set->name},
                      {"features", stack->names()},
                      {"maps", mapsJson},
                      {"width", g.width},
                      {"height", g.height},
                      {"resolution_m", g.resolution_m},
                      {"origin", {g.origin.x, g.origin.y}},
                      {"geometry_from", geometryFrom},
                      {"scans", scanCount},
                      {"labelled_cells", labelledCells},
                      {"unknown_pixels", unknownPixels},
                      {"images_outside_trajectory", imagesOutside},
                      {"keyframes_off_grid", keyframesOffGrid},
                      {"beyond_range_share", beyondRangeShare},
                      {"unused_terrain_classes", unusedClasses},
                      {"label_layer", terrainLabels ? json(kTerrainLabelLayer) : json(nullptr)},
                      {"seconds", seconds},
                      {"out", o.out},
                      {"png", o.png}}
                     .dump(2)
              << "\n";
    return kExitOk;
  }
  std::cout << "feature set '" << set->name << "': " << stack->count() << " features on " << g.width << " x "
            << g.height << " cells at " << g.resolution_m << " m/cell (";
  for (std::size_t i = 0; i < stack->count(); ++i) std::cout << (i ? ", " : "") << stack->info()[i].name;
  std::cout << ")\n  maps:";
  for (const auto& [name, info] : mapsJson.items())
    std::cout << "\n    " << name << ": " << info["cells"].get<std::size_t>() << " cells from "
              << info["source"].get<std::string>();
  if (!o.keyframes.empty() || bagImages)
    std::cout << "\n  terrain: " << labelledCells << " cells labelled"
              << (unknownPixels ? ", " + std::to_string(unknownPixels) + " pixels of unknown colours" : "")
              << (imagesOutside ? ", " + std::to_string(imagesOutside) + " images outside the trajectory's time span skipped"
                                : "")
              << "; layer " << kTerrainLabelLayer << ": the terrain class per cell";
  std::cout << "\n  built in " << seconds << " s; wrote " << o.out << (o.png.empty() ? "" : " and " + o.png) << "\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenCV's own decoder warnings ("imread_(...): can't read header") would print beside latnav's
  // message for the same file; latnav reports unreadable images itself, naming the file.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"latnav: lattice planning with costs learned from demonstrations"};
  app.set_version_flag("--version", std::string("latnav ") + kVersion);
  app.require_subcommand(1);
  // Global options (--json, --log-level) anywhere on the line: `latnav plan ... --json` too.
  app.fallthrough();
  std::string logLevel = "warn";
  bool jsonOut = false;
  app.add_option("--log-level", logLevel, "error, warn, info or debug")->capture_default_str();
  app.add_flag("--json", jsonOut, "machine-readable JSON results on standard output");
  app.footer("Exit codes: 0 solved/ok, 1 approximate, 2 invalid input, 3 timeout, 4 start in collision, "
             "5 goal in collision, 6 no path, 7 infeasible (feasibility). See docs/cli.md.");

  // plan
  PlanOptions po;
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
                   "lattice, or a baseline on --map: grid (8-connected A*), rrtstar, bitstar, prmstar (OMPL)")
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

  // primitives
  auto* prim = app.add_subcommand("primitives", "generate, check and convert motion primitive sets");
  prim->require_subcommand(1);
  GenerateOptions go;
  auto* gen = prim->add_subcommand("generate", "generate a primitive set with OMPL Dubins / Reeds-Shepp curves");
  gen->add_option("--model", go.model, "diff, diff_no_turn_in_place, car or reeds_shepp")->capture_default_str();
  gen->add_option("--resolution", go.resolution, "[m/cell]")->capture_default_str();
  gen->add_option("--headings", go.headings, "number of headings")->capture_default_str();
  gen->add_flag("--uniform-headings", go.uniform, "uniform headings instead of the grid-aligned set");
  gen->add_option("--turning-radius", go.turningRadius, "minimum turning radius [m]")->capture_default_str();
  gen->add_option("--max-length", go.maxLength, "longest primitive [m]; 0: automatic")->capture_default_str();
  gen->add_option("--reverse-cost", go.reverseCost, "cost multiplier of reverse primitives")->capture_default_str();
  gen->add_option("--turn-in-place-cost", go.turnInPlaceCost, "cost multiplier of turns in place")->capture_default_str();
  gen->add_option("--out", go.out, "output file: .mprim (SBPL) or .json (Nav2)")->required();
  gen->add_option("--vehicle", go.vehicle,
                  "vehicle URDF: the drive sets the model, its minimum turning radius the radius");
  gen->add_option("--limits", go.limits, "the vehicle's limits YAML (default: ROBOT.limits.yaml beside ROBOT.urdf)");
  auto* genModel = gen->get_option("--model");
  auto* genRadius = gen->get_option("--turning-radius");
  std::string checkFile;
  auto* check = prim->add_subcommand("check", "load and validate a primitive set, print a summary");
  check->add_option("file", checkFile, ".mprim or .json")->required();
  std::string convertIn, convertOut;
  auto* convert = prim->add_subcommand("convert", "convert between SBPL .mprim and Nav2 .json");
  convert->add_option("input", convertIn, "input file")->required();
  convert->add_option("output", convertOut, "output file")->required();

  // vehicle
  std::string vehicleUrdf, vehicleLimits, vehiclePng;
  auto* vehicleCmd = app.add_subcommand("vehicle", "vehicles from URDF plus a limits YAML");
  vehicleCmd->require_subcommand(1);
  auto* vehicleShow = vehicleCmd->add_subcommand(
      "show", "print footprint, dimensions, wheelbase, track, drive, limits and sensor frames; draw the footprint");
  vehicleShow->add_option("urdf", vehicleUrdf, "robot URDF (expanded: run xacro first)")->required();
  vehicleShow->add_option("--limits", vehicleLimits, "limits YAML (default: ROBOT.limits.yaml beside ROBOT.urdf)");
  vehicleShow->add_option("--png", vehiclePng, "draw the footprint, wheels and sensors to this PNG");

  // feasibility
  std::string feasPrims, feasPath, feasMap, feasVehicle, feasLimits;
  primitives::VehicleLimits limits;
  bool noReverse = false, noTurnInPlace = false;
  auto* feas = app.add_subcommand("feasibility", "check a primitive set or a path against a vehicle's limits");
  feas->add_option("--primitives", feasPrims, "primitive set (.mprim or .json)");
  feas->add_option("--path", feasPath, "path CSV with a header x,y[,theta]");
  feas->add_option("--min-turning-radius", limits.minTurningRadius_m, "[m]; 0: any")->capture_default_str();
  feas->add_flag("--no-reverse", noReverse, "the vehicle cannot reverse");
  feas->add_flag("--no-turn-in-place", noTurnInPlace, "the vehicle cannot turn in place");
  feas->add_option("--heading-tolerance", limits.headingTolerance_rad, "[rad]")->capture_default_str();
  feas->add_option("--vehicle", feasVehicle, "vehicle URDF: its limits replace the limit options; with --map its footprint");
  feas->add_option("--limits", feasLimits, "the vehicle's limits YAML (default: ROBOT.limits.yaml beside ROBOT.urdf)");
  feas->add_option("--map", feasMap,
                   "ROS map YAML: --path is also checked for collisions of the --vehicle footprint (exact, FCL) against "
                   "its occupied cells; outside the map counts as occupied");
  auto* feasRadius = feas->get_option("--min-turning-radius");

  // profile
  std::string profileFile;
  auto* prof = app.add_subcommand("profile", "navigation profiles");
  prof->require_subcommand(1);
  auto* profCheck = prof->add_subcommand("check", "validate a profile; names every problem by file, line and key");
  profCheck->add_option("file", profileFile, "profile YAML")->required();

  // bench
  navstack::BenchOptions bo;
  auto* bench = app.add_subcommand("bench", "run benchmark scenarios, one JSON line per run");
  bench->add_option("--data", bo.dataDir, "../shared/data (default: $LATNAV_DATA)");
  bench->add_option("--suite", bo.suite, "all, sbpl, willow, demo or budget")->capture_default_str();
  bench->add_option("--filter", bo.filter, "only scenarios whose name contains this");
  bench->add_option("--repeat", bo.repeat, "runs per scenario and planner")->check(app::kWholeNumber)->capture_default_str();
  std::string benchOut, benchPlanners;
  bench->add_option("--out", benchOut, "also append the JSON lines to this file");
  bench->add_option("--planners", benchPlanners,
                    "comma-separated planners on every scenario's problem: lattice (the scenario's own search), grid, "
                    "dijkstra, rrtstar, bitstar, prmstar (default: lattice)");
  bench->add_option("--profiles", bo.profiles, "profile YAMLs whose planner (lattice or baseline) runs on every scenario");
  bench->add_option("--time-limit", bo.timeLimit_s, "the baselines' time budget per run [s] (0: grid unbounded, OMPL 1 s)")
      ->capture_default_str();
  bench->add_option("--max-iterations", bo.maxIterations, "OMPL planners: iterations at most (0: none)")->check(app::kWholeNumber)->capture_default_str();
  bench->add_option("--turning-radius", bo.turningRadius_m, "OMPL planners: turning radius [m] (0: the scenario's)")
      ->capture_default_str();
  bench->add_option("--ompl-space", bo.omplSpace, "OMPL planners: dubins or reeds_shepp")->capture_default_str();
  bench->add_option("--seed", bo.seed, "OMPL's random seed (run r uses seed + r)")->check(app::kWholeNumber)->capture_default_str();
  bench->add_option("--ompl-log", bo.omplLog,
                    "also write OMPL benchmark logs (ompl_benchmark_statistics.py, Planner Arena): this file, or "
                    "one per scenario beside it (FILE's stem.SCENARIO.log) when several run");

  // demo
  navstack::DemoOptions dem;
  auto* demo = app.add_subcommand("demo", "the main job on an embedded site: plans, pictures, tables");
  demo->add_option("--out", dem.outputDir, "output folder")->capture_default_str();
  demo->add_option("--seed", dem.seed, "site seed")->check(app::kWholeNumber)->capture_default_str();

  // map
  MapBuildOptions mo;
  auto* mapCmd = app.add_subcommand("map", "build maps from sensor logs");
  mapCmd->require_subcommand(1);
  auto* mapBuild = mapCmd->add_subcommand(
      "build",
      "integrate a laser log (CARMEN .log[.gz] or latnav scan CSV) and/or PCD point clouds into a log-odds map; write "
      "ROS YAML + PGM");
  mapBuild->add_option("--scans", mo.source.scans,
                       "laser logs: CARMEN FLASER/ROBOTLASER1 (.gz read directly) or scan CSV; several are fused in "
                       "the order given (--scans A B, or --scans A --scans B)");
  addBagOptions(mapBuild, mo.source);
  mapBuild->add_option("--cloud-topic", mo.source.cloudTopic,
                       "with --bag: a sensor_msgs/PointCloud2 topic too, each cloud at the interpolated pose (the "
                       "sensor's mount: --sensor-offset, --sensor-height); --scan-topic '' for clouds alone");
  mapBuild->add_option("--sensor-height", mo.source.sensorHeight, "with --cloud-topic: the sensor's height above the ground [m]")
      ->capture_default_str();
  mapBuild->add_option("--clouds", mo.clouds,
                       "point clouds: PCD files (0.7, DATA ascii or binary; VIEWPOINT = sensor pose), integrated after "
                       "the scans in the order given; with or instead of --scans");
  mapBuild->add_option("--resolution", mo.resolution, "[m/cell]")->capture_default_str();
  mapBuild->add_option("--out", mo.out, "ROS map YAML to write (the PGM goes beside it)")->required();
  mapBuild->add_option("--png", mo.png, "also write a picture of the log-odds");
  mapBuild->add_option("--max-range", mo.maxRange, "[m] readings at or beyond are no return; 0: the log's")
      ->capture_default_str();
  mapBuild->add_option("--clearing-range", mo.clearingRange, "[m] how far a no-return beam clears")->capture_default_str();
  mapBuild->add_option("--padding", mo.padding, "[m] margin around the poses and beam ends")->capture_default_str();

  // features
  FeaturesBuildOptions fo;
  auto* featuresCmd = app.add_subcommand("features", "environment feature maps (binary maps, blurred copies, bias)");
  featuresCmd->require_subcommand(1);
  auto* featuresBuild = featuresCmd->add_subcommand(
      "build",
      "build a behaviour's feature stack from its sources (maps, laser log, label images, masks, intel); write it as "
      "a layer stack");
  featuresBuild->add_option("--set", fo.set, "feature set YAML (e.g. features/standard.yaml)")->required();
  featuresBuild->add_option("--maps", fo.maps,
                            "ROS map YAMLs, occupied = 1, each map.yaml[:name] (name: the file stem)");
  featuresBuild->add_option("--stack", fo.stack, "layer stack folder: every layer is a binary map (value >= 0.5)");
  featuresBuild->add_option("--grid", fo.grid,
                            "the grid: width,height,resolution,origin_x,origin_y (cells, m/cell, m); default: the "
                            "first map's, else the laser log's bounds");
  featuresBuild->add_option("--scans", fo.source.scans,
                            "laser logs (CARMEN .log[.gz] or scan CSV; several fused in the order given): the "
                            "'obstacle' map, the log-odds occupancy");
  addBagOptions(featuresBuild, fo.source);
  featuresBuild->add_option("--resolution", fo.resolution, "[m/cell] of a grid taken from the laser log's bounds")
      ->capture_default_str();
  featuresBuild->add_option("--padding", fo.padding, "[m] margin of a grid taken from the laser log's bounds")
      ->capture_default_str();
  featuresBuild->add_option("--max-range", fo.maxRange, "[m] laser readings at or beyond are no return; 0: the log's")
      ->capture_default_str();
  featuresBuild->add_option("--clearing-range", fo.clearingRange, "[m] how far a no-return beam clears")
      ->capture_default_str();
  featuresBuild->add_option("--solid-classes", fo.solidClasses,
                            "terrain classes of --keyframes that join the obstacle map (the navigator's rule)")
      ->capture_default_str();
  featuresBuild->add_flag("--no-solid-fusion", fo.noSolidFusion, "keep the obstacle map the LiDAR's alone");
  featuresBuild->add_option("--obstacle-log-odds", fo.obstacleLogOdds,
                            "observed cells with log-odds >= this are obstacles")
      ->capture_default_str();
  featuresBuild->add_option("--camera", fo.camera, "camera YAML: intrinsics, max range, mounting (with --keyframes)");
  featuresBuild->add_option("--keyframes", fo.keyframes,
                            "keyframe list YAMLs (several: projected in the order given, one camera): label images "
                            "and camera or robot poses; one map per terrain class");
  featuresBuild->add_option("--classes", fo.classes, "terrain class table YAML: segmenter labels -> terrain classes");
  featuresBuild->add_option("--colours", fo.colours,
                            "colour table (id name R G B lines, e.g. RUGD's): label images are colour-coded");
  featuresBuild->add_option("--image-topic", fo.imageTopic,
                            "with --bag: sensor_msgs/Image topic of label images (mono8/16, or colour with --colours), "
                            "each at the --odom-topic pose interpolated to its stamp; instead of --camera/--keyframes");
  featuresBuild->add_option("--camera-info-topic", fo.cameraInfoTopic,
                            "with --image-topic: sensor_msgs/CameraInfo topic (K, size, plumb_bob D)")
      ->capture_default_str();
  featuresBuild->add_option("--camera-mount", fo.cameraMount,
                            "with --image-topic: camera body in the robot frame, x,y,z,roll,pitch,yaw [m, rad] "
                            "(camera.yaml's mounting: x forward, z up, pitch > 0 looks down)")
      ->capture_default_str();
  featuresBuild->add_option("--camera-max-range", fo.cameraMaxRange,
                            "with --image-topic: [m] cells farther away get no votes (camera.yaml's max_range_m); 0: 15")
      ->capture_default_str();
  featuresBuild->add_option("--masks", fo.masks,
                            "binary mask images, one pixel per cell, row 0 = top: mask.png[:name] (name: the stem)");
  featuresBuild->add_option("--intel", fo.intel, "zones of danger / polygons YAML, rasterised onto the maps");
  featuresBuild->add_option("--out", fo.out, "layer stack folder to write")->required();
  featuresBuild->add_option("--png", fo.png, "also write a colour picture of the binary maps");
  featuresBuild->add_option("--png-scale", fo.pngScale, "pixels per cell in the picture")->capture_default_str();
  featuresBuild->add_flag("--missing-empty", fo.missingEmpty, "a map the set needs but nobody gives is all zeros");
  featuresBuild->add_option("--threads", fo.threads, "build threads; 0: all cores")->capture_default_str();

  const auto learnCommands = app::addLearnCommands(app);
  const auto simCommands = app::addSimCommands(app);
  const auto sweepCommands = app::addSweepCommands(*app.get_subcommand("experiment"));
  const auto bagCommands = app::addBagCommands(app);
  const auto costmapCommands = app::addCostmapCommands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e) == 0 ? 0 : kExitInvalid;
    // --json anywhere on the line: the usage error as the JSON error envelope too.
    if (code != 0 && std::any_of(argv + 1, argv + argc, [](const char* a) { return std::string_view(a) == "--json"; }))
      std::cout << app::errorJson(e.what(), code) << "\n";
    return code;
  }
  app::jsonErrors() = jsonOut;
  if (auto bad = app::nonFiniteOption(app)) return fail(*bad);
  core::LogLevel level;
  if (!core::parseLogLevel(logLevel, level)) return fail("--log-level: expected error, warn, info or debug, got '" + logLevel + "'");
  core::setLogLevel(level);

  try {
    if (*plan) {
      for (const CLI::Option* opt : plan->get_options())
        if (opt->count() > 0) po.given.insert(opt->get_name());
      return runPlan(po, jsonOut);
    }
    if (const int code = app::runLearnCommands(*learnCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runSimCommands(*simCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runSweepCommands(*sweepCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runBagCommands(*bagCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runCostmapCommands(*costmapCommands, jsonOut); code >= 0) return code;
    if (*vehicleShow) return runVehicleShow(vehicleUrdf, vehicleLimits, vehiclePng, jsonOut);
    if (*gen) {
      if (!go.limits.empty() && go.vehicle.empty()) return fail("--limits needs --vehicle");
      if (!go.vehicle.empty() && genModel->count() > 0)
        return fail("--model and --vehicle: give one; the vehicle's drive sets the model");
      auto model = primitives::parseDriveModel(go.model);
      if (!model) return fail("--model: " + model.error().message);
      primitives::GeneratorParams gp;
      gp.model = *model;
      gp.resolution_m = go.resolution;
      gp.headingCount = go.headings;
      gp.gridAlignedHeadings = !go.uniform;
      gp.turningRadius_m = go.turningRadius;
      gp.maxLength_m = go.maxLength;
      gp.reverseCostMultiplier = go.reverseCost;
      gp.turnInPlaceCostMultiplier = go.turnInPlaceCost;
      std::optional<primitives::Vehicle> vehicle;
      if (!go.vehicle.empty()) {
        auto v = loadVehicleWarn(go.vehicle, go.limits);
        if (!v) return fail(v.error().message);
        const double r = v->limits.minTurningRadius_m;
        if (genRadius->count() > 0 && r > 0 && go.turningRadius < r)
          return fail("--turning-radius: expected >= the vehicle's minimum turning radius " + std::to_string(r) +
                      " m, got " + std::to_string(go.turningRadius));
        vehicle = std::move(*v);
      }
      auto set = vehicle ? primitives::generateVehiclePrimitives(*vehicle, gp) : primitives::generatePrimitives(gp);
      if (!set) return fail(set.error().message);
      if (vehicle && genRadius->count() > 0 && vehicle->limits.minTurningRadius_m > 0 &&
          go.turningRadius > vehicle->limits.minTurningRadius_m) {
        // A wider radius than the vehicle needs was asked for: regenerate at it.
        primitives::Vehicle wider = *vehicle;
        wider.limits.minTurningRadius_m = go.turningRadius;
        set = primitives::generateVehiclePrimitives(wider, gp);
        if (!set) return fail(set.error().message);
      }
      if (auto s = primitives::writePrimitiveFile(*set, go.out); !s) return fail(s.error().message);
      const auto report = primitives::checkPrimitiveSet(
          *set, vehicle ? vehicle->feasibilityLimits() : primitives::vehicleLimitsFor(gp));
      printSetSummary(*set, jsonOut);
      if (vehicle && !jsonOut)
        std::cout << "  vehicle " << vehicle->name << ": drive " << primitives::toString(vehicle->drive)
                  << ", model " << primitives::toString(primitives::generatorParamsFor(*vehicle, gp).model)
                  << ", turning radius " << set->minTurningRadius_m.value_or(0.0) << " m\n";
      if (!jsonOut) std::cout << "  feasibility: " << report.summary() << "\n  written to " << go.out << "\n";
      return report.feasible() ? kExitOk : kExitInfeasible;
    }
    if (*check) {
      auto set = primitives::readPrimitiveFile(checkFile);
      if (!set) return fail(set.error().message);
      printSetSummary(**set, jsonOut);
      return kExitOk;
    }
    if (*convert) {
      auto set = primitives::readPrimitiveFile(convertIn);
      if (!set) return fail(set.error().message);
      if (auto s = primitives::writePrimitiveFile(**set, convertOut); !s) return fail(s.error().message);
      if (!jsonOut) std::cout << convertIn << " -> " << convertOut << ": " << (*set)->size() << " primitives\n";
      return kExitOk;
    }
    if (*feas) {
      if (feasPrims.empty() == feasPath.empty()) return fail("feasibility: give exactly one of --primitives or --path");
      limits.reverseAllowed = !noReverse;
      limits.turnInPlaceAllowed = !noTurnInPlace;
      if (!feasLimits.empty() && feasVehicle.empty()) return fail("--limits needs --vehicle");
      if (!feasMap.empty() && (feasVehicle.empty() || feasPath.empty()))
        return fail("--map needs --vehicle (the footprint) and --path");
      std::optional<primitives::Vehicle> vehicle;
      if (!feasVehicle.empty()) {
        if (feasRadius->count() > 0 || noReverse || noTurnInPlace)
          return fail("--vehicle sets the limits: give it or --min-turning-radius / --no-reverse / --no-turn-in-place");
        auto v = loadVehicleWarn(feasVehicle, feasLimits);
        if (!v) return fail(v.error().message);
        const double tolerance = limits.headingTolerance_rad;
        limits = v->feasibilityLimits();
        limits.headingTolerance_rad = tolerance;
        vehicle = std::move(*v);
      }
      primitives::FeasibilityReport report;
      if (!feasPrims.empty()) {
        auto set = primitives::readPrimitiveFile(feasPrims);
        if (!set) return fail(set.error().message);
        report = primitives::checkPrimitiveSet(**set, limits);
      } else {
        auto traj = core::readTrajectoryCsv(feasPath);
        if (!traj) return fail(traj.error().message);
        report = primitives::checkPath(traj->poses, traj->hasTheta, limits);
        if (!feasMap.empty()) {
          auto map = costlayers::readRosMap(feasMap);
          if (!map) return fail(map.error().message);
          core::Grid<std::uint8_t> occupied(map->occupancy.geometry(), 0);
          for (std::size_t i = 0; i < occupied.size(); ++i)
            occupied[i] = map->occupancy[i] >= map->occupiedThreshold ? 1 : 0;  // NaN (unknown) is not occupied
          auto checker = primitives::CollisionChecker::create(vehicle->footprint);
          if (!checker) return fail(feasVehicle + ": " + checker.error().message);
          checker->setObstacles(occupied);
          for (const auto& p : traj->poses)
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || (traj->hasTheta && !std::isfinite(p.theta)))
              return fail(feasPath + ": a pose is not finite: the collision check needs finite poses");
          const auto poses = traj->hasTheta ? traj->poses : primitives::headingsFromTravel(traj->poses);
          primitives::appendCollisionViolations(*checker, poses, report);
        }
      }
      if (jsonOut) {
        json v = json::array();
        for (const auto& x : report.violations)
          v.push_back({{"type", primitives::toString(x.type)},
                       {"primitive_id", x.primitiveId},
                       {"start_heading", x.startHeading},
                       {"pose_index", x.poseIndex},
                       {"x", x.pose.x},
                       {"y", x.pose.y},
                       {"value", x.value},
                       {"limit", x.limit},
                       {"message", x.message}});
        std::cout << json{{"latnav_version", kVersion}, {"feasible", report.feasible()}, {"violations", v}}.dump(2) << "\n";
      } else {
        std::cout << report.summary() << "\n";
      }
      return report.feasible() ? kExitOk : kExitInfeasible;
    }
    if (*profCheck) {
      auto p = navstack::loadProfile(profileFile);
      if (!p) return fail(p.error().message);
      if (jsonOut) {
        json layers = json::array();
        for (const auto& l : p->layers) layers.push_back({{"name", l.name}, {"type", l.type}});
        json j{{"latnav_version", kVersion}, {"profile", p->name}, {"valid", true}, {"layers", layers},
               {"notes", p->notes}, {"footprint_vertices", p->footprint.vertices().size()}};
        if (p->vehicle)
          j["vehicle"] = {{"name", p->vehicle->name}, {"urdf", p->vehicle->urdfPath},
                          {"limits", p->vehicle->limitsPath}, {"drive", primitives::toString(p->vehicle->drive)}};
        if (p->generate)
          j["primitives"] = {{"model", primitives::toString(p->generate->model)},
                             {"turning_radius_m", p->generate->turningRadius_m}};
        std::cout << j.dump(2) << "\n";
      } else {
        std::cout << profileFile << ": profile '" << p->name << "' is valid: " << p->layers.size() << " layers (";
        for (std::size_t i = 0; i < p->layers.size(); ++i) std::cout << (i ? ", " : "") << p->layers[i].name;
        std::cout << "), planner " << lattice::toString(p->planner.algorithm) << "\n";
        if (p->vehicle)
          std::cout << "vehicle: " << p->vehicle->name << " (" << primitives::toString(p->vehicle->drive) << ", from "
                    << p->vehicle->urdfPath << "): footprint of " << p->footprint.vertices().size() << " vertices"
                    << (p->generate ? std::string(", primitives ") + primitives::toString(p->generate->model) +
                                          " at turning radius " + shortNumber(p->generate->turningRadius_m) + " m"
                                    : std::string())
                    << "\n";
        for (const std::string& note : p->notes) std::cout << "note: " << note << "\n";
      }
      return kExitOk;
    }
    if (*bench) {
      if (bo.dataDir.empty()) {
        if (const char* d = std::getenv("LATNAV_DATA")) {
          bo.dataDir = d;
        } else {
          // The documented layout: ../shared/data beside the clone (or beside the working directory).
          namespace stdfs = std::filesystem;
          for (const stdfs::path& p : {stdfs::path(LATNAV_SOURCE_ROOT) / ".." / "shared" / "data",
                                       stdfs::path("..") / "shared" / "data"})
            if (stdfs::exists(p / "sbpl" / "mprim" / "pr2.mprim")) {
              bo.dataDir = stdfs::weakly_canonical(p).string();
              core::logInfo("bench: data from " + bo.dataDir + " (no --data, no LATNAV_DATA)");
              break;
            }
        }
      }
      std::ofstream file;
      if (!benchOut.empty()) {
        file.open(benchOut, std::ios::app);
        if (!file) return fail("--out: cannot open '" + benchOut + "' for appending");
      }
      bo.planners.clear();
      for (std::size_t at = 0; !benchPlanners.empty() && at <= benchPlanners.size();) {
        const std::size_t comma = std::min(benchPlanners.find(',', at), benchPlanners.size());
        const std::string name = benchPlanners.substr(at, comma - at);
        if (name.empty()) return fail("--planners: expected comma-separated planner names, got '" + benchPlanners + "'");
        bo.planners.push_back(name);
        at = comma + 1;
      }
      // Progress on stderr (stdout holds the JSON lines): a bar on a terminal, plain lines otherwise.
      core::Progress progress(std::cerr, "bench", core::Progress::stderrIsTerminal());
      if (level != core::LogLevel::Error) {
        bo.progress = [&](const std::string& m) { progress.message("bench: " + m); };
        bo.progressCount = [&](std::size_t done, std::size_t total) { progress.count(done, total); };
      }
      auto s = navstack::runBench(bo, std::cout, benchOut.empty() ? nullptr : &file);
      progress.finish();
      return s ? kExitOk : fail(s.error().message);
    }
    if (*demo) {
      auto report = navstack::runDemo(dem);
      if (!report) return fail(report.error().message);
      std::cout << (jsonOut ? report->json : report->table) << "\n";
      if (!jsonOut) std::cout << "pictures, plans and tables in " << dem.outputDir << "/\n";
      return report->allSolved ? kExitOk : 1;
    }
    if (*mapBuild) return runMapBuild(mo, jsonOut);
    if (*featuresBuild) {
      fo.scanTopicGiven = featuresBuild->count("--scan-topic") > 0;
      return runFeaturesBuild(fo, jsonOut);
    }
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return kExitInvalid;
}
