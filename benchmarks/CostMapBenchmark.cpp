// Master-grid update of a 1000 x 1000 layered cost map with four layers (static, inflation,
// unknown and a second static prior; and static, log-odds, inflation, unknown), in full, in a
// window and after one beam (only the dirty window), against a same-run reference: copying the
// 4 MB grid.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <random>

#include "latnav/costlayers/InflationLayer.hpp"
#include "latnav/costlayers/LayeredCostMap.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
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

// The stack: static prior, log-odds obstacles (from 2,000 beams), inflation, unknown.
std::unique_ptr<costlayers::LayeredCostMap> makeLogOddsMap(std::mt19937& rng) {
  const core::GridGeometry g{1000, 1000, 0.05, {0.0, 0.0}};
  std::uniform_real_distribution<double> u(0, 1);
  core::CostGrid prior(g, 0.0f);
  for (std::size_t i = 0; i < prior.size(); ++i) {
    const double r = u(rng);
    prior[i] = r < 0.01 ? std::numeric_limits<float>::infinity() : (r < 0.1 ? std::numeric_limits<float>::quiet_NaN() : 0.0f);
  }
  auto map = std::make_unique<costlayers::LayeredCostMap>(g);
  (void)map->addLayer(std::make_unique<costlayers::StaticLayer>("static", prior));
  costlayers::LogOddsLayer::Params lp;
  lp.minHitsLethal = 1;
  (void)map->addLayer(std::make_unique<costlayers::LogOddsLayer>("obstacles", lp));
  costlayers::InflationLayer::Params ip;
  ip.inflationRadius_m = 0.5;
  ip.inscribedRadius_m = 0.2;
  (void)map->addLayer(std::make_unique<costlayers::InflationLayer>("inflation", ip));
  (void)map->addLayer(std::make_unique<costlayers::UnknownLayer>("unknown", costlayers::UnknownLayer::Params{50.0f}));
  auto& obstacles = static_cast<costlayers::LogOddsLayer&>(*map->findLayer("obstacles"));
  for (int i = 0; i < 2000; ++i) {
    const core::Point2 from{50 * u(rng), 50 * u(rng)};
    const double a = 6.283185307179586 * u(rng), r = 1 + 9 * u(rng);
    obstacles.integrateBeam(from, {from.x + r * std::cos(a), from.y + r * std::sin(a)}, true);
  }
  return map;
}

void BM_MasterUpdate1000x1000StaticLogOddsInflationUnknown(benchmark::State& state) {
  std::mt19937 rng(6);
  auto map = makeLogOddsMap(rng);
  for (auto _ : state) {
    map->update();
    benchmark::DoNotOptimize(map->master().get());
  }
}

// One new 2 m beam, then only the dirty window (grown by the inflation radius) is updated.
void BM_MasterUpdateDirtyAfterOneBeam(benchmark::State& state) {
  std::mt19937 rng(7);
  auto map = makeLogOddsMap(rng);
  map->update();
  auto& obstacles = static_cast<costlayers::LogOddsLayer&>(*map->findLayer("obstacles"));
  std::uniform_real_distribution<double> u(0, 1);
  for (auto _ : state) {
    const core::Point2 from{2 + 46 * u(rng), 2 + 46 * u(rng)};
    const double a = 6.283185307179586 * u(rng);
    obstacles.integrateBeam(from, {from.x + 2 * std::cos(a), from.y + 2 * std::sin(a)}, true);
    map->updateDirty();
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
BENCHMARK(BM_MasterUpdate1000x1000StaticLogOddsInflationUnknown)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MasterUpdateDirtyAfterOneBeam)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReferenceCopy4MB)->Unit(benchmark::kMillisecond);

}  // namespace
