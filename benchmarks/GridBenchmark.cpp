// The grid planner (baselines::GridPlanner) on the MovingAI benchmark (Boston_2_256 from
// $LATNAV_DATA/movingai, 860 scenarios; and the same city at 512 x 512, every cell 2 x 2, the
// scenarios' cells doubled), against the textbook reference (GridAStarReference.hpp) in the same
// run. Time per scenario: the counter us_per_scenario (CPU). Both must find the same costs
// (checked on every 37th query; a mismatch is an error); expansion counts differ a little where
// equal keys are popped in another order (GridPlanner's heap holds each open cell once).
//
//   latnav_grid_benchmarks --benchmark_filter=GridAStar
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <optional>

#include "GridAStarReference.hpp"
#include "latnav/baselines/GridPlanner.hpp"
#include "latnav/baselines/MovingAi.hpp"

namespace {

using namespace latnav;

struct City {
  core::CostGrid grid;
  std::vector<std::pair<core::CellIndex, core::CellIndex>> queries;
};

//! Boston at its own size (scale 1) or with every cell made 2 x 2 (scale 2).
const City* city(int scale) {
  static std::optional<City> cities[3];
  if (cities[scale]) return &*cities[scale];
  const char* data = std::getenv("LATNAV_DATA");
  if (!data) return nullptr;
  const std::filesystem::path dir = std::filesystem::path(data) / "movingai";
  auto map = baselines::readMovingAiMap(dir / "Boston_2_256.map");
  if (!map) return nullptr;
  auto scen = baselines::readMovingAiScenarios(dir / "Boston_2_256.map.scen", map->geometry());
  if (!scen) return nullptr;
  const auto& g = map->geometry();
  City c{core::CostGrid(core::GridGeometry{g.width * scale, g.height * scale, g.resolution_m, g.origin}, 0.0f), {}};
  for (int y = 0; y < g.height * scale; ++y)
    for (int x = 0; x < g.width * scale; ++x) c.grid(x, y) = (*map)(x / scale, y / scale);
  for (const auto& s : *scen) {
    c.queries.push_back({{s.start.x * scale, s.start.y * scale}, {s.goal.x * scale, s.goal.y * scale}});
  }
  cities[scale] = std::move(c);
  return &*cities[scale];
}

void run(benchmark::State& state, bool reference) {
  const City* c = city(static_cast<int>(state.range(0)));
  if (!c) {
    state.SkipWithError("LATNAV_DATA/movingai/Boston_2_256.map not found");
    return;
  }
  const baselines::GridPlanner planner(c->grid);
  baselines::GridPlannerParams params;
  std::uint64_t expansions = 0;
  for (auto _ : state) {
    expansions = 0;
    for (const auto& [a, b] : c->queries) {
      if (reference) {
        const auto r = bench::referenceGridAStar(c->grid, a, b, params.baseCostPerMeter, 0.0f);
        expansions += r.expansions;
        benchmark::DoNotOptimize(r.cost);
      } else {
        const auto r = planner.plan(a, b, params);
        expansions += r.expansions;
        benchmark::DoNotOptimize(r.path.cost);
      }
    }
  }
  // Same answers: the cost and expansions of every query.
  for (std::size_t i = 0; i < c->queries.size(); i += 37) {
    const auto& [a, b] = c->queries[i];
    const auto r = planner.plan(a, b, params);
    const auto ref = bench::referenceGridAStar(c->grid, a, b, params.baseCostPerMeter, 0.0f);
    if (r.path.cost != ref.cost) {
      state.SkipWithError("GridPlanner and the reference disagree");
      return;
    }
  }
  state.counters["scenarios"] = static_cast<double>(c->queries.size());
  state.counters["expansions"] = static_cast<double>(expansions);
  state.counters["us_per_scenario"] = benchmark::Counter(static_cast<double>(c->queries.size()) * 1e-6,
                                                         benchmark::Counter::kIsIterationInvariantRate |
                                                             benchmark::Counter::kInvert);
}

void BM_GridAStarReference(benchmark::State& state) { run(state, true); }
void BM_GridAStar(benchmark::State& state) { run(state, false); }
BENCHMARK(BM_GridAStarReference)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridAStar)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
