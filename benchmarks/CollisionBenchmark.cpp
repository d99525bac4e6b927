// Google Benchmark micro-benchmarks of footprint collision models: the grid swept-cell model
// (computed once per primitive set) and FCL's exact checks (per path), for the example rover.
#include <benchmark/benchmark.h>

#include <random>

#include "latnav/lattice/FootprintCells.hpp"
#include "latnav/primitives/CollisionChecker.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"

namespace {

using namespace latnav;

// The footprint of examples/vehicles/skid_steer_rover (0.99 x 0.67 m; corners cut by the wheels).
core::Polygon rover() {
  return core::Polygon({{-0.495, -0.27}, {-0.42, -0.335}, {0.42, -0.335}, {0.495, -0.27}, {0.495, 0.27}, {0.42, 0.335},
                        {-0.42, 0.335}, {-0.495, 0.27}});
}

primitives::MotionPrimitiveSet diffSet() {
  primitives::GeneratorParams p;
  p.resolution_m = 0.05;
  p.turningRadius_m = 1.0;
  return primitives::generatePrimitives(p).value();
}

// Swept cells of every primitive of a 16-heading differential set (what LatticeEnvironment builds).
void BM_GridSweptCellsWholeSet(benchmark::State& state) {
  const auto set = diffSet();
  const core::Polygon fp = rover();
  std::size_t cells = 0;
  for (auto _ : state) {
    cells = 0;
    for (const auto& p : set.all()) cells += lattice::sweptCells(fp, p.poses, set.resolution()).size();
    benchmark::DoNotOptimize(cells);
  }
  state.counters["primitives"] = static_cast<double>(set.size());
  state.counters["cells"] = static_cast<double>(cells);
}

// FCL exact swept cells of the same set (the verification reference).
void BM_FclSweptCellsWholeSet(benchmark::State& state) {
  const auto set = diffSet();
  auto checker = primitives::CollisionChecker::create(rover()).value();
  std::size_t cells = 0;
  for (auto _ : state) {
    cells = 0;
    for (const auto& p : set.all()) cells += checker.sweptCells(p.poses, set.resolution()).size();
    benchmark::DoNotOptimize(cells);
  }
  state.counters["cells"] = static_cast<double>(cells);
}

// FCL path check: a 20 m path on a 30 x 30 m map at 0.05 m with 2 % random obstacles, free corridor.
void BM_FclPathCheck(benchmark::State& state) {
  core::Grid<std::uint8_t> occ(core::GridGeometry{600, 600, 0.05, {0.0, 0.0}}, 0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int y = 0; y < 600; ++y)
    for (int x = 0; x < 600; ++x)
      if ((y < 260 || y > 340) && u(rng) < 0.02) occ(x, y) = 1;
  auto checker = primitives::CollisionChecker::create(rover()).value();
  checker.setObstacles(occ);
  std::vector<core::Pose2> path;
  for (int i = 0; i <= 200; ++i) path.push_back({5.0 + 0.1 * i, 15.0 + 0.3 * std::sin(0.05 * i), 0.015 * std::cos(0.05 * i)});
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = checker.checkPath(path).size();
    benchmark::DoNotOptimize(hits);
  }
  state.counters["hits"] = static_cast<double>(hits);
  state.counters["path_m"] = 20.0;
}

}  // namespace

BENCHMARK(BM_GridSweptCellsWholeSet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FclSweptCellsWholeSet)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FclPathCheck)->Unit(benchmark::kMillisecond);
