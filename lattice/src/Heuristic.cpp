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
    Pred p{o.dx, o.dy, o.lengthCost, static_cast<std::uint32_t>(predCells_.size()), 0, 0, 0, 0, 0, 0, 0, 0};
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
    p.reach = std::max({std::abs(o.dx), std::abs(o.dy), std::abs(sx + p.minX), std::abs(sx + p.maxX),
                        std::abs(sy + p.minY), std::abs(sy + p.maxY)});
    margin_ = std::max(margin_, p.reach);
    preds_.push_back(p);
  }
  // Shortest reach first: a cell near a costly cell still takes the short edges without reading
  // cells (see clearance_).
  std::stable_sort(preds_.begin(), preds_.end(), [](const Pred& a, const Pred& b) { return a.reach < b.reach; });
  computeClearance();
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
  inverseBucketWidth_ = 1.0 / bucketWidth_;
  // A ring spanning more than the largest edge holds every live key (no far keys).
  const double buckets = maxEdge / bucketWidth_ + 2.0;
  std::size_t ringSize = 1;
  while (ringSize < kRingBuckets && static_cast<double>(ringSize) < buckets) ringSize *= 2;
  ring_.resize(ringSize);
  ringMask_ = ringSize - 1;
  for (std::uint32_t c : goalCells) {
    dist_[c] = encodeDistance(0.0f);
    push(c, 0.0);
  }
}

void LatticeHeuristic::computeClearance() {
  // A relaxed edge whose every cell (source, end, those between) costs exactly 0 costs its length
  // cost alone (SBPL: base x (0 + 1); Integral: base x length + 0), the value the full loop
  // computes, without reading a cell. clearance_ says for which edges of a cell that holds: the
  // Chebyshev distance to the closest cell that costs more than 0 or lies off the map, capped at
  // margin_ + 1, so the edges with reach below it.
  const bool sbpl = env_.mode().kind == CostMode::Kind::SbplCompatible;
  if (margin_ >= 254 || (sbpl && !(env_.mode().sbpl.obstacleThreshold > 0 && env_.mode().sbpl.inscribedThreshold > 0)))
    return;
  const int w = width_, h = height_;
  const int cap = margin_ + 1;
  const float* g = env_.grid().data();
  plainPreds_.assign(static_cast<std::size_t>(cap) + 1, 0);
  for (int c = 0; c <= cap; ++c)
    for (const Pred& p : preds_) plainPreds_[static_cast<std::size_t>(c)] += p.reach < c ? 1u : 0u;
  // Rows: the distance to the closest costly cell in the same row (the map's ends count).
  std::vector<std::uint8_t> across(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    const float* row = g + static_cast<std::size_t>(y) * w;
    std::uint8_t* out = across.data() + static_cast<std::size_t>(y) * w;
    int left = 0;
    for (int x = 0; x < w; ++x) {
      left = row[x] != 0.0f ? 0 : std::min(left + 1, cap);
      out[x] = static_cast<std::uint8_t>(left);
    }
    int right = 0;
    for (int x = w - 1; x >= 0; --x) {
      right = row[x] != 0.0f ? 0 : std::min(right + 1, cap);
      out[x] = std::min(out[x], static_cast<std::uint8_t>(right));
    }
  }
  // Columns: the Chebyshev distance is the smallest over the rows within cap of
  // max(row distance, rows apart); rows off the map count as costly.
  clearance_ = ZeroedBuffer<std::uint8_t>(static_cast<std::size_t>(w) * h, true);
  for (int y = 0; y < h; ++y) {
    std::uint8_t* out = clearance_.data() + static_cast<std::size_t>(y) * w;
    const std::uint8_t edge = static_cast<std::uint8_t>(std::min({cap, y + 1, h - y}));
    for (int x = 0; x < w; ++x) out[x] = edge;
    for (int dy = -cap + 1; dy < cap; ++dy) {
      const int yy = y + dy;
      if (yy < 0 || yy >= h) continue;
      const std::uint8_t apart = static_cast<std::uint8_t>(std::abs(dy));
      const std::uint8_t* in = across.data() + static_cast<std::size_t>(yy) * w;
      for (int x = 0; x < w; ++x) out[x] = std::min(out[x], std::max(in[x], apart));
    }
  }
}

