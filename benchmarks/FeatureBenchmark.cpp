// Building the standard feature set (obstacle, road, grass, avoidance; blurred at 1, 2, 3, 4
// cells; bias: 21 features) on a 1000 x 1000 grid, against same-run references: one memcpy of
// the whole 84 MB cell-major result (the bytes the build must write at least once) and one
// memcpy of a single 4 MB float grid.
//
//   latnav_feature_benchmarks --benchmark_filter='Standard|Reference' --benchmark_repetitions=5
//
// The navigator's live update (perception::LiveFeatures): one camera keyframe's view (60 x 60
// cells, 15 m at 0.25 m) rebuilt with rebuildFeatureStackWindow, against the full rebuild of the
// same stack in the same run (BM_LiveWindowVsFullRebuild reports the ratio).
//
//   latnav_feature_benchmarks --benchmark_filter='Live' --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstring>
#include <random>
#include <vector>

#include "latnav/perception/FeatureStack.hpp"
#include "latnav/perception/LiveFeatures.hpp"

namespace {

using namespace latnav;

constexpr int kSide = 1000;

perception::FeatureSet standardSet() {
  perception::FeatureSet set;
  set.name = "standard";
  for (const char* s : {"obstacle", "road", "grass", "avoidance"}) set.maps.push_back({s, {1, 2, 3, 4}, false, true});
  return set;
}

perception::FeatureSet edgeOfRoadSet() {
  perception::FeatureSet set;
  set.name = "edge_of_road";
  set.maps.push_back({"obstacle", {4}, false, true});
  set.maps.push_back({"road", {3, 6}, false, true});
  set.maps.push_back({"grass", {3, 6, 9}, false, true});
  return set;
}

//! A seeded site: a road band, grass elsewhere, scattered obstacles, a few zones of danger.
perception::BinaryMaps makeMaps() {
  const core::GridGeometry g{kSide, kSide, 0.2, {0.0, 0.0}};
  perception::BinaryMaps maps;
  for (const char* s : {"obstacle", "road", "grass", "avoidance"}) maps.emplace(s, core::Grid<std::uint8_t>(g, 0));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const bool road = std::abs(x - 500 - 100.0 * std::sin(y / 150.0)) < 40 || std::abs(y - 300) < 25;
      maps.at("road")(x, y) = road;
      maps.at("grass")(x, y) = !road && u(rng) < 0.9;
      maps.at("obstacle")(x, y) = !road && u(rng) < 0.02;
      const double dx = x - 700, dy = y - 700;
      maps.at("avoidance")(x, y) = dx * dx + dy * dy < 60 * 60;
    }
  return maps;
}

void BM_BuildStandard1000x1000(benchmark::State& state) {
  const auto maps = makeMaps();
  const auto set = standardSet();
  perception::BuildOptions o;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto stack = perception::buildFeatureStack(set, maps, o);
    benchmark::DoNotOptimize(stack.value().values().data());
  }
  state.counters["features"] = 21;
  state.counters["cells_per_s"] = benchmark::Counter(1e6 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_BuildStandard1000x1000)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->UseRealTime()  // the build threads are not the benchmark thread
    ->Unit(benchmark::kMillisecond);

//! Rebuilt into the same stack (new scans or intel): the 84 MB are reused, not freshly zeroed pages.
void BM_RebuildStandard1000x1000(benchmark::State& state) {
  const auto maps = makeMaps();
  const auto set = standardSet();
  perception::BuildOptions o;
  o.threads = static_cast<int>(state.range(0));
  perception::FeatureStack stack;
  for (auto _ : state) {
    if (!perception::rebuildFeatureStack(stack, set, maps, o)) state.SkipWithError("rebuild failed");
    benchmark::DoNotOptimize(stack.values().data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RebuildStandard1000x1000)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_BuildEdgeOfRoad1000x1000(benchmark::State& state) {
  const auto maps = makeMaps();
  const auto set = edgeOfRoadSet();
  for (auto _ : state) {
    auto stack = perception::buildFeatureStack(set, maps);
    benchmark::DoNotOptimize(stack.value().values().data());
  }
}
BENCHMARK(BM_BuildEdgeOfRoad1000x1000)->Unit(benchmark::kMillisecond);

//! The reference blur: one map at one radius, by the scalar double-precision definition.
void BM_ReferenceBlurOneMapRadius4(benchmark::State& state) {
  const auto maps = makeMaps();
  core::Grid<float> road(maps.at("road").geometry(), 0.0f);
  for (std::size_t i = 0; i < road.size(); ++i) road[i] = maps.at("road")[i];
  for (auto _ : state) benchmark::DoNotOptimize(perception::gaussianBlur(road, 4).data());
}
BENCHMARK(BM_ReferenceBlurOneMapRadius4)->Unit(benchmark::kMillisecond);

//! memcpy of the whole result (1000 x 1000 x 21 floats, 84 MB) between preallocated buffers.
void BM_ReferenceMemcpy84MB(benchmark::State& state) {
  std::vector<float> a(std::size_t{kSide} * kSide * 21, 1.0f), b(a.size(), 0.0f);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), a.size() * sizeof(float));
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ReferenceMemcpy84MB)->Unit(benchmark::kMillisecond);

//! memcpy of one full 1000 x 1000 float grid (4 MB).
void BM_ReferenceMemcpyGrid4MB(benchmark::State& state) {
  std::vector<float> a(std::size_t{kSide} * kSide, 1.0f), b(a.size(), 0.0f);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), a.size() * sizeof(float));
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ReferenceMemcpyGrid4MB)->Unit(benchmark::kMillisecond);

// --- live updates ------------------------------------------------------------------------------

void BM_LiveWindowVsFullRebuild(benchmark::State& state) {
  auto maps = makeMaps();
  const auto set = standardSet();
  auto stack = perception::buildFeatureStack(set, maps).value();
  const costlayers::CellWindow view{470, 470, 530, 530};
  double windowSeconds = 0.0, fullSeconds = 0.0;
  std::size_t n = 0;
  for (auto _ : state) {
    // Alternate: the same change, rebuilt over its window, then over the whole map.
    for (int y = view.y0; y < view.y1; ++y)
      for (int x = view.x0; x < view.x1; ++x) maps.at("grass")(x, y) ^= 1;
    const auto t0 = std::chrono::steady_clock::now();
    auto w = perception::rebuildFeatureStackWindow(stack, set, maps, view);
    const auto t1 = std::chrono::steady_clock::now();
    auto s = perception::rebuildFeatureStack(stack, set, maps);
    const auto t2 = std::chrono::steady_clock::now();
    if (!w || !s) {
      state.SkipWithError("rebuild failed");
      break;
    }
    benchmark::DoNotOptimize(stack.values().data());
    windowSeconds += std::chrono::duration<double>(t1 - t0).count();
    fullSeconds += std::chrono::duration<double>(t2 - t1).count();
    ++n;
  }
  if (n > 0) {
    state.counters["window_ms"] = 1e3 * windowSeconds / static_cast<double>(n);
    state.counters["full_ms"] = 1e3 * fullSeconds / static_cast<double>(n);
    state.counters["window_over_full"] = windowSeconds / fullSeconds;
  }
}
BENCHMARK(BM_LiveWindowVsFullRebuild)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace
