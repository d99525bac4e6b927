#include "latnav/baselines/GridPlanner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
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

struct GridPlanner::Workspace {
  std::mutex busy;
  std::vector<double> g;
  std::vector<std::int32_t> parent;
  //! stamp[i] == generation: g and parent of cell i belong to the current plan; + 1: closed too.
  std::vector<std::uint32_t> stamp;
  std::uint32_t generation = 0;
  //! The open list: a binary heap with decrease-key (each open cell once; pos[i] its slot).
  std::vector<QueueEntry> heap;
  std::vector<std::uint32_t> pos;

  static bool before(const QueueEntry& a, const QueueEntry& b) { return b > a; }
  void place(std::size_t slot, const QueueEntry& e) {
    heap[slot] = e;
    pos[e.index] = static_cast<std::uint32_t>(slot);
  }
  void siftUp(std::size_t slot) {
    const QueueEntry e = heap[slot];
    while (slot > 0) {
      const std::size_t up = (slot - 1) / 2;
      if (!before(e, heap[up])) break;
      place(slot, heap[up]);
      slot = up;
    }
    place(slot, e);
  }
  void push(const QueueEntry& e) {
    heap.push_back(e);
    siftUp(heap.size() - 1);
  }
  //! A lower key for a cell already in the heap.
  void decrease(const QueueEntry& e) {
    heap[pos[e.index]] = e;
    siftUp(pos[e.index]);
  }
  QueueEntry pop() {
    const QueueEntry top = heap.front();
    const QueueEntry last = heap.back();
    heap.pop_back();
    const std::size_t n = heap.size();
    if (n > 0) {
      std::size_t slot = 0;
      for (;;) {
        std::size_t child = 2 * slot + 1;
        if (child >= n) break;
        if (child + 1 < n && before(heap[child + 1], heap[child])) ++child;
        if (!before(heap[child], last)) break;
        place(slot, heap[child]);
        slot = child;
      }
      place(slot, last);
    }
    return top;
  }

  //! A new plan: cells of earlier plans read as unvisited (g = inf, open).
  void begin(std::size_t cells) {
    if (stamp.size() != cells) {
      g.assign(cells, kInf);
      parent.assign(cells, -1);
      stamp.assign(cells, 0);
      pos.assign(cells, 0);
      generation = 0;
    }
    generation += 2;
    if (generation == 0 || generation + 1 == 0) {  // wrapped: forget every stamp
      std::fill(stamp.begin(), stamp.end(), 0u);
      generation = 2;
    }
    heap.clear();
  }
  bool seen(std::size_t i) const { return stamp[i] >= generation; }
  bool closed(std::size_t i) const { return stamp[i] == generation + 1; }
  double gOf(std::size_t i) const { return seen(i) ? g[i] : kInf; }
};

GridPlanner::~GridPlanner() = default;

GridPlanner::GridPlanner(const core::CostGrid& costs) : costs_(costs), workspace_(std::make_unique<Workspace>()) {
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
  const int w = costs.width(), h = costs.height(), pw = w + 2;
  padded_.assign(static_cast<std::size_t>(pw) * static_cast<std::size_t>(h + 2), std::numeric_limits<float>::infinity());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      padded_[static_cast<std::size_t>(y + 1) * pw + static_cast<std::size_t>(x + 1)] = costs(x, y);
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
  core::StopCondition stop;
  if (params.timeLimit_s > 0) stop.setDeadlineSeconds(params.timeLimit_s);
  if (params.maxExpansions > 0) stop = stop.withMaxIterations(params.maxExpansions);
  if (cancel != nullptr) stop = stop.withCancel(cancel);
  return plan(start, goal, params, stop);
}

GridPlanResult GridPlanner::plan(const core::Point2& start, const core::Point2& goal, const GridPlannerParams& params,
                                 core::StopCondition stop) const {
  const auto& geo = costs_.geometry();
  auto s = geo.worldToCell(start);
  auto g = geo.worldToCell(goal);
  if (!s || !g) {
    GridPlanResult r;
    r.status = core::PlannerStatus::InvalidInput;
    std::ostringstream m;
    m << "grid planner: " << (!s ? "start" : "goal") << " (" << (!s ? start.x : goal.x) << ", "
      << (!s ? start.y : goal.y) << ") m is off the map (" << geo.widthMeters() << " x " << geo.heightMeters()
      << " m at origin (" << geo.origin.x << ", " << geo.origin.y << "))";
    r.message = m.str();
    return r;
  }
  return plan(*s, *g, params, stop);
}

