#pragma once
// The conformance suite every cost layer passes: writes stay inside the window it was given,
// repeated updates are idempotent, values are >= 0, +inf or NaN. Each test binary instantiates it
// with the layers of its module: LayerConformanceTest.cpp (costlayers), tests/learn (ioc_reward).
//
//   INSTANTIATE_TEST_SUITE_P(Layers, LayerConformance, ::testing::ValuesIn(myLayerCases()), layerCaseName);
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "latnav/costlayers/CostLayer.hpp"

namespace latnav::costlayers::conformance {

inline constexpr float kInf = std::numeric_limits<float>::infinity();
inline const float kNaN = std::numeric_limits<float>::quiet_NaN();

inline core::GridGeometry geometry() { return {64, 48, 0.1, {-2.0, 1.0}}; }

// A master with lethal blobs, costs and unknown cells, as the layers below would leave it.
inline core::CostGrid randomMaster(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  core::CostGrid m(geometry(), 0.0f);
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double r = u(rng);
    m[i] = r < 0.05 ? kInf : (r < 0.2 ? kNaN : static_cast<float>(10 * u(rng)));
  }
  return m;
}

inline bool same(float a, float b) { return (a != a && b != b) || a == b; }

//! One layer type: `make` returns a layer configured for the geometry and fed its inputs (a
//! log-odds layer's beams, a reward layer's features and weights: they need configure() first),
//! not yet updated.
struct LayerCase {
  const char* name;
  std::function<std::unique_ptr<CostLayer>(const core::GridGeometry&)> make;
};

//! `layer` configured for `geometry` (the common first step of the cases).
inline std::unique_ptr<CostLayer> configured(std::unique_ptr<CostLayer> layer, const core::GridGeometry& geometry) {
  const auto s = layer->configure(geometry);
  EXPECT_TRUE(s) << layer->type() << ": " << s.error().message;
  return layer;
}

class LayerConformance : public ::testing::TestWithParam<LayerCase> {};

TEST_P(LayerConformance, WritesStayInsideTheWindowAndAreIdempotent) {
  auto layer = GetParam().make(geometry());
  ASSERT_TRUE(layer);
  const core::CostGrid master = randomMaster(3);
  layer->update(master, CellWindow::all(geometry()));
  const core::CostGrid full = layer->costs();
  std::size_t known = 0;
  for (float v : full.values()) {
    EXPECT_TRUE(v != v || v >= 0.0f) << "values must be >= 0, +inf or NaN";
    known += v == v ? 1 : 0;
  }
  EXPECT_GT(known, 0u) << GetParam().name << ": the case's inputs leave the layer without a single known cost";

  // A fresh layer updated only in a window: inside equals the full update, outside untouched.
  auto windowed = GetParam().make(geometry());
  ASSERT_TRUE(windowed);
  const core::CostGrid before = windowed->costs();
  const CellWindow w{10, 7, 37, 30};
  windowed->update(master, w);
  for (int y = 0; y < geometry().height; ++y)
    for (int x = 0; x < geometry().width; ++x) {
      if (w.contains(x, y)) {
        EXPECT_TRUE(same(windowed->costs()(x, y), full(x, y))) << GetParam().name << " at " << x << "," << y;
      } else {
        EXPECT_TRUE(same(windowed->costs()(x, y), before(x, y))) << GetParam().name << " wrote outside at " << x << "," << y;
      }
    }
  // Idempotent: the same update again changes nothing.
  layer->update(master, CellWindow::all(geometry()));
  for (std::size_t i = 0; i < full.size(); ++i) EXPECT_TRUE(same(layer->costs()[i], full[i]));
  // Windows partly or wholly off the grid are clipped, never a crash.
  layer->update(master, CellWindow{-10, -10, 5, 5});
  layer->update(master, CellWindow{100, 100, 120, 130});
}

inline std::string layerCaseName(const ::testing::TestParamInfo<LayerCase>& i) { return i.param.name; }

}  // namespace latnav::costlayers::conformance
