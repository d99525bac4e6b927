#include "Bench.hpp"

#include <nlohmann/json.hpp>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "latnav/baselines/GridPlanner.hpp"
#include "latnav/baselines/OmplPlanner.hpp"
#include "CliSupport.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Log.hpp"
#include "latnav/core/Progress.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/navstack/PlannerRegistry.hpp"
#include "latnav/lattice/SbplEnvironment.hpp"
#include "latnav/learn/Demonstration.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "Demo.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"

namespace latnav::app {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

//! One scenario's planning problem: the lattice environment and the scenario's own lattice
//! settings, and what the baselines need to plan on the same map.
struct Problem {
  std::shared_ptr<const core::CostGrid> grid;  //!< the baselines' map: lethal cells +inf
  std::shared_ptr<lattice::LatticeEnvironment> env;
  core::Polygon footprint;
  core::Pose2 start, goal;
  lattice::PlannerParams params;   //!< the scenario's lattice search
  double baseCostPerMeter = 1.0;   //!< the baselines' per-metre cost
  double turningRadius_m = 1.0;    //!< the OMPL planners' default
  double setupSeconds = 0.0;
  nlohmann::json info = nlohmann::json::object();  //!< extra fields of the JSON line
};

//! A budget scenario's run (suite "budget"): the JSON fields of one timed call under a budget.
using BudgetRun = std::function<core::Expected<nlohmann::json>(const BenchOptions&)>;

struct Scenario {
  std::string name;
  std::string suite;
  bool needsData;
  std::function<core::Expected<Problem>(const BenchOptions&)> problem;
  BudgetRun budget = {};  //!< set for the budget suite (then `problem` is unused)
};

//! A planner of a bench run: the scenario's lattice search, a baseline, or a profile's planner.
struct PlannerSpec {
  std::string name;
  navstack::Profile::PlannerKind kind = navstack::Profile::PlannerKind::Lattice;
  std::string registryName = "lattice";  //!< its name in navstack::PlannerRegistry
  bool scenarioLattice = true;  //!< Lattice: the scenario's own params (else `lattice`)
  lattice::PlannerParams lattice;
  baselines::GridPlannerParams grid;
  baselines::OmplPlannerParams ompl;
  bool omplTurningRadiusGiven = false;  //!< else the scenario's
  std::string settings;         //!< one line for the OMPL log's common properties
};

lattice::PlannerParams astar() { return {}; }
lattice::PlannerParams euclideanAstar() {
  lattice::PlannerParams p;
  p.useDijkstraHeuristic = false;  // the same-run reference: A* with the Euclidean bound only
  return p;
}
lattice::PlannerParams backwardAstar() {
  lattice::PlannerParams p;
  p.backward = true;
  return p;
}
lattice::PlannerParams arastar(double eps, double timeLimit) {
  lattice::PlannerParams p;
  p.algorithm = lattice::PlannerParams::Algorithm::ARAStar;
  p.epsilon = eps;
  p.timeLimit_s = timeLimit;
  return p;
}

void record(const lattice::PlanResult& r, double setupSeconds, nlohmann::json& j) {
  j["status"] = lattice::toString(r.status);
  j["cost"] = r.plan.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.plan.cost);
  j["length_m"] = r.plan.empty() ? nlohmann::json(nullptr)
                                 : nlohmann::json(core::polylineLength(r.plan.densePoses.empty() ? r.plan.poses : r.plan.densePoses));
  j["epsilon"] = r.stats.epsilonReached;
  j["expansions"] = r.stats.expansions;
  j["generated"] = r.stats.generated;
  j["heuristic_cells"] = r.stats.heuristicCells;
  j["seconds"] = r.stats.seconds;
  j["setup_seconds"] = setupSeconds;
  j["first_solution_seconds"] = r.stats.firstSolutionSeconds;
  j["expansions_per_second"] = r.stats.seconds > 0 ? static_cast<double>(r.stats.expansions) / r.stats.seconds : 0.0;
  nlohmann::json its = nlohmann::json::array();
  for (const auto& it : r.stats.iterations)
    its.push_back({{"epsilon", it.epsilon}, {"cost", it.cost}, {"expansions", it.expansions}, {"seconds", it.seconds}});
  j["iterations"] = its;
}

//! The baselines' map: the environment's grid with the cells the lattice planner treats as
//! obstacles (SBPL mode: >= the obstacle or inscribed threshold) set to +inf.
std::shared_ptr<const core::CostGrid> baselineGrid(const core::CostGrid& grid, const lattice::CostMode& mode) {
  auto out = std::make_shared<core::CostGrid>(grid);
  if (mode.kind == lattice::CostMode::Kind::SbplCompatible) {
    const float lethal = std::min(mode.sbpl.obstacleThreshold, mode.sbpl.inscribedThreshold);
    for (auto& v : out->values())
      if (v >= lethal) v = std::numeric_limits<float>::infinity();
  }
  return out;
}

