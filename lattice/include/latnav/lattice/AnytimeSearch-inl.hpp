#pragma once
//! AnytimeSearch<Space>: A*, weighted A* and ARA* (anytime, decreasing epsilon, reusing the
//! search between iterations) over any discrete state space. The per-node hot path has no
//! virtual calls, no std::function and no allocation per expansion: per-state data lives in one
//! lazily zeroed array; OPEN is a binary heap with lazy deletion (an improved state is pushed
//! again and stale entries are skipped when popped), which keeps the heap's sifting out of the
//! per-state array.
//!
//! Space requirements:
//!   std::uint32_t stateCount() const;
//!   double heuristic(std::uint32_t s);                    // admissible, consistent; +inf = dead end
//!   bool isGoal(std::uint32_t s) const;
//!   template <class F> void forEachSuccessor(std::uint32_t s, F&& f);  // f(succ, cost, tag)
//!   std::uint32_t predecessor(std::uint32_t s, std::uint16_t tag) const;
//!   double goalDistance(std::uint32_t s) const;           // only compared: approximate plans end at the closest state
//!
//!   AnytimeSearch<MySpace> search;
//!   SearchOutcome out = search.run(space, start, {3.0, 1.0, 0.2, true}, stop, stats);
//!   std::vector<std::uint32_t> states; std::vector<std::uint16_t> tags; search.path(out.goal, space, states, tags);
#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>

#include <sys/mman.h>
#include <limits>
#include <memory>
#include <vector>

#include "latnav/core/StopCondition.hpp"
#include "latnav/lattice/PlannerTypes.hpp"

namespace latnav::lattice {

struct SearchParams {
  double initialEpsilon = 1.0;
  double finalEpsilon = 1.0;
  double epsilonStep = 0.2;
  bool anytime = false;
};

struct SearchOutcome {
  enum class Kind { Found, Exhausted, Stopped } kind = Kind::Exhausted;
  bool hasSolution = false;
  std::uint32_t goal = 0;       //!< best goal state found
  double cost = 0.0;
  double epsilon = 0.0;         //!< bound of the best solution
  std::uint32_t closest = 0;    //!< visited state with the smallest goalDistance()
};

template <class Space>
class AnytimeSearch {
 public:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  //! `expanded`, when given, receives every expanded state in order (for pictures).
  SearchOutcome run(Space& space, std::uint32_t start, const SearchParams& params, core::StopCondition& stop,
                    PlannerStats& stats, std::vector<std::uint32_t>* expanded = nullptr);

  //! States start..goal and the tags of the steps between them.
  void path(std::uint32_t goal, const Space& space, std::vector<std::uint32_t>& states,
            std::vector<std::uint16_t>& tags) const;
  double g(std::uint32_t s) const { return info_[s].g; }
  bool visited(std::uint32_t s) const { return (info_[s].flags & kVisited) != 0; }

