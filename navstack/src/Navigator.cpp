#include "latnav/navstack/Navigator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/lattice/FootprintCells.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/RewardLayer.hpp"
#include "latnav/learn/SiteFeatures.hpp"

namespace latnav::navstack {

namespace {
std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}
}  // namespace

const char* toString(NavStatus s) {
  switch (s) {
    case NavStatus::Idle: return "idle";
    case NavStatus::Following: return "following";
    case NavStatus::Replanned: return "replanned";
    case NavStatus::ReplanFailed: return "replan failed";
    case NavStatus::GoalReached: return "goal reached";
    case NavStatus::NoPath: return "no path";
    case NavStatus::StartInCollision: return "start in collision";
    case NavStatus::GoalInCollision: return "goal in collision";
    case NavStatus::Timeout: return "timeout";
    case NavStatus::InvalidInput: return "invalid input";
  }
  return "?";
}

core::Status NavigatorParams::validate() const {
  if (auto s = tracker.validate(); !s) return core::makeError("NavigatorParams.tracker: " + s.error().message);
  if (!(costRiseThreshold > 0.0))
    return core::makeError("NavigatorParams.costRiseThreshold: expected > 0 (+inf allowed), got " + num(costRiseThreshold));
  if (!(replanBehind_m >= 0.0) || !std::isfinite(replanBehind_m))
    return core::makeError("NavigatorParams.replanBehind_m: expected a finite value >= 0, got " + num(replanBehind_m));
  if (!(minReplanInterval_s >= 0.0) || !std::isfinite(minReplanInterval_s))
    return core::makeError("NavigatorParams.minReplanInterval_s: expected a finite value >= 0, got " +
                           num(minReplanInterval_s));
  return core::Ok{};
}

core::Expected<Navigator> Navigator::create(const Profile& profile, const StackOptions& options,
                                            const NavigatorParams& params) {
  if (auto s = params.validate(); !s) return s.error();
  auto stack = buildStack(profile, options);
  if (!stack) return stack.error();
  Navigator nav;
  nav.params_ = params;
  nav.tracker_ = PathTracker(params.tracker);
  nav.stack_ = std::make_unique<Stack>(std::move(*stack));
  auto& map = nav.stack_->costMap();
  for (std::size_t i = 0; i < map.layerCount(); ++i) {
    if (dynamic_cast<costlayers::LogOddsLayer*>(&map.layer(i))) nav.logOddsLayers_.push_back(i);
    if (!nav.reward_) nav.reward_ = dynamic_cast<learn::IocRewardLayer*>(&map.layer(i));
  }
  return nav;
}

// --- sensor input ------------------------------------------------------------------------------

