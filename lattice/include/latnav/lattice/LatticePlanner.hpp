#pragma once
//! LatticePlanner: A*, weighted A* and ARA* over a LatticeEnvironment. Start and goal snap to
//! the cell containing them and the nearest heading bin; the goal tolerance (xy radius, heading)
//! defaults to the exact cell and bin. Every request honours its stop condition and returns a
//! PlanResult with a status, the best plan so far and statistics.
//!
//!   LatticePlanner planner(env);
//!   PlannerParams p; p.algorithm = PlannerParams::Algorithm::ARAStar; p.epsilon = 3.0; p.timeLimit_s = 0.5;
//!   PlanResult r = planner.plan({1.0, 2.0, 0.0}, {8.0, 5.0, M_PI / 2}, p);
#include <atomic>
#include <cstdint>
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/core/StopCondition.hpp"
#include "latnav/lattice/LatticeEnvironment.hpp"
#include "latnav/lattice/PlannerTypes.hpp"

namespace latnav::lattice {

struct PlannerParams {
  enum class Algorithm { AStar, WeightedAStar, ARAStar };
  Algorithm algorithm = Algorithm::AStar;
  double epsilon = 1.0;              //!< weighted A*: the weight; ARA*: the initial epsilon
  double finalEpsilon = 1.0;         //!< ARA*: stop improving at this epsilon
  double epsilonStep = 0.2;          //!< ARA*: decrease per iteration
  double timeLimit_s = 0.0;          //!< 0: none
  std::uint64_t maxExpansions = 0;   //!< 0: none
  double goalTolerance_m = 0.0;      //!< 0: the goal cell exactly
  double goalHeadingTolerance_rad = 0.0;  //!< 0: the goal heading bin exactly
  bool useDijkstraHeuristic = true;  //!< false: Euclidean only
  bool allowApproximate = false;     //!< no path: return the plan to the state closest to the goal
  bool recordExpansions = false;     //!< fill PlanResult::expanded (for pictures; costs memory)
  //! Backward searches from the goal to the start (as SBPL's planners can); it needs an exact
  //! goal (no tolerances) and gives no approximate plans. The heuristic then grows from the start.
  bool backward = false;
};
const char* toString(PlannerParams::Algorithm a);
core::Expected<PlannerParams::Algorithm> parseAlgorithm(const std::string& name);  //!< "astar", "wastar", "arastar"

class LatticePlanner {
 public:
  explicit LatticePlanner(const LatticeEnvironment& env) : env_(env) {}

  //! World poses [m, rad].
  PlanResult plan(const core::Pose2& start, const core::Pose2& goal, const PlannerParams& params,
                  const std::atomic<bool>* cancel = nullptr) const;
  //! World poses, stopping at `stop` (the params' time and expansion limits are not added: see
  //! core::StopCondition::within).
  PlanResult plan(const core::Pose2& start, const core::Pose2& goal, const PlannerParams& params,
                  core::StopCondition stop) const;
  //! Lattice states directly.
  PlanResult plan(const LatticeState& start, const LatticeState& goal, const PlannerParams& params,
                  core::StopCondition stop) const;

  //! Snaps a world pose; nullopt when it is off the map or not finite.
  std::optional<LatticeState> snap(const core::Pose2& pose) const;
  core::Pose2 statePose(const LatticeState& s) const;
  //! Sum of action costs along a plan, recomputed from the environment (for verification).
  double recomputeCost(const Plan& plan) const;

 private:
  //! The plan along `states` (tags: the actions between them): poses, primitives, dense poses,
  //! cumulative costs, cost and length.
  void assemblePlan(const std::vector<LatticeState>& states, const std::vector<std::uint16_t>& tags, Plan& plan) const;

  const LatticeEnvironment& env_;
};

}  // namespace latnav::lattice