 private:
  static constexpr std::uint8_t kVisited = 1, kStart = 2, kIncons = 4, kQueued = 8;
  // Packed to 12 bytes: at 88M states (a 0.025 m building map at 16 headings) every byte counts.
  struct __attribute__((packed)) StateInfo {
    double g;
    std::uint16_t tag;
    std::uint8_t closedIteration;
    std::uint8_t flags;
  };
  // 16 bytes, so a node's four children share one cache line. g is kept as float only to
  // detect stale entries (a state expanded twice is caught by closedIteration) and break ties.
  struct HeapNode {
    double key;
    float g;
    std::uint32_t state;
  };
  // Anonymous mmap: zero pages on first touch, so states the search never reaches cost no
  // memory. (Not huge pages: a sparse early search, e.g. ARA*'s first iteration across a large
  // map, would make the kernel zero 2 MB for every state it touches.)
  struct MappedDeleter {
    std::size_t bytes = 0;
    void operator()(StateInfo* p) const {
      if (p) ::munmap(p, bytes);
    }
  };
  static std::unique_ptr<StateInfo[], MappedDeleter> allocateStates(std::size_t count) {
    const std::size_t page = 4096;
    const std::size_t bytes = ((count * sizeof(StateInfo) + page - 1) / page) * page;
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    return std::unique_ptr<StateInfo[], MappedDeleter>(static_cast<StateInfo*>(p), MappedDeleter{bytes});
  }
  // Places element 0 three nodes past a 64-byte boundary, so the four children of any node
  // (elements 4i+1 .. 4i+4) fill exactly one cache line: a sift-down touches one line per level.
  template <class T>
  struct ChildAlignedAllocator {
    using value_type = T;
    static constexpr std::size_t kLine = 64, kSkip = 3;
    static_assert(sizeof(T) * 4 == kLine);
    ChildAlignedAllocator() = default;
    template <class U>
    ChildAlignedAllocator(const ChildAlignedAllocator<U>&) {}
    T* allocate(std::size_t n) {
      void* p = ::operator new((n + kSkip) * sizeof(T), std::align_val_t{kLine});
      return static_cast<T*>(p) + kSkip;
    }
    void deallocate(T* p, std::size_t) { ::operator delete(p - kSkip, std::align_val_t{kLine}); }
    template <class U>
    bool operator==(const ChildAlignedAllocator<U>&) const {
      return true;
    }
  };
  using HeapVector = std::vector<HeapNode, ChildAlignedAllocator<HeapNode>>;
  static bool before(const HeapNode& a, const HeapNode& b) { return a.key < b.key || (a.key == b.key && a.g > b.g); }
  // OPEN: a 4-ary min-heap with lazy deletion (shallower than a binary heap, and the children
  // of a node sit in one cache line).
  void push(std::uint32_t s, double key) {
    heap_.push_back({key, static_cast<float>(info_[s].g), s});
    siftUp(heap_.size() - 1);
  }
  void siftUp(std::size_t i) {
    const HeapNode n = heap_[i];
    while (i > 0) {
      const std::size_t parent = (i - 1) / 4;
      if (!before(n, heap_[parent])) break;
      heap_[i] = heap_[parent];
      i = parent;
    }
    heap_[i] = n;
  }
  void popTop() {
    const HeapNode last = heap_.back();
    heap_.pop_back();
    const std::size_t size = heap_.size();
    if (size == 0) return;
    std::size_t i = 0;
    for (;;) {
      const std::size_t first = 4 * i + 1;
      if (first >= size) break;
      std::size_t best = first;
      const std::size_t end = first + 4 < size ? first + 4 : size;
      for (std::size_t c = first + 1; c < end; ++c)
        if (before(heap_[c], heap_[best])) best = c;
      if (!before(heap_[best], last)) break;
      heap_[i] = heap_[best];
      i = best;
    }
    heap_[i] = last;
  }
  void makeHeap() {
    for (std::size_t i = 1; i < heap_.size(); ++i) siftUp(i);
  }
  struct Successor {
    std::uint32_t state;
    std::uint16_t tag;
    double cost;
  };
  std::vector<Successor> successors_;
  // OPEN at epsilon 1: with a consistent heuristic keys never decrease, so a radix heap serves:
  // a push appends to the bucket of the highest bit in which the key's bits differ from the last
  // minimum's (non-negative doubles order like their bits), and only the lowest non-empty
  // bucket is ever scanned or split. Appends instead of the 4-ary heap's sift-downs, which miss
  // the cache at every level once OPEN outgrows it. Same order: smallest key, then largest g.
  struct RadixOpen {
    // Buckets 1..64 are lists of fixed-size chunks from one pool, recycled as buckets are split:
    // OPEN's memory follows its live entries, where growable vectors would each keep up to twice
    // their high-water size (and briefly three times while growing). Bucket 0 (all at the
    // minimum key) is a vector kept as a max-heap on g: ties go to the larger g.
    static constexpr std::size_t kChunk = 1024;  // entries per chunk: 16 KB
    struct Chunk {
      std::array<HeapNode, kChunk> nodes;
      Chunk* next = nullptr;
      std::size_t size = 0;
    };
    struct List {
      Chunk* head = nullptr;
      Chunk* tail = nullptr;
      bool empty() const { return head == nullptr; }
    };
    std::array<List, 65> buckets;  // [0] unused: see minimum
    std::vector<HeapNode> minimum;
    std::vector<std::unique_ptr<Chunk>> pool;  // owns every chunk
    Chunk* spare = nullptr;                    // free chunks, linked through next
    std::uint64_t last = 0;  // bits of the current minimum key
    std::size_t count = 0;
    static std::uint64_t bits(double k) { return std::bit_cast<std::uint64_t>(k); }
    static std::size_t bucketOf(std::uint64_t b, std::uint64_t minimum) {
      return b == minimum ? 0 : static_cast<std::size_t>(64 - std::countl_zero(b ^ minimum));
    }
    void release(Chunk* c) {
      c->size = 0;
      c->next = spare;
      spare = c;
    }
    void clear() {
      for (List& l : buckets) {
        for (Chunk* c = l.head; c;) {
          Chunk* next = c->next;
          release(c);
          c = next;
        }
        l = List{};
      }
      minimum.clear();
      last = 0;
      count = 0;
    }
    void append(List& l, const HeapNode& n) {
      if (!l.tail || l.tail->size == kChunk) {
        Chunk* c = spare;
        if (c) {
          spare = c->next;
          c->next = nullptr;
        } else {
          pool.push_back(std::make_unique<Chunk>());  // once per kChunk entries at most
          c = pool.back().get();
        }
        (l.tail ? l.tail->next : l.head) = c;
        l.tail = c;
      }
      l.tail->nodes[l.tail->size++] = n;
    }
    void place(const HeapNode& n, std::size_t i) {
      if (i == 0) {
        minimum.push_back(n);
        std::push_heap(minimum.begin(), minimum.end(), smallerG);
      } else {
        append(buckets[i], n);
      }
    }
    void push(HeapNode n) {
      std::uint64_t b = bits(n.key);
      // A key rounded below the minimum (consistency holds up to rounding) is the minimum.
      if (b < last) {
        b = last;
        n.key = std::bit_cast<double>(last);
      }
      place(n, bucketOf(b, last));
      ++count;
    }
    template <class F>
    void forEach(F&& f) const {
      for (const HeapNode& n : minimum) f(n);
      for (const List& l : buckets)
        for (const Chunk* c = l.head; c; c = c->next)
          for (std::size_t k = 0; k < c->size; ++k) f(c->nodes[k]);
    }
    static bool smallerG(const HeapNode& a, const HeapNode& b) { return a.g < b.g; }
    const HeapNode& top() {
      if (minimum.empty()) {
        std::size_t i = 1;
        while (buckets[i].empty()) ++i;
        const List split = buckets[i];
        buckets[i] = List{};
        std::uint64_t m = ~std::uint64_t{0};
        for (const Chunk* c = split.head; c; c = c->next)
          for (std::size_t k = 0; k < c->size; ++k) m = std::min(m, bits(c->nodes[k].key));
        last = m;
        // Every entry shares more leading bits with the new minimum: it moves to a lower bucket.
        // Each chunk goes back to the pool once moved, so the split needs no memory of its own.
        for (Chunk* c = split.head; c;) {
          for (std::size_t k = 0; k < c->size; ++k) {
            const HeapNode& n = c->nodes[k];
            const std::size_t j = bucketOf(bits(n.key), last);
            if (j == 0) {
              minimum.push_back(n);
            } else {
              append(buckets[j], n);
            }
          }
          Chunk* next = c->next;
          release(c);
          c = next;
        }
        std::make_heap(minimum.begin(), minimum.end(), smallerG);
      }
      return minimum.front();
    }
    void pop() {  // the entry of the last top()
      std::pop_heap(minimum.begin(), minimum.end(), smallerG);
      minimum.pop_back();
      --count;
    }
  };
  RadixOpen radix_;
  bool useRadix_ = false;
  void pushOpen(std::uint32_t s, double key) {
    if (useRadix_) {
      radix_.push({key, static_cast<float>(info_[s].g), s});
    } else {
      push(s, key);
    }
  }
  bool openEmpty() const { return useRadix_ ? radix_.count == 0 : heap_.empty(); }
  const HeapNode& openTop() { return useRadix_ ? radix_.top() : heap_.front(); }
  void popOpen() {
    if (useRadix_) {
      radix_.pop();
    } else {
      popTop();
    }
  }
  //! Drops stale entries (a better g was pushed since, or already expanded this iteration).
  void dropStale(std::uint8_t iteration) {
    while (!openEmpty()) {
      const HeapNode& top = openTop();
      const StateInfo& si = info_[top.state];
      if (top.g == static_cast<float>(si.g) && si.closedIteration != iteration) return;
      popOpen();
    }
  }

