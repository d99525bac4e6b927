// Master-grid update of a 1000 x 1000 layered cost map with four layers (static, inflation,
// unknown and a second static prior), against a same-run reference: copying the 4 MB grid.
#include <benchmark/benchmark.h>

#include <cstring>
#include <limits>
#include <memory>
#include <random>

#include "latnav/costlayers/InflationLayer.hpp"
#include "latnav/costlayers/LayeredCostMap.hpp"
#include "latnav/costlayers/StaticLayer.hpp"
#include "latnav/costlayers/UnknownLayer.hpp"

namespace {

using namespace latnav;

std::unique_ptr<costlayers::LayeredCostMap> makeMap() {
  const core::GridGeometry g{1000, 1000, 0.05, {0.0, 0.0}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  core::CostGrid prior(g, 0.0f), terrain(g, 0.0f);
  for (std::size_t i = 0; i < prior.size(); ++i) {
    const double r = u(rng);
    prior[i] = r < 0.01 ? std::numeric_limits<float>::infinity() : (r < 0.1 ? std::numeric_limits<float>::quiet_NaN() : 0.0f);
    terrain[i] = static_cast<float>(3.0 * u(rng));
  }
  auto map = std::make_unique<costlayers::LayeredCostMap>(g);
  (void)map->addLayer(std::make_unique<costlayers::StaticLayer>("static", prior));
  (void)map->addLayer(std::make_unique<costlayers::StaticLayer>("terrain", terrain, costlayers::CombineRule::Sum));
  costlayers::InflationLayer::Params ip;
  ip.inflationRadius_m = 0.5;
  ip.inscribedRadius_m = 0.2;
  (void)map->addLayer(std::make_unique<costlayers::InflationLayer>("inflation", ip));
  (void)map->addLayer(std::make_unique<costlayers::UnknownLayer>("unknown", costlayers::UnknownLayer::Params{50.0f}));
  return map;
}

void BM_MasterUpdate1000x1000FourLayers(benchmark::State& state) {
  auto map = makeMap();
  for (auto _ : state) {
    map->update();
    benchmark::DoNotOptimize(map->master().get());
  }
  state.counters["cells_per_s"] = benchmark::Counter(1e6 * state.iterations(), benchmark::Counter::kIsRate);
}

void BM_MasterUpdateWindow100x100(benchmark::State& state) {
  auto map = makeMap();
  map->update();
  for (auto _ : state) {
    map->update(costlayers::CellWindow{450, 450, 550, 550});
    benchmark::DoNotOptimize(map->master().get());
  }
}

void BM_ReferenceCopy4MB(benchmark::State& state) {
  core::CostGrid a(core::GridGeometry{1000, 1000, 0.05, {0.0, 0.0}}, 1.0f), b = a;
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), a.size() * sizeof(float));
    benchmark::DoNotOptimize(b.data());
  }
}

BENCHMARK(BM_MasterUpdate1000x1000FourLayers)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MasterUpdateWindow100x100)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReferenceCopy4MB)->Unit(benchmark::kMillisecond);

}  // namespace
