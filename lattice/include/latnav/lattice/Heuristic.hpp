#pragma once
//! Admissible, consistent heuristics for the lattice search, per cell (heading-free):
//!  - Euclidean: distance to the goal region times the environment's minimum cost per metre;
//!  - 2D Dijkstra, grown lazily backwards from the goal cells over the relaxed lattice whose
//!    edges are the primitives' distinct (dx, dy) offsets, each with a lower bound on the cost of
//!    any primitive with that offset from that cell (SBPL: minimum base cost x (max(source, end
//!    cost) + 1); Integral: base x length + (source + end cost) x resolution / 2, since the
//!    centre line runs at least half a cell inside its first and its last cell).
//! (Both use the cells that every primitive with the offset passes, not only its ends.)
//! Every lattice edge maps onto a relaxed edge that costs no more, so the Dijkstra distance is a
//! lower bound that satisfies the triangle inequality along lattice edges.
//!
//!   LatticeHeuristic h(env, goalCells, true);
//!   double lb = h.value(x, y);   // +inf: the goal cannot be reached from (x, y)
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "latnav/core/StopCondition.hpp"
#include "latnav/lattice/LatticeEnvironment.hpp"
#include "latnav/lattice/ZeroedBuffer.hpp"

namespace latnav::lattice {

class LatticeHeuristic {
 public:
  //! goalCells: flat cell indices (y * width + x) of the goal region; goalCenter and
  //! goalRadius_m give the Euclidean part.
  //! `fromRoots`: false (forward search) grows the Dijkstra backwards from the goal cells, a
  //! lower bound on the cost to reach them; true (backward search) grows it forwards from the
  //! given cells (the start), a lower bound on the cost from them.
  LatticeHeuristic(const LatticeEnvironment& env, const std::vector<std::uint32_t>& goalCells, core::Point2 goalCenter,
                   double goalRadius_m, bool useDijkstra, bool fromRoots = false);

  double value(int x, int y) {
    const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
    // The relaxed-lattice distance already dominates the Euclidean bound (every relaxed edge
    // costs at least the minimum cost per metre times its chord), so it is used alone.
    if (!useDijkstra_) return euclidean(x, y);
    return valueAtCell(static_cast<std::uint32_t>(i));
  }
  //! value() by flat cell index (y * width + x), when usesDijkstra().
  double valueAtCell(std::uint32_t cell) {
    // One load on the hot path: the settled value, stored negated (see value_).
    const float v = value_[cell];
    if (std::signbit(v)) return -v;
    growUntil(cell);
    const float g = value_[cell];
    if (std::signbit(g)) return -g;
    // The growth was stopped (stopWith) before the cell settled: the Euclidean bound, still a
    // lower bound; the search stops at its next check of the same condition.
    const auto w = static_cast<std::uint32_t>(width_);
    return euclidean(static_cast<int>(cell % w), static_cast<int>(cell / w));
  }
  //! The Dijkstra's growth checks `stop` (deadline, cancel flag; not its iteration cap) every
  //! few thousand settled cells and, once it holds, settles no more cells: its set-up on a large
  //! map then counts against the planner's budget. `stop` must outlive the heuristic; nullptr:
  //! never stop.
  void stopWith(core::StopCondition* stop) { stop_ = stop; }
  //! True once the growth was stopped by the condition given to stopWith.
  bool stopped() const { return stopped_; }
  bool usesDijkstra() const { return useDijkstra_; }
  double euclidean(int x, int y) const {
    const double dx = (x + 0.5) * res_ - goalX_;
    const double dy = (y + 0.5) * res_ - goalY_;
    const double d = std::sqrt(dx * dx + dy * dy) - goalRadius_m_;
    return d > 0 ? d * rate_ : 0.0;
  }
  std::uint64_t settledCells() const { return settledCount_; }

 private:
  void growUntil(std::size_t target);
  struct Pred;
  template <bool Sbpl, bool FromRoots, bool Interior>
  void relax(std::uint32_t cell, double d, std::size_t clearance);
  //! `preds` as edges over cells that all cost 0.
  void relaxPlain(std::uint32_t cell, double d, const std::vector<Pred>& preds);
  void computeDetours();
  void computeClearance();
  void buildSets(int cap);

