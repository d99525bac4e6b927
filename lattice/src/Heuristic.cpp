#include "latnav/lattice/Heuristic.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace latnav::lattice {

namespace {
// d rounded down to float: a lower bound stays one.
inline float floatBelow(double d) {
  float v = static_cast<float>(d);
  // v > d >= 0 here, so the next float towards zero is one bit pattern below.
  if (static_cast<double>(v) > d) v = std::bit_cast<float>(std::bit_cast<std::uint32_t>(v) - 1u);
  return v;
}
}  // namespace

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
  value_ = ZeroedBuffer<float>(env.geometry().cellCount(), true);
  dist_ = ZeroedBuffer<std::uint32_t>(env.geometry().cellCount(), true);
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
  computePlainCells();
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
  bucketWidth_ = 0.5 * minEdge;
  // Very high cell costs would need more than 2^22 buckets: widen them instead; the ring holds
  // every live key as long as it spans more than the largest edge, and a widened bucket is
  // emptied smallest key first.
  constexpr double kMaxBuckets = 4194304.0;
  double buckets = maxEdge / bucketWidth_ + 2.0;
  if (buckets > kMaxBuckets) {
    bucketWidth_ = maxEdge / (kMaxBuckets - 2.0);
    buckets = kMaxBuckets;
    exactBuckets_ = false;
  }
  ring_.resize(static_cast<std::size_t>(buckets));
  inverseBucketWidth_ = 1.0 / bucketWidth_;
  for (std::uint32_t c : goalCells) {
    dist_[c] = encodeDistance(0.0f);
    push(c, 0.0);
  }
}

void LatticeHeuristic::computePlainCells() {
  // A cell is plain when every cell within margin_ (in x and y) costs exactly 0: then every
  // relaxed edge it settles costs its length cost alone (SBPL: base x (0 + 1); Integral: base x
  // length + 0), the same value the full loop computes, without reading a cell.
  const bool sbpl = env_.mode().kind == CostMode::Kind::SbplCompatible;
  if (margin_ >= 255 || (sbpl && !(env_.mode().sbpl.obstacleThreshold > 0 && env_.mode().sbpl.inscribedThreshold > 0)))
    return;
  const int w = width_, h = height_, m = margin_;
  const float* g = env_.grid().data();
  plain_ = ZeroedBuffer<std::uint8_t>(static_cast<std::size_t>(w) * h, true);
  ZeroedBuffer<std::uint8_t> up(static_cast<std::size_t>(w) * h, true);
  std::vector<std::uint8_t> run(static_cast<std::size_t>(w));
  // Rows: 1 where no non-zero cell lies within m in the same row.
  for (int y = 0; y < h; ++y) {
    const float* row = g + static_cast<std::size_t>(y) * w;
    std::uint8_t* ok = plain_.data() + static_cast<std::size_t>(y) * w;
    int left = 255;
    for (int x = 0; x < w; ++x) {
      left = row[x] != 0.0f ? 0 : std::min(left + 1, 255);
      run[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(left);
    }
    int right = 255;
    for (int x = w - 1; x >= 0; --x) {
      right = row[x] != 0.0f ? 0 : std::min(right + 1, 255);
      ok[x] = std::min<int>(run[static_cast<std::size_t>(x)], right) > m ? 1 : 0;
    }
  }
  // Columns: plain where the m rows above and below (and the cell's) are all 1.
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* ok = plain_.data() + static_cast<std::size_t>(y) * w;
    std::uint8_t* u = up.data() + static_cast<std::size_t>(y) * w;
    const std::uint8_t* above = y > 0 ? u - w : nullptr;
    for (int x = 0; x < w; ++x)
      u[x] = ok[x] ? static_cast<std::uint8_t>(std::min(255, (above ? above[x] : 0) + 1)) : std::uint8_t{0};
  }
  std::fill(run.begin(), run.end(), std::uint8_t{0});
  for (int y = h - 1; y >= 0; --y) {
    std::uint8_t* ok = plain_.data() + static_cast<std::size_t>(y) * w;
    const std::uint8_t* u = up.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const int down = ok[x] ? std::min(255, run[static_cast<std::size_t>(x)] + 1) : 0;
      run[static_cast<std::size_t>(x)] = static_cast<std::uint8_t>(down);
      ok[x] = (u[x] > m && down > m && x >= m && x < w - m && y >= m && y < h - m) ? 1 : 0;
    }
  }
}

