#pragma once
// The reference for the grid planner's benchmark (BM_GridAStar*): 8-connected A* as a textbook
// writes it, and as latnav's GridPlanner was before it kept its search state between plans and
// padded the grid: fresh g / parent / closed arrays per query, bounds checks per neighbour, a
// std::priority_queue. Same cost model, move order and tie-breaking, so the same paths and
// expansion counts; only the speed differs. Benchmarks only.
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <vector>

#include "latnav/core/Grid.hpp"

namespace latnav::bench {

struct ReferenceGridResult {
  bool solved = false;
  double cost = std::numeric_limits<double>::infinity();
  std::uint64_t expansions = 0;
};

inline ReferenceGridResult referenceGridAStar(const core::CostGrid& costs, core::CellIndex start, core::CellIndex goal,
                                              double baseCostPerMeter, float minCellCost) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kSqrt2 = 1.41421356237309504880;
  struct Move {
    int dx, dy;
    double length;
  };
  constexpr Move kMoves[8] = {{1, 0, 1.0},     {-1, 0, 1.0},     {0, 1, 1.0},      {0, -1, 1.0},
                              {1, 1, kSqrt2}, {1, -1, kSqrt2}, {-1, 1, kSqrt2}, {-1, -1, kSqrt2}};
  struct Entry {
    double f, g;
    std::uint32_t index;
    bool operator>(const Entry& o) const { return f > o.f || (f == o.f && g < o.g); }
  };
  auto octile = [](int dx, int dy) {
    const int ax = std::abs(dx), ay = std::abs(dy);
    return (std::max(ax, ay) - std::min(ax, ay)) + kSqrt2 * std::min(ax, ay);
  };
  const auto& geo = costs.geometry();
  const double res = geo.resolution_m, hScale = res * (baseCostPerMeter + minCellCost);
  const std::size_t n = geo.cellCount();
  std::vector<double> g(n, kInf);
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto s = static_cast<std::uint32_t>(geo.index(start.x, start.y));
  const auto t = static_cast<std::uint32_t>(geo.index(goal.x, goal.y));
  g[s] = 0.0;
  open.push({hScale * octile(goal.x - start.x, goal.y - start.y), 0.0, s});
  ReferenceGridResult r;
  const int w = geo.width;
  while (!open.empty()) {
    const Entry top = open.top();
    open.pop();
    if (closed[top.index] || top.g > g[top.index]) continue;
    closed[top.index] = 1;
    if (top.index == t) {
      r.solved = true;
      r.cost = g[t];
      return r;
    }
    ++r.expansions;
    const int x = static_cast<int>(top.index % w), y = static_cast<int>(top.index / w);
    const double ca = costs[top.index];
    for (const Move& m : kMoves) {
      const int nx = x + m.dx, ny = y + m.dy;
      if (!geo.contains(nx, ny)) continue;
      const auto ni = static_cast<std::uint32_t>(geo.index(nx, ny));
      if (closed[ni]) continue;
      const float cb = costs[ni];
      if (!std::isfinite(cb)) continue;
      if (m.dx != 0 && m.dy != 0 && (!std::isfinite(costs(nx, y)) || !std::isfinite(costs(x, ny)))) continue;
      const double ng = top.g + m.length * res * (baseCostPerMeter + 0.5 * (ca + cb));
      if (ng < g[ni]) {
        g[ni] = ng;
        parent[ni] = static_cast<std::int32_t>(top.index);
        open.push({ng + hScale * octile(goal.x - nx, goal.y - ny), ng, ni});
      }
    }
  }
  return r;
}

}  // namespace latnav::bench
