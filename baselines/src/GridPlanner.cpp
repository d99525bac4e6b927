#include "latnav/baselines/GridPlanner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>

namespace latnav::baselines {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.41421356237309504880;

struct Move {
  int dx, dy;
  double length_cells;
};
constexpr Move kMoves[8] = {{1, 0, 1.0},     {-1, 0, 1.0},     {0, 1, 1.0},      {0, -1, 1.0},
                            {1, 1, kSqrt2}, {1, -1, kSqrt2}, {-1, 1, kSqrt2}, {-1, -1, kSqrt2}};

//! Octile distance in cells.
double octile(int dx, int dy) {
  const int ax = std::abs(dx), ay = std::abs(dy);
  const int lo = std::min(ax, ay), hi = std::max(ax, ay);
  return (hi - lo) + kSqrt2 * lo;
}

struct QueueEntry {
  double f;
  double g;
  std::uint32_t index;
  // Ties on f: prefer the larger g (deeper node), which reaches the goal sooner.
  bool operator>(const QueueEntry& o) const { return f > o.f || (f == o.f && g < o.g); }
};

std::string cellText(core::CellIndex c) {
  std::ostringstream s;
  s << "(" << c.x << ", " << c.y << ")";
  return s.str();
}

}  // namespace

GridPlanner::GridPlanner(const core::CostGrid& costs) : costs_(costs) {
  float lo = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < costs.size(); ++i) {
    const float c = costs[i];
    if (std::isnan(c) || c < 0.0f) {
      std::ostringstream s;
      s << "grid planner: cell " << cellText({static_cast<int>(i % costs.width()), static_cast<int>(i / costs.width())})
        << " has cost " << c << "; costs must be >= 0 or +inf";
      gridError_ = s.str();
      break;
    }
    lo = std::min(lo, c);
  }
  minCellCost_ = std::isfinite(lo) ? lo : 0.0f;
}

double GridPlanner::moveCost(core::CellIndex from, core::CellIndex to, double baseCostPerMeter) const {
  const auto& geo = costs_.geometry();
  const int dx = to.x - from.x, dy = to.y - from.y;
  if (!geo.contains(from) || !geo.contains(to) || std::abs(dx) > 1 || std::abs(dy) > 1 || (dx == 0 && dy == 0))
    return kInf;
  const float ca = costs_(from.x, from.y), cb = costs_(to.x, to.y);
  if (!std::isfinite(ca) || !std::isfinite(cb)) return kInf;
  if (dx != 0 && dy != 0 &&
      (!std::isfinite(costs_(from.x + dx, from.y)) || !std::isfinite(costs_(from.x, from.y + dy))))
    return kInf;
  const double length_m = (dx != 0 && dy != 0 ? kSqrt2 : 1.0) * geo.resolution_m;
  return length_m * (baseCostPerMeter + 0.5 * (static_cast<double>(ca) + static_cast<double>(cb)));
}

double GridPlanner::pathCost(const std::vector<core::CellIndex>& cells, double baseCostPerMeter) const {
  double sum = 0.0;
  for (std::size_t i = 1; i < cells.size(); ++i) sum += moveCost(cells[i - 1], cells[i], baseCostPerMeter);
  return sum;
}

GridPlanResult GridPlanner::plan(core::CellIndex start, core::CellIndex goal, const GridPlannerParams& params) const {
  core::StopCondition stop;
  if (params.timeLimit_s > 0) stop.setDeadlineSeconds(params.timeLimit_s);
  if (params.maxExpansions > 0) stop = stop.withMaxIterations(params.maxExpansions);
  return plan(start, goal, params, stop);
}

GridPlanResult GridPlanner::plan(const core::Point2& start, const core::Point2& goal, const GridPlannerParams& params,
                                 const std::atomic<bool>* cancel) const {
  const auto& geo = costs_.geometry();
  auto s = geo.worldToCell(start);
  auto g = geo.worldToCell(goal);
  if (!s || !g) {
    GridPlanResult r;
    r.status = lattice::PlannerStatus::InvalidInput;
    std::ostringstream m;
    m << "grid planner: " << (!s ? "start" : "goal") << " (" << (!s ? start.x : goal.x) << ", "
      << (!s ? start.y : goal.y) << ") m is off the map (" << geo.widthMeters() << " x " << geo.heightMeters()
      << " m at origin (" << geo.origin.x << ", " << geo.origin.y << "))";
    r.message = m.str();
    return r;
  }
  core::StopCondition stop;
  if (params.timeLimit_s > 0) stop.setDeadlineSeconds(params.timeLimit_s);
  if (params.maxExpansions > 0) stop = stop.withMaxIterations(params.maxExpansions);
  if (cancel != nullptr) stop = stop.withCancel(cancel);
  return plan(*s, *g, params, stop);
}