core::Expected<Problem> sbplProblem(const BenchOptions& o, const std::string& envName, const std::string& mprim,
                                    lattice::PlannerParams params, bool footprint) {
  const auto t0 = Clock::now();
  auto file = lattice::readSbplEnvironment(o.dataDir + "/sbpl/nav3d/" + envName);
  if (!file) return file.error();
  auto prims = primitives::readMprimFile(o.dataDir + "/sbpl/mprim/" + mprim);
  if (!prims) return prims.error();
  Problem p;
  p.footprint = footprint ? core::Polygon::rectangle(-0.05, 0.05, -0.03, 0.03) : core::Polygon{};
  const auto mode = lattice::CostMode::sbplMode(file->params);
  auto env = lattice::LatticeEnvironment::create(file->costs, *prims, p.footprint, mode);
  if (!env) return env.error();
  p.env = std::make_shared<lattice::LatticeEnvironment>(std::move(*env));
  p.grid = baselineGrid(*file->costs, mode);
  p.start = file->start;
  p.goal = file->goal;
  p.params = params;
  p.turningRadius_m = 10.0 * file->costs->resolution();
  p.setupSeconds = since(t0);
  return p;
}

// The Willow Garage building (0.1 m) upsampled 4x to 0.025 m: 2264 x 2432 cells, pr2.mprim's
// 16 headings, integral cost mode, unknown space lethal, from the top-left wing to the bottom.
core::Expected<Problem> willowProblem(const BenchOptions& o, lattice::PlannerParams params) {
  const auto t0 = Clock::now();
  auto map = io::readRosMap(o.dataDir + "/maps/willow-2010-02-18-0.10.yaml");
  if (!map) return map.error();
  io::RosMap::CostParams cp;
  cp.unknownCost = std::numeric_limits<float>::infinity();
  auto grid = std::make_shared<core::CostGrid>(io::upsample(map->toCostGrid(cp), 4));
  auto prims = primitives::readMprimFile(o.dataDir + "/sbpl/mprim/pr2.mprim");
  if (!prims) return prims.error();
  const auto mode = lattice::CostMode::integralMode({1.0, 0.5});
  auto env = lattice::LatticeEnvironment::create(grid, *prims, {}, mode);
  if (!env) return env.error();
  Problem p;
  p.env = std::make_shared<lattice::LatticeEnvironment>(std::move(*env));
  p.grid = grid;
  p.start = core::Pose2{16.05, 56.25, 0.0};
  p.goal = core::Pose2{26.55, 4.75, -core::kPi / 2};
  p.params = params;
  p.turningRadius_m = 0.5;
  p.info["cells"] = {grid->width(), grid->height()};
  p.setupSeconds = since(t0);
  return p;
}

core::Expected<Problem> demoProblem(lattice::PlannerParams params) {
  const auto t0 = Clock::now();
  DemoOptions o;
  auto grid = std::make_shared<core::CostGrid>(makeDemoSite(o));
  primitives::GeneratorParams gp;
  gp.resolution_m = o.resolution_m;
  gp.turnInPlaceCostMultiplier = 2.0;
  auto prims = primitives::generatePrimitives(gp);
  if (!prims) return prims.error();
  auto set = std::make_shared<const primitives::MotionPrimitiveSet>(std::move(*prims));
  Problem p;
  p.footprint = core::Polygon::rectangle(-0.35, 0.35, -0.25, 0.25);
  auto env = lattice::LatticeEnvironment::create(grid, set, p.footprint, lattice::CostMode::integralMode({1.0, 0.5}));
  if (!env) return env.error();
  p.env = std::make_shared<lattice::LatticeEnvironment>(std::move(*env));
  p.grid = grid;
  p.start = core::Pose2{3.0, 3.0, 0.0};
  p.goal = core::Pose2{o.width_m - 3.0, o.height_m - 3.0, core::kPi / 2};
  p.params = params;
  p.turningRadius_m = gp.turningRadius_m;
  p.setupSeconds = since(t0);
  return p;
}

// ---- The budget suite (issue 19): one call under a time budget each, timed from outside; the
// line gives the budget, the measured wall time, their ratio, the status and whether the wall time
// is within the target (10 % + 50 ms over the budget).

nlohmann::json budgetFields(double budget_s, double wall_s, const std::string& status) {
  return {{"budget_s", budget_s},
          {"wall_s", wall_s},
          {"ratio", wall_s / budget_s},
          {"budget_status", status},
          {"within_budget", wall_s <= 1.1 * budget_s + 0.05}};
}

