#pragma once
// The per-action cost functions of LatticeEnvironment, inline: they run once per generated
// successor, the innermost loop of every search.
#include <algorithm>
#include <limits>

#include "latnav/lattice/LatticeEnvironment.hpp"

namespace latnav::lattice {

[[gnu::always_inline]] inline double LatticeEnvironment::integralCost(int x, int y, const Action& a) const {
  constexpr float kInfF = std::numeric_limits<float>::infinity();
  constexpr double kInfD = std::numeric_limits<double>::infinity();
  const float* g = grid_->data();
  const int w = width_;
  const double base = mode_.integral.baseCostPerMeter;
  double sum = 0.0;
  if (inside(x, y, a)) {
    // Inside the map (the usual case): flat offsets from the source cell, no bounds checks.
    const float* src = g + static_cast<std::size_t>(y) * w + x;
    for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
      const float c = src[centerFlat_[i]];
      if (c == kInfF) return kInfD;
      sum += (base + static_cast<double>(c)) * static_cast<double>(centerLengths_[i]);
    }
    for (std::uint32_t i = a.footprintBegin; i < a.footprintEnd; ++i)
      if (src[footprintFlat_[i]] == kInfF) return kInfD;
    if (headingCosts_) {
      // Direction-dependent extra cost of each centre cell in the heading bin it is crossed in.
      const std::size_t cells = grid_->size();
      const auto at = static_cast<std::ptrdiff_t>(y) * w + x;
      const float* hc = headingCosts_->data();
      for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
        const auto c = static_cast<std::size_t>(at + centerFlat_[i]);
        sum += static_cast<double>(hc[centerBins_[i] * cells + c]) * static_cast<double>(centerLengths_[i]);
      }
    }
    return a.multiplier * sum + a.baseCost;
  }
  for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
    const int cx = x + centerCells_[i].dx, cy = y + centerCells_[i].dy;
    if (cx < 0 || cy < 0 || cx >= w || cy >= height_) return kInfD;
    const float c = g[static_cast<std::size_t>(cy) * w + cx];
    if (c == kInfF) return kInfD;
    sum += (base + static_cast<double>(c)) * static_cast<double>(centerLengths_[i]);
  }
  for (std::uint32_t i = a.footprintBegin; i < a.footprintEnd; ++i) {
    const int cx = x + footprintCellTable_[i].dx, cy = y + footprintCellTable_[i].dy;
    if (cx < 0 || cy < 0 || cx >= w || cy >= height_) return kInfD;
    if (g[static_cast<std::size_t>(cy) * w + cx] == kInfF) return kInfD;
  }
  if (headingCosts_) {
    const std::size_t cells = grid_->size();
    const float* hc = headingCosts_->data();
    for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
      const std::size_t c = static_cast<std::size_t>(y + centerCells_[i].dy) * w + (x + centerCells_[i].dx);
      sum += static_cast<double>(hc[centerBins_[i] * cells + c]) * static_cast<double>(centerLengths_[i]);
    }
  }
  return a.multiplier * sum + a.baseCost;
}

[[gnu::always_inline]] inline double LatticeEnvironment::sbplCost(int x, int y, const Action& a) const {
  constexpr double kInfD = std::numeric_limits<double>::infinity();
  const float* g = grid_->data();
  const int w = width_;
  const auto& m = mode_.sbpl;
  const int ex = x + a.dx, ey = y + a.dy;
  if (x < 0 || y < 0 || x >= w || y >= height_ || ex < 0 || ey < 0 || ex >= w || ey >= height_) return kInfD;
  const float source = g[static_cast<std::size_t>(y) * w + x];
  const float end = g[static_cast<std::size_t>(ey) * w + ex];
  if (source >= m.obstacleThreshold || end >= m.obstacleThreshold) return kInfD;
  if (end >= m.inscribedThreshold) return kInfD;
  float maxCost = 0.0f;
  if (inside(x, y, a)) {
    // Inside the map (the usual case): flat offsets from the source cell, no bounds checks.
    const float* src = g + static_cast<std::size_t>(y) * w + x;
    for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
      maxCost = std::max(maxCost, src[centerFlat_[i]]);
      if (maxCost >= m.inscribedThreshold) return kInfD;
    }
    if (a.footprintEnd > a.footprintBegin && maxCost >= m.possiblyCircumscribedThreshold) {
      for (std::uint32_t i = a.footprintBegin; i < a.footprintEnd; ++i)
        if (src[footprintFlat_[i]] >= m.obstacleThreshold) return kInfD;
    }
  } else {
    for (std::uint32_t i = a.centerBegin; i < a.centerEnd; ++i) {
      const int cx = x + centerCells_[i].dx, cy = y + centerCells_[i].dy;
      if (cx < 0 || cy < 0 || cx >= w || cy >= height_) return kInfD;
      maxCost = std::max(maxCost, g[static_cast<std::size_t>(cy) * w + cx]);
      if (maxCost >= m.inscribedThreshold) return kInfD;
    }
    if (a.footprintEnd > a.footprintBegin && maxCost >= m.possiblyCircumscribedThreshold) {
      for (std::uint32_t i = a.footprintBegin; i < a.footprintEnd; ++i) {
        const int cx = x + footprintCellTable_[i].dx, cy = y + footprintCellTable_[i].dy;
        if (cx < 0 || cy < 0 || cx >= w || cy >= height_) return kInfD;
        if (g[static_cast<std::size_t>(cy) * w + cx] >= m.obstacleThreshold) return kInfD;
      }
    }
  }
  maxCost = std::max({maxCost, source, end});
  return a.baseCost * (static_cast<double>(maxCost) + 1.0);
}

}  // namespace latnav::lattice