core::Status Navigator::addScan(const costlayers::LaserScan& scan) {
  const Profile& p = stack_->profile();
  if (logOddsLayers_.empty())
    return core::makeError(p.file + ": profile '" + p.name + "' has no log_odds layer to feed a scan into");
  auto& map = stack_->costMap();
  for (std::size_t i : logOddsLayers_) {
    auto& layer = static_cast<costlayers::LogOddsLayer&>(map.layer(i));
    map.withLayer(layer, [&](costlayers::CostLayer&) { layer.integrateScan(scan); });
  }
  mapDirty_ = true;
  // The obstacle map is one of the site's binary maps.
  if (perception_) featuresDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::enablePerception(costlayers::GroundProjection projection, costlayers::FeatureSet featureSet) {
  const Profile& p = stack_->profile();
  if (!reward_)
    return core::makeError(p.file + ": profile '" + p.name +
                           "' has no ioc_reward layer: label images and intel have nothing to feed");
  const auto& g = stack_->costMap().geometry();
  const auto& pg = projection.geometry();
  if (!(pg == g))
    return core::makeError("enablePerception: the ground projection's grid (" + std::to_string(pg.width) + " x " +
                           std::to_string(pg.height) + " cells of " + num(pg.resolution_m) +
                           " m) must be the map's (" + std::to_string(g.width) + " x " + std::to_string(g.height) +
                           " cells of " + num(g.resolution_m) + " m, same origin)");
  perception_ = std::make_unique<Perception>(Perception{std::move(projection), std::move(featureSet), {}});
  featuresDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::addLabelImage(const costlayers::LabelImage& labels, const costlayers::CameraPose& pose) {
  if (!perception_)
    return core::makeError("addLabelImage: no perception enabled (call enablePerception with a ground projection "
                           "and the behaviour's feature set; the profile needs an ioc_reward layer)");
  auto id = perception_->projection.addKeyframe(labels, pose);
  if (!id) return core::makeError("addLabelImage: " + id.error().message);
  featuresDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::setIntel(const costlayers::Intel& intel) {
  if (!perception_)
    return core::makeError("setIntel: no perception enabled (call enablePerception with a ground projection "
                           "and the behaviour's feature set; the profile needs an ioc_reward layer)");
  perception_->intel = intel;
  featuresDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::rebuildFeatures() {
  featuresDirty_ = false;
  if (!perception_ || !reward_) return core::Ok{};
  const auto& g = stack_->costMap().geometry();
  costlayers::BinaryMaps maps;
  const auto& classes = perception_->projection.classes().classNames();
  auto masks = perception_->projection.classMasks();
  for (std::size_t i = 0; i < classes.size() && i < masks.size(); ++i) maps[classes[i]] = std::move(masks[i]);
  if (!logOddsLayers_.empty()) {
    auto& layer = static_cast<costlayers::LogOddsLayer&>(stack_->costMap().layer(logOddsLayers_.front()));
    maps["obstacle"] = layer.occupancy();
  }
  if (auto s = costlayers::addIntel(perception_->intel, g, maps); !s) return s.error();
  auto site = learn::siteFeaturesFromMaps(perception_->featureSet, std::move(maps),
                                          {.lethalMap = "", .lethalRequired = false, .missingMapsEmpty = true});
  if (!site) return core::makeError("perception: " + site.error().message);
  if (auto s = reward_->setFeatures(site->stack); !s) return s.error();
  mapDirty_ = true;
  return core::Ok{};
}

// --- learned costs -----------------------------------------------------------------------------

core::Status Navigator::setRewardFeatures(std::shared_ptr<const costlayers::FeatureStack> features) {
  const Profile& p = stack_->profile();
  if (!reward_) return core::makeError(p.file + ": profile '" + p.name + "' has no ioc_reward layer for feature maps");
  if (!features) return core::makeError("setRewardFeatures: expected a feature stack, got none");
  if (auto s = reward_->setFeatures(std::move(features)); !s) return s.error();
  mapDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::setBehaviour(const learn::Behaviour& behaviour) {
  const Profile& p = stack_->profile();
  if (!reward_) return core::makeError(p.file + ": profile '" + p.name + "' has no ioc_reward layer for weights");
  if (auto s = reward_->setBehaviour(behaviour); !s) return s.error();
  mapDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::setWeights(std::vector<double> weights) {
  const Profile& p = stack_->profile();
  if (!reward_) return core::makeError(p.file + ": profile '" + p.name + "' has no ioc_reward layer for weights");
  if (auto s = reward_->setWeights(std::move(weights)); !s) return s.error();
  mapDirty_ = true;
  return core::Ok{};
}

// --- planning ----------------------------------------------------------------------------------

std::shared_ptr<const core::CostGrid> Navigator::master() const { return stack_->costMap().master(); }

core::Status Navigator::refresh() {
  if (featuresDirty_)
    if (auto s = rebuildFeatures(); !s) return s;
  if (!mapDirty_) return core::Ok{};
  mapDirty_ = false;
  if (auto s = stack_->refreshDirty(); !s) return s;
  checkPending_ = true;
  return core::Ok{};
}

namespace {
NavStatus fromPlanner(lattice::PlannerStatus s) {
  switch (s) {
    case lattice::PlannerStatus::Solved:
    case lattice::PlannerStatus::Approximate: return NavStatus::Following;
    case lattice::PlannerStatus::Timeout: return NavStatus::Timeout;
    case lattice::PlannerStatus::StartInCollision: return NavStatus::StartInCollision;
    case lattice::PlannerStatus::GoalInCollision: return NavStatus::GoalInCollision;
    case lattice::PlannerStatus::NoPath: return NavStatus::NoPath;
    case lattice::PlannerStatus::InvalidInput: return NavStatus::InvalidInput;
  }
  return NavStatus::InvalidInput;
}
}  // namespace

void Navigator::adoptPlan(lattice::Plan plan) {
  plan_ = std::move(plan);
  planGrid_ = stack_->costMap().master();
  pathCells_.clear();
  const auto& g = planGrid_->geometry();
  const auto& fp = stack_->profile().footprint;
  const std::vector<core::Pose2>& poses = plan_.densePoses.empty() ? plan_.poses : plan_.densePoses;
  double s = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (i > 0) s += std::hypot(poses[i].x - poses[i - 1].x, poses[i].y - poses[i - 1].y);
    const core::CellIndex c = g.worldToCellUnchecked({poses[i].x, poses[i].y});
    const core::Point2 centre = g.cellCenter(c.x, c.y);
    const core::Pose2 rel{poses[i].x - centre.x, poses[i].y - centre.y, poses[i].theta};
    if (g.contains(c)) pathCells_.push_back({s, static_cast<std::uint32_t>(g.index(c.x, c.y)), true});
    for (const lattice::CellOffset& o : lattice::footprintCells(fp, rel, g.resolution_m)) {
      const int x = c.x + o.dx, y = c.y + o.dy;
      if (!g.contains(x, y) || (o.dx == 0 && o.dy == 0)) continue;
      pathCells_.push_back({s, static_cast<std::uint32_t>(g.index(x, y)), false});
    }
  }
  tracker_ = PathTracker(params_.tracker);
  if (auto st = tracker_.setPath(poses); !st) {
    plan_ = {};
    pathCells_.clear();
  }
  checkPending_ = false;
}

NavStatus Navigator::planFrom(const core::Pose2& start, bool isReplan) {
  lastResult_ = stack_->plan(start, *goal_);
  ++plans_;
  NavStatus st = fromPlanner(lastResult_.status);
  // Solved / Approximate, or a timeout that still has a best-so-far plan.
  const bool usable = !lastResult_.plan.empty() && (st == NavStatus::Following || st == NavStatus::Timeout);
  if (usable) {
    adoptPlan(std::move(lastResult_.plan));
    lastResult_.plan = plan_;
    if (isReplan) st = NavStatus::Replanned;
  } else if (isReplan) {
    st = NavStatus::ReplanFailed;
  }
  return st;
}

NavStatus Navigator::setGoal(const core::Pose2& start, const core::Pose2& goal) {
  goal_ = goal;
  plan_ = {};
  pathCells_.clear();
  tracker_ = PathTracker(params_.tracker);
  lastTrigger_.reset();
  if (auto s = refresh(); !s) {
    lastResult_ = {};
    lastResult_.status = lattice::PlannerStatus::InvalidInput;
    lastResult_.message = s.error().message;
    goal_.reset();
    return lastStatus_ = NavStatus::InvalidInput;
  }
  lastStatus_ = planFrom(start, false);
  if (plan_.empty()) goal_.reset();
  return lastStatus_;
}

NavStatus Navigator::setGoal(const core::Pose2& goal) {
  if (!pose_) {
    goal_.reset();
    plan_ = {};
    pathCells_.clear();
    lastResult_ = {};
    lastResult_.status = lattice::PlannerStatus::InvalidInput;
    lastResult_.message = "setGoal: no robot pose yet (call tick() or setPose() first, or give the start)";
    return lastStatus_ = NavStatus::InvalidInput;
  }
  return setGoal(*pose_, goal);
}

void Navigator::cancel() {
  goal_.reset();
  plan_ = {};
  pathCells_.clear();
  tracker_ = PathTracker(params_.tracker);
  lastStatus_ = NavStatus::Idle;
}

bool Navigator::pathBlocked() {
  const core::CostGrid& now = *stack_->costMap().master();
  const core::CostGrid& then = *planGrid_;
  if (!(now.geometry() == then.geometry())) return true;
  const double from = tracker_.progress() - params_.replanBehind_m;
  const float* a = then.data();
  const float* b = now.data();
  const double rise = params_.costRiseThreshold;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // pathCells_ is sorted by arc length: skip the part behind the robot.
  auto it = std::lower_bound(pathCells_.begin(), pathCells_.end(), from,
                             [](const PathCell& c, double s) { return c.s < s; });
  for (; it != pathCells_.end(); ++it) {
    const float before = a[it->cell], after = b[it->cell];
    const bool nowLethal = after == kInf && before != kInf;
    const bool rose = it->centre && std::isfinite(after) && std::isfinite(before) &&
                      static_cast<double>(after) - static_cast<double>(before) > rise;
    if (nowLethal || rose) {
      const auto& g = now.geometry();
      const int x = static_cast<int>(it->cell % static_cast<std::uint32_t>(g.width));
      const int y = static_cast<int>(it->cell / static_cast<std::uint32_t>(g.width));
      lastTrigger_ = g.cellCenter(x, y);
      return true;
    }
  }
  return false;
}

Navigator::Command Navigator::tick(const core::Pose2& robotPose, double speed_mps, double dt_s) {
  Command out;
  pose_ = robotPose;
  if (std::isfinite(dt_s) && dt_s > 0.0) clock_s_ += dt_s;
  if (!goal_ || plan_.empty()) {
    out.done = true;
    out.status = lastStatus_ == NavStatus::GoalReached ? NavStatus::GoalReached : NavStatus::Idle;
    return out;
  }
  NavStatus status = NavStatus::Following;
  if (auto s = refresh(); !s) {
    // A map that cannot be updated leaves the last master in place; keep following.
    status = NavStatus::ReplanFailed;
  }
  if (checkPending_ && clock_s_ - lastReplan_s_ >= params_.minReplanInterval_s) {
    checkPending_ = false;
    if (pathBlocked()) {
      lastReplan_s_ = clock_s_;
      status = planFrom(robotPose, true);
      if (status == NavStatus::Replanned)
        ++replans_;
      else {
        ++failedReplans_;
        checkPending_ = true;  // try again after the interval
      }
    }
  }
  const PathTracker::Command c = tracker_.update(robotPose, speed_mps, dt_s);
  out.v_mps = c.v_mps;
  out.omega_radps = c.omega_radps;
  out.done = c.done;
  if (c.done) {
    status = NavStatus::GoalReached;
    goal_.reset();
  }
  out.status = status;
  lastStatus_ = status;
  return out;
}

}  // namespace latnav::navstack