  std::unique_ptr<StateInfo[], MappedDeleter> info_;
  std::uint32_t stateCount_ = 0;
  HeapVector heap_;
  std::vector<std::uint32_t> incons_;
};

template <class Space>
SearchOutcome AnytimeSearch<Space>::run(Space& space, std::uint32_t start, const SearchParams& params,
                                        core::StopCondition& stop, PlannerStats& stats,
                                        std::vector<std::uint32_t>* expanded) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  constexpr double kInf = std::numeric_limits<double>::infinity();

  stateCount_ = space.stateCount();
  info_ = allocateStates(stateCount_);
  heap_.clear();
  radix_.clear();
  incons_.clear();
  successors_.reserve(1024);
  heap_.reserve(std::min<std::size_t>(stateCount_, std::size_t{1} << 20));

  SearchOutcome out;
  double bestGoalG = kInf;
  double closestH = kInf;
  out.closest = start;
  std::uint8_t iteration = 1;
  double eps = std::max(1.0, params.initialEpsilon);
  const double finalEps = std::max(1.0, std::min(params.finalEpsilon, eps));

  {
    StateInfo& s0 = info_[start];
    s0.g = 0.0;
    s0.flags = kVisited | kStart;
    const double h = space.heuristic(start);
    closestH = space.goalDistance(start);
    if (space.isGoal(start)) {
      bestGoalG = 0.0;
      out.goal = start;
      out.hasSolution = true;
    }
    useRadix_ = eps == 1.0;
    if (std::isfinite(h)) pushOpen(start, eps * h);
  }

