// Google Benchmark micro-benchmarks of LogOddsLayer's ray casting: beam-cells per second against
// three references on the same beams (a classic branchy Amanatides-Woo walk with the same cell
// update, the same cell updates replayed from a precomputed index list, and the same number of
// cells touched along rows), a generated 5,000-scan x 360-beam log (mean range ~10 m, 0.05 m
// cells) against the layer's previous implementation (RayCastReference.hpp: separately, and
// alternating in one benchmark whose new_over_old counter is the ratio), and map builds from
// the real CARMEN logs (LATNAV_DATA).
//
//   LATNAV_DATA=../shared/data latnav_raycast_benchmarks --benchmark_counters_tabular=true
//   latnav_raycast_benchmarks --benchmark_filter=NewVsOld      # the ratio alone, ~10 s
// Rates are per CPU second (single-threaded work; robust on a shared machine).
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/perception/MapBuild.hpp"
#include "RayCastReference.hpp"

namespace {

using namespace latnav;
using costlayers::CellEvidence;
using costlayers::LogOddsLayer;

// 100 m x 100 m at 0.05 m; beams of U(2, 18) m (mean 10 m) from sensors scattered in the middle.
const core::GridGeometry kGrid{2000, 2000, 0.05, {-50.0, -50.0}};

struct Beam {
  core::Point2 from, to;
};

const std::vector<Beam>& randomBeams() {
  static const std::vector<Beam> beams = [] {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> pos(-25.0, 25.0), ang(-core::kPi, core::kPi), len(2.0, 18.0);
    std::vector<Beam> out;
    for (int s = 0; s < 200; ++s) {  // 200 sensor poses x 360 beams, like scans
      const core::Point2 p{pos(rng), pos(rng)};
      const double a0 = ang(rng);
      for (int i = 0; i < 360; ++i) {
        const double a = a0 + i * core::kTwoPi / 360.0, r = len(rng);
        out.push_back({p, {p.x + r * std::cos(a), p.y + r * std::sin(a)}});
      }
    }
    return out;
  }();
  return beams;
}

// The classic walk (Amanatides & Woo 1987): step along whichever axis reaches its next border
// first, one data-dependent branch per cell. Same cell update as the layer's.
template <typename Visit>
void classicWalk(const core::GridGeometry& g, core::Point2 a, core::Point2 b, Visit&& visit) {
  const double x0 = (a.x - g.origin.x) / g.resolution_m, y0 = (a.y - g.origin.y) / g.resolution_m;
  const double x1 = (b.x - g.origin.x) / g.resolution_m, y1 = (b.y - g.origin.y) / g.resolution_m;
  int x = static_cast<int>(std::floor(x0)), y = static_cast<int>(std::floor(y0));
  const int ex = static_cast<int>(std::floor(x1)), ey = static_cast<int>(std::floor(y1));
  const double dx = x1 - x0, dy = y1 - y0;
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double tdx = dx != 0 ? std::fabs(1.0 / dx) : 1e300, tdy = dy != 0 ? std::fabs(1.0 / dy) : 1e300;
  double tx = dx != 0 ? ((sx > 0 ? x + 1 - x0 : x0 - x) * tdx) : 1e300;
  double ty = dy != 0 ? ((sy > 0 ? y + 1 - y0 : y0 - y) * tdy) : 1e300;
  int n = std::abs(ex - x) + std::abs(ey - y);
  for (; n > 0; --n) {
    if (g.contains(x, y)) visit(g.index(x, y), false);
    if (tx < ty) {
      x += sx;
      tx += tdx;
    } else {
      y += sy;
      ty += tdy;
    }
  }
  if (g.contains(x, y)) visit(g.index(x, y), true);
}

inline void applyMiss(CellEvidence& c) {
  c.passes += 1;
  c.logOdds = std::max(c.logOdds - 0.4f, -2.0f);
}
inline void applyHit(CellEvidence& c) {
  c.hits += 1;
  c.logOdds = std::min(c.logOdds + 0.85f, 3.5f);
}

void setCounters(benchmark::State& state, std::uint64_t cellsPerIteration, std::uint64_t beamsPerIteration) {
  const double cells = static_cast<double>(cellsPerIteration) * static_cast<double>(state.iterations());
  state.counters["beam_cells_per_s"] = benchmark::Counter(cells, benchmark::Counter::kIsRate);
  state.counters["ns_per_cell"] =
      benchmark::Counter(cells * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["cells_per_beam"] = static_cast<double>(cellsPerIteration) / static_cast<double>(beamsPerIteration);
}

void BM_LayerCastBeams(benchmark::State& state) {
  const auto& beams = randomBeams();
  LogOddsLayer layer("bench", {});
  if (!layer.configure(kGrid)) return state.SkipWithError("configure failed");
  for (auto _ : state) {
    for (const Beam& b : beams) layer.integrateBeam(b.from, b.to, true);
    benchmark::ClobberMemory();
  }
  setCounters(state, layer.counters().cellVisits / static_cast<std::uint64_t>(state.iterations()), beams.size());
}
BENCHMARK(BM_LayerCastBeams)->Unit(benchmark::kMillisecond);

void BM_ReferenceClassicWalk(benchmark::State& state) {
  const auto& beams = randomBeams();
  core::Grid<CellEvidence> grid(kGrid, CellEvidence{});
  CellEvidence* cells = grid.data();
  std::uint64_t visits = 0;
  for (auto _ : state) {
    visits = 0;
    for (const Beam& b : beams)
      classicWalk(kGrid, b.from, b.to, [&](std::size_t i, bool end) {
        end ? applyHit(cells[i]) : applyMiss(cells[i]);
        ++visits;
      });
    benchmark::ClobberMemory();
  }
  setCounters(state, visits, beams.size());
}
BENCHMARK(BM_ReferenceClassicWalk)->Unit(benchmark::kMillisecond);

// The same cell updates as the classic walk, replayed from its index list: the memory traffic
// of these beams with no traversal arithmetic at all.
void BM_ReferenceIndexReplay(benchmark::State& state) {
  const auto& beams = randomBeams();
  std::vector<std::uint32_t> index;
  for (const Beam& b : beams)
    classicWalk(kGrid, b.from, b.to, [&](std::size_t i, bool end) {
      index.push_back(static_cast<std::uint32_t>(i) | (end ? 0x80000000u : 0u));
    });
  core::Grid<CellEvidence> grid(kGrid, CellEvidence{});
  CellEvidence* cells = grid.data();
  for (auto _ : state) {
    for (const std::uint32_t e : index) {
      CellEvidence& c = cells[e & 0x7fffffffu];
      (e & 0x80000000u) ? applyHit(c) : applyMiss(c);
    }
    benchmark::ClobberMemory();
  }
  setCounters(state, index.size(), beams.size());
}
BENCHMARK(BM_ReferenceIndexReplay)->Unit(benchmark::kMillisecond);

// As many cells per beam as the layer visits, but along the beam's start row: contiguous
// memory, the cheapest way to touch that many cells.
void BM_ReferenceRowTouch(benchmark::State& state) {
  const auto& beams = randomBeams();
  LogOddsLayer probe("probe", {});
  if (!probe.configure(kGrid)) return state.SkipWithError("configure failed");
  std::vector<std::pair<std::size_t, std::uint32_t>> runs;  // start index, cells
  std::uint64_t total = 0;
  for (const Beam& b : beams) {
    const std::uint64_t before = probe.counters().cellVisits;
    probe.integrateBeam(b.from, b.to, true);
    const auto n = static_cast<std::uint32_t>(probe.counters().cellVisits - before);
    const auto c = kGrid.worldToCellUnchecked(b.from);
    const int x0 = std::min(c.x, kGrid.width - static_cast<int>(n));
    runs.push_back({kGrid.index(x0, c.y), n});
    total += n;
  }
  core::Grid<CellEvidence> grid(kGrid, CellEvidence{});
  CellEvidence* cells = grid.data();
  for (auto _ : state) {
    for (const auto& [start, n] : runs) {
      for (std::uint32_t k = 0; k + 1 < n; ++k) applyMiss(cells[start + k]);
      applyHit(cells[start + n - 1]);
    }
    benchmark::ClobberMemory();
  }
  setCounters(state, total, beams.size());
}
BENCHMARK(BM_ReferenceRowTouch)->Unit(benchmark::kMillisecond);

// 5,000 scans x 360 beams over 360 degrees, ranges 10 m +- 6 m varying smoothly along the scan
// (coherent like real ones), 2 % no-return, the robot on a 25 m-radius loop.
const io::ScanLogData& generatedLog() {
  static const io::ScanLogData log = [] {
    io::ScanLogData out;
    out.source = "generated";
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 5000; ++k) {
      const double phi = core::kTwoPi * k / 5000.0 * 3.0;
      io::LaserScan s;
      s.time_s = 0.1 * k;
      s.sensorPose = {25.0 * std::cos(phi), 25.0 * std::sin(phi), phi + core::kPi / 2};
      s.angleMin_rad = -core::kPi;
      s.angleIncrement_rad = core::kTwoPi / 360.0;
      s.rangeMax_m = 30.0;
      const double p1 = u(rng) * core::kTwoPi, p2 = u(rng) * core::kTwoPi;
      for (int i = 0; i < 360; ++i) {
        const double a = core::kTwoPi * i / 360.0;
        const double r = 10.0 + 4.0 * std::sin(3.0 * a + p1) + 2.0 * std::sin(11.0 * a + p2);
        s.ranges_m.push_back(u(rng) < 0.02 ? std::numeric_limits<float>::infinity() : static_cast<float>(r));
      }
      out.scans.push_back(std::move(s));
    }
    return out;
  }();
  return log;
}

void BM_IntegrateGeneratedLog(benchmark::State& state) {
  const auto& log = generatedLog();
  perception::MapBuildParams p;
  p.resolution_m = 0.05;
  auto geometry = perception::mapBounds(log, p);
  if (!geometry) return state.SkipWithError(geometry.error().message.c_str());
  LogOddsLayer layer("bench", p.layer);
  if (!layer.configure(*geometry)) return state.SkipWithError("configure failed");
  std::uint64_t cells = 0, beams = 0;
  for (auto _ : state) {
    state.PauseTiming();
    layer.clearEvidence();
    state.ResumeTiming();
    for (const auto& s : log.scans) layer.integrateScan(s);
    benchmark::ClobberMemory();
    cells = layer.counters().cellVisits;
    beams = layer.counters().beams;
  }
  setCounters(state, cells, beams);
  state.SetLabel(std::to_string(geometry->width) + "x" + std::to_string(geometry->height) + " cells");
}
BENCHMARK(BM_IntegrateGeneratedLog)->Unit(benchmark::kMillisecond);

// The same log into the layer as it was before the split storage (RayCastReference.hpp): the
// in-run reference of BM_IntegrateGeneratedLog.
void BM_ReferenceIntegrateGeneratedLogOld(benchmark::State& state) {
  const auto& log = generatedLog();
  perception::MapBuildParams p;
  p.resolution_m = 0.05;
  auto geometry = perception::mapBounds(log, p);
  if (!geometry) return state.SkipWithError(geometry.error().message.c_str());
  bench::ReferenceLogOddsLayer layer(*geometry, p.layer);
  std::uint64_t cells = 0, beams = 0;
  for (auto _ : state) {
    state.PauseTiming();
    layer.clearEvidence();
    state.ResumeTiming();
    for (const auto& s : log.scans) layer.integrateScan(s);
    benchmark::ClobberMemory();
    cells = layer.cellVisits();
    beams = layer.beams();
  }
  setCounters(state, cells, beams);
}
BENCHMARK(BM_ReferenceIntegrateGeneratedLogOld)->Unit(benchmark::kMillisecond);

double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// New against old, alternating within each iteration so both see the same machine load: the
// counters are each one's CPU milliseconds for the whole log and new_over_old, their ratio
// (over all iterations). Also checks that both give the same evidence in every cell.
void BM_IntegrateGeneratedLogNewVsOld(benchmark::State& state) {
  const auto& log = generatedLog();
  perception::MapBuildParams p;
  p.resolution_m = 0.05;
  auto geometry = perception::mapBounds(log, p);
  if (!geometry) return state.SkipWithError(geometry.error().message.c_str());
  LogOddsLayer layer("bench", p.layer);
  if (!layer.configure(*geometry)) return state.SkipWithError("configure failed");
  bench::ReferenceLogOddsLayer old(*geometry, p.layer);
  double newSeconds = 0, oldSeconds = 0;
  int round = 0;
  for (auto _ : state) {
    // Each cleared just before its run (clearing leaves part of the grid in the cache), and the
    // order alternates between iterations.
    for (int k = 0; k < 2; ++k) {
      const bool runOld = (k == 0) == (round % 2 == 0);
      if (runOld) old.clearEvidence();
      else layer.clearEvidence();
      const double t0 = threadCpuSeconds();
      if (runOld)
        for (const auto& s : log.scans) old.integrateScan(s);
      else
        for (const auto& s : log.scans) layer.integrateScan(s);
      benchmark::ClobberMemory();
      (runOld ? oldSeconds : newSeconds) += threadCpuSeconds() - t0;
    }
    ++round;
  }
  const auto& ref = old.cells();
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const CellEvidence c = layer.cell(i);
    if (c.hits != ref[i].hits || c.passes != ref[i].passes || c.logOdds != ref[i].logOdds)
      return state.SkipWithError(("new and old evidence differ in cell " + std::to_string(i)).c_str());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["new_cpu_ms"] = 1e3 * newSeconds / n;
  state.counters["old_cpu_ms"] = 1e3 * oldSeconds / n;
  state.counters["new_over_old"] = newSeconds / oldSeconds;
  state.counters["new_ns_per_cell"] = 1e9 * newSeconds / n / static_cast<double>(layer.counters().cellVisits);
}
BENCHMARK(BM_IntegrateGeneratedLogNewVsOld)->Unit(benchmark::kMillisecond)->Iterations(4);

// The cell updates of the generated log's first 500 scans (46 M, 184 MB of indices), replayed
// from the classic walk's index list: the log's memory traffic without traversal, the reference
// for its ns per cell.
void BM_ReferenceGeneratedLogReplay(benchmark::State& state) {
  const auto& log = generatedLog();
  perception::MapBuildParams p;
  auto geometry = perception::mapBounds(log, p);
  if (!geometry) return state.SkipWithError(geometry.error().message.c_str());
  std::vector<std::uint32_t> index;
  constexpr std::size_t kScans = 500;
  index.reserve(kScans * 360 * 260);
  for (std::size_t k = 0; k < kScans; ++k) {
    const auto& s = log.scans[k];
    for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
      const float r = s.ranges_m[i];
      const bool ret = r < s.rangeMax_m;
      const double len = ret ? r : p.layer.clearingRange_m, a = s.beamAngle(i);
      const core::Point2 from{s.sensorPose.x, s.sensorPose.y};
      classicWalk(*geometry, from, {from.x + len * std::cos(a), from.y + len * std::sin(a)},
                  [&](std::size_t c, bool end) { index.push_back(static_cast<std::uint32_t>(c) | (end && ret ? 0x80000000u : 0u)); });
    }
  }
  core::Grid<CellEvidence> grid(*geometry, CellEvidence{});
  CellEvidence* cells = grid.data();
  for (auto _ : state) {
    for (const std::uint32_t e : index) {
      CellEvidence& c = cells[e & 0x7fffffffu];
      (e & 0x80000000u) ? applyHit(c) : applyMiss(c);
    }
    benchmark::ClobberMemory();
  }
  setCounters(state, index.size(), kScans * 360);
}
BENCHMARK(BM_ReferenceGeneratedLogReplay)->Unit(benchmark::kMillisecond);

