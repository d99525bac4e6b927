// Incremental updates of the layered cost map: after random obstacle edits, updating only the
// dirty window (grown by the layers' influence radii) gives, bit for bit, the master a full
// update gives, for stacks with one and two inflation layers, lethal inscribed bands and lethal
// unknown space (the cases where a layer above the inflation makes cells lethal).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <ostream>
#include <random>

#include "latnav/costlayers/InflationLayer.hpp"
#include "latnav/costlayers/LayeredCostMap.hpp"
#include "latnav/costlayers/StaticLayer.hpp"
#include "latnav/costlayers/UnknownLayer.hpp"

namespace latnav::costlayers {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// A layer whose cells a test edits; it reports the bounding window of the edits as dirty.
class EditableLayer : public CostLayer {
 public:
  EditableLayer(std::string name, core::CostGrid values)
      : CostLayer(std::move(name), CombineRule::Max), values_(std::move(values)) {}
  std::string type() const override { return "test_editable"; }
  core::Status configure(const core::GridGeometry& g) override {
    costs_ = core::CostGrid(g, kNaN);
    return core::Ok{};
  }
  void update(const core::CostGrid&, const CellWindow& window) override {
    const CellWindow w = window.clipped(costs_.geometry());
    for (int y = w.y0; y < w.y1; ++y)
      for (int x = w.x0; x < w.x1; ++x) costs_(x, y) = values_(x, y);
    if (!dirty_.empty() && w.x0 <= dirty_.x0 && w.y0 <= dirty_.y0 && w.x1 >= dirty_.x1 && w.y1 >= dirty_.y1)
      dirty_ = {};
  }
  CellWindow dirtyWindow() const override { return dirty_; }
  void set(int x, int y, float v) {
    values_(x, y) = v;
    const CellWindow c{x, y, x + 1, y + 1};
    dirty_ = dirty_.empty() ? c
                            : CellWindow{std::min(dirty_.x0, c.x0), std::min(dirty_.y0, c.y0),
                                         std::max(dirty_.x1, c.x1), std::max(dirty_.y1, c.y1)};
  }
  const core::CostGrid& values() const { return values_; }

 private:
  core::CostGrid values_;
  CellWindow dirty_{};
};

struct Stack {
  const char* name;
  bool inscribedLethal;
  bool twoInflations;
  float unknownCost;
};

void PrintTo(const Stack& s, std::ostream* os) { *os << s.name; }

core::GridGeometry geometry() { return {150, 110, 0.05, {-1.0, 2.0}}; }

InflationLayer::Params inflation(bool inscribedLethal, double radius_m) {
  InflationLayer::Params p;
  p.inflationRadius_m = radius_m;
  p.inscribedRadius_m = 0.1;
  p.inscribedLethal = inscribedLethal;
  return p;
}

std::unique_ptr<LayeredCostMap> makeMap(const Stack& s, const core::CostGrid& obstacles,
                                        const core::CostGrid& terrain) {
  auto map = std::make_unique<LayeredCostMap>(geometry(), LayeredCostMapParams{s.unknownCost});
  EXPECT_TRUE(map->addLayer(std::make_unique<EditableLayer>("obstacles", obstacles)));
  EXPECT_TRUE(map->addLayer(std::make_unique<StaticLayer>("terrain", terrain, CombineRule::Sum)));
  EXPECT_TRUE(map->addLayer(std::make_unique<InflationLayer>("inflation", inflation(s.inscribedLethal, 0.4))));
  EXPECT_TRUE(map->addLayer(std::make_unique<UnknownLayer>("unknown", UnknownLayer::Params{s.unknownCost})));
  if (s.twoInflations) {
    EXPECT_TRUE(map->addLayer(std::make_unique<InflationLayer>("inflation2", inflation(false, 0.25))));
  }
  return map;
}

// Number of cells whose bits differ (NaN never reaches the master, so bits are the values).
int differingCells(const core::CostGrid& a, const core::CostGrid& b) {
  int n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += std::memcmp(&a[i], &b[i], sizeof(float)) != 0;
  return n;
}

class IncrementalUpdate : public ::testing::TestWithParam<Stack> {};

TEST_P(IncrementalUpdate, DirtyWindowUpdateEqualsFullUpdate) {
  const Stack s = GetParam();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  core::CostGrid obstacles(geometry(), 0.0f), terrain(geometry(), 0.0f);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const double r = u(rng);
    obstacles[i] = r < 0.01 ? kInf : (r < 0.08 ? kNaN : 0.0f);
    terrain[i] = u(rng) < 0.05 ? kNaN : static_cast<float>(2 * u(rng));
  }
  auto map = makeMap(s, obstacles, terrain);
  map->update();
  auto* edits = static_cast<EditableLayer*>(map->findLayer("obstacles"));
  ASSERT_NE(edits, nullptr);
  std::uniform_int_distribution<int> px(0, geometry().width - 1), py(0, geometry().height - 1), size(1, 6);
  int changedTotal = 0;
  for (int step = 0; step < 40; ++step) {
    // A random blob: an obstacle appears, one is cleared, or cells become unknown; near the
    // border too, and sometimes several blobs apart (one dirty window around all of them).
    const int blobs = step % 5 == 4 ? 3 : 1;
    for (int b = 0; b < blobs; ++b) {
      const int x0 = px(rng), y0 = py(rng), w = size(rng), h = size(rng);
      const double kind = u(rng);
      const float v = kind < 0.5 ? kInf : (kind < 0.85 ? 0.0f : kNaN);
      for (int y = y0; y < std::min(y0 + h, geometry().height); ++y)
        for (int x = x0; x < std::min(x0 + w, geometry().width); ++x) edits->set(x, y, v);
    }
    const auto before = map->master();
    map->updateDirty();
    EXPECT_TRUE(edits->dirtyWindow().empty());
    auto fresh = makeMap(s, edits->values(), terrain);
    fresh->update();
    ASSERT_EQ(differingCells(*map->master(), *fresh->master()), 0) << s.name << ", step " << step;
    changedTotal += differingCells(*before, *map->master());
  }
  EXPECT_GT(changedTotal, 400) << "the edits changed the master";
}