//! The lattice planner on a scenario's problem with a time limit: the planner's whole call (the
//! heuristic's set-up included) is timed.
core::Expected<nlohmann::json> latticeBudget(core::Expected<Problem> problem, double budget_s) {
  if (!problem) return problem.error();
  lattice::LatticePlanner planner(*problem->env);
  const auto t0 = Clock::now();
  const lattice::PlanResult r = planner.plan(problem->start, problem->goal, problem->params);
  const double wall = since(t0);
  nlohmann::json j = problem->info;
  record(r, problem->setupSeconds, j);
  j["result_poses"] = r.plan.poses.size();
  j.update(budgetFields(budget_s, wall, lattice::toString(r.status)));
  return j;
}

// The training of TrainBudgetTest (tests/learn): an 800 x 800 site at 0.5 m, two binary maps with
// one blurred copy each (road: diagonal bands, grass: a checkerboard of 23-cell squares), three
// straight demonstrations across it, zero initial weights, l2 0.1.
core::Expected<nlohmann::json> trainingBudget(double budget_s) {
  constexpr int kSize = 800;
  const core::GridGeometry g{kSize, kSize, 0.5, {0.0, 0.0}};
  const auto t0 = Clock::now();
  perception::BinaryMaps maps;
  maps["road"] = core::Grid<std::uint8_t>(g, 0);
  maps["grass"] = core::Grid<std::uint8_t>(g, 0);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      maps["road"](x, y) = ((x + y) / 37) % 3 == 0;
      maps["grass"](x, y) = ((x / 23) + (y / 23)) % 2 == 0 && ((x + y) / 37) % 3 != 0;
    }
  perception::FeatureSet set;
  set.name = "budget";
  for (const auto& [source, radius] : {std::pair<std::string, double>{"road", 2.0}, {"grass", 3.0}}) {
    perception::FeatureMapSpec spec;
    spec.source = source;
    spec.radii = {radius};
    set.maps.push_back(spec);
  }
  auto built = perception::buildFeatureStack(set, maps);
  if (!built) return built.error();
  auto stack = std::make_shared<const perception::FeatureStack>(std::move(*built));
  const core::Grid<std::uint8_t> lethal(g, 0);
  std::vector<learn::Demonstration> demos;
  const int lo = 5, hi = kSize - 6;
  for (int d = 0; d < 3; ++d) {
    std::vector<core::CellIndex> cells;
    for (int i = 0; i <= hi - lo; ++i)
      cells.push_back(d == 0 ? core::CellIndex{lo + i, lo + i}
                             : d == 1 ? core::CellIndex{lo + i, kSize / 2} : core::CellIndex{hi - i, lo + i});
    auto demo = learn::makeDemonstrationFromCells("line" + std::to_string(d), std::move(cells), stack, lethal);
    if (!demo) return demo.error();
    demos.push_back(std::move(*demo));
  }
  const double setup = since(t0);
  learn::TrainOptions options;
  options.l2 = 0.1;
  const std::vector<double> theta0(stack->names().size(), 0.0);
  const auto t1 = Clock::now();
  auto r = learn::trainMaxEnt(demos, theta0, options, core::StopCondition::afterSeconds(budget_s));
  const double wall = since(t1);
  if (!r) return r.error();
  nlohmann::json j = {{"cells", {kSize, kSize}},
                      {"status", learn::toString(r->status)},
                      {"message", r->message},
                      {"evaluations", r->evaluations},
                      {"iterations", r->history.size()},
                      {"weights", r->theta.size()},
                      {"setup_seconds", setup},
                      {"seconds", wall}};
  if (std::isfinite(r->logLikelihood)) j["log_likelihood"] = r->logLikelihood;
  j.update(budgetFields(budget_s, wall, learn::toString(r->status)));
  return j;
}

void addBudgetScenarios(std::vector<Scenario>& s);

