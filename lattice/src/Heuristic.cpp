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
  value_.assign(env.geometry().cellCount(), std::numeric_limits<float>::quiet_NaN());
  const auto& cells = env.offsetCells();
  for (const auto& o : env.offsets()) {
    Pred p{o.dx, o.dy, o.lengthCost, static_cast<std::uint32_t>(predCells_.size()), 0, 0, 0, 0, 0, 0, 0};
    for (std::uint32_t i = o.cellBegin; i < o.cellEnd; ++i) {
      p.minX = std::min(p.minX, cells[i].dx);
      p.maxX = std::max(p.maxX, cells[i].dx);
      p.minY = std::min(p.minY, cells[i].dy);
      p.maxY = std::max(p.maxY, cells[i].dy);
      predCells_.push_back({static_cast<std::int64_t>(cells[i].dy) * width_ + cells[i].dx, cells[i].weight});
    }
    p.cellEnd = static_cast<std::uint32_t>(predCells_.size());
    const std::int64_t flat = static_cast<std::int64_t>(o.dy) * width_ + o.dx;
    p.sourceOffset = fromRoots_ ? 0 : -flat;
    p.otherOffset = fromRoots_ ? flat : -flat;
    // Every cell touched relative to the settled cell: the source box, shifted when the source
    // is not the settled cell, and the other end.
    const int sx = fromRoots_ ? 0 : -o.dx, sy = fromRoots_ ? 0 : -o.dy;
    margin_ = std::max({margin_, std::abs(o.dx), std::abs(o.dy), std::abs(sx + p.minX), std::abs(sx + p.maxX),
                        std::abs(sy + p.minY), std::abs(sy + p.maxY)});
    preds_.push_back(p);
  }
  // Bucket width and ring size from the smallest and largest possible relaxed edge.
  double minEdge = std::numeric_limits<double>::infinity(), maxEdge = 0.0;
  float maxCost = 0.0f;
  for (float c : env.grid().values())
    if (std::isfinite(c)) maxCost = std::max(maxCost, c);
  const bool sbpl = env.mode().kind == CostMode::Kind::SbplCompatible;
  for (const Pred& p : preds_) {
    minEdge = std::min(minEdge, p.lengthCost);
    double hi = p.lengthCost;
    if (sbpl) {
      hi = p.lengthCost * (static_cast<double>(std::min(maxCost, 255.0f)) + 1.0);
    } else {
      for (std::uint32_t k = p.cellBegin; k < p.cellEnd; ++k) hi += static_cast<double>(maxCost) * predCells_[k].weight;
    }
    maxEdge = std::max(maxEdge, hi);
  }
  if (!(minEdge > 0) || !std::isfinite(minEdge)) minEdge = 1.0;
  bucketWidth_ = minEdge * (1.0 - 1e-9);
  // Very high cell costs would need more than 2^22 buckets: widen them instead; the ring holds
  // every live key as long as it spans more than the largest edge, and a widened bucket is
  // emptied smallest key first.
  double buckets = maxEdge / bucketWidth_ + 2.0;
  if (buckets > 4194304.0) {
    bucketWidth_ = maxEdge / 4194302.0;
    buckets = 4194304.0;
    exactBuckets_ = false;
  }
  ring_.resize(static_cast<std::size_t>(buckets));
  for (std::uint32_t c : goalCells) {
    dist_[c] = 0.0;
    push(c, 0.0);
  }
}

