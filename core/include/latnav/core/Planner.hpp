#pragma once
//! Planner: the one interface every planner answers through (the lattice planner, the grid
//! search, the OMPL planners), so callers dispatch once. A planner is created with its settings
//! and the map it searches (navstack/PlannerRegistry.hpp creates them by name); a request takes
//! world poses and a stop condition. The virtual call is per request: each implementation's
//! search loop is its own, non-virtual code.
//!
//!   std::unique_ptr<core::Planner> planner = registry.create("arastar", inputs, config).value();
//!   core::PlanResult r = planner->plan({1.0, 2.0, 0.0}, {8.0, 5.0, M_PI / 2}, core::StopCondition{});
//!   double check = planner->recomputeCost(r.plan);  // == r.plan.cost
#include <string>

#include "latnav/core/PlanResult.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/StopCondition.hpp"

namespace latnav::core {

class Planner {
 public:
  virtual ~Planner() = default;
  //! The name it was created under ("arastar", "grid", "bitstar", ...).
  virtual const std::string& name() const = 0;
  //! Plans from start to goal (world poses [m, rad]). The search stops at its configured budget
  //! (time limit, expansion or iteration limit) or at `stop`, whichever comes first, and then
  //! returns the best plan so far with status Timeout.
  virtual PlanResult plan(const Pose2& start, const Pose2& goal, StopCondition stop) const = 0;
  //! The planner's cost model summed along `plan`, recomputed independently of the search (for
  //! verification); +inf when a step is not a legal move.
  virtual double recomputeCost(const Plan& plan) const = 0;
  //! Whether the planner returns a least-cost plan in its own action space when it solves
  //! (A* with an admissible heuristic, Dijkstra); sampling planners and inflated searches do not.
  virtual bool optimal() const = 0;
};

}  // namespace latnav::core
