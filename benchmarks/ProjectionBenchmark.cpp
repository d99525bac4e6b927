// Terrain projection of one label image into a 0.25 m grid (camera 1 m high, pitched down 15
// degrees, max range 20 m), for a 344 x 275 image (half RUGD) and a 1280 x 720 one. Targets:
// >= 100 Hz and >= 20 Hz on one core. Same-run reference: one pass over the image's pixels
// (a class histogram through the same lookup table), the least any projection must do.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "latnav/perception/GroundProjection.hpp"

namespace {

using namespace latnav;
using perception::CameraIntrinsics;
using perception::CameraPose;
using perception::GroundProjection;
using perception::LabelImage;

constexpr double kDeg = core::kPi / 180.0;
constexpr std::uint16_t kSky = 9;
const core::GridGeometry kGrid{200, 200, 0.25, {-25.0, -25.0}};
const CameraPose kPose{0.0, 0.0, 1.0, 0.0, 15.0 * kDeg, 0.3};

CameraIntrinsics camera(int width, int height, bool distorted) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  // Horizontal field of view about 60 degrees (small image) and 70 degrees (HD).
  k.fx = k.fy = width < 640 ? 300.0 : 900.0;
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  if (distorted) k.k1 = -0.25, k.k2 = 0.06, k.p1 = 0.001, k.p2 = -0.0005;
  return k;
}

//! A terrain of 2 m x 3 m patches of four classes, seen by the camera; sky above the horizon.
LabelImage render(const CameraIntrinsics& k) {
  LabelImage img(k.width, k.height, kSky);
  const perception::PosedCamera cam(k, kPose);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const auto g = cam.groundPoint({static_cast<double>(u), static_cast<double>(v)}, 0.0);
      if (!g) continue;
      const auto px = static_cast<std::uint32_t>(static_cast<int>(std::floor(g->x / 2.0)) + 1000);
      const auto py = static_cast<std::uint32_t>(static_cast<int>(std::floor(g->y / 3.0)) + 1000);
      img(u, v) = static_cast<std::uint16_t>(((px * 2654435761u) ^ (py * 40503u)) >> 7 & 3u);
    }
  return img;
}

GroundProjection projection(const CameraIntrinsics& k) {
  GroundProjection::Params p;
  p.maxRange_m = 20.0;
  return GroundProjection::create(
             kGrid, k, perception::TerrainClassTable::identity({"road", "grass", "gravel", "building"}).value(), p)
      .value();
}

void setCounters(benchmark::State& state, const std::vector<GroundProjection::Vote>& votes) {
  std::uint64_t pixels = 0;
  std::size_t cells = 0;
  for (std::size_t i = 0; i < votes.size(); ++i) {
    pixels += votes[i].pixels;
    cells += i == 0 || votes[i].cell != votes[i - 1].cell;
  }
  state.counters["Hz"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cells"] = static_cast<double>(cells);
  state.counters["pixels_voted"] = static_cast<double>(pixels);
}

// castVotes: footprint, vertex projection, quad rasterisation and per-cell counting.
void BM_CastVotes(benchmark::State& state) {
  const CameraIntrinsics k =
      camera(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), state.range(2) != 0);
  const LabelImage img = render(k);
  const GroundProjection proj = projection(k);
  std::vector<GroundProjection::Vote> votes;
  for (auto _ : state) {
    (void)proj.castVotes(img, kPose, votes);
    benchmark::DoNotOptimize(votes.data());
    benchmark::ClobberMemory();
  }
  setCounters(state, votes);
}

// A whole keyframe: the above, plus keeping the mapped image and accumulating (then removing, so
// the map stays the same size).
void BM_AddAndRemoveKeyframe(benchmark::State& state) {
  const CameraIntrinsics k = camera(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), false);
  const LabelImage img = render(k);
  GroundProjection proj = projection(k);
  for (auto _ : state) {
    const auto id = proj.addKeyframe(img, kPose).value();
    benchmark::DoNotOptimize(proj.labels().data());
    (void)proj.removeKeyframe(id);
  }
  state.counters["Hz"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Reference: one pass over the pixels, counting classes through the same lookup table.
void BM_ReferencePixelPass(benchmark::State& state) {
  const CameraIntrinsics k = camera(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), false);
  const LabelImage img = render(k);
  const GroundProjection proj = projection(k);
  const std::uint8_t* lookup = proj.classes().lookup();
  for (auto _ : state) {
    std::array<std::uint32_t, 256> histogram{};
    for (std::uint16_t id : img.ids) ++histogram[lookup[id]];
    benchmark::DoNotOptimize(histogram.data());
    benchmark::ClobberMemory();
  }
  state.counters["Hz"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_CastVotes)->Args({344, 275, 0})->Args({1280, 720, 0})->Args({1280, 720, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AddAndRemoveKeyframe)->Args({344, 275})->Args({1280, 720})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReferencePixelPass)->Args({344, 275})->Args({1280, 720})->Unit(benchmark::kMicrosecond);

}  // namespace
