#include "latnav/baselines/OmplPlanner.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/goals/GoalRegion.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/StateCostIntegralObjective.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/config.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <type_traits>

#include "latnav/lattice/FootprintCells.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace latnav::baselines {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

//! Convex hull (Andrew's monotone chain), counter-clockwise, no collinear points.
std::vector<core::Point2> convexHull(std::vector<core::Point2> p) {
  std::sort(p.begin(), p.end(), [](const core::Point2& a, const core::Point2& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
  });
  if (p.size() < 3) return p;
  auto cross = [](const core::Point2& o, const core::Point2& a, const core::Point2& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<core::Point2> h(2 * p.size());
  std::size_t k = 0;
  for (const auto& q : p) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], q) <= 0) --k;
    h[k++] = q;
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

//! A polygon that contains every point within `margin` of `footprint` (mitred offset of its
//! convex hull); a square of half-side `margin` for a point robot.
core::Polygon dilated(const core::Polygon& footprint, double margin) {
  std::vector<core::Point2> hull = convexHull(footprint.vertices());
  if (hull.size() < 3) return core::Polygon::rectangle(-margin, margin, -margin, margin);
  const std::size_t n = hull.size();
  std::vector<core::Point2> normal(n);
  std::vector<double> offset(n);
  for (std::size_t i = 0; i < n; ++i) {
    const core::Point2 a = hull[i], b = hull[(i + 1) % n];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    normal[i] = {(b.y - a.y) / len, -(b.x - a.x) / len};  // outward for counter-clockwise
    offset[i] = normal[i].x * a.x + normal[i].y * a.y + margin;
  }
  std::vector<core::Point2> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = (i + n - 1) % n;  // edges j and i meet at hull[i]
    const double det = normal[j].x * normal[i].y - normal[j].y * normal[i].x;
    out[i] = {(offset[j] * normal[i].y - normal[j].y * offset[i]) / det,
              (normal[j].x * offset[i] - offset[j] * normal[i].x) / det};
  }
  return core::Polygon(std::move(out));
}

bool footprintFree(const core::CostGrid& costs, const core::Polygon& footprint, const core::Pose2& pose) {
  const auto& geo = costs.geometry();
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) return false;
  const core::CellIndex c = geo.worldToCellUnchecked({pose.x, pose.y});
  const core::Point2 centre = geo.cellCenter(c.x, c.y);
  const core::Pose2 local{pose.x - centre.x, pose.y - centre.y, pose.theta};
  for (const lattice::CellOffset& o : lattice::footprintCells(footprint, local, geo.resolution_m)) {
    const int x = c.x + o.dx, y = c.y + o.dy;
    if (!geo.contains(x, y) || !std::isfinite(costs(x, y))) return false;
  }
  return true;
}

core::Pose2 toPose(const ob::State* s) {
  const auto* se2 = s->as<ob::SE2StateSpace::StateType>();
  return {se2->getX(), se2->getY(), se2->getYaw()};
}

void fromPose(const core::Pose2& p, ob::State* s) {
  auto* se2 = s->as<ob::SE2StateSpace::StateType>();
  se2->setXY(p.x, p.y);
  se2->setYaw(core::normalizeAngle(p.theta));
}

//! Calls f(state) at n + 1 poses equally spaced along the space's shortest curve from a to b;
//! the curve is computed once. Returns the curve length [m].
template <typename SpaceT, typename PathT, typename F>
double alongCurve(const SpaceT& space, double rho, const ob::State* a, const ob::State* b, double step, ob::State* tmp,
                  F&& f) {
  // (interpolate's own first-time path computation is skipped for t = 0, so compute it here.)
  PathT path;
  if constexpr (std::is_same_v<SpaceT, ob::DubinsStateSpace>)
    path = space.dubins(a, b);
  else
    path = space.reedsShepp(a, b);
  bool firstTime = false;
  const double length = rho * path.length();
  const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
  f(a, n);
  for (int k = 1; k < n; ++k) {
    space.interpolate(a, b, static_cast<double>(k) / n, firstTime, path, tmp);
    f(tmp, n);
  }
  f(b, n);
  return length;
}