std::vector<Scenario> scenarios() {
  std::vector<Scenario> s;
  auto sbpl = [&](std::string name, std::string env, std::string mprim, lattice::PlannerParams p, bool fp) {
    s.push_back({std::move(name), "sbpl", true,
                 [=](const BenchOptions& o) { return sbplProblem(o, env, mprim, p, fp); }});
  };
  sbpl("sbpl/env1+pr2/astar", "env1.cfg", "pr2.mprim", astar(), false);
  sbpl("sbpl/cubicle+pr2/astar-euclidean", "cubicle-25mm-inflated-env.cfg", "pr2.mprim", euclideanAstar(), false);
  sbpl("sbpl/cubicle+pr2/astar", "cubicle-25mm-inflated-env.cfg", "pr2.mprim", astar(), false);
  sbpl("sbpl/cubicle+pr2/astar-backward", "cubicle-25mm-inflated-env.cfg", "pr2.mprim", backwardAstar(), false);
  sbpl("sbpl/cubicle+pr2/astar+footprint", "cubicle-25mm-inflated-env.cfg", "pr2.mprim", astar(), true);
  sbpl("sbpl/cubicle+pr2/arastar3", "cubicle-25mm-inflated-env.cfg", "pr2.mprim", arastar(3.0, 0.0), false);
  sbpl("sbpl/env2+pr2_10cm/astar-euclidean", "env2.cfg", "pr2_10cm.mprim", euclideanAstar(), false);
  sbpl("sbpl/env2+pr2_10cm/astar", "env2.cfg", "pr2_10cm.mprim", astar(), false);
  sbpl("sbpl/env2+pr2_10cm/astar-backward", "env2.cfg", "pr2_10cm.mprim", backwardAstar(), false);
  sbpl("sbpl/env2+pr2_10cm/arastar3", "env2.cfg", "pr2_10cm.mprim", arastar(3.0, 0.0), false);
  s.push_back({"willow4x+pr2/astar", "willow", true, [](const BenchOptions& o) {
                 auto p = astar();
                 p.timeLimit_s = 20.0;
                 return willowProblem(o, p);
               }});
  s.push_back({"willow4x+pr2/arastar3", "willow", true,
               [](const BenchOptions& o) { return willowProblem(o, arastar(3.0, 20.0)); }});
  s.push_back({"willow4x+pr2/arastar3-euclidean", "willow", true, [](const BenchOptions& o) {
                 auto p = arastar(3.0, 20.0);
                 p.useDijkstraHeuristic = false;
                 return willowProblem(o, p);
               }});
  s.push_back({"demo/astar", "demo", false, [](const BenchOptions&) { return demoProblem(astar()); }});
  s.push_back({"demo/arastar3", "demo", false, [](const BenchOptions&) { return demoProblem(arastar(3.0, 10.0)); }});
  addBudgetScenarios(s);
  return s;
}

void addBudgetScenarios(std::vector<Scenario>& s) {
  const auto limited = [](lattice::PlannerParams p, double budget_s) {
    p.timeLimit_s = budget_s;
    return p;
  };
  s.push_back({"budget/willow4x+pr2/astar-0.2s", "budget", true, {}, [=](const BenchOptions& o) {
                 return latticeBudget(willowProblem(o, limited(astar(), 0.2)), 0.2);
               }});
  s.push_back({"budget/env2+pr2_10cm/astar-0.02s", "budget", true, {}, [=](const BenchOptions& o) {
                 return latticeBudget(sbplProblem(o, "env2.cfg", "pr2_10cm.mprim", limited(astar(), 0.02), false), 0.02);
               }});
  s.push_back({"budget/env2+pr2_10cm/arastar3-0.02s", "budget", true, {}, [=](const BenchOptions& o) {
                 return latticeBudget(sbplProblem(o, "env2.cfg", "pr2_10cm.mprim", arastar(3.0, 0.02), false), 0.02);
               }});
  s.push_back({"budget/train800x800-2s", "budget", false, {},
               [](const BenchOptions&) { return trainingBudget(2.0); }});
}

