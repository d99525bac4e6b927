#include "latnav/navstack/Bench.hpp"

#include <nlohmann/json.hpp>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <memory>

#include "latnav/core/Version.hpp"
#include "latnav/costlayers/RosMap.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/lattice/SbplEnvironment.hpp"
#include "latnav/navstack/Demo.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"

namespace latnav::navstack {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Scenario {
  std::string name;
  std::string suite;
  bool needsData;
  // Fills the JSON object of one run; returns false with "error" set on failure.
  std::function<void(const BenchOptions&, nlohmann::json&)> run;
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

void runSbpl(const BenchOptions& o, const std::string& envName, const std::string& mprim, lattice::PlannerParams params,
             bool footprint, nlohmann::json& j) {
  const auto t0 = Clock::now();
  auto file = lattice::readSbplEnvironment(o.dataDir + "/sbpl/nav3d/" + envName);
  if (!file) return void(j["error"] = file.error().message);
  auto prims = primitives::readMprimFile(o.dataDir + "/sbpl/mprim/" + mprim);
  if (!prims) return void(j["error"] = prims.error().message);
  const core::Polygon fp = footprint ? core::Polygon::rectangle(-0.05, 0.05, -0.03, 0.03) : core::Polygon{};
  auto env = lattice::LatticeEnvironment::create(file->costs, *prims, fp, lattice::CostMode::sbplMode(file->params));
  if (!env) return void(j["error"] = env.error().message);
  const double setup = since(t0);
  lattice::LatticePlanner planner(*env);
  record(planner.plan(file->start, file->goal, params), setup, j);
}

// The Willow Garage building (0.1 m) upsampled 4x to 0.025 m: 2264 x 2432 cells, pr2.mprim's
// 16 headings, integral cost mode, unknown space lethal, from the top-left wing to the bottom.
void runWillow(const BenchOptions& o, lattice::PlannerParams params, nlohmann::json& j) {
  const auto t0 = Clock::now();
  auto map = costlayers::readRosMap(o.dataDir + "/maps/willow-2010-02-18-0.10.yaml");
  if (!map) return void(j["error"] = map.error().message);
  costlayers::RosMap::CostParams cp;
  cp.unknownCost = std::numeric_limits<float>::infinity();
  auto grid = std::make_shared<core::CostGrid>(costlayers::upsample(map->toCostGrid(cp), 4));
  auto prims = primitives::readMprimFile(o.dataDir + "/sbpl/mprim/pr2.mprim");
  if (!prims) return void(j["error"] = prims.error().message);
  auto env = lattice::LatticeEnvironment::create(grid, *prims, {}, lattice::CostMode::integralMode({1.0, 0.5}));
  if (!env) return void(j["error"] = env.error().message);
  const double setup = since(t0);
  lattice::LatticePlanner planner(*env);
  j["cells"] = {grid->width(), grid->height()};
  record(planner.plan(core::Pose2{16.05, 56.25, 0.0}, core::Pose2{26.55, 4.75, -core::kPi / 2}, params), setup, j);
}

void runDemoSite(lattice::PlannerParams params, nlohmann::json& j) {
  const auto t0 = Clock::now();
  DemoOptions o;
  auto grid = std::make_shared<core::CostGrid>(makeDemoSite(o));
  primitives::GeneratorParams gp;
  gp.resolution_m = o.resolution_m;
  gp.turnInPlaceCostMultiplier = 2.0;
  auto prims = primitives::generatePrimitives(gp);
  if (!prims) return void(j["error"] = prims.error().message);
  auto set = std::make_shared<const primitives::MotionPrimitiveSet>(std::move(*prims));
  auto env = lattice::LatticeEnvironment::create(grid, set, core::Polygon::rectangle(-0.35, 0.35, -0.25, 0.25),
                                                 lattice::CostMode::integralMode({1.0, 0.5}));
  if (!env) return void(j["error"] = env.error().message);
  const double setup = since(t0);
  lattice::LatticePlanner planner(*env);
  record(planner.plan(core::Pose2{3.0, 3.0, 0.0}, core::Pose2{o.width_m - 3.0, o.height_m - 3.0, core::kPi / 2}, params),
         setup, j);
}

std::vector<Scenario> scenarios() {
  std::vector<Scenario> s;
  auto sbpl = [&](std::string name, std::string env, std::string mprim, lattice::PlannerParams p, bool fp) {
    s.push_back({std::move(name), "sbpl", true, [=](const BenchOptions& o, nlohmann::json& j) {
                   runSbpl(o, env, mprim, p, fp, j);
                 }});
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
  s.push_back({"willow4x+pr2/astar", "willow", true,
               [](const BenchOptions& o, nlohmann::json& j) {
                 auto p = astar();
                 p.timeLimit_s = 20.0;
                 runWillow(o, p, j);
               }});
  s.push_back({"willow4x+pr2/arastar3", "willow", true,
               [](const BenchOptions& o, nlohmann::json& j) { runWillow(o, arastar(3.0, 20.0), j); }});
  s.push_back({"willow4x+pr2/arastar3-euclidean", "willow", true,
               [](const BenchOptions& o, nlohmann::json& j) {
                 auto p = arastar(3.0, 20.0);
                 p.useDijkstraHeuristic = false;
                 runWillow(o, p, j);
               }});
  s.push_back({"demo/astar", "demo", false, [](const BenchOptions&, nlohmann::json& j) { runDemoSite(astar(), j); }});
  s.push_back({"demo/arastar3", "demo", false,
               [](const BenchOptions&, nlohmann::json& j) { runDemoSite(arastar(3.0, 10.0), j); }});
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
  if (o.suite != "all" && o.suite != "sbpl" && o.suite != "willow" && o.suite != "demo")
    return core::makeError("bench: --suite expected one of all, sbpl, willow, demo, got '" + o.suite + "'");
  if (o.repeat < 1) return core::makeError("bench: --repeat expected >= 1, got " + std::to_string(o.repeat));
  for (const auto& sc : scenarios()) {
    if (o.suite != "all" && sc.suite != o.suite) continue;
    if (!o.filter.empty() && sc.name.find(o.filter) == std::string::npos) continue;
    for (int rep = 0; rep < o.repeat; ++rep) {
      nlohmann::json j = {{"scenario", sc.name}, {"latnav_version", kVersion}, {"format_version", kFormatVersion},
                          {"repeat", rep}};
      if (sc.needsData && o.dataDir.empty()) {
        j["skipped"] = "needs --data (or LATNAV_DATA): ../shared/data";
        out << j.dump() << std::endl;
        if (copy) *copy << j.dump() << std::endl;
        continue;
      }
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
          sc.run(o, r);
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
    }
  }
  return core::Ok{};
}

}  // namespace latnav::navstack
