#pragma once
// The per-action cost functions of LatticeEnvironment, inline: they run once per generated
// successor, the innermost loop of every search.
#include <algorithm>
#include <limits>

#include "latnav/lattice/LatticeEnvironment.hpp"

namespace latnav::lattice {

[[gnu::always_inline]] inline double LatticeEnvironment::integralCost(int x, int y, const Action& a) const {
  const float* g = grid_->data();
  const int w = width_;
  const bool in = inside(x, y, a);
  const double base = mode_.integral.baseCostPerMeter;
  double sum = 0.0;
  for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
    const int cx = x + centerCells_[i].dx, cy = y + centerCells_[i].dy;
    if (!in && (cx < 0 || cy < 0 || cx >= w || cy >= height_)) return std::numeric_limits<double>::infinity();
    const float c = g[static_cast<std::size_t>(cy) * w + cx];
    if (c == std::numeric_limits<float>::infinity()) return std::numeric_limits<double>::infinity();
    sum += (base + static_cast<double>(c)) * static_cast<double>(centerLengths_[i]);
  }
  for (std::uint32_t i = a.footprintBegin; i < a.footprintEnd; ++i) {
    const int cx = x + footprintCellTable_[i].dx, cy = y + footprintCellTable_[i].dy;
    if (!in && (cx < 0 || cy < 0 || cx >= w || cy >= height_)) return std::numeric_limits<double>::infinity();
    if (g[static_cast<std::size_t>(cy) * w + cx] == std::numeric_limits<float>::infinity()) return std::numeric_limits<double>::infinity();
  }
  return a.multiplier * sum + a.baseCost;
}

[[gnu::always_inline]] inline double LatticeEnvironment::sbplCost(int x, int y, const Action& a) const {
  const float* g = grid_->data();
  const int w = width_;
  const auto& m = mode_.sbpl;
  const int ex = x + a.dx, ey = y + a.dy;
  if (x < 0 || y < 0 || x >= w || y >= height_ || ex < 0 || ey < 0 || ex >= w || ey >= height_) return std::numeric_limits<double>::infinity();
  const float source = g[static_cast<std::size_t>(y) * w + x];
  const float end = g[static_cast<std::size_t>(ey) * w + ex];
  if (source >= m.obstacleThreshold || end >= m.obstacleThreshold) return std::numeric_limits<double>::infinity();
  if (end >= m.inscribedThreshold) return std::numeric_limits<double>::infinity();
  const bool in = inside(x, y, a);
  float maxCost = 0.0f;
  for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
    const int cx = x + centerCells_[i].dx, cy = y + centerCells_[i].dy;
    if (!in && (cx < 0 || cy < 0 || cx >= w || cy >= height_)) return std::numeric_limits<double>::infinity();
    maxCost = std::max(maxCost, g[static_cast<std::size_t>(cy) * w + cx]);
    if (maxCost >= m.inscribedThreshold) return std::numeric_limits<double>::infinity();
  }
  if (a.footprintEnd > a.footprintBegin && maxCost >= m.possiblyCircumscribedThreshold) {
    for (std::uint32_t i = a.footprintBegin; i < a.footprintEnd; ++i) {
      const int cx = x + footprintCellTable_[i].dx, cy = y + footprintCellTable_[i].dy;
      if (!in && (cx < 0 || cy < 0 || cx >= w || cy >= height_)) return std::numeric_limits<double>::infinity();
      if (g[static_cast<std::size_t>(cy) * w + cx] >= m.obstacleThreshold) return std::numeric_limits<double>::infinity();
    }
  }
  maxCost = std::max({maxCost, source, end});
  return a.baseCost * (static_cast<double>(maxCost) + 1.0);
}

}  // namespace latnav::lattice