template <bool Sbpl, bool FromRoots, bool Interior>
void LatticeHeuristic::relax(std::uint32_t cell, double d) {
  const float* g = env_.grid().data();
  const float obs = env_.mode().sbpl.obstacleThreshold;
  const float insc = env_.mode().sbpl.inscribedThreshold;
  constexpr float kInfF = std::numeric_limits<float>::infinity();
  const int nx = static_cast<int>(cell % static_cast<std::uint32_t>(width_));
  const int ny = static_cast<int>(cell / static_cast<std::uint32_t>(width_));
  const float cn = g[cell];
  // Backwards from the goal the settled cell is a primitive's end, forwards from the start its
  // source: nothing can end (resp. start) on an obstacle.
  if constexpr (Sbpl) {
    if (cn >= obs || (!FromRoots && cn >= insc)) return;
  } else {
    if (cn == kInfF) return;
  }
  const std::int64_t c = static_cast<std::int64_t>(cell);
  for (const Pred& p : preds_) {
    if constexpr (!Interior) {
      const int sx = FromRoots ? nx : nx - p.dx, sy = FromRoots ? ny : ny - p.dy;
      const int ox = FromRoots ? nx + p.dx : sx, oy = FromRoots ? ny + p.dy : sy;
      if (ox < 0 || oy < 0 || ox >= width_ || oy >= height_) continue;
      if (sx + p.minX < 0 || sy + p.minY < 0 || sx + p.maxX >= width_ || sy + p.maxY >= height_) continue;
    }
    const std::size_t oi = static_cast<std::size_t>(c + p.otherOffset);
    if (value_[oi] == value_[oi]) continue;  // settled
    const std::size_t si = static_cast<std::size_t>(c + p.sourceOffset);
    const float cs = g[si];
    const float ce = FromRoots ? g[oi] : cn;
    const float* base = g + si;
    double edge;
    if constexpr (Sbpl) {
      if (cs >= obs || ce >= obs || ce >= insc) continue;
      float m = cs > ce ? cs : ce;
      bool blocked = false;
      for (std::uint32_t k = p.cellBegin; k < p.cellEnd; ++k) {
        const float v = base[predCells_[k].offset];
        blocked |= v >= insc;
        m = v > m ? v : m;
      }
      if (blocked) continue;
      edge = p.lengthCost * (static_cast<double>(m) + 1.0);
    } else {
      if (cs == kInfF || ce == kInfF) continue;
      edge = p.lengthCost;
      for (std::uint32_t k = p.cellBegin; k < p.cellEnd; ++k)
        edge += static_cast<double>(base[predCells_[k].offset]) * static_cast<double>(predCells_[k].weight);
      if (!(edge < std::numeric_limits<double>::infinity())) continue;  // a lethal cell on the way
    }
    const double nd = d + edge;
    if (nd < dist_[oi]) {
      dist_[oi] = nd;
      push(static_cast<std::uint32_t>(oi), nd);
    }
  }
}

void LatticeHeuristic::growUntil(std::size_t target) {
  const bool sbpl = env_.mode().kind == CostMode::Kind::SbplCompatible;
  while (queued_ > 0 && value_[target] != value_[target]) {
    auto& bucket = ring_[currentBucket_ % ring_.size()];
    if (bucket.empty()) {
      ++currentBucket_;
      continue;
    }
    if (!exactBuckets_) {
      // Widened buckets are not final in any order: take the smallest key first.
      std::size_t best = bucket.size() - 1;
      for (std::size_t i = 0; i + 1 < bucket.size(); ++i)
        if (dist_[bucket[i]] < dist_[bucket[best]]) best = i;
      std::swap(bucket[best], bucket.back());
    }
    const std::uint32_t cell = bucket.back();
    bucket.pop_back();
    --queued_;
    const double d = dist_[cell];
    // Stale entries: already settled, or pushed into an earlier bucket than its final key.
    if (value_[cell] == value_[cell] || static_cast<std::uint64_t>(d / bucketWidth_) != currentBucket_) continue;
    const Node n{d, cell};
    float v = static_cast<float>(n.d);
    if (static_cast<double>(v) > n.d) v = std::nextafter(v, 0.0f);
    value_[n.cell] = v;
    ++settledCount_;
    const int x = static_cast<int>(n.cell % static_cast<std::uint32_t>(width_));
    const int y = static_cast<int>(n.cell / static_cast<std::uint32_t>(width_));
    const bool interior = x >= margin_ && y >= margin_ && x < width_ - margin_ && y < height_ - margin_;
    if (sbpl) {
      if (fromRoots_) interior ? relax<true, true, true>(n.cell, n.d) : relax<true, true, false>(n.cell, n.d);
      else interior ? relax<true, false, true>(n.cell, n.d) : relax<true, false, false>(n.cell, n.d);
    } else {
      if (fromRoots_) interior ? relax<false, true, true>(n.cell, n.d) : relax<false, true, false>(n.cell, n.d);
      else interior ? relax<false, false, true>(n.cell, n.d) : relax<false, false, false>(n.cell, n.d);
    }
  }
  if (value_[target] != value_[target]) value_[target] = std::numeric_limits<float>::infinity();  // unreachable
}

}  // namespace latnav::lattice