template <bool FromRoots>
void LatticeHeuristic::relaxPlain(std::uint32_t cell, double d) {
  const float* const value = value_.data();
  std::uint32_t* const dist = dist_.data();
  const std::int64_t c = static_cast<std::int64_t>(cell);
  for (const Pred& p : preds_) {
    const std::size_t oi = static_cast<std::size_t>(c + p.otherOffset);
    if (std::signbit(value[oi])) continue;  // settled
    const float nd = floatBelow(d + p.lengthCost);
    // Not reached (0) wraps to the largest value: any distance improves on it.
    if (std::bit_cast<std::uint32_t>(nd) < dist[oi] - 1u) {
      dist[oi] = encodeDistance(nd);
      push(static_cast<std::uint32_t>(oi), nd);
    }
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
  // Locals, not members: the pushes below write memory the compiler cannot tell apart from them.
  const float* const value = value_.data();
  std::uint32_t* const dist = dist_.data();
  const PredCell* const predCells = predCells_.data();
  const int width = width_, height = height_;
  const std::int64_t c = static_cast<std::int64_t>(cell);
  for (const Pred& p : preds_) {
    if constexpr (!Interior) {
      const int sx = FromRoots ? nx : nx - p.dx, sy = FromRoots ? ny : ny - p.dy;
      const int ox = FromRoots ? nx + p.dx : sx, oy = FromRoots ? ny + p.dy : sy;
      if (ox < 0 || oy < 0 || ox >= width || oy >= height) continue;
      if (sx + p.minX < 0 || sy + p.minY < 0 || sx + p.maxX >= width || sy + p.maxY >= height) continue;
    }
    const std::size_t oi = static_cast<std::size_t>(c + p.otherOffset);
    if (std::signbit(value[oi])) continue;  // settled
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
        const float v = base[predCells[k].offset];
        blocked |= v >= insc;
        m = v > m ? v : m;
      }
      if (blocked) continue;
      edge = p.lengthCost * (static_cast<double>(m) + 1.0);
    } else {
      if (cs == kInfF || ce == kInfF) continue;
      edge = p.lengthCost;
      for (std::uint32_t k = p.cellBegin; k < p.cellEnd; ++k)
        edge += static_cast<double>(base[predCells[k].offset]) * static_cast<double>(predCells[k].weight);
      if (!(edge < std::numeric_limits<double>::infinity())) continue;  // a lethal cell on the way
    }
    const float nd = floatBelow(d + edge);
    if (std::bit_cast<std::uint32_t>(nd) < dist[oi] - 1u) {
      dist[oi] = encodeDistance(nd);
      push(static_cast<std::uint32_t>(oi), nd);
    }
  }
}

void LatticeHeuristic::growUntil(std::size_t target) {
  const bool sbpl = env_.mode().kind == CostMode::Kind::SbplCompatible;
  float* const value = value_.data();
  const std::uint32_t* const dist = dist_.data();
  while (queued_ > 0 && !std::signbit(value[target])) {
    auto& bucket = ring_[currentBucket_ % ring_.size()];
    if (bucket.empty()) {
      ++currentBucket_;
      continue;
    }
    if (!exactBuckets_) {
      // Widened buckets are not final in any order: take the smallest key first.
      std::size_t best = bucket.size() - 1;
      for (std::size_t i = 0; i + 1 < bucket.size(); ++i)
        if (dist[bucket[i]] < dist[bucket[best]]) best = i;  // the encoding keeps the order
      std::swap(bucket[best], bucket.back());
    }
    const std::uint32_t cell = bucket.back();
    bucket.pop_back();
    --queued_;
    const float d = decodeDistance(dist[cell]);
    // Stale entries: already settled, or pushed into an earlier bucket than its final key.
    if (std::signbit(value[cell]) || bucketOf(d) != currentBucket_) continue;
    value[cell] = -d;
    ++settledCount_;
    const int x = static_cast<int>(cell % static_cast<std::uint32_t>(width_));
    const int y = static_cast<int>(cell / static_cast<std::uint32_t>(width_));
    const bool interior = x >= margin_ && y >= margin_ && x < width_ - margin_ && y < height_ - margin_;
    if (!plain_.empty() && plain_[cell]) {
      fromRoots_ ? relaxPlain<true>(cell, d) : relaxPlain<false>(cell, d);
    } else if (sbpl) {
      if (fromRoots_) interior ? relax<true, true, true>(cell, d) : relax<true, true, false>(cell, d);
      else interior ? relax<true, false, true>(cell, d) : relax<true, false, false>(cell, d);
    } else {
      if (fromRoots_) interior ? relax<false, true, true>(cell, d) : relax<false, true, false>(cell, d);
      else interior ? relax<false, false, true>(cell, d) : relax<false, false, false>(cell, d);
    }
  }
  if (!std::signbit(value[target])) value[target] = -std::numeric_limits<float>::infinity();  // unreachable
}

}  // namespace latnav::lattice