void LatticeHeuristic::relaxPlain(std::uint32_t cell, double d, std::size_t count) {
  std::uint32_t* const dist = dist_.data();
  const std::int64_t c = static_cast<std::int64_t>(cell);
  const Pred* const preds = preds_.data();
  for (std::size_t i = 0; i < count; ++i) {
    const Pred& p = preds[i];
    const std::size_t oi = static_cast<std::size_t>(c + p.otherOffset);
    // No check for settled cells: a settled cell's distance is below d plus half the smallest
    // edge (Dijkstra order, half-edge buckets), so below nd, and the test below fails for it.
    const float nd = floatBelow(d + p.lengthCost);
    // Not reached (0) wraps to the largest value: any distance improves on it.
    if (std::bit_cast<std::uint32_t>(nd) < dist[oi] - 1u) {
      dist[oi] = encodeDistance(nd);
      push(static_cast<std::uint32_t>(oi), nd);
    }
  }
}

template <bool Sbpl, bool FromRoots, bool Interior>
void LatticeHeuristic::relax(std::uint32_t cell, double d, std::size_t plainCount) {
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
  // The edges whose cells all cost 0 (within the clearance; they stay on the map), then the rest.
  relaxPlain(cell, d, plainCount);
  for (auto it = preds_.begin() + static_cast<std::ptrdiff_t>(plainCount); it != preds_.end(); ++it) {
    const Pred& p = *it;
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

void LatticeHeuristic::pushFar(std::uint64_t bucket, std::uint32_t cell) {
  far_.push_back({bucket, cell});
  std::push_heap(far_.begin(), far_.end(), [](const FarEntry& a, const FarEntry& b) { return a.bucket > b.bucket; });
}

void LatticeHeuristic::admitFar() {
  auto later = [](const FarEntry& a, const FarEntry& b) { return a.bucket > b.bucket; };
  // Only the ring's own buckets are ever empty here: with nothing in them, skip to the next far key.
  if (queued_ == far_.size()) currentBucket_ = std::max(currentBucket_, far_.front().bucket);
  while (!far_.empty() && far_.front().bucket < currentBucket_ + ring_.size()) {
    ring_[far_.front().bucket & ringMask_].push_back(far_.front().cell);
    std::pop_heap(far_.begin(), far_.end(), later);
    far_.pop_back();
  }
}

void LatticeHeuristic::growUntil(std::size_t target) {
  const bool sbpl = env_.mode().kind == CostMode::Kind::SbplCompatible;
  float* const value = value_.data();
  const std::uint32_t* const dist = dist_.data();
  while (queued_ > 0 && !std::signbit(value[target])) {
    auto& bucket = ring_[currentBucket_ & ringMask_];
    if (bucket.empty()) {
      ++currentBucket_;
      if (!far_.empty()) admitFar();
      continue;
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
    const std::size_t k = clearance_.empty() ? 0 : plainPreds_[clearance_[cell]];
    if (k == preds_.size()) {
      relaxPlain(cell, d, k);
    } else if (sbpl) {
      if (fromRoots_) interior ? relax<true, true, true>(cell, d, k) : relax<true, true, false>(cell, d, k);
      else interior ? relax<true, false, true>(cell, d, k) : relax<true, false, false>(cell, d, k);
    } else {
      if (fromRoots_) interior ? relax<false, true, true>(cell, d, k) : relax<false, true, false>(cell, d, k);
      else interior ? relax<false, false, true>(cell, d, k) : relax<false, false, false>(cell, d, k);
    }
  }
  if (!std::signbit(value[target])) value[target] = -std::numeric_limits<float>::infinity();  // unreachable
}

}  // namespace latnav::lattice