GridPlanResult GridPlanner::plan(core::CellIndex start, core::CellIndex goal, const GridPlannerParams& params,
                                 core::StopCondition stop) const {
  const auto t0 = std::chrono::steady_clock::now();
  GridPlanResult r;
  auto finish = [&](lattice::PlannerStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  const auto& geo = costs_.geometry();
  if (!gridError_.empty()) return finish(lattice::PlannerStatus::InvalidInput, gridError_);
  if (!(params.baseCostPerMeter >= 0.0) || !std::isfinite(params.baseCostPerMeter))
    return finish(lattice::PlannerStatus::InvalidInput,
                  "grid planner: baseCostPerMeter must be finite and >= 0, got " +
                      std::to_string(params.baseCostPerMeter));
  if (!geo.contains(start))
    return finish(lattice::PlannerStatus::InvalidInput, "grid planner: start cell " + cellText(start) +
                                                            " is off the " + std::to_string(geo.width) + " x " +
                                                            std::to_string(geo.height) + " grid");
  if (!geo.contains(goal))
    return finish(lattice::PlannerStatus::InvalidInput, "grid planner: goal cell " + cellText(goal) +
                                                            " is off the " + std::to_string(geo.width) + " x " +
                                                            std::to_string(geo.height) + " grid");
  if (!std::isfinite(costs_(start.x, start.y)))
    return finish(lattice::PlannerStatus::StartInCollision,
                  "grid planner: start cell " + cellText(start) + " is lethal");
  if (!std::isfinite(costs_(goal.x, goal.y)))
    return finish(lattice::PlannerStatus::GoalInCollision, "grid planner: goal cell " + cellText(goal) + " is lethal");

  const std::size_t n = geo.cellCount();
  const double res = geo.resolution_m;
  // Admissible and consistent: every metre costs at least base + the cheapest cell.
  const double hScale = params.useHeuristic ? res * (params.baseCostPerMeter + minCellCost_) : 0.0;
  std::vector<double> gCost(n, kInf);
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  std::vector<QueueEntry> storage;
  storage.reserve(1024);
  std::priority_queue<QueueEntry, std::vector<QueueEntry>, std::greater<>> open(std::greater<>{}, std::move(storage));

  const auto startIndex = static_cast<std::uint32_t>(geo.index(start.x, start.y));
  const auto goalIndex = static_cast<std::uint32_t>(geo.index(goal.x, goal.y));
  gCost[startIndex] = 0.0;
  open.push({hScale * octile(goal.x - start.x, goal.y - start.y), 0.0, startIndex});
  const int w = geo.width;
  bool found = false;
  while (!open.empty()) {
    if (stop.shouldStop(r.expansions)) {
      return finish(lattice::PlannerStatus::Timeout, "grid planner: stopped after " + std::to_string(r.expansions) +
                                                         " expansions before reaching the goal");
    }
    const QueueEntry top = open.top();
    open.pop();
    if (closed[top.index] || top.g > gCost[top.index]) continue;
    closed[top.index] = 1;
    if (top.index == goalIndex) {
      found = true;
      break;
    }
    ++r.expansions;
    const int x = static_cast<int>(top.index % w), y = static_cast<int>(top.index / w);
    const double ca = costs_[top.index];
    for (const Move& m : kMoves) {
      const int nx = x + m.dx, ny = y + m.dy;
      if (!geo.contains(nx, ny)) continue;
      const auto ni = static_cast<std::uint32_t>(geo.index(nx, ny));
      if (closed[ni]) continue;
      const float cb = costs_[ni];
      if (!std::isfinite(cb)) continue;
      if (m.dx != 0 && m.dy != 0 && (!std::isfinite(costs_(nx, y)) || !std::isfinite(costs_(x, ny)))) continue;
      const double ng = top.g + m.length_cells * res * (params.baseCostPerMeter + 0.5 * (ca + cb));
      if (ng < gCost[ni]) {
        gCost[ni] = ng;
        parent[ni] = static_cast<std::int32_t>(top.index);
        open.push({ng + hScale * octile(goal.x - nx, goal.y - ny), ng, ni});
      }
    }
  }
  if (!found)
    return finish(lattice::PlannerStatus::NoPath, "grid planner: the goal cell " + cellText(goal) +
                                                      " is unreachable from " + cellText(start));

  std::vector<std::uint32_t> chain;
  for (std::int32_t i = static_cast<std::int32_t>(goalIndex); i >= 0; i = parent[static_cast<std::size_t>(i)])
    chain.push_back(static_cast<std::uint32_t>(i));
  std::reverse(chain.begin(), chain.end());
  GridPath& path = r.path;
  path.cells.reserve(chain.size());
  for (std::uint32_t i : chain) {
    const core::CellIndex c{static_cast<int>(i % w), static_cast<int>(i / w)};
    path.cells.push_back(c);
    path.points.push_back(geo.cellCenter(c.x, c.y));
    path.cumulativeCost.push_back(gCost[i]);
  }
  double lengthCells = 0.0;
  for (std::size_t i = 1; i < path.cells.size(); ++i) {
    const bool diagonal = path.cells[i].x != path.cells[i - 1].x && path.cells[i].y != path.cells[i - 1].y;
    lengthCells += diagonal ? kSqrt2 : 1.0;
  }
  path.length_m = lengthCells * res;
  path.cost = gCost[goalIndex];
  return finish(lattice::PlannerStatus::Solved, "");
}

}  // namespace latnav::baselines