//! The planners of the options: names, then profiles. Errors name the option and the value.
core::Expected<std::vector<PlannerSpec>> plannerSpecs(const BenchOptions& o) {
  std::vector<PlannerSpec> specs;
  auto space = baselines::parseOmplSpace(o.omplSpace);
  if (!space) return core::makeError("bench: --ompl-space: " + space.error().message);
  if (!(o.timeLimit_s >= 0.0) || !std::isfinite(o.timeLimit_s))
    return core::makeError("bench: --time-limit: expected seconds >= 0, got " + std::to_string(o.timeLimit_s));
  if (!(o.turningRadius_m >= 0.0) || !std::isfinite(o.turningRadius_m))
    return core::makeError("bench: --turning-radius: expected metres >= 0 (0: the scenario's), got " +
                           std::to_string(o.turningRadius_m));
  std::vector<std::string> names = o.planners;
  if (names.empty() && o.profiles.empty()) names = {"lattice"};
  for (const auto& name : names) {
    PlannerSpec sp;
    sp.name = name;
    const auto kind = navstack::builtinPlannerKind(name);
    if (name == "lattice") {
      sp.settings = "the scenario's lattice search";
    } else if (kind == navstack::PlannerKind::Grid) {
      sp.kind = navstack::Profile::PlannerKind::Grid;
      sp.registryName = name;
      sp.grid.useHeuristic = name == "grid";
      sp.grid.timeLimit_s = o.timeLimit_s;
      sp.settings = std::string("8-connected ") + (name == "grid" ? "A*" : "Dijkstra");
    } else if (kind == navstack::PlannerKind::Ompl) {
      const auto alg = baselines::parseOmplAlgorithm(name);
      sp.kind = navstack::Profile::PlannerKind::Ompl;
      sp.registryName = name;
      sp.ompl.algorithm = *alg;
      sp.ompl.space = *space;
      if (const std::string why = baselines::omplSpaceConflict(*alg, *space); !why.empty())
        return core::makeError("bench: --planners " + name + " with --ompl-space " + baselines::toString(*space) + ": " + why);
      sp.ompl.timeLimit_s = o.timeLimit_s > 0.0 ? o.timeLimit_s : 1.0;
      sp.ompl.maxIterations = o.maxIterations;
      sp.omplTurningRadiusGiven = o.turningRadius_m > 0.0;
      if (sp.omplTurningRadiusGiven) sp.ompl.turningRadius_m = o.turningRadius_m;
      sp.settings = name + " in " + baselines::toString(*space);
    } else {
      return core::makeError("bench: --planners: expected lattice, grid, dijkstra, rrtstar, bitstar or prmstar, got '" +
                             name + "'");
    }
    specs.push_back(sp);
  }
  for (const auto& file : o.profiles) {
    auto profile = navstack::loadProfile(file);
    if (!profile) return core::makeError("bench: --profiles: " + profile.error().message);
    PlannerSpec sp;
    sp.name = profile->name;
    sp.kind = profile->plannerKind;
    if (sp.kind != navstack::Profile::PlannerKind::Lattice) sp.registryName = profile->plannerName;
    sp.scenarioLattice = false;
    sp.lattice = profile->planner;
    sp.grid = profile->grid;
    sp.ompl = profile->ompl;
    sp.omplTurningRadiusGiven = true;
    sp.settings = "profile " + file + " (planner.algorithm " + profile->plannerName + ")";
    specs.push_back(sp);
  }
  for (std::size_t i = 0; i < specs.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (specs[i].name == specs[k].name)
        return core::makeError("bench: planner '" + specs[i].name + "' given twice (--planners and --profiles names must differ)");
  return specs;
}

//! Runs one planner on a scenario's problem; fills the JSON object of the run.
void runPlanner(const Scenario& sc, const PlannerSpec& sp, const BenchOptions& o, int rep, nlohmann::json& j) {
  if (sc.budget) {  // latnav's own planner and trainer under their budgets; no baselines
    if (!(sp.kind == navstack::Profile::PlannerKind::Lattice && sp.scenarioLattice))
      return void(j["skipped"] = "a budget scenario runs latnav's own planner or trainer (planner lattice) only");
    auto r = sc.budget(o);
    if (!r) return void(j["error"] = r.error().message);
    j.update(*r);
    return;
  }
  auto problem = sc.problem(o);
  if (!problem) return void(j["error"] = problem.error().message);
  const Problem& p = *problem;
  for (const auto& [k, v] : p.info.items()) j[k] = v;
  navstack::PlannerConfig config;
  config.lattice = sp.scenarioLattice ? p.params : sp.lattice;
  config.grid = sp.grid;
  config.ompl = sp.ompl;
  if (!sp.omplTurningRadiusGiven) config.ompl.turningRadius_m = p.turningRadius_m;
  config.ompl.baseCostPerMeter = p.baseCostPerMeter;
  const std::uint32_t seed = o.seed + static_cast<std::uint32_t>(rep);
  if (sp.kind == navstack::Profile::PlannerKind::Ompl) baselines::OmplPlanner::setRandomSeed(seed);  // a fresh child: takes effect
  auto planner = navstack::PlannerRegistry::builtins().create(sp.registryName, {p.grid, p.env.get(), p.footprint}, config);
  if (!planner) return void(j["error"] = planner.error().message);
  const core::PlanResult r = (*planner)->plan(p.start, p.goal, core::StopCondition{});
  if (sp.kind == navstack::Profile::PlannerKind::Lattice) return record(r, p.setupSeconds, j);
  j["status"] = lattice::toString(r.status);
  j["message"] = r.message;
  j["cost"] = r.plan.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.plan.cost);
  j["length_m"] = r.plan.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.plan.length_m);
  if (sp.kind == navstack::Profile::PlannerKind::Grid) {
    j["expansions"] = r.stats.expansions;
    j["seconds"] = r.stats.seconds;
    j["setup_seconds"] = p.setupSeconds;
    j["first_solution_seconds"] = r.plan.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.stats.seconds);
    j["expansions_per_second"] = r.stats.seconds > 0 ? static_cast<double>(r.stats.expansions) / r.stats.seconds : 0.0;
    return;
  }
  j["seconds"] = r.stats.seconds;
  j["setup_seconds"] = p.setupSeconds;
  j["time_limit_s"] = config.ompl.timeLimit_s;
  j["turning_radius_m"] = config.ompl.turningRadius_m;
  j["seed"] = seed;
}

// ---- OMPL's benchmark log format (ompl_benchmark_statistics.py; the grammar is in OMPL's
// benchmark documentation): one experiment per scenario, one block per planner.

