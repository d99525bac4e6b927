#pragma once
//! Result values of a plan request, shared by every planner (the lattice planner and the
//! baselines): status, plan and statistics. Normal outcomes (no path, timeout, start in collision)
//! are statuses, never exceptions.
//!
//!   core::PlanResult r = planner->plan(start, goal, core::StopCondition{});
//!   if (r.status == core::PlannerStatus::Solved) std::cout << r.plan.cost;
//!   std::cout << core::toString(r.status) << ", " << r.stats.expansions << " expansions";
#include <cstdint>
#include <string>
#include <vector>

#include "latnav/core/Pose2.hpp"

namespace latnav::core {

enum class PlannerStatus {
  Solved,            //!< a plan to the goal at the requested final epsilon
  Approximate,       //!< no plan to the goal: the plan ends at the state closest to it
  Timeout,           //!< the stop condition fired first; plan holds the best so far (may be empty)
  StartInCollision,
  GoalInCollision,
  NoPath,            //!< the search space is exhausted: the goal is unreachable
  InvalidInput       //!< e.g. NaN, a pose off the map; message says which
};
const char* toString(PlannerStatus s);
//! Process exit code for a status (documented in docs/cli.md): 0 solved, 1 approximate,
//! 3 timeout, 4 start in collision, 5 goal in collision, 6 no path, 2 invalid input.
int exitCode(PlannerStatus s);

struct IterationStats {
  double epsilon = 1.0;
  double cost = 0.0;            //!< +inf when the iteration found no plan
  std::uint64_t expansions = 0;  //!< cumulative
  double seconds = 0.0;          //!< cumulative, since the request began
};

struct PlannerStats {
  std::uint64_t expansions = 0;
  std::uint64_t generated = 0;
  std::uint64_t heuristicCells = 0;  //!< cells the 2D Dijkstra settled
  double seconds = 0.0;
  double firstSolutionSeconds = -1.0;  //!< -1: none
  double epsilonReached = 0.0;         //!< suboptimality bound of the returned plan (0: none)
  std::vector<IterationStats> iterations;
};

//! A state of the x-y-heading lattice: cell and heading bin.
struct LatticeState {
  int x = 0, y = 0, heading = 0;
  bool operator==(const LatticeState&) const = default;
};

struct Plan {
  std::vector<LatticeState> states;      //!< start ... goal (lattice plans only)
  std::vector<int> primitives;           //!< per step: index into MotionPrimitiveSet::all() (size states - 1)
  std::vector<double> cumulativeCost;    //!< per state (grid plans: per cell), 0 at the start
  std::vector<core::Pose2> poses;        //!< world pose of each state (cell centre, bin angle)
  std::vector<core::Pose2> densePoses;   //!< every intermediate pose of every primitive, in the world
  double cost = 0.0;
  //! Path length [m] as the planner measures it: grid plans the polyline through the cell
  //! centres, OMPL plans their curves (reverse segments count positive), lattice plans the
  //! polyline through their dense poses.
  double length_m = 0.0;
  //! No plan: neither lattice states nor poses (the baselines fill poses only).
  bool empty() const { return states.empty() && poses.empty(); }
};

struct PlanResult {
  PlannerStatus status = PlannerStatus::InvalidInput;
  std::string message;
  Plan plan;
  PlannerStats stats;
  std::vector<LatticeState> expanded;  //!< only with PlannerParams::recordExpansions
};

//! Length of the polyline through the poses' positions [m].
double polylineLength(const std::vector<Pose2>& poses);

}  // namespace latnav::core