  const LatticeEnvironment& env_;
  int width_ = 0, height_ = 0;
  double res_ = 1.0, goalX_ = 0, goalY_ = 0, goalRadius_m_ = 0, rate_ = 0;
  bool useDijkstra_ = true;
  bool fromRoots_ = false;
  // Per cell, the settled value and the tentative distance: floats rounded down (so each stays a
  // lower bound), encoded so that zero bytes mean "not yet" and the arrays need no filling pass:
  // value_ holds -value once settled (+0.0: not settled; -inf: unreachable); dist_ holds the
  // float's bits + 1 (0: not reached; non-negative floats order like their bits). Apart, so the
  // search's lookups of settled values touch 4 bytes per cell.
  ZeroedBuffer<float> value_;
  ZeroedBuffer<std::uint32_t> dist_;
  static std::uint32_t encodeDistance(float d) { return std::bit_cast<std::uint32_t>(d) + 1u; }
  static float decodeDistance(std::uint32_t e) { return std::bit_cast<float>(e - 1u); }
  // Per cell, the Chebyshev distance (capped) to the closest cell that costs more than 0 or lies
  // off the map: the relaxed edges reaching less far cost their length costs, and those a chain
  // of such edges replaces (Pred::skipFrom) need no relaxing. Empty when the shortcut does not
  // apply. Per clearance: the edges taken as length costs and those that read cells.
  ZeroedBuffer<std::uint8_t> clearance_;
  std::vector<std::vector<Pred>> plainSets_, fullSets_;
  // Dial's bucket queue: bucket width = half the smallest relaxed edge (half, so a distance
  // rounded down to float still lands in a later bucket while distances stay below 2^22
  // smallest edges), so every cell in the lowest non-empty bucket is final and the order inside
  // a bucket does not matter. A ring of a power of two buckets (at most kRingBuckets) holds the
  // keys within its span of the current bucket; keys beyond it (edges through costly cells, when
  // the largest edge spans more) wait in a min-heap and move into the ring as it advances.
  static constexpr std::size_t kRingBuckets = 4096;
  std::uint64_t bucketOf(double d) const { return static_cast<std::uint64_t>(d * inverseBucketWidth_); }
  void push(std::uint32_t cell, double d) {
    const std::uint64_t b = bucketOf(d);
    if (b < currentBucket_ + ring_.size()) {
      ring_[b & ringMask_].push_back(cell);
    } else {
      pushFar(b, cell);
    }
    ++queued_;
  }
  void pushFar(std::uint64_t bucket, std::uint32_t cell);
  //! Moves the far keys that the ring now spans into it.
  void admitFar();
  double bucketWidth_ = 1.0;
  double inverseBucketWidth_ = 1.0;
  std::vector<std::vector<std::uint32_t>> ring_;
  std::uint64_t ringMask_ = 0;
  struct FarEntry {
    std::uint64_t bucket;
    std::uint32_t cell;
  };
  std::vector<FarEntry> far_;  // min-heap on bucket
  std::uint64_t currentBucket_ = 0;
  std::uint64_t queued_ = 0;  // in the ring and far_
  struct Pred {
    int dx, dy;
    double lengthCost;
    std::uint32_t cellBegin, cellEnd;
    int minX, maxX, minY, maxY;  // bounding box of the cells, relative to the source
    int reach;                   // Chebyshev distance of the farthest cell read from the settled cell
    int skipFrom;                // clearance from which a plain chain of other edges replaces it
    int middleReach;             // how far the cells read reach from the middle of their box
    std::int64_t middleOffset;   // flat offset of that middle cell from the settled cell
    std::int64_t sourceOffset;   // flat offset of the primitive's source from the settled cell
    std::int64_t otherOffset;    // flat offset of the cell being relaxed from the settled cell
  };
  int margin_ = 0;  // settled cells at least this far from every border skip bounds checks
  struct PredCell {
    std::int64_t offset;  // flat index offset relative to the source cell
    float weight;
  };
  std::vector<PredCell> predCells_;
  std::vector<Pred> preds_;
  std::uint64_t settledCount_ = 0;
  core::StopCondition* stop_ = nullptr;
  bool stopped_ = false;
};

}  // namespace latnav::lattice