//! The run properties, in the order of every run line: name, type, and the JSON field.
struct LogProperty {
  const char* name;
  const char* type;
  const char* field;
};
const std::vector<LogProperty>& logProperties() {
  static const std::vector<LogProperty> props = {
      {"time", "REAL", "seconds"},
      {"memory", "REAL", "peak_rss_mb"},
      {"solved", "BOOLEAN", ""},
      {"approximate solution", "BOOLEAN", ""},
      {"status", "ENUM", "status"},
      {"solution cost", "REAL", "cost"},
      {"solution length", "REAL", "length_m"},
      {"expansions", "INTEGER", "expansions"},
      {"first solution time", "REAL", "first_solution_seconds"},
      {"setup time", "REAL", "setup_seconds"},
      {"epsilon", "REAL", "epsilon"},
  };
  return props;
}

const std::vector<lattice::PlannerStatus>& allStatuses() {
  using S = lattice::PlannerStatus;
  static const std::vector<S> all = {S::Solved, S::Approximate, S::Timeout, S::StartInCollision,
                                     S::GoalInCollision, S::NoPath, S::InvalidInput};
  return all;
}

std::string logNumber(const nlohmann::json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number()) {  // the JSON line's own text of the number (shortest round trip)
    const double d = v.get<double>();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
    return v.dump();
  }
  return "";
}

std::string logValue(const LogProperty& prop, const nlohmann::json& run) {
  const bool hasStatus = run.contains("status") && run["status"].is_string();
  const std::string status = hasStatus ? run["status"].get<std::string>() : "";
  const std::string name = prop.name;
  if (name == "solved") return hasStatus ? ((status == "solved" || status == "approximate") ? "1" : "0") : "0";
  if (name == "approximate solution") return hasStatus ? (status == "approximate" ? "1" : "0") : "0";
  if (name == "status") {
    const auto& all = allStatuses();
    for (std::size_t i = 0; i < all.size(); ++i)
      if (status == lattice::toString(all[i])) return std::to_string(i);
    return std::to_string(all.size() - 1);  // errors count as invalid input
  }
  if (!run.contains(prop.field)) return "";
  return logNumber(run[prop.field]);
}

struct ScenarioLog {
  std::string scenario;
  std::string date;
  double seconds = 0.0;
  std::vector<std::pair<const PlannerSpec*, std::vector<nlohmann::json>>> planners;
};

std::string logDate() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string hostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "unknown";
  std::string h(buf);
  for (char& c : h)
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  return h;
}

std::string omplLogText(const ScenarioLog& log, const BenchOptions& o) {
  std::ostringstream t;
  t << "OMPL version " << baselines::omplVersion() << "\n";
  std::string experiment = log.scenario;
  for (char& c : experiment)
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  t << "Experiment " << experiment << "\n";
  t << "Running on " << hostName() << "\n";
  t << "Starting at " << log.date << "\n";
  t << "<<<|\nlatnav " << kVersion << " bench: scenario " << log.scenario << ", suite " << o.suite << ", "
    << log.planners.size() << " planners on the same map, footprint, start and goal\n|>>>\n";
  t << "<<<|\n|>>>\n";
  t << o.seed << " is the random seed\n";
  double limit = 0.0;
  for (const auto& [spec, runs] : log.planners) {
    if (spec->kind == navstack::Profile::PlannerKind::Ompl) limit = std::max(limit, spec->ompl.timeLimit_s);
    if (spec->kind == navstack::Profile::PlannerKind::Grid) limit = std::max(limit, spec->grid.timeLimit_s);
    for (const auto& r : runs)
      if (r.contains("time_limit_s") && r["time_limit_s"].is_number()) limit = std::max(limit, r["time_limit_s"].get<double>());
  }
  t << limit << " seconds per run\n";
  t << 0 << " MB per run\n";
  t << o.repeat << " runs per planner\n";
  t << log.seconds << " seconds spent to collect the data\n";
  t << "1 enum types\nstatus";
  for (const auto s : allStatuses()) t << "|" << lattice::toString(s);
  t << "\n";
  t << log.planners.size() << " planners\n";
  for (const auto& [spec, runs] : log.planners) {
    t << spec->name << "\n";
    t << "1 common properties\n";
    std::string settings = spec->settings;
    for (char& c : settings)
      if (c == '\n') c = ' ';
    t << "settings = " << settings << "\n";
    t << logProperties().size() << " properties for each run\n";
    for (const auto& prop : logProperties()) t << prop.name << " " << prop.type << "\n";
    t << runs.size() << " runs\n";
    for (const auto& run : runs) {
      for (const auto& prop : logProperties()) t << logValue(prop, run) << "; ";
      t << "\n";
    }
    t << ".\n";
  }
  return t.str();
}

std::string scenarioSlug(const std::string& name) {
  std::string s = name;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return s;
}

}  // namespace

std::vector<std::string> benchScenarioNames(const std::string& suite) {
  std::vector<std::string> names;
  for (const auto& s : scenarios())
    if (suite == "all" || s.suite == suite) names.push_back(s.name);
  return names;
}

