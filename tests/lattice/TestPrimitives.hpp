#pragma once
// A small hand-built 8-heading primitive set for lattice tests (independent of the generator
// and the file readers): per heading a one-step straight, a two-step straight, left and right
// turns to the neighbouring headings, and turns in place.
#include <cmath>
#include <memory>
#include <random>

#include "latnav/core/Grid.hpp"
#include "latnav/primitives/MotionPrimitiveSet.hpp"

namespace latnav::testing {

inline primitives::MotionPrimitiveSetPtr makeTestPrimitives(double res, bool turnInPlace = true) {
  using primitives::MotionPrimitive;
  auto headings = primitives::HeadingSet::gridAligned(8).value();
  const int dirs[8][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  std::vector<MotionPrimitive> prims;
  for (int h = 0; h < 8; ++h) {
    int id = 0;
    auto add = [&](int dx, int dy, int endH, int samples) {
      MotionPrimitive p;
      p.id = id++;
      p.startHeading = h;
      p.endHeading = (endH + 8) % 8;
      p.dx = dx;
      p.dy = dy;
      const double a0 = headings.angle(h);
      const double dA = core::normalizeAngle(headings.angle(p.endHeading) - a0);
      for (int k = 0; k <= samples; ++k) {
        const double t = static_cast<double>(k) / samples;
        p.poses.push_back({t * dx * res, t * dy * res, core::normalizeAngle(a0 + t * dA)});
      }
      primitives::computeDerivedFields(p);
      prims.push_back(p);
    };
    const int* d = dirs[h];
    const int* l = dirs[(h + 1) % 8];
    const int* r = dirs[(h + 7) % 8];
    add(d[0], d[1], h, 4);
    add(2 * d[0], 2 * d[1], h, 8);
    add(d[0] + l[0], d[1] + l[1], h + 1, 8);
    add(d[0] + r[0], d[1] + r[1], h - 1, 8);
    if (turnInPlace) {
      add(0, 0, h + 1, 4);
      add(0, 0, h - 1, 4);
    }
  }
  return std::make_shared<primitives::MotionPrimitiveSet>(res, headings, std::move(prims));
}

// Random costs in [0, maxCost), a fraction of lethal cells (+inf, or `lethalValue`).
inline std::shared_ptr<core::CostGrid> makeRandomGrid(int w, int h, double res, unsigned seed, double lethalFraction,
                                                      float maxCost, bool integerCosts, float lethalValue) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> cost(0.0f, maxCost);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto grid = std::make_shared<core::CostGrid>(core::GridGeometry{w, h, res, {0.0, 0.0}}, 0.0f);
  for (std::size_t i = 0; i < grid->size(); ++i) {
    float c = cost(rng);
    if (integerCosts) c = std::floor(c);
    (*grid)[i] = u(rng) < lethalFraction ? lethalValue : c;
  }
  return grid;
}

}  // namespace latnav::testing