//! Integral of (base + cell cost) along motions: the trapezoid rule over n = ceil(length /
//! step) equal pieces of the curve (sub-curves of shortest curves are shortest, so each piece
//! is length / n long). The heuristic base * distance is admissible: every state costs >= base.
class GridCostObjective : public ob::StateCostIntegralObjective {
 public:
  GridCostObjective(const ob::SpaceInformationPtr& si, const core::CostGrid& costs, double base, double step,
                    OmplPlannerParams::Space space, double rho)
      : ob::StateCostIntegralObjective(si, true), costs_(costs), base_(base), step_(step), space_(space), rho_(rho) {
    description_ = "latnav grid cost integral";
  }
  ob::Cost stateCost(const ob::State* s) const override { return ob::Cost(cellCost(toPose(s))); }
  ob::Cost motionCost(const ob::State* a, const ob::State* b) const override {
    ob::State* tmp = si_->allocState();
    double sum = 0.0;
    double previous = 0.0;
    bool first = true;
    int pieces = 1;
    auto counted = [&](const ob::State* s, int n) {
      pieces = n;
      const double c = cellCost(toPose(s));
      if (!first) sum += 0.5 * (previous + c);
      previous = c;
      first = false;
    };
    double length = 0.0;
    if (space_ == OmplPlannerParams::Space::Dubins)
      length = alongCurve<ob::DubinsStateSpace, ob::DubinsStateSpace::DubinsPath>(
          *si_->getStateSpace()->as<ob::DubinsStateSpace>(), rho_, a, b, step_, tmp, counted);
    else
      length = alongCurve<ob::ReedsSheppStateSpace, ob::ReedsSheppStateSpace::ReedsSheppPath>(
          *si_->getStateSpace()->as<ob::ReedsSheppStateSpace>(), rho_, a, b, step_, tmp, counted);
    si_->freeState(tmp);
    return ob::Cost(sum * length / pieces);
  }
  ob::Cost motionCostHeuristic(const ob::State* a, const ob::State* b) const override {
    return ob::Cost(base_ * si_->distance(a, b));
  }

 private:
  double cellCost(const core::Pose2& p) const {
    const auto c = costs_.geometry().worldToCell({p.x, p.y});
    if (!c) return kInf;
    return base_ + static_cast<double>(costs_(c->x, c->y));
  }
  const core::CostGrid& costs_;
  double base_;
  double step_;
  OmplPlannerParams::Space space_;
  double rho_;
};

struct Problem {
  ob::SpaceInformationPtr si;
  std::shared_ptr<GridCostObjective> objective;
  double collisionStep_m = 0.0;
  double margin_m = 0.0;
};

Problem makeProblem(const core::CostGrid& costs, const core::Polygon& footprint, const OmplPlannerParams& params) {
  Problem pr;
  ob::StateSpacePtr space;
  if (params.space == OmplPlannerParams::Space::Dubins)
    space = std::make_shared<ob::DubinsStateSpace>(params.turningRadius_m);
  else
    space = std::make_shared<ob::ReedsSheppStateSpace>(params.turningRadius_m);
  const auto& geo = costs.geometry();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, geo.origin.x);
  bounds.setHigh(0, geo.origin.x + geo.widthMeters());
  bounds.setLow(1, geo.origin.y);
  bounds.setHigh(1, geo.origin.y + geo.heightMeters());
  space->as<ob::SE2StateSpace>()->setBounds(bounds);
  pr.si = std::make_shared<ob::SpaceInformation>(space);
  pr.collisionStep_m = params.collisionStep_m > 0 ? params.collisionStep_m : 0.25 * geo.resolution_m;
  // Between two checks a footprint point moves at most step * (1 + R / rho); the pose in between
  // is within half of that of a checked one.
  const double radius = footprint.empty() ? 0.0 : footprint.circumscribedRadius();
  pr.margin_m = 0.5 * pr.collisionStep_m * (1.0 + radius / params.turningRadius_m);
  const core::Polygon checked = dilated(footprint, pr.margin_m);
  const core::CostGrid* grid = &costs;
  pr.si->setStateValidityChecker(
      [grid, checked](const ob::State* s) { return footprintFree(*grid, checked, toPose(s)); });
  pr.si->setStateValidityCheckingResolution(pr.collisionStep_m / space->getMaximumExtent());
  // These validators compute each curve once per motion, not once per checked pose.
  if (params.space == OmplPlannerParams::Space::Dubins)
    pr.si->setMotionValidator(std::make_shared<ob::DubinsMotionValidator>(pr.si));
  else
    pr.si->setMotionValidator(std::make_shared<ob::ReedsSheppMotionValidator>(pr.si));
  pr.si->setup();
  pr.objective = std::make_shared<GridCostObjective>(pr.si, costs, params.baseCostPerMeter, pr.collisionStep_m,
                                                     params.space, params.turningRadius_m);
  return pr;
}