core::Status runBench(const BenchOptions& o, std::ostream& out, std::ostream* copy) {
  if (o.suite != "all" && o.suite != "sbpl" && o.suite != "willow" && o.suite != "demo" && o.suite != "budget")
    return core::makeError("bench: --suite expected one of all, sbpl, willow, demo, budget, got '" + o.suite + "'");
  if (o.repeat < 1) return core::makeError("bench: --repeat expected >= 1, got " + std::to_string(o.repeat));
  auto specs = plannerSpecs(o);
  if (!specs) return specs.error();
  std::vector<ScenarioLog> logs;
  std::size_t selected = 0, needData = 0;
  const auto wantedScenario = [&](const Scenario& sc) {
    return (o.suite == "all" || sc.suite == o.suite) && (o.filter.empty() || sc.name.find(o.filter) != std::string::npos);
  };
  std::size_t total = 0;
  for (const auto& sc : scenarios()) total += wantedScenario(sc);
  const std::size_t totalRuns = total * specs->size() * static_cast<std::size_t>(o.repeat);
  std::size_t runsDone = 0;
  const auto counted = [&] {
    if (o.progressCount) o.progressCount(++runsDone, totalRuns);
  };
  for (const auto& sc : scenarios()) {
    if (!wantedScenario(sc)) continue;
    ++selected;
    if (sc.needsData && o.dataDir.empty()) ++needData;
    ScenarioLog log;
    log.scenario = sc.name;
    log.date = logDate();
    const auto t0 = Clock::now();
    bool skipped = false;
    for (const PlannerSpec& spec : *specs) {
      std::vector<nlohmann::json> runs;
      for (int rep = 0; rep < o.repeat; ++rep) {
        nlohmann::json j = {{"scenario", sc.name}, {"planner", spec.name}, {"latnav_version", kVersion},
                            {"format_version", kFormatVersion}, {"repeat", rep}};
        if (sc.needsData && o.dataDir.empty()) {
          j["skipped"] = "needs --data (or LATNAV_DATA): ../shared/data";
          out << j.dump() << std::endl;
          if (copy) *copy << j.dump() << std::endl;
          skipped = true;
          counted();
          continue;
        }
        if (o.progress)
          o.progress(sc.name + ", " + spec.name + ", run " + std::to_string(rep + 1) + " of " +
                     std::to_string(o.repeat) + " (scenario " + std::to_string(selected) + " of " +
                     std::to_string(total) + ")");
        // Run in a child so that peak memory is this run's alone.
        int fds[2];
        if (::pipe(fds) != 0) return core::makeError("bench: pipe() failed");
        out.flush();
        const pid_t pid = ::fork();
        if (pid < 0) return core::makeError("bench: fork() failed");
        if (pid == 0) {
          ::close(fds[0]);
          nlohmann::json r = j;
          try {
            runPlanner(sc, spec, o, rep, r);
          } catch (const std::exception& e) {
            r["error"] = e.what();
          }
          const std::string text = r.dump();
          std::size_t done = 0;
          while (done < text.size()) {
            const ssize_t n = ::write(fds[1], text.data() + done, text.size() - done);
            if (n <= 0) break;
            done += static_cast<std::size_t>(n);
          }
          ::close(fds[1]);
          ::_exit(0);
        }
        ::close(fds[1]);
        std::string text;
        char buf[4096];
        ssize_t n;
        while ((n = ::read(fds[0], buf, sizeof buf)) > 0) text.append(buf, static_cast<std::size_t>(n));
        ::close(fds[0]);
        int status = 0;
        struct rusage usage {};
        ::wait4(pid, &status, 0, &usage);
        nlohmann::json r;
        try {
          r = nlohmann::json::parse(text);
        } catch (const nlohmann::json::exception&) {
          r = j;
          r["error"] = "the run crashed or was killed (exit status " + std::to_string(status) + ")";
        }
        r["peak_rss_mb"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
        out << r.dump() << std::endl;
        if (copy) *copy << r.dump() << std::endl;
        runs.push_back(std::move(r));
        counted();
      }
      log.planners.push_back({&spec, std::move(runs)});
    }
    log.seconds = since(t0);
    if (!skipped) logs.push_back(std::move(log));
  }
  if (selected == 0)
    return core::makeError("bench: no scenario of suite '" + o.suite + "' matches --filter '" + o.filter + "'");
  if (needData == selected)
    return core::makeError("bench: every scenario selected (" + std::to_string(selected) +
                           ") needs the shared data and none was found: give --data DIR (../shared/data) or set "
                           "LATNAV_DATA");
  if (!o.omplLog.empty()) {
    if (logs.empty()) return core::makeError("bench: --ompl-log " + o.omplLog + ": no scenario ran (nothing to write)");
    const fs::path base(o.omplLog);
    for (const auto& log : logs) {
      const fs::path file = logs.size() == 1 ? base
                                             : base.parent_path() / (base.stem().string() + "." + scenarioSlug(log.scenario) + ".log");
      if (auto s = core::writeFileAtomic(file.string(), omplLogText(log, o)); !s)
        return core::makeError("bench: --ompl-log: " + s.error().message);
    }
  }
  return core::Ok{};
}

struct BenchCommands {
  CLI::App* bench = nullptr;
  BenchOptions options;
  std::string out, planners;  // --out, --planners (comma-separated)
};

std::shared_ptr<BenchCommands> addBenchCommands(CLI::App& app) {
  auto c = std::make_shared<BenchCommands>();
  BenchOptions& bo = c->options;
  auto* bench = c->bench = app.add_subcommand("bench", "run benchmark scenarios, one JSON line per run");
  bench->add_option("--data", bo.dataDir, "../shared/data (default: $LATNAV_DATA)");
  bench->add_option("--suite", bo.suite, "all, sbpl, willow, demo or budget")->capture_default_str();
  bench->add_option("--filter", bo.filter, "only scenarios whose name contains this");
  bench->add_option("--repeat", bo.repeat, "runs per scenario and planner")->check(kWholeNumber)->capture_default_str();
  bench->add_option("--out", c->out, "also append the JSON lines to this file");
  bench->add_option("--planners", c->planners,
                    "comma-separated planners on every scenario's problem: lattice (the scenario's own search), grid, "
                    "dijkstra, rrtstar, bitstar, prmstar (default: lattice)");
  bench->add_option("--profiles", bo.profiles, "profile YAMLs whose planner (lattice or baseline) runs on every scenario");
  bench->add_option("--time-limit", bo.timeLimit_s, "the baselines' time budget per run [s] (0: grid unbounded, OMPL 1 s)")
      ->capture_default_str();
  bench->add_option("--max-iterations", bo.maxIterations, "OMPL planners: iterations at most (0: none)")->check(kWholeNumber)->capture_default_str();
  bench->add_option("--turning-radius", bo.turningRadius_m, "OMPL planners: turning radius [m] (0: the scenario's)")
      ->capture_default_str();
  bench->add_option("--ompl-space", bo.omplSpace, "OMPL planners: dubins or reeds_shepp")->capture_default_str();
  bench->add_option("--seed", bo.seed, "OMPL's random seed (run r uses seed + r)")->check(kWholeNumber)->capture_default_str();
  bench->add_option("--ompl-log", bo.omplLog,
                    "also write OMPL benchmark logs (ompl_benchmark_statistics.py, Planner Arena): this file, or "
                    "one per scenario beside it (FILE's stem.SCENARIO.log) when several run");
  return c;
}

namespace {

//! --data, else $LATNAV_DATA, else the documented layout: ../shared/data beside the clone (or
//! beside the working directory); empty when none has the data.
std::string benchDataDir(const std::string& given) {
  if (!given.empty()) return given;
  if (const char* d = std::getenv("LATNAV_DATA")) return d;
  for (const fs::path& p : {fs::path(LATNAV_SOURCE_ROOT) / ".." / "shared" / "data", fs::path("..") / "shared" / "data"})
    if (fs::exists(p / "sbpl" / "mprim" / "pr2.mprim")) {
      const std::string dir = fs::weakly_canonical(p).string();
      core::logInfo("bench: data from " + dir + " (no --data, no LATNAV_DATA)");
      return dir;
    }
  return {};
}

int runBenchCommand(const BenchCommands& c) {
  BenchOptions bo = c.options;
  bo.dataDir = benchDataDir(bo.dataDir);
  std::ofstream file;
  if (!c.out.empty()) {
    file.open(c.out, std::ios::app);
    if (!file) return fail("--out: cannot open '" + c.out + "' for appending");
  }
  bo.planners.clear();
  for (std::size_t at = 0; !c.planners.empty() && at <= c.planners.size();) {
    const std::size_t comma = std::min(c.planners.find(',', at), c.planners.size());
    const std::string name = c.planners.substr(at, comma - at);
    if (name.empty()) return fail("--planners: expected comma-separated planner names, got '" + c.planners + "'");
    bo.planners.push_back(name);
    at = comma + 1;
  }
  // Progress on stderr (stdout holds the JSON lines): a bar on a terminal, plain lines otherwise.
  core::Progress progress(std::cerr, "bench", core::Progress::stderrIsTerminal());
  if (core::logLevel() != core::LogLevel::Error) {
    bo.progress = [&](const std::string& m) { progress.message("bench: " + m); };
    bo.progressCount = [&](std::size_t done, std::size_t total) { progress.count(done, total); };
  }
  auto s = runBench(bo, std::cout, c.out.empty() ? nullptr : &file);
  progress.finish();
  return s ? kExitOk : fail(s.error().message);
}

}  // namespace

int runBenchCommands(const BenchCommands& c, bool /*jsonOut: the JSON lines are bench's only output*/) {
  if (*c.bench) return runBenchCommand(c);
  return -1;
}

}  // namespace latnav::app