TEST_P(IncrementalUpdate, AnyWindowEqualsFullUpdateInsideIt) {
  const Stack s = GetParam();
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0, 1);
  core::CostGrid obstacles(geometry(), 0.0f), terrain(geometry(), 1.0f);
  for (std::size_t i = 0; i < obstacles.size(); ++i) obstacles[i] = u(rng) < 0.02 ? kInf : (u(rng) < 0.1 ? kNaN : 0.0f);
  auto full = makeMap(s, obstacles, terrain);
  full->update();
  // A map never updated in full: only the window is computed, from the layers' inputs around it.
  for (const CellWindow w : {CellWindow{0, 0, 30, 20}, CellWindow{40, 30, 90, 70}, CellWindow{120, 100, 150, 110}}) {
    auto windowed = makeMap(s, obstacles, terrain);
    windowed->update(w);
    for (int y = 0; y < geometry().height; ++y)
      for (int x = 0; x < geometry().width; ++x) {
        const float got = (*windowed->master())(x, y);
        const float expected = w.contains(x, y) ? (*full->master())(x, y) : s.unknownCost;
        ASSERT_EQ(std::memcmp(&got, &expected, sizeof(float)), 0) << s.name << " at " << x << "," << y;
      }
  }
}

INSTANTIATE_TEST_SUITE_P(Stacks, IncrementalUpdate,
                         ::testing::Values(Stack{"plain", false, false, 50.0f},
                                           Stack{"inscribed_lethal", true, false, 50.0f},
                                           Stack{"lethal_unknown", false, false, kInf},
                                           Stack{"two_inflations", true, true, kInf}),
                         [](const ::testing::TestParamInfo<Stack>& i) { return std::string(i.param.name); });

TEST(LayeredCostMap, SnapshotsHeldByPlannersSurviveIncrementalUpdates) {
  core::CostGrid obstacles(geometry(), 0.0f), terrain(geometry(), 0.0f);
  auto map = makeMap(Stack{"plain", false, false, 50.0f}, obstacles, terrain);
  map->update();
  auto* edits = static_cast<EditableLayer*>(map->findLayer("obstacles"));
  const auto held = map->master();
  const core::CostGrid copy = *held;
  for (int step = 0; step < 6; ++step) {
    edits->set(10 + 20 * step, 50, kInf);
    map->updateDirty();
  }
  EXPECT_EQ(differingCells(*held, copy), 0) << "a held snapshot is never written";
  EXPECT_EQ((*map->master())(110, 50), kInf);
  EXPECT_EQ((*map->master())(10, 50), kInf);
}

}  // namespace
}  // namespace latnav::costlayers
