#pragma once
// The lattice tests' one brute force: a plain Dijkstra over every (x, y, heading) state that reads
// nothing but LatticeEnvironment::actionCost, written independently of the planners and the
// heuristics it checks. State index: (y * width + x) * headingCount + heading.
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "latnav/core/PlanResult.hpp"
#include "latnav/lattice/LatticeEnvironment.hpp"

namespace latnav::testing {

struct LatticeDijkstraResult {
  std::vector<double> dist;      //!< per state; +inf: not reached (or not settled before the stop)
  std::uint64_t expansions = 0;  //!< states settled
};

inline std::size_t latticeStateIndex(const lattice::LatticeEnvironment& env, int x, int y, int heading) {
  return (static_cast<std::size_t>(y) * static_cast<std::size_t>(env.width()) + static_cast<std::size_t>(x)) *
             static_cast<std::size_t>(env.headingCount()) +
         static_cast<std::size_t>(heading);
}

//! Costs from the roots along the actions (forward), or to them against the actions (backward:
//! dist[s] is the cheapest cost from s to a root). Stops once `stopAt` (a state index) is settled.
inline LatticeDijkstraResult latticeDijkstra(const lattice::LatticeEnvironment& env, const std::vector<std::size_t>& roots,
                                            bool forward = true,
                                            std::size_t stopAt = std::numeric_limits<std::size_t>::max()) {
  const int w = env.width(), h = env.height(), nh = env.headingCount();
  LatticeDijkstraResult out;
  out.dist.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * static_cast<std::size_t>(nh),
                  std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  for (const std::size_t r : roots) {
    out.dist[r] = 0.0;
    q.push({0.0, r});
  }
  const auto relax = [&](double d, std::size_t j) {
    if (d < out.dist[j]) q.push({out.dist[j] = d, j});
  };
  while (!q.empty()) {
    const auto [d, i] = q.top();
    q.pop();
    if (d > out.dist[i]) continue;
    ++out.expansions;
    if (i == stopAt) break;
    const int t = static_cast<int>(i % static_cast<std::size_t>(nh));
    const int cell = static_cast<int>(i / static_cast<std::size_t>(nh));
    const int x = cell % w, y = cell / w;
    if (forward) {
      for (std::uint32_t a = env.actionBegin(t); a < env.actionBegin(t + 1); ++a) {
        const lattice::Action& act = env.action(a);
        const double c = env.actionCost(x, y, act);
        if (std::isfinite(c)) relax(d + c, latticeStateIndex(env, x + act.dx, y + act.dy, act.endHeading));
      }
    } else {
      for (std::uint32_t k = env.incomingBegin(t); k < env.incomingBegin(t + 1); ++k) {
        const lattice::Action& act = env.action(env.incomingAction(k));
        const int sx = x - act.dx, sy = y - act.dy;
        if (sx < 0 || sy < 0 || sx >= w || sy >= h) continue;
        const double c = env.actionCost(sx, sy, act);
        if (std::isfinite(c)) relax(d + c, latticeStateIndex(env, sx, sy, act.startHeading));
      }
    }
  }
  return out;
}

//! The cheapest cost from state s to state g (+inf: unreachable), and the states settled.
inline double latticeDijkstraCost(const lattice::LatticeEnvironment& env, core::LatticeState s, core::LatticeState g,
                                  std::uint64_t* expansions = nullptr) {
  const std::size_t goal = latticeStateIndex(env, g.x, g.y, g.heading);
  const auto r = latticeDijkstra(env, {latticeStateIndex(env, s.x, s.y, s.heading)}, true, goal);
  if (expansions != nullptr) *expansions = r.expansions;
  return r.dist[goal];
}

}  // namespace latnav::testing
