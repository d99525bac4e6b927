#include "latnav/lattice/Heuristic.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <utility>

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
    Pred p{o.dx, o.dy, o.lengthCost, static_cast<std::uint32_t>(predCells_.size()), 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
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
    // The box of every cell read (the settled cell and the other end included), its middle cell
    // and how far the box reaches from it.
    const int ex = fromRoots_ ? o.dx : sx, ey = fromRoots_ ? o.dy : sy;
    const int x0 = std::min({0, ex, sx + p.minX}), x1 = std::max({0, ex, sx + p.maxX});
    const int y0 = std::min({0, ey, sy + p.minY}), y1 = std::max({0, ey, sy + p.maxY});
    const int mx = x0 + (x1 - x0) / 2, my = y0 + (y1 - y0) / 2;
    p.middleOffset = static_cast<std::int64_t>(my) * width_ + mx;
    p.middleReach = std::max({x1 - mx, mx - x0, y1 - my, my - y0});
    margin_ = std::max(margin_, p.reach);
    preds_.push_back(p);
  }
  computeDetours();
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

void LatticeHeuristic::computeDetours() {
  // A relaxed edge is redundant where a chain of other edges, each over cells that cost 0, leads
  // to the same cell for no more: the distances stay the same without it. Find, longest first,
  // the edges such a chain of the edges kept replaces, and the clearance from which the whole
  // chain is plain: the farthest cell any of its edges reads, from the settled cell.
  const int span = 2 * margin_ + 2, side = 2 * span + 1;
  auto at = [&](int x, int y) { return static_cast<std::size_t>(y + span) * static_cast<std::size_t>(side) + (x + span); };
  struct Node {
    double cost;
    int reach;
  };
  std::vector<Node> best;
  using Item = std::pair<double, std::size_t>;
  std::vector<std::uint8_t> kept(preds_.size(), 1);
  // The cheapest chain of kept edges (all but `skip`) from the settled cell to (tx, ty), its cost
  // bounded by `limit`; returns its cost (+inf: none) and the farthest reach along it.
  auto chain = [&](std::size_t skip, int tx, int ty, double limit) {
    best.assign(static_cast<std::size_t>(side) * side, Node{std::numeric_limits<double>::infinity(), 0});
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    best[at(0, 0)] = {0.0, 0};
    open.push({0.0, at(0, 0)});
    while (!open.empty()) {
      const auto [cost, i] = open.top();
      open.pop();
      if (cost > best[i].cost) continue;
      const int x = static_cast<int>(i % static_cast<std::size_t>(side)) - span;
      const int y = static_cast<int>(i / static_cast<std::size_t>(side)) - span;
      if (x == tx && y == ty) break;
      const int here = std::max(std::abs(x), std::abs(y));
      for (std::size_t k = 0; k < preds_.size(); ++k) {
        if (!kept[k] || k == skip) continue;
        const Pred& q = preds_[k];
        const int nx = x + (fromRoots_ ? q.dx : -q.dx), ny = y + (fromRoots_ ? q.dy : -q.dy);
        if (std::abs(nx) > span || std::abs(ny) > span) continue;
        const double nc = cost + q.lengthCost;
        if (nc > limit) continue;
        const int reach = std::max(best[i].reach, here + q.reach);
        Node& n = best[at(nx, ny)];
        if (nc < n.cost || (nc == n.cost && reach < n.reach)) {
          n = {nc, reach};
          open.push({nc, at(nx, ny)});
        }
      }
    }
    return best[at(tx, ty)];
  };
  std::vector<std::size_t> order(preds_.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return preds_[a].lengthCost > preds_[b].lengthCost; });
  // Relative slack for the chain's cost: the sums differ from the edge's only by rounding.
  constexpr double kSlack = 1e-12;
  auto target = [&](const Pred& p) { return std::make_pair(fromRoots_ ? p.dx : -p.dx, fromRoots_ ? p.dy : -p.dy); };
  for (std::size_t k : order) {
    const auto [tx, ty] = target(preds_[k]);
    if (chain(k, tx, ty, preds_[k].lengthCost * (1 + kSlack)).cost <= preds_[k].lengthCost * (1 + kSlack)) kept[k] = 0;
  }
  for (std::size_t k = 0; k < preds_.size(); ++k) {
    Pred& p = preds_[k];
    p.skipFrom = std::numeric_limits<int>::max();
    if (kept[k]) continue;
    const auto [tx, ty] = target(p);
    // Against the final kept set: a chain found earlier may have used edges removed since.
    const Node n = chain(preds_.size(), tx, ty, p.lengthCost * (1 + kSlack));
    if (n.cost <= p.lengthCost * (1 + kSlack)) {
      p.skipFrom = n.reach + 1;
    } else {
      kept[k] = 1;
    }
  }
}

void LatticeHeuristic::buildSets(int cap) {
  // Per clearance c: the edges skipped (their chain is plain), those taken as length costs
  // (reach below c) and those that read cells. Shortest reach first within each.
  plainSets_.assign(static_cast<std::size_t>(cap) + 1, {});
  fullSets_.assign(static_cast<std::size_t>(cap) + 1, {});
  std::vector<Pred> byReach = preds_;
  std::stable_sort(byReach.begin(), byReach.end(), [](const Pred& a, const Pred& b) { return a.reach < b.reach; });
  for (int c = 0; c <= cap; ++c)
    for (const Pred& p : byReach) {
      if (p.skipFrom <= c) continue;
      (p.reach < c ? plainSets_ : fullSets_)[static_cast<std::size_t>(c)].push_back(p);
    }
}