og::PathGeometric toPath(const Problem& pr, const std::vector<core::Pose2>& waypoints) {
  og::PathGeometric path(pr.si);
  ob::State* s = pr.si->allocState();
  for (const auto& p : waypoints) {
    fromPose(p, s);
    path.append(s);
  }
  pr.si->freeState(s);
  return path;
}

std::string poseText(const core::Pose2& p) {
  std::ostringstream s;
  s << "(" << p.x << ", " << p.y << ", " << p.theta << ")";
  return s.str();
}

}  // namespace

const char* toString(OmplPlannerParams::Algorithm a) {
  switch (a) {
    case OmplPlannerParams::Algorithm::RRTStar: return "rrtstar";
    case OmplPlannerParams::Algorithm::BITStar: return "bitstar";
    case OmplPlannerParams::Algorithm::PRMStar: return "prmstar";
  }
  return "?";
}

const char* toString(OmplPlannerParams::Space s) {
  return s == OmplPlannerParams::Space::Dubins ? "dubins" : "reeds_shepp";
}

core::Expected<OmplPlannerParams::Algorithm> parseOmplAlgorithm(const std::string& name) {
  if (name == "rrtstar") return OmplPlannerParams::Algorithm::RRTStar;
  if (name == "bitstar") return OmplPlannerParams::Algorithm::BITStar;
  if (name == "prmstar") return OmplPlannerParams::Algorithm::PRMStar;
  return core::makeError("unknown OMPL planner '" + name + "' (expected rrtstar, bitstar or prmstar)");
}

const char* omplVersion() {
  // OMPL_VERSION is empty in some distributions' config.h; the numeric parts are always there.
#define LATNAV_STR2(x) #x
#define LATNAV_STR(x) LATNAV_STR2(x)
  static const std::string v = std::string(OMPL_VERSION).empty()
                                   ? LATNAV_STR(OMPL_MAJOR_VERSION) "." LATNAV_STR(OMPL_MINOR_VERSION) "." LATNAV_STR(OMPL_PATCH_VERSION)
                                   : std::string(OMPL_VERSION);
#undef LATNAV_STR
#undef LATNAV_STR2
  return v.c_str();
}

core::Expected<OmplPlannerParams::Space> parseOmplSpace(const std::string& name) {
  if (name == "dubins") return OmplPlannerParams::Space::Dubins;
  if (name == "reeds_shepp") return OmplPlannerParams::Space::ReedsShepp;
  return core::makeError("unknown state space '" + name + "' (expected dubins or reeds_shepp)");
}

OmplPlanner::OmplPlanner(const core::CostGrid& costs, core::Polygon footprint)
    : costs_(costs), footprint_(std::move(footprint)) {
  // OMPL's informational lines ("RRTstar: Started planning ...") would flood the CLI's output.
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}

void OmplPlanner::setRandomSeed(std::uint32_t seed) { ompl::RNG::setSeed(seed); }

bool OmplPlanner::isValid(const core::Pose2& pose) const { return footprintFree(costs_, footprint_, pose); }

std::string OmplPlanner::checkParams(const OmplPlannerParams& p) const {
  std::ostringstream s;
  if (costs_.size() == 0) return "OMPL planner: the cost grid is empty";
  if (!(p.turningRadius_m > 0) || !std::isfinite(p.turningRadius_m))
    s << "OMPL planner: turning radius must be > 0 m, got " << p.turningRadius_m;
  else if (!(p.timeLimit_s > 0) || !std::isfinite(p.timeLimit_s))
    s << "OMPL planner: time limit must be > 0 s, got " << p.timeLimit_s;
  else if (!(p.baseCostPerMeter >= 0) || !std::isfinite(p.baseCostPerMeter))
    s << "OMPL planner: baseCostPerMeter must be finite and >= 0, got " << p.baseCostPerMeter;
  else if (!(p.collisionStep_m >= 0) || !std::isfinite(p.collisionStep_m))
    s << "OMPL planner: collision step must be >= 0 m, got " << p.collisionStep_m;
  else if (!(p.outputStep_m >= 0) || !std::isfinite(p.outputStep_m))
    s << "OMPL planner: output step must be >= 0 m, got " << p.outputStep_m;
  else if (!(p.goalTolerance > 0) || !std::isfinite(p.goalTolerance))
    s << "OMPL planner: goal tolerance must be > 0, got " << p.goalTolerance;
  else if (const std::string why = omplSpaceConflict(p.algorithm, p.space); !why.empty())
    s << "OMPL planner: " << why;
  return s.str();
}

