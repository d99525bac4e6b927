#pragma once
//! OmplPlanner: OMPL's asymptotically optimal planners (RRT*, BIT*, PRM*) as baselines over the
//! same master cost grid as the lattice planner. Car-like motions in a Dubins (forward only) or
//! Reeds-Shepp (forward and reverse) space with the vehicle's turning radius; PRM* needs the
//! Reeds-Shepp space (its roadmap is undirected and Dubins motions are not reversible).
//!
//! Validity: a pose is valid when every cell its footprint covers (lattice::footprintCells: the
//! same rule as the lattice planner's) lies on the map and is not lethal (+inf). Motions are
//! checked at poses `collisionStep_m` apart against the footprint dilated by the most any
//! footprint point can move between two checks (step * (1 + circumscribed radius / turning
//! radius) / 2), so every pose in between is valid under the plain footprint as well.
//! Objective: the integral along the path of (baseCostPerMeter + cost of the cell under the
//! pose): per motion, the trapezoid rule over n = ceil(length / collisionStep_m) equal pieces
//! of its curve (a StateCostIntegralObjective whose motion cost computes each curve once).
//!
//!   OmplPlanner planner(map.master(), vehicle.footprint);
//!   OmplPlannerParams p; p.algorithm = OmplPlannerParams::Algorithm::BITStar; p.turningRadius_m = 1.2;
//!   OmplPlanResult r = planner.plan({1.0, 2.0, 0.0}, {8.0, 5.0, M_PI / 2}, p);
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/StopCondition.hpp"
#include "latnav/core/PlanResult.hpp"

namespace latnav::baselines {

struct OmplPlannerParams {
  enum class Algorithm { RRTStar, BITStar, PRMStar };
  enum class Space { Dubins, ReedsShepp };
  Algorithm algorithm = Algorithm::RRTStar;
  Space space = Space::ReedsShepp;
  double turningRadius_m = 1.0;      //!< > 0
  double timeLimit_s = 1.0;          //!< > 0: the planners use all of it to improve the path
  std::uint64_t maxIterations = 0;   //!< 0: none; else stop after this many termination checks
  double baseCostPerMeter = 1.0;     //!< >= 0, added to every cell's cost [cost/m]
  double collisionStep_m = 0.0;      //!< 0: a quarter cell
  double goalTolerance = 1e-3;       //!< OMPL goal threshold (space distance) [m]
  double outputStep_m = 0.0;         //!< spacing of densePoses; 0: a quarter cell
};
const char* toString(OmplPlannerParams::Algorithm a);
const char* toString(OmplPlannerParams::Space s);
//! "rrtstar", "bitstar", "prmstar".
core::Expected<OmplPlannerParams::Algorithm> parseOmplAlgorithm(const std::string& name);
//! "dubins", "reeds_shepp".
core::Expected<OmplPlannerParams::Space> parseOmplSpace(const std::string& name);
//! Empty when `a` can plan in `s`, else why not: prmstar needs reeds_shepp (the one rule, which
//! the planner checks and profiles and the bench check early to name their key).
std::string omplSpaceConflict(OmplPlannerParams::Algorithm a, OmplPlannerParams::Space s);
//! The version of the OMPL library latnav was built with (e.g. "1.5.2").
const char* omplVersion();

struct OmplPlanResult {
  core::PlannerStatus status = core::PlannerStatus::InvalidInput;
  std::string message;
  std::vector<core::Pose2> poses;       //!< the planner's waypoints, start ... goal
  std::vector<core::Pose2> densePoses;  //!< the curves between them, outputStep_m apart
  double cost = 0.0;                    //!< objective value of the path
  double length_m = 0.0;                //!< curve length (reverse segments count positive)
  double seconds = 0.0;
  bool empty() const { return poses.empty(); }
};

class OmplPlanner {
 public:
  //! Keeps a reference to `costs`: it must outlive the planner. An empty footprint is a point.
  OmplPlanner(const core::CostGrid& costs, core::Polygon footprint);

  OmplPlanResult plan(const core::Pose2& start, const core::Pose2& goal, const OmplPlannerParams& params,
                      const std::atomic<bool>* cancel = nullptr) const;
  //! The same, stopping also at `stop` (checked at every OMPL termination check, each counting
  //! as one iteration); the params' time limit still applies.
  OmplPlanResult plan(const core::Pose2& start, const core::Pose2& goal, const OmplPlannerParams& params,
                      core::StopCondition stop) const;

  //! The footprint checker: all covered cells on the map and not lethal.
  bool isValid(const core::Pose2& pose) const;
  //! The objective re-evaluated on waypoints (connected by the params' space): sum of OMPL's
  //! motion costs. +inf when params are invalid.
  double objectiveCost(const std::vector<core::Pose2>& waypoints, const OmplPlannerParams& params) const;
  //! Curve length through waypoints in the params' space [m].
  double pathLength(const std::vector<core::Pose2>& waypoints, const OmplPlannerParams& params) const;
  //! Seeds OMPL's random numbers for reproducible runs. OMPL's seed is process-wide and takes
  //! effect only before its first random number generator exists (before the first plan).
  static void setRandomSeed(std::uint32_t seed);
  //! Empty when the params are usable, else what is wrong.
  std::string checkParams(const OmplPlannerParams& params) const;

 private:
  OmplPlanResult plan(const core::Pose2& start, const core::Pose2& goal, const OmplPlannerParams& params,
                      const std::atomic<bool>* cancel, core::StopCondition* stop) const;
  const core::CostGrid& costs_;
  core::Polygon footprint_;
};

}  // namespace latnav::baselines