void LatticeHeuristic::computeClearance() {
  // A relaxed edge whose every cell (source, end, those between) costs exactly 0 costs its length
  // cost alone (SBPL: base x (0 + 1); Integral: base x length + 0), the value the full loop
  // computes, without reading a cell. clearance_ says for which edges of a cell that holds: the
  // Chebyshev distance to the closest cell that costs more than 0 or lies off the map, capped at
  // margin_ + 1, so the edges with reach below it.
  const bool sbpl = env_.mode().kind == CostMode::Kind::SbplCompatible;
  if (margin_ >= 254 || (sbpl && !(env_.mode().sbpl.obstacleThreshold > 0 && env_.mode().sbpl.inscribedThreshold > 0))) {
    buildSets(0);  // every edge reads its cells
    return;
  }
  const int w = width_, h = height_;
  int cap = margin_ + 1;
  for (const Pred& p : preds_)
    if (p.skipFrom < 255) cap = std::max(cap, p.skipFrom);
  if (cap > 255) cap = 255;
  buildSets(cap);
  const float* g = env_.grid().data();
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

void LatticeHeuristic::relaxPlain(std::uint32_t cell, double d, const std::vector<Pred>& preds) {
  std::uint32_t* const dist = dist_.data();
  const std::int64_t c = static_cast<std::int64_t>(cell);
  for (const Pred& p : preds) {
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
void LatticeHeuristic::relax(std::uint32_t cell, double d, std::size_t clearance) {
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
  std::uint32_t* const dist = dist_.data();
  // Every settled cell's distance lies below d plus one bucket width (Dijkstra order).
  const std::uint32_t settledBits = std::bit_cast<std::uint32_t>(floatBelow(d + bucketWidth_));
  const PredCell* const predCells = predCells_.data();
  const std::uint8_t* const clear = clearance_.empty() ? nullptr : clearance_.data();
  const int width = width_, height = height_;
  const std::int64_t c = static_cast<std::int64_t>(cell);
  // The edges whose cells all cost 0 (within the clearance; they stay on the map), then the rest.
  relaxPlain(cell, d, plainSets_[clearance]);
  for (const Pred& p : fullSets_[clearance]) {
    if constexpr (!Interior) {
      const int sx = FromRoots ? nx : nx - p.dx, sy = FromRoots ? ny : ny - p.dy;
      const int ox = FromRoots ? nx + p.dx : sx, oy = FromRoots ? ny + p.dy : sy;
      if (ox < 0 || oy < 0 || ox >= width || oy >= height) continue;
      if (sx + p.minX < 0 || sy + p.minY < 0 || sx + p.maxX >= width || sy + p.maxY >= height) continue;
    }
    const std::size_t oi = static_cast<std::size_t>(c + p.otherOffset);
    // Settled, or no edge can improve it (every edge is at least two bucket widths long).
    if (dist[oi] - 1u <= settledBits) continue;
    const std::size_t si = static_cast<std::size_t>(c + p.sourceOffset);
    double edge;
    if (clear && clear[c + p.middleOffset] > p.middleReach) {
      // Every cell it reads costs 0 (the clearance around the middle of its box says so).
      edge = p.lengthCost;
    } else if constexpr (Sbpl) {
      const float cs = g[si];
      const float ce = FromRoots ? g[oi] : cn;
      const float* base = g + si;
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
      const float cs = g[si];
      const float ce = FromRoots ? g[oi] : cn;
      const float* base = g + si;
      if (cs == kInfF || ce == kInfF) continue;
      // Cells mostly cost 0 or are lethal (occupancy maps): tell those apart first, without the
      // sum's chain of dependent additions. The same edge either way.
      std::uint32_t costly = 0;
      bool lethal = false;
      for (std::uint32_t k = p.cellBegin; k < p.cellEnd; ++k) {
        const float v = base[predCells[k].offset];
        costly |= std::bit_cast<std::uint32_t>(v);
        lethal |= v == kInfF;
      }
      if (lethal) continue;
      edge = p.lengthCost;
      if (costly != 0) {
        for (std::uint32_t k = p.cellBegin; k < p.cellEnd; ++k)
          edge += static_cast<double>(base[predCells[k].offset]) * static_cast<double>(predCells[k].weight);
        if (!(edge < std::numeric_limits<double>::infinity())) continue;  // the sum overflowed
      }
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
  if (stopped_) return;
  // Settled cells until the next look at the stop condition (deadline, cancel flag).
  constexpr std::uint32_t kStopCheckCells = 4096;
  std::uint32_t untilCheck = kStopCheckCells;
  while (queued_ > 0 && !std::signbit(value[target])) {
    if (stop_ != nullptr && --untilCheck == 0) {
      untilCheck = kStopCheckCells;
      if (stop_->checkNow()) {
        stopped_ = true;
        return;  // target stays unsettled: valueAtCell falls back to the Euclidean bound
      }
    }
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
    const std::size_t k = clearance_.empty() ? 0 : clearance_[cell];
    if (fullSets_[k].empty()) {
      relaxPlain(cell, d, plainSets_[k]);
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