std::string omplSpaceConflict(OmplPlannerParams::Algorithm a, OmplPlannerParams::Space s) {
  if (a == OmplPlannerParams::Algorithm::PRMStar && s == OmplPlannerParams::Space::Dubins)
    return "prmstar needs the reeds_shepp space (its roadmap is undirected and Dubins motions are not reversible)";
  return {};
}

double OmplPlanner::objectiveCost(const std::vector<core::Pose2>& waypoints, const OmplPlannerParams& params) const {
  if (!checkParams(params).empty() || waypoints.empty()) return kInf;
  const Problem pr = makeProblem(costs_, footprint_, params);
  return toPath(pr, waypoints).cost(pr.objective).value();
}

double OmplPlanner::pathLength(const std::vector<core::Pose2>& waypoints, const OmplPlannerParams& params) const {
  if (!checkParams(params).empty()) return kInf;
  const Problem pr = makeProblem(costs_, footprint_, params);
  return toPath(pr, waypoints).length();
}

OmplPlanResult OmplPlanner::plan(const core::Pose2& start, const core::Pose2& goal, const OmplPlannerParams& params,
                                 const std::atomic<bool>* cancel) const {
  return plan(start, goal, params, cancel, nullptr);
}

OmplPlanResult OmplPlanner::plan(const core::Pose2& start, const core::Pose2& goal, const OmplPlannerParams& params,
                                 core::StopCondition stop) const {
  // OMPL's termination checks are far apart (each a sample and its rewiring): check every one.
  core::StopCondition everyCheck = stop.withCheckInterval(1);
  return plan(start, goal, params, nullptr, &everyCheck);
}

