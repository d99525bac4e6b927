#include "latnav/lattice/Heuristic.hpp"

#include <cmath>
#include <algorithm>
#include <limits>

namespace latnav::lattice {

LatticeHeuristic::LatticeHeuristic(const LatticeEnvironment& env, const std::vector<std::uint32_t>& goalCells,
                                   core::Point2 goalCenter, double goalRadius_m, bool useDijkstra, bool fromRoots)
    : env_(env),
      width_(env.width()),
      height_(env.height()),
      res_(env.geometry().resolution_m),
      goalX_(goalCenter.x),
      goalY_(goalCenter.y),
      goalRadius_m_(goalRadius_m),
      rate_(env.minCostPerMeter()),
      useDijkstra_(useDijkstra),
      fromRoots_(fromRoots) {
  if (!useDijkstra_) return;
  dist_.assign(env.geometry().cellCount(), std::numeric_limits<double>::infinity());
  settled_.assign(env.geometry().cellCount(), 0);
  value_.assign(env.geometry().cellCount(), std::numeric_limits<float>::quiet_NaN());
  const auto& cells = env.offsetCells();
  for (const auto& o : env.offsets()) {
    Pred p{o.dx, o.dy, o.lengthCost, static_cast<std::uint32_t>(predCells_.size()), 0, 0, 0, 0, 0};
    for (std::uint32_t i = o.cellBegin; i < o.cellEnd; ++i) {
      p.minX = std::min(p.minX, cells[i].dx);
      p.maxX = std::max(p.maxX, cells[i].dx);
      p.minY = std::min(p.minY, cells[i].dy);
      p.maxY = std::max(p.maxY, cells[i].dy);
      predCells_.push_back({static_cast<std::int64_t>(cells[i].dy) * width_ + cells[i].dx, cells[i].weight});
    }
    p.cellEnd = static_cast<std::uint32_t>(predCells_.size());
    preds_.push_back(p);
  }
  for (std::uint32_t c : goalCells) {
    dist_[c] = 0.0;
    open_.push({0.0, c});
  }
}

void LatticeHeuristic::growUntil(std::size_t target) {
  const float* g = env_.grid().data();
  const bool sbpl = env_.mode().kind == CostMode::Kind::SbplCompatible;
  const float obs = env_.mode().sbpl.obstacleThreshold;
  const float insc = env_.mode().sbpl.inscribedThreshold;
  constexpr float kInfF = std::numeric_limits<float>::infinity();
  while (!open_.empty() && !settled_[target]) {
    const Node n = open_.top();
    open_.pop();
    if (settled_[n.cell] || n.d > dist_[n.cell]) continue;
    settled_[n.cell] = 1;
    ++settledCount_;
    {
      float v = static_cast<float>(n.d);
      if (static_cast<double>(v) > n.d) v = std::nextafter(v, 0.0f);
      value_[n.cell] = v;
    }
    const int nx = static_cast<int>(n.cell % static_cast<std::uint32_t>(width_));
    const int ny = static_cast<int>(n.cell / static_cast<std::uint32_t>(width_));
    const float cn = g[n.cell];
    // Backwards from the goal the settled cell is a primitive's end, forwards from the start
    // its source: nothing can end (resp. start) on an obstacle.
    if (fromRoots_ ? (sbpl ? cn >= obs : cn == kInfF) : (sbpl ? (cn >= obs || cn >= insc) : cn == kInfF)) continue;
    for (const Pred& p : preds_) {
      const int sx = fromRoots_ ? nx : nx - p.dx, sy = fromRoots_ ? ny : ny - p.dy;
      const int ox = fromRoots_ ? nx + p.dx : sx, oy = fromRoots_ ? ny + p.dy : sy;  // the other cell
      if (ox < 0 || oy < 0 || ox >= width_ || oy >= height_) continue;
      const std::size_t oi = static_cast<std::size_t>(oy) * width_ + ox;
      if (settled_[oi]) continue;
      const std::size_t si = static_cast<std::size_t>(sy) * width_ + sx;
      const std::size_t ei = fromRoots_ ? oi : n.cell;
      const float cs = g[si];
      const float ce = g[ei];
      if (sbpl ? (cs >= obs || ce >= obs || ce >= insc) : (cs == kInfF || ce == kInfF)) continue;
      // Cells the primitive would cross must lie on the map.
      if (sx + p.minX < 0 || sy + p.minY < 0 || sx + p.maxX >= width_ || sy + p.maxY >= height_) continue;
      const float* base = g + si;
      double edge;
      bool blocked = false;
      if (sbpl) {
        float m = cs > ce ? cs : ce;
        for (std::uint32_t k = p.cellBegin; k < p.cellEnd; ++k) {
          const float c = base[predCells_[k].offset];
          if (c >= insc) {
            blocked = true;
            break;
          }
          m = c > m ? c : m;
        }
        edge = p.lengthCost * (static_cast<double>(m) + 1.0);
      } else {
        edge = p.lengthCost;
        for (std::uint32_t k = p.cellBegin; k < p.cellEnd; ++k) {
          const float c = base[predCells_[k].offset];
          if (c == kInfF) {
            blocked = true;
            break;
          }
          edge += static_cast<double>(c) * static_cast<double>(predCells_[k].weight);
        }
      }
      if (blocked) continue;
      const double nd = n.d + edge;
      if (nd < dist_[oi]) {
        dist_[oi] = nd;
        open_.push({nd, static_cast<std::uint32_t>(oi)});
      }
    }
  }
  if (!settled_[target]) {  // unreachable
    settled_[target] = 1;
    value_[target] = std::numeric_limits<float>::infinity();
  }
}

}  // namespace latnav::lattice