GridPlanResult GridPlanner::plan(core::CellIndex start, core::CellIndex goal, const GridPlannerParams& params,
                                 core::StopCondition stop) const {
  const auto t0 = std::chrono::steady_clock::now();
  GridPlanResult r;
  auto finish = [&](core::PlannerStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  const auto& geo = costs_.geometry();
  if (!gridError_.empty()) return finish(core::PlannerStatus::InvalidInput, gridError_);
  if (!(params.baseCostPerMeter >= 0.0) || !std::isfinite(params.baseCostPerMeter))
    return finish(core::PlannerStatus::InvalidInput,
                  "grid planner: baseCostPerMeter must be finite and >= 0, got " +
                      std::to_string(params.baseCostPerMeter));
  if (!geo.contains(start))
    return finish(core::PlannerStatus::InvalidInput, "grid planner: start cell " + cellText(start) +
                                                            " is off the " + std::to_string(geo.width) + " x " +
                                                            std::to_string(geo.height) + " grid");
  if (!geo.contains(goal))
    return finish(core::PlannerStatus::InvalidInput, "grid planner: goal cell " + cellText(goal) +
                                                            " is off the " + std::to_string(geo.width) + " x " +
                                                            std::to_string(geo.height) + " grid");
  if (!std::isfinite(costs_(start.x, start.y)))
    return finish(core::PlannerStatus::StartInCollision,
                  "grid planner: start cell " + cellText(start) + " is lethal");
  if (!std::isfinite(costs_(goal.x, goal.y)))
    return finish(core::PlannerStatus::GoalInCollision, "grid planner: goal cell " + cellText(goal) + " is lethal");

  const double res = geo.resolution_m;
  // Admissible and consistent: every metre costs at least base + the cheapest cell.
  const double hScale = params.useHeuristic ? res * (params.baseCostPerMeter + minCellCost_) : 0.0;
  const double base = params.baseCostPerMeter;
  // The search runs on the padded grid: index p = (y + 1) * pw + (x + 1); the border is lethal.
  const int w = geo.width, pw = w + 2;
  const std::ptrdiff_t moveOffset[8] = {1, -1, pw, -pw, pw + 1, -pw + 1, pw - 1, -pw - 1};
  const double moveLength[8] = {res, res, res, res, kSqrt2 * res, kSqrt2 * res, kSqrt2 * res, kSqrt2 * res};
  auto padIndex = [pw](int x, int y) { return static_cast<std::uint32_t>((y + 1) * pw + (x + 1)); };

  std::unique_lock<std::mutex> lock(workspace_->busy, std::try_to_lock);
  Workspace local;
  Workspace& ws = lock.owns_lock() ? *workspace_ : local;
  ws.begin(padded_.size());
  const std::uint32_t open = ws.generation, closed = ws.generation + 1;
  const float* cost = padded_.data();

  const std::uint32_t startIndex = padIndex(start.x, start.y), goalIndex = padIndex(goal.x, goal.y);
  ws.g[startIndex] = 0.0;
  ws.parent[startIndex] = -1;
  ws.stamp[startIndex] = open;
  ws.push({hScale * octile(goal.x - start.x, goal.y - start.y), 0.0, startIndex});
  bool found = false;
  while (!ws.heap.empty()) {
    if (stop.shouldStop(r.expansions)) {
      return finish(core::PlannerStatus::Timeout, "grid planner: stopped after " + std::to_string(r.expansions) +
                                                         " expansions before reaching the goal");
    }
    const QueueEntry top = ws.pop();  // each open cell is in the heap once, at its best key
    ws.stamp[top.index] = closed;
    if (top.index == goalIndex) {
      found = true;
      break;
    }
    ++r.expansions;
    const int x = static_cast<int>(top.index % static_cast<std::uint32_t>(pw)) - 1;
    const int y = static_cast<int>(top.index / static_cast<std::uint32_t>(pw)) - 1;
    const double ca = cost[top.index];
    for (int k = 0; k < 8; ++k) {
      const auto ni = static_cast<std::uint32_t>(static_cast<std::ptrdiff_t>(top.index) + moveOffset[k]);
      const float cb = cost[ni];
      if (!std::isfinite(cb)) continue;  // lethal, or the border
      const std::uint32_t st = ws.stamp[ni];
      if (st == closed) continue;
      // A diagonal needs both orthogonal neighbours it passes free (no corner cutting).
      if (k >= 4 && (!std::isfinite(cost[static_cast<std::ptrdiff_t>(top.index) + kMoves[k].dx]) ||
                     !std::isfinite(cost[static_cast<std::ptrdiff_t>(top.index) + kMoves[k].dy * pw])))
        continue;
      const double ng = top.g + moveLength[k] * (base + 0.5 * (ca + cb));
      const bool inOpen = st == open;
      if (!inOpen || ng < ws.g[ni]) {
        ws.g[ni] = ng;
        ws.parent[ni] = static_cast<std::int32_t>(top.index);
        ws.stamp[ni] = open;
        const int nx = x + kMoves[k].dx, ny = y + kMoves[k].dy;
        const QueueEntry e{ng + hScale * octile(goal.x - nx, goal.y - ny), ng, ni};
        if (inOpen) ws.decrease(e);
        else ws.push(e);
      }
    }
  }
  if (!found)
    return finish(core::PlannerStatus::NoPath, "grid planner: the goal cell " + cellText(goal) +
                                                      " is unreachable from " + cellText(start));

  std::vector<std::uint32_t> chain;
  for (std::int32_t i = static_cast<std::int32_t>(goalIndex); i >= 0; i = ws.parent[static_cast<std::size_t>(i)])
    chain.push_back(static_cast<std::uint32_t>(i));
  std::reverse(chain.begin(), chain.end());
  GridPath& path = r.path;
  path.cells.reserve(chain.size());
  for (std::uint32_t i : chain) {
    const core::CellIndex c{static_cast<int>(i % static_cast<std::uint32_t>(pw)) - 1,
                            static_cast<int>(i / static_cast<std::uint32_t>(pw)) - 1};
    path.cells.push_back(c);
    path.points.push_back(geo.cellCenter(c.x, c.y));
    path.cumulativeCost.push_back(ws.g[i]);
  }
  double lengthCells = 0.0;
  for (std::size_t i = 1; i < path.cells.size(); ++i) {
    const bool diagonal = path.cells[i].x != path.cells[i - 1].x && path.cells[i].y != path.cells[i - 1].y;
    lengthCells += diagonal ? kSqrt2 : 1.0;
  }
  path.length_m = lengthCells * res;
  path.cost = ws.g[goalIndex];
  return finish(core::PlannerStatus::Solved, "");
}

}  // namespace latnav::baselines
