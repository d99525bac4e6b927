// Google Benchmark micro-benchmarks of the lattice planner on SBPL's own problems and the
// Willow Garage building (need LATNAV_DATA) and on a generated random map (always available).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "latnav/io/RosMap.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/lattice/SbplEnvironment.hpp"
#include "latnav/primitives/MprimFormat.hpp"

namespace {

using namespace latnav;

struct Loaded {
  lattice::SbplEnvironmentFile file;
  std::unique_ptr<lattice::LatticeEnvironment> env;
};

std::unique_ptr<Loaded> load(const std::string& envName, const std::string& mprim, const core::Polygon& footprint) {
  const char* d = std::getenv("LATNAV_DATA");
  if (!d) return nullptr;
  auto file = lattice::readSbplEnvironment(std::string(d) + "/sbpl/nav3d/" + envName);
  auto prims = primitives::readMprimFile(std::string(d) + "/sbpl/mprim/" + mprim);
  if (!file || !prims) return nullptr;
  auto env = lattice::LatticeEnvironment::create(file->costs, *prims, footprint, lattice::CostMode::sbplMode(file->params));
  if (!env) return nullptr;
  auto out = std::make_unique<Loaded>();
  out->file = std::move(*file);
  out->env = std::make_unique<lattice::LatticeEnvironment>(std::move(*env));
  return out;
}

void runSbpl(benchmark::State& state, const char* envName, const char* mprim, lattice::PlannerParams params,
             bool footprint) {
  auto l = load(envName, mprim, footprint ? core::Polygon::rectangle(-0.05, 0.05, -0.03, 0.03) : core::Polygon{});
  if (!l) {
    state.SkipWithError("LATNAV_DATA unset or unreadable");
    return;
  }
  lattice::LatticePlanner planner(*l->env);
  double cost = 0, expansions = 0;
  for (auto _ : state) {
    auto r = planner.plan(l->file.start, l->file.goal, params);
    cost = r.plan.cost;
    expansions = static_cast<double>(r.stats.expansions);
    benchmark::DoNotOptimize(r);
  }
  state.counters["cost"] = cost;
  state.counters["expansions"] = expansions;
  state.counters["expansions_per_s"] = benchmark::Counter(expansions * state.iterations(), benchmark::Counter::kIsRate);
}

// `latnav bench`'s willow4x+pr2 environment (the 0.1 m map upsampled 4x, unknown lethal, integral
// costs); nullopt, with the benchmark skipped and the reason given, without LATNAV_DATA.
std::optional<lattice::LatticeEnvironment> willow4xPr2(benchmark::State& state) {
  const char* d = std::getenv("LATNAV_DATA");
  if (!d) {
    state.SkipWithError("LATNAV_DATA unset");
    return std::nullopt;
  }
  auto map = io::readRosMap(std::string(d) + "/maps/willow-2010-02-18-0.10.yaml");
  auto prims = primitives::readMprimFile(std::string(d) + "/sbpl/mprim/pr2.mprim");
  if (!map || !prims) {
    state.SkipWithError("LATNAV_DATA unreadable");
    return std::nullopt;
  }
  io::RosMap::CostParams cp;
  cp.unknownCost = std::numeric_limits<float>::infinity();
  auto grid = std::make_shared<core::CostGrid>(io::upsample(map->toCostGrid(cp), 4));
  auto env = lattice::LatticeEnvironment::create(grid, *prims, {}, lattice::CostMode::integralMode({1.0, 0.5}));
  if (!env) {
    state.SkipWithError(env.error().message.c_str());
    return std::nullopt;
  }
  return std::move(*env);
}

// `latnav bench`'s willow4x+pr2 problem (the 0.1 m map upsampled 4x, unknown lethal, integral
// costs), ARA* from epsilon 3 stopped after its first solution: the time to a first plan, most of
// it the relaxed-lattice Dijkstra (counter heuristic_cells).
void BM_WillowPr2AraStarFirst(benchmark::State& state) {
  auto env = willow4xPr2(state);
  if (!env) return;
  lattice::LatticePlanner planner(*env);
  lattice::PlannerParams params;
  params.algorithm = lattice::PlannerParams::Algorithm::ARAStar;
  params.epsilon = 3.0;
  params.finalEpsilon = 3.0;
  double cost = 0, expansions = 0, cells = 0;
  for (auto _ : state) {
    auto r = planner.plan(core::Pose2{16.05, 56.25, 0.0}, core::Pose2{26.55, 4.75, -core::kPi / 2}, params);
    cost = r.plan.cost;
    expansions = static_cast<double>(r.stats.expansions);
    cells = static_cast<double>(r.stats.heuristicCells);
    benchmark::DoNotOptimize(r);
  }
  state.counters["cost"] = cost;
  state.counters["expansions"] = expansions;
  state.counters["heuristic_cells"] = cells;
}

// The same problem with optimal A* and a 0.2 s budget (issue 19): the relaxed-lattice Dijkstra
// must stop with the search. Counters: elapsed_over_budget (plan time / budget, the target is
// <= 1.1 + 0.05 s / budget = 1.35), timed_out (1 when the plan reported the time limit).
void BM_WillowPr2AStarBudget(benchmark::State& state) {
  auto env = willow4xPr2(state);
  if (!env) return;
  lattice::LatticePlanner planner(*env);
  lattice::PlannerParams params;
  params.timeLimit_s = 0.2;
  double worst = 0.0, timedOut = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = planner.plan(core::Pose2{16.05, 56.25, 0.0}, core::Pose2{26.55, 4.75, -core::kPi / 2}, params);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    worst = std::max(worst, s / params.timeLimit_s);
    timedOut = r.status == lattice::PlannerStatus::Timeout ? 1.0 : 0.0;
    benchmark::DoNotOptimize(r);
  }
  state.counters["elapsed_over_budget"] = worst;
  state.counters["timed_out"] = timedOut;
}

lattice::PlannerParams astar() { return {}; }
lattice::PlannerParams arastar() {
  lattice::PlannerParams p;
  p.algorithm = lattice::PlannerParams::Algorithm::ARAStar;
  p.epsilon = 3.0;
  return p;
}

void BM_Env1Pr2AStar(benchmark::State& s) { runSbpl(s, "env1.cfg", "pr2.mprim", astar(), false); }
void BM_CubiclePr2AStar(benchmark::State& s) { runSbpl(s, "cubicle-25mm-inflated-env.cfg", "pr2.mprim", astar(), false); }
void BM_CubiclePr2AStarFootprint(benchmark::State& s) {
  runSbpl(s, "cubicle-25mm-inflated-env.cfg", "pr2.mprim", astar(), true);
}
void BM_CubiclePr2AraStar(benchmark::State& s) { runSbpl(s, "cubicle-25mm-inflated-env.cfg", "pr2.mprim", arastar(), false); }
void BM_Env2Pr2AStar(benchmark::State& s) { runSbpl(s, "env2.cfg", "pr2_10cm.mprim", astar(), false); }
void BM_Env2Pr2AraStar(benchmark::State& s) { runSbpl(s, "env2.cfg", "pr2_10cm.mprim", arastar(), false); }

BENCHMARK(BM_Env1Pr2AStar)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CubiclePr2AStar)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CubiclePr2AStarFootprint)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CubiclePr2AraStar)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Env2Pr2AStar)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Env2Pr2AraStar)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WillowPr2AraStarFirst)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WillowPr2AStarBudget)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