void BM_BuildMapGeneratedLog(benchmark::State& state) {
  const auto& log = generatedLog();
  perception::MapBuildParams p;
  p.resolution_m = 0.05;
  for (auto _ : state) {
    auto layer = perception::buildMap(log, p);
    if (!layer) return state.SkipWithError(layer.error().message.c_str());
    benchmark::DoNotOptimize(layer->get());
  }
}
BENCHMARK(BM_BuildMapGeneratedLog)->Unit(benchmark::kMillisecond);

void BM_BuildMapRealLog(benchmark::State& state, const char* name, double resolution) {
  const char* d = std::getenv("LATNAV_DATA");
  if (!d) return state.SkipWithError("LATNAV_DATA is unset");
  auto log = io::readCarmenLog(std::string(d) + "/lidar/" + name + "-corrected.log.gz");
  if (!log) return state.SkipWithError(log.error().message.c_str());
  perception::MapBuildParams p;
  p.resolution_m = resolution;
  std::uint64_t cells = 0, beams = 0;
  for (auto _ : state) {
    auto layer = perception::buildMap(*log, p);
    if (!layer) return state.SkipWithError(layer.error().message.c_str());
    cells = (*layer)->counters().cellVisits;
    beams = (*layer)->counters().beams;
    benchmark::DoNotOptimize(layer->get());
  }
  setCounters(state, cells, beams);
}
BENCHMARK_CAPTURE(BM_BuildMapRealLog, aces_005, "aces", 0.05)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildMapRealLog, csail_005, "csail", 0.05)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildMapRealLog, aces_010, "aces", 0.1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildMapRealLog, csail_010, "csail", 0.1)->Unit(benchmark::kMillisecond);

void BM_ReadCarmenLog(benchmark::State& state, const char* name) {
  const char* d = std::getenv("LATNAV_DATA");
  if (!d) return state.SkipWithError("LATNAV_DATA is unset");
  for (auto _ : state) {
    auto log = io::readCarmenLog(std::string(d) + "/lidar/" + name + "-corrected.log.gz");
    if (!log) return state.SkipWithError(log.error().message.c_str());
    benchmark::DoNotOptimize(log->scans.data());
  }
}
BENCHMARK_CAPTURE(BM_ReadCarmenLog, aces, "aces")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ReadCarmenLog, csail, "csail")->Unit(benchmark::kMillisecond);

}  // namespace
