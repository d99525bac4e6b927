// LatticeEnvironment::actionValidity against the cost function it summarises: on random maps
// with lethal blobs, every (cell, action) bit equals whether actionCost is finite, for a point
// robot and a rectangular footprint, in Integral and SBPL mode.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>

#include "latnav/core/Polygon.hpp"
#include "latnav/lattice/LatticeEnvironment.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"

namespace latnav::lattice {
namespace {

std::shared_ptr<core::CostGrid> blobGrid(int w, int h, unsigned seed, float lethal, float maxCost) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1), size(1, 4);
  std::uniform_real_distribution<float> cost(0.0f, maxCost);
  auto grid = std::make_shared<core::CostGrid>(core::GridGeometry{w, h, 0.25, {0.0, 0.0}}, 0.0f);
  for (auto& c : grid->values()) c = std::floor(cost(rng));
  for (int r = 0; r < 12; ++r) {
    const int x0 = px(rng), y0 = py(rng), sw = size(rng), sh = size(rng);
    for (int y = y0; y < std::min(h, y0 + sh); ++y)
      for (int x = x0; x < std::min(w, x0 + sw); ++x) (*grid)(x, y) = lethal;
  }
  return grid;
}

int checkAgainstActionCost(const LatticeEnvironment& env) {
  const auto bits = env.actionValidity();
  const std::size_t words = env.validityWords();
  EXPECT_EQ(bits.size(), static_cast<std::size_t>(env.width()) * env.height() * words);
  int valid = 0;
  for (int y = 0; y < env.height(); ++y)
    for (int x = 0; x < env.width(); ++x) {
      const std::size_t cell = static_cast<std::size_t>(y) * env.width() + x;
      for (int h = 0; h < env.headingCount(); ++h)
        for (std::uint32_t ai = env.actionBegin(h); ai < env.actionBegin(h + 1); ++ai) {
          const bool bit = (bits[cell * words + ai / 64] >> (ai % 64)) & 1u;
          const bool finite = std::isfinite(env.actionCost(x, y, env.action(ai)));
          EXPECT_EQ(bit, finite) << "cell (" << x << ", " << y << ") action " << ai;
          if (bit != finite) return valid;
          valid += finite ? 1 : 0;
        }
    }
  return valid;
}

primitives::MotionPrimitiveSetPtr generated() {
  primitives::GeneratorParams gp;
  gp.resolution_m = 0.25;
  gp.turningRadius_m = 0.6;
  return std::make_shared<const primitives::MotionPrimitiveSet>(primitives::generatePrimitives(gp).value());
}

TEST(ActionValidity, IntegralModeMatchesActionCostForAPointAndABox) {
  const auto prims = generated();
  ASSERT_GT(prims->all().size(), 64u);  // more than one word per cell
  for (unsigned seed : {1u, 2u}) {
    const auto grid = blobGrid(37, 29, seed, std::numeric_limits<float>::infinity(), 5.0f);
    for (const auto& fp : {core::Polygon{}, core::Polygon::rectangle(-0.5, 0.5, -0.33, 0.33)}) {
      const auto env = LatticeEnvironment::create(grid, prims, fp, CostMode::integralMode()).value();
      const int valid = checkAgainstActionCost(env);
      // Neither everything nor nothing: the comparison covered both answers.
      EXPECT_GT(valid, 1000);
      EXPECT_LT(valid, static_cast<int>(37 * 29 * prims->all().size()));
    }
  }
}

TEST(ActionValidity, SbplModeMatchesActionCost) {
  SbplCostParams p;
  p.obstacleThreshold = 4.0f;
  p.inscribedThreshold = 3.0f;
  p.possiblyCircumscribedThreshold = 2.0f;
  const auto grid = blobGrid(31, 23, 3, 4.0f, 4.0f);
  const auto env =
      LatticeEnvironment::create(grid, generated(), core::Polygon::rectangle(-0.4, 0.4, -0.3, 0.3), CostMode::sbplMode(p))
          .value();
  const int valid = checkAgainstActionCost(env);
  EXPECT_GT(valid, 100);
}

}  // namespace
}  // namespace latnav::lattice
