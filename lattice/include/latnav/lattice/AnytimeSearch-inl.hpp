#pragma once
//! AnytimeSearch<Space>: A*, weighted A* and ARA* (anytime, decreasing epsilon, reusing the
//! search between iterations) over any discrete state space. The per-node hot path has no
//! virtual calls, no std::function and no allocation per expansion: per-state data lives in one
//! lazily zeroed array, OPEN is an indexed binary heap.
//!
//! Space requirements:
//!   std::uint32_t stateCount() const;
//!   double heuristic(std::uint32_t s);                    // admissible, consistent; +inf = dead end
//!   bool isGoal(std::uint32_t s) const;
//!   template <class F> void forEachSuccessor(std::uint32_t s, F&& f);  // f(succ, cost, tag)
//!   std::uint32_t predecessor(std::uint32_t s, std::uint16_t tag) const;
//!
//!   AnytimeSearch<MySpace> search;
//!   SearchOutcome out = search.run(space, start, {3.0, 1.0, 0.2, true}, stop, stats);
//!   std::vector<std::uint32_t> states; std::vector<std::uint16_t> tags; search.path(out.goal, space, states, tags);
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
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
  std::uint32_t closest = 0;    //!< visited state with the smallest heuristic
};

template <class Space>
class AnytimeSearch {
 public:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  SearchOutcome run(Space& space, std::uint32_t start, const SearchParams& params, core::StopCondition& stop,
                    PlannerStats& stats);

  //! States start..goal and the tags of the steps between them.
  void path(std::uint32_t goal, const Space& space, std::vector<std::uint32_t>& states,
            std::vector<std::uint16_t>& tags) const;
  double g(std::uint32_t s) const { return info_[s].g; }
  bool visited(std::uint32_t s) const { return (info_[s].flags & kVisited) != 0; }

 private:
  static constexpr std::uint8_t kVisited = 1, kStart = 2, kIncons = 4;
  struct StateInfo {
    double g;
    std::uint32_t heapPos;  // 1-based position in heap_, 0: not in OPEN
    std::uint16_t tag;
    std::uint8_t closedIteration;
    std::uint8_t flags;
  };
  struct HeapNode {
    double key;
    double g;
    std::uint32_t state;
  };
  struct FreeDeleter {
    void operator()(StateInfo* p) const { std::free(p); }
  };
  static bool before(const HeapNode& a, const HeapNode& b) { return a.key < b.key || (a.key == b.key && a.g > b.g); }
  void siftUp(std::size_t i);
  void siftDown(std::size_t i);
  void push(std::uint32_t s, double key);
  std::uint32_t pop();

  std::unique_ptr<StateInfo[], FreeDeleter> info_;
  std::uint32_t stateCount_ = 0;
  std::vector<HeapNode> heap_;
  std::vector<std::uint32_t> incons_;
};

template <class Space>
void AnytimeSearch<Space>::siftUp(std::size_t i) {
  HeapNode n = heap_[i];
  while (i > 0) {
    const std::size_t parent = (i - 1) / 2;
    if (!before(n, heap_[parent])) break;
    heap_[i] = heap_[parent];
    info_[heap_[i].state].heapPos = static_cast<std::uint32_t>(i + 1);
    i = parent;
  }
  heap_[i] = n;
  info_[n.state].heapPos = static_cast<std::uint32_t>(i + 1);
}

template <class Space>
void AnytimeSearch<Space>::siftDown(std::size_t i) {
  const std::size_t size = heap_.size();
  HeapNode n = heap_[i];
  for (;;) {
    std::size_t child = 2 * i + 1;
    if (child >= size) break;
    if (child + 1 < size && before(heap_[child + 1], heap_[child])) ++child;
    if (!before(heap_[child], n)) break;
    heap_[i] = heap_[child];
    info_[heap_[i].state].heapPos = static_cast<std::uint32_t>(i + 1);
    i = child;
  }
  heap_[i] = n;
  info_[n.state].heapPos = static_cast<std::uint32_t>(i + 1);
}

template <class Space>
void AnytimeSearch<Space>::push(std::uint32_t s, double key) {
  StateInfo& si = info_[s];
  if (si.heapPos != 0) {
    const std::size_t i = si.heapPos - 1;
    heap_[i].key = key;
    heap_[i].g = si.g;
    siftUp(i);  // keys only decrease within an iteration
  } else {
    heap_.push_back({key, si.g, s});
    siftUp(heap_.size() - 1);
  }
}

template <class Space>
std::uint32_t AnytimeSearch<Space>::pop() {
  const std::uint32_t s = heap_.front().state;
  info_[s].heapPos = 0;
  heap_.front() = heap_.back();
  heap_.pop_back();
  if (!heap_.empty()) siftDown(0);
  return s;
}

template <class Space>
SearchOutcome AnytimeSearch<Space>::run(Space& space, std::uint32_t start, const SearchParams& params,
                                        core::StopCondition& stop, PlannerStats& stats) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  constexpr double kInf = std::numeric_limits<double>::infinity();

  stateCount_ = space.stateCount();
  // calloc: pages the search never touches cost no memory.
  info_.reset(static_cast<StateInfo*>(std::calloc(stateCount_, sizeof(StateInfo))));
  if (!info_) throw std::bad_alloc();
  heap_.clear();
  incons_.clear();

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
    closestH = h;
    if (space.isGoal(start)) {
      bestGoalG = 0.0;
      out.goal = start;
      out.hasSolution = true;
    }
    if (std::isfinite(h)) push(start, eps * h);
  }

  bool stopped = false;
  for (;;) {
    // ImprovePath
    while (!heap_.empty()) {
      if (bestGoalG <= heap_.front().key) break;
      if (stop.shouldStop(stats.expansions)) {
        stopped = true;
        break;
      }
      const std::uint32_t s = pop();
      StateInfo& si = info_[s];
      si.closedIteration = iteration;
      ++stats.expansions;
      if (space.isGoal(s)) continue;
      const double gs = si.g;
      space.forEachSuccessor(s, [&](std::uint32_t t, double cost, std::uint16_t tag) {
        ++stats.generated;
        StateInfo& ti = info_[t];
        const double ng = gs + cost;
        if ((ti.flags & kVisited) && ng >= ti.g) return;
        const bool firstVisit = !(ti.flags & kVisited);
        ti.g = ng;
        ti.tag = tag;
        ti.flags |= kVisited;
        const double h = space.heuristic(t);
        if (firstVisit && h < closestH) {
          closestH = h;
          out.closest = t;
        }
        if (space.isGoal(t) && ng < bestGoalG) {
          bestGoalG = ng;
          out.goal = t;
          out.hasSolution = true;
        }
        if (!std::isfinite(h)) return;
        if (ti.closedIteration == iteration) {
          if (!(ti.flags & kIncons)) {
            ti.flags |= kIncons;
            incons_.push_back(t);
          }
        } else {
          push(t, ng + eps * h);
        }
      });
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
    ++iteration;
    for (std::uint32_t t : incons_) {
      info_[t].flags &= static_cast<std::uint8_t>(~kIncons);
      if (info_[t].heapPos == 0) heap_.push_back({0.0, info_[t].g, t});
    }
    incons_.clear();
    for (HeapNode& n : heap_) n.key = info_[n.state].g + eps * space.heuristic(n.state);
    // Rebuild the heap bottom-up with the new keys.
    for (std::size_t i = 0; i < heap_.size(); ++i) info_[heap_[i].state].heapPos = static_cast<std::uint32_t>(i + 1);
    if (heap_.size() > 1)
      for (std::size_t i = heap_.size() / 2; i-- > 0;) siftDown(i);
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
