#pragma once
//! GridPlanner: 8-connected A* (Dijkstra with the heuristic off) over a master cost grid; the
//! plain grid path the lattice planner is compared against. Moves have their exact octile
//! lengths (1 or sqrt 2 cells); a diagonal move needs both orthogonal neighbours it passes
//! free (no corner cutting); +inf cells are blocked.
//!
//! Cost model: a move of length L [m] from cell a to cell b costs
//!   L * (baseCostPerMeter + (cost(a) + cost(b)) / 2),
//! the integral of (base + cell cost) along the move when each endpoint cell owns half of it.
//! Uniform costs (all 0, base 1) make the cost the path length in metres.
//!
//!   GridPlanner planner(map.master());
//!   GridPlanResult r = planner.plan(core::CellIndex{2, 3}, core::CellIndex{40, 17}, GridPlannerParams{});
//!   if (r.status == core::PlannerStatus::Solved) std::cout << r.path.length_m;
#include <atomic>
#include <memory>
#include <cstdint>
#include <string>
#include <vector>

#include "latnav/core/Grid.hpp"
#include "latnav/core/StopCondition.hpp"
#include "latnav/core/PlanResult.hpp"

namespace latnav::baselines {

struct GridPlannerParams {
  bool useHeuristic = true;        //!< false: Dijkstra
  double baseCostPerMeter = 1.0;   //!< >= 0, added to every cell's cost [cost/m]
  double timeLimit_s = 0.0;        //!< 0: none
  std::uint64_t maxExpansions = 0; //!< 0: none
};

struct GridPath {
  std::vector<core::CellIndex> cells;  //!< start ... goal
  std::vector<core::Point2> points;    //!< world cell centres [m]
  std::vector<double> cumulativeCost;  //!< per cell, 0 at the start
  double cost = 0.0;
  double length_m = 0.0;
  bool empty() const { return cells.empty(); }
};

struct GridPlanResult {
  core::PlannerStatus status = core::PlannerStatus::InvalidInput;
  std::string message;
  GridPath path;
  std::uint64_t expansions = 0;
  double seconds = 0.0;
};

class GridPlanner {
 public:
  //! Keeps a reference: the grid must outlive the planner. Costs must be >= 0 or +inf. The
  //! planner keeps a copy of the costs with a lethal border (neighbours need no bounds checks),
  //! so changes to the grid after construction are not seen: build a new planner.
  explicit GridPlanner(const core::CostGrid& costs);
  GridPlanner(GridPlanner&&) noexcept = default;
  GridPlanner(const GridPlanner&) = delete;
  GridPlanner& operator=(const GridPlanner&) = delete;
  ~GridPlanner();

  GridPlanResult plan(core::CellIndex start, core::CellIndex goal, const GridPlannerParams& params,
                      core::StopCondition stop) const;
  GridPlanResult plan(core::CellIndex start, core::CellIndex goal, const GridPlannerParams& params) const;
  //! World points [m]: the cells containing them.
  GridPlanResult plan(const core::Point2& start, const core::Point2& goal, const GridPlannerParams& params,
                      const std::atomic<bool>* cancel = nullptr) const;
  //! World points, stopping at `stop` (the params' limits are not added).
  GridPlanResult plan(const core::Point2& start, const core::Point2& goal, const GridPlannerParams& params,
                      core::StopCondition stop) const;

  //! Cost of one move between 8-neighbours per the cost model above (+inf when blocked or cut).
  double moveCost(core::CellIndex from, core::CellIndex to, double baseCostPerMeter) const;
  //! Sum of moveCost along a path (for verification); +inf when a step is not a legal move.
  double pathCost(const std::vector<core::CellIndex>& cells, double baseCostPerMeter) const;

 private:
  struct Workspace;
  const core::CostGrid& costs_;
  float minCellCost_ = 0.0f;  //!< for the admissible heuristic
  std::string gridError_;     //!< non-empty when the grid holds a negative or NaN cost
  //! The costs with a one-cell +inf border, (width + 2) x (height + 2), row-major.
  std::vector<float> padded_;
  //! Search state kept between plans (g, parent, a generation stamp per cell, the open list), so
  //! a query touches only the cells it reaches: no per-query allocation or clearing. One plan at
  //! a time uses it; a concurrent plan() on the same planner uses a workspace of its own.
  std::unique_ptr<Workspace> workspace_;
};

}  // namespace latnav::baselines
