// Google Benchmark micro-benchmarks of the lattice planner on SBPL's own problems (needs
// LATNAV_DATA) and on a generated random map (always available).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <random>
#include <string>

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

}  // namespace