  bool stopped = false;
  for (;;) {
    // ImprovePath
    for (;;) {
      dropStale(iteration);
      if (openEmpty() || bestGoalG <= openTop().key) break;
      if (stop.shouldStop(stats.expansions)) {
        stopped = true;
        break;
      }
      const std::uint32_t s = openTop().state;
      popOpen();
      // The next candidate's state is read by dropStale() after this expansion: fetch it now.
      if (!useRadix_ && !heap_.empty()) __builtin_prefetch(&info_[heap_.front().state]);
      StateInfo& si = info_[s];
      si.closedIteration = iteration;
      ++stats.expansions;
      if (expanded) expanded->push_back(s);
      if (space.isGoal(s)) continue;
      const double gs = si.g;
      // Two passes: collect the successors and prefetch their per-state data (random accesses
      // into a large array dominate otherwise), then relax them.
      successors_.clear();
      space.forEachSuccessor(s, [&](std::uint32_t t, double cost, std::uint16_t tag) {
        __builtin_prefetch(&info_[t], 1);
        successors_.push_back({t, tag, cost});
      });
      stats.generated += successors_.size();
      for (const Successor& succ : successors_) {
        const std::uint32_t t = succ.state;
        const double cost = succ.cost;
        const std::uint16_t tag = succ.tag;
        StateInfo& ti = info_[t];
        const double ng = gs + cost;
        if ((ti.flags & kVisited) && ng >= ti.g) continue;
        const bool firstVisit = !(ti.flags & kVisited);
        ti.g = ng;
        ti.tag = tag;
        ti.flags |= kVisited;
        const double h = space.heuristic(t);
        if (firstVisit) {
          const double d = space.goalDistance(t);
          if (d < closestH) {
            closestH = d;
            out.closest = t;
          }
        }
        if (space.isGoal(t) && ng < bestGoalG) {
          bestGoalG = ng;
          out.goal = t;
          out.hasSolution = true;
        }
        if (!std::isfinite(h)) continue;
        if (ti.closedIteration == iteration) {
          if (!(ti.flags & kIncons)) {
            ti.flags |= kIncons;
            incons_.push_back(t);
          }
        } else {
          pushOpen(t, ng + eps * h);
        }
      }
    }
    const bool found = std::isfinite(bestGoalG);
    IterationStats it;
    it.epsilon = eps;
    it.cost = found ? bestGoalG : kInf;
    it.expansions = stats.expansions;
    it.seconds = elapsed();
    if (found && !stopped) {
      stats.iterations.push_back(it);
      if (stats.firstSolutionSeconds < 0) stats.firstSolutionSeconds = it.seconds;
      out.cost = bestGoalG;
      out.epsilon = eps;
    } else if (found && stopped && !out.epsilon) {
      // Stopped before any iteration finished, but a goal was reached: no bound is proven.
      out.cost = bestGoalG;
    }
    if (stopped) {
      out.kind = SearchOutcome::Kind::Stopped;
      break;
    }
    if (!found) {
      out.kind = SearchOutcome::Kind::Exhausted;
      break;
    }
    if (!params.anytime || eps <= finalEps || iteration >= 250) {
      out.kind = SearchOutcome::Kind::Found;
      break;
    }
    eps = std::max(finalEps, eps - params.epsilonStep);
    // OPEN for the next iteration: the live entries (one per state) plus INCONS, rekeyed.
    HeapVector next;
    next.reserve((useRadix_ ? radix_.count : heap_.size()) + incons_.size());
    auto keepLive = [&](const HeapNode& n) {
      StateInfo& si = info_[n.state];
      if (n.g != static_cast<float>(si.g) || si.closedIteration == iteration || (si.flags & kQueued)) return;
      si.flags |= kQueued;
      next.push_back(n);
    };
    if (useRadix_) {
      radix_.forEach(keepLive);
    } else {
      for (const HeapNode& n : heap_) keepLive(n);
    }
    for (std::uint32_t t : incons_) {
      StateInfo& si = info_[t];
      si.flags &= static_cast<std::uint8_t>(~kIncons);
      if (si.flags & kQueued) continue;
      si.flags |= kQueued;
      next.push_back({0.0, static_cast<float>(si.g), t});
    }
    incons_.clear();
    ++iteration;
    for (HeapNode& n : next) {
      info_[n.state].flags &= static_cast<std::uint8_t>(~kQueued);
      n.key = info_[n.state].g + eps * space.heuristic(n.state);
    }
    useRadix_ = eps == 1.0;
    if (useRadix_) {
      heap_.clear();
      radix_.clear();
      for (const HeapNode& n : next) radix_.push(n);
    } else {
      heap_ = std::move(next);
      makeHeap();
    }
  }
  stats.seconds = elapsed();
  return out;
}

template <class Space>
void AnytimeSearch<Space>::path(std::uint32_t goal, const Space& space, std::vector<std::uint32_t>& states,
                                std::vector<std::uint16_t>& tags) const {
  states.clear();
  tags.clear();
  std::uint32_t s = goal;
  for (std::uint32_t guard = 0; guard <= stateCount_; ++guard) {
    states.push_back(s);
    if (info_[s].flags & kStart) break;
    tags.push_back(info_[s].tag);
    s = space.predecessor(s, info_[s].tag);
  }
  std::reverse(states.begin(), states.end());
  std::reverse(tags.begin(), tags.end());
}

}  // namespace latnav::lattice