OmplPlanResult OmplPlanner::plan(const core::Pose2& start, const core::Pose2& goal, const OmplPlannerParams& params,
                                 const std::atomic<bool>* cancel, core::StopCondition* stop) const {
  const auto t0 = std::chrono::steady_clock::now();
  OmplPlanResult r;
  auto finish = [&](core::PlannerStatus status, std::string message) {
    r.status = status;
    r.message = std::move(message);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (std::string e = checkParams(params); !e.empty()) return finish(core::PlannerStatus::InvalidInput, e);
  const auto& geo = costs_.geometry();
  if (auto fits = lattice::checkFootprintFits(footprint_, geo, "OMPL planner"); !fits)
    return finish(core::PlannerStatus::InvalidInput, fits.error().message);
  for (const auto* which : {&start, &goal}) {
    if (!geo.worldToCell({which->x, which->y}) || !std::isfinite(which->theta))
      return finish(core::PlannerStatus::InvalidInput, std::string("OMPL planner: ") +
                                                              (which == &start ? "start " : "goal ") +
                                                              poseText(*which) + " is off the map or not finite");
  }
  if (!isValid(start))
    return finish(core::PlannerStatus::StartInCollision,
                  "OMPL planner: the footprint at the start " + poseText(start) + " covers a lethal or off-map cell");
  if (!isValid(goal))
    return finish(core::PlannerStatus::GoalInCollision,
                  "OMPL planner: the footprint at the goal " + poseText(goal) + " covers a lethal or off-map cell");

  const Problem pr = makeProblem(costs_, footprint_, params);
  auto pdef = std::make_shared<ob::ProblemDefinition>(pr.si);
  ob::ScopedState<> s(pr.si->getStateSpace()), g(pr.si->getStateSpace());
  fromPose(start, s.get());
  fromPose(goal, g.get());
  pdef->setStartAndGoalStates(s, g, params.goalTolerance);
  pdef->setOptimizationObjective(pr.objective);
  // The planners keep improving until the budget is spent; no cost threshold stops them early.
  pr.objective->setCostThreshold(ob::Cost(0.0));
  // Admissible cost-to-go for informed sampling (BIT*): every metre costs at least the base.
  const double base = params.baseCostPerMeter;
  pr.objective->setCostToGoHeuristic([base](const ob::State* state, const ob::Goal* goalRegion) {
    return ob::Cost(base * goalRegion->as<ob::GoalRegion>()->distanceGoal(state));
  });

  ob::PlannerPtr planner;
  switch (params.algorithm) {
    case OmplPlannerParams::Algorithm::RRTStar: planner = std::make_shared<og::RRTstar>(pr.si); break;
    case OmplPlannerParams::Algorithm::BITStar: planner = std::make_shared<og::BITstar>(pr.si, "kBITstar"); break;  // k-nearest, OMPL's default
    case OmplPlannerParams::Algorithm::PRMStar: planner = std::make_shared<og::PRMstar>(pr.si); break;
  }
  planner->setProblemDefinition(pdef);
  planner->setup();

  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(params.timeLimit_s);
  std::unique_ptr<ob::IterationTerminationCondition> iterations;
  if (params.maxIterations > 0) {
    iterations = std::make_unique<ob::IterationTerminationCondition>(static_cast<unsigned>(
        std::min<std::uint64_t>(params.maxIterations, std::numeric_limits<unsigned>::max())));
    ptc = ob::plannerOrTerminationCondition(ptc, *iterations);
  }
  if (cancel != nullptr)
    ptc = ob::plannerOrTerminationCondition(
        ptc, ob::PlannerTerminationCondition([cancel] { return cancel->load(std::memory_order_relaxed); }));
  // The caller's stop condition, polled at every termination check (one check: one iteration).
  // PRM* checks from a second thread as well, hence the lock.
  std::uint64_t checks = 0;
  std::mutex stopMutex;
  if (stop != nullptr)
    ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition([stop, &checks, &stopMutex] {
                                              const std::lock_guard<std::mutex> lock(stopMutex);
                                              return stop->shouldStop(checks++);
                                            }));

  const ob::PlannerStatus status = planner->solve(ptc);
  const auto code = static_cast<ob::PlannerStatus::StatusType>(status);
  const std::string name = std::string(toString(params.algorithm)) + " (" + toString(params.space) + ")";
  if (code == ob::PlannerStatus::INVALID_START)
    return finish(core::PlannerStatus::StartInCollision,
                  "OMPL planner: the start " + poseText(start) + " is within the motion checker's margin of " +
                      std::to_string(pr.margin_m) + " m of a lethal or off-map cell");
  if (code == ob::PlannerStatus::INVALID_GOAL)
    return finish(core::PlannerStatus::GoalInCollision,
                  "OMPL planner: the goal " + poseText(goal) + " is within the motion checker's margin of " +
                      std::to_string(pr.margin_m) + " m of a lethal or off-map cell");
  core::PlannerStatus outcome;
  if (code == ob::PlannerStatus::EXACT_SOLUTION) outcome = core::PlannerStatus::Solved;
  else if (code == ob::PlannerStatus::APPROXIMATE_SOLUTION) outcome = core::PlannerStatus::Approximate;
  else if (code == ob::PlannerStatus::TIMEOUT) outcome = core::PlannerStatus::Timeout;
  else return finish(core::PlannerStatus::InvalidInput, "OMPL planner: " + name + " failed: " + status.asString());

  if (pdef->hasSolution()) {
    auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    for (std::size_t i = 0; i < path->getStateCount(); ++i) r.poses.push_back(toPose(path->getState(i)));
    r.cost = path->cost(pr.objective).value();
    r.length_m = path->length();
    const double step = params.outputStep_m > 0 ? params.outputStep_m : 0.25 * geo.resolution_m;
    og::PathGeometric dense(*path);
    dense.interpolate(static_cast<unsigned>(std::ceil(r.length_m / step)) + 1u);
    for (std::size_t i = 0; i < dense.getStateCount(); ++i) r.densePoses.push_back(toPose(dense.getState(i)));
  }
  std::string message;
  if (outcome == core::PlannerStatus::Approximate)
    message = "OMPL planner: " + name + " reached only an approximate solution";
  else if (outcome == core::PlannerStatus::Timeout)
    message = "OMPL planner: " + name + " found no path within the budget";
  return finish(outcome, message);
}

}  // namespace latnav::baselines
