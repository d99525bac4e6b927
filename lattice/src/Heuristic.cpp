#include "latnav/lattice/Heuristic.hpp"

#include <cmath>
#include <limits>

namespace latnav::lattice {

LatticeHeuristic::LatticeHeuristic(const LatticeEnvironment& env, const std::vector<std::uint32_t>& goalCells,
                                   core::Point2 goalCenter, double goalRadius_m, bool useDijkstra)
    : env_(env),
      width_(env.width()),
      height_(env.height()),
      res_(env.geometry().resolution_m),
      goalX_(goalCenter.x),
      goalY_(goalCenter.y),
      goalRadius_m_(goalRadius_m),
      rate_(env.minCostPerMeter()),
      useDijkstra_(useDijkstra) {
  if (!useDijkstra_) return;
  dist_.assign(env.geometry().cellCount(), std::numeric_limits<double>::infinity());
  settled_.assign(env.geometry().cellCount(), 0);
  for (const auto& o : env.offsets()) preds_.push_back({o.dx, o.dy, o.lengthCost, o.cellCostFactor});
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
    const int ex = static_cast<int>(n.cell % static_cast<std::uint32_t>(width_));
    const int ey = static_cast<int>(n.cell / static_cast<std::uint32_t>(width_));
    const float ce = g[n.cell];
    if (sbpl ? (ce >= obs || ce >= insc) : ce == kInfF) continue;  // nothing can end here
    for (const Pred& p : preds_) {
      const int sx = ex - p.dx, sy = ey - p.dy;
      if (sx < 0 || sy < 0 || sx >= width_ || sy >= height_) continue;
      const std::size_t si = static_cast<std::size_t>(sy) * width_ + sx;
      if (settled_[si]) continue;
      const float cs = g[si];
      double edge;
      if (sbpl) {
        if (cs >= obs) continue;
        edge = p.lengthCost * (static_cast<double>(cs > ce ? cs : ce) + 1.0);
      } else {
        if (cs == kInfF) continue;
        edge = p.lengthCost + p.cellFactor * (static_cast<double>(cs) + static_cast<double>(ce));
      }
      const double nd = n.d + edge;
      if (nd < dist_[si]) {
        dist_[si] = nd;
        open_.push({nd, static_cast<std::uint32_t>(si)});
      }
    }
  }
  if (!settled_[target]) settled_[target] = 1;  // unreachable: stays +inf
}

}  // namespace latnav::lattice
