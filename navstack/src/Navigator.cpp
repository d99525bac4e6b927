#include "latnav/navstack/Navigator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "latnav/core/Format.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/lattice/FootprintCells.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/RewardLayer.hpp"
#include "latnav/learn/SiteFeatures.hpp"

namespace latnav::navstack {

namespace {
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
    return core::makeError("NavigatorParams.costRiseThreshold: expected > 0 (+inf allowed), got " + core::formatG(costRiseThreshold));
  if (!(replanBehind_m >= 0.0) || !std::isfinite(replanBehind_m))
    return core::makeError("NavigatorParams.replanBehind_m: expected a finite value >= 0, got " + core::formatG(replanBehind_m));
  if (!(minReplanInterval_s >= 0.0) || !std::isfinite(minReplanInterval_s))
    return core::makeError("NavigatorParams.minReplanInterval_s: expected a finite value >= 0, got " +
                           core::formatG(minReplanInterval_s));
  if (!(mapUpdatePeriod_s >= 0.0) || !std::isfinite(mapUpdatePeriod_s))
    return core::makeError("NavigatorParams.mapUpdatePeriod_s: expected a finite value >= 0, got " + core::formatG(mapUpdatePeriod_s));
  if (!(replanFinalEpsilon == 0.0 || replanFinalEpsilon >= 1.0) || !std::isfinite(replanFinalEpsilon))
    return core::makeError("NavigatorParams.replanFinalEpsilon: expected 0 (the profile's) or a finite epsilon >= 1, got " +
                           core::formatG(replanFinalEpsilon));
  if (!(replanPeriod_s >= 0.0) || !std::isfinite(replanPeriod_s))
    return core::makeError("NavigatorParams.replanPeriod_s: expected a finite value >= 0, got " + core::formatG(replanPeriod_s));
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

core::Status Navigator::addScan(const io::LaserScan& scan) {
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
  if (live_) featuresDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::enablePerception(perception::GroundProjection projection, perception::FeatureSet featureSet) {
  const Profile& p = stack_->profile();
  if (!reward_)
    return core::makeError(p.file + ": profile '" + p.name +
                           "' has no ioc_reward layer: label images and intel have nothing to feed");
  const auto& g = stack_->costMap().geometry();
  const auto& pg = projection.geometry();
  if (!(pg == g))
    return core::makeError("enablePerception: the ground projection's grid (" + std::to_string(pg.width) + " x " +
                           std::to_string(pg.height) + " cells of " + core::formatG(pg.resolution_m) +
                           " m) must be the map's (" + std::to_string(g.width) + " x " + std::to_string(g.height) +
                           " cells of " + core::formatG(g.resolution_m) + " m, same origin)");
  auto live = perception::LiveFeatures::create(std::move(featureSet), std::move(projection));
  if (!live) return core::makeError("enablePerception: " + live.error().message);
  live_ = std::make_unique<perception::LiveFeatures>(std::move(*live));
  rewardHasLiveStack_ = false;
  featuresDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::addLabelImage(const perception::LabelImage& labels, const perception::CameraPose& pose) {
  if (!live_)
    return core::makeError("addLabelImage: no perception enabled (call enablePerception with a ground projection "
                           "and the behaviour's feature set; the profile needs an ioc_reward layer)");
  if (auto s = live_->addKeyframe(labels, pose); !s) return core::makeError("addLabelImage: " + s.error().message);
  featuresDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::setIntel(const perception::Intel& intel) {
  if (!live_)
    return core::makeError("setIntel: no perception enabled (call enablePerception with a ground projection "
                           "and the behaviour's feature set; the profile needs an ioc_reward layer)");
  if (auto s = live_->setIntel(intel); !s) return core::makeError("setIntel: " + s.error().message);
  featuresDirty_ = true;
  return core::Ok{};
}

core::Status Navigator::rebuildFeatures() {
  featuresDirty_ = false;
  if (!live_ || !reward_) return core::Ok{};
  if (!logOddsLayers_.empty()) {
    auto& layer = static_cast<costlayers::LogOddsLayer&>(stack_->costMap().layer(logOddsLayers_.front()));
    // The cells the scans since the last map update touched (the layered map clears it).
    if (auto s = live_->updateObstacles(layer, layer.dirtyWindow()); !s) return core::makeError("perception: " + s.error().message);
  }
  auto changed = live_->update();
  if (!changed) return core::makeError("perception: " + changed.error().message);
  if (!rewardHasLiveStack_) {
    if (auto s = reward_->setFeatures(live_->stack()); !s) return s.error();
    // Cells the robot has no evidence of are unknown (the profile's unknown cost), not bias-only.
    if (params_.unobservedUnknown) reward_->setObservedMask(live_->observed(), stack_->profile().unknownCost);
    // The solid cells the features were learned with (training never enters them) are lethal.
    reward_->setLethalMask(live_->solid());
    rewardHasLiveStack_ = true;
  } else {
    reward_->markFeaturesChanged(*changed);
  }
  mapDirty_ = true;
  return core::Ok{};
}

// --- learned costs -----------------------------------------------------------------------------

core::Status Navigator::setRewardFeatures(std::shared_ptr<const perception::FeatureStack> features) {
  const Profile& p = stack_->profile();
  if (!reward_) return core::makeError(p.file + ": profile '" + p.name + "' has no ioc_reward layer for feature maps");
  if (!features) return core::makeError("setRewardFeatures: expected a feature stack, got none");
  if (auto s = reward_->setFeatures(std::move(features)); !s) return s.error();
  rewardHasLiveStack_ = false;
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

std::shared_ptr<const std::vector<double>> Navigator::rewardWeights() const {
  return reward_ ? reward_->weights() : nullptr;
}

core::Expected<std::function<core::Status(std::vector<double>)>> Navigator::weightDeployer() {
  const Profile& p = stack_->profile();
  if (!reward_) return core::makeError(p.file + ": profile '" + p.name + "' has no ioc_reward layer for weights");
  learn::IocRewardLayer* layer = reward_;
  std::shared_ptr<std::atomic<std::size_t>> counter = deployed_;
  return std::function<core::Status(std::vector<double>)>([layer, counter](std::vector<double> w) -> core::Status {
    if (auto s = layer->setWeights(std::move(w)); !s) return s;
    counter->fetch_add(1);
    return core::Ok{};
  });
}

// --- planning ----------------------------------------------------------------------------------

std::shared_ptr<const core::CostGrid> Navigator::master() const { return stack_->costMap().master(); }

core::Status Navigator::refresh() {
  if (const std::size_t d = deployed_->load(); d != deployedTaken_) {
    deployedTaken_ = d;  // new weights in the reward layer: it recomputes everything
    mapDirty_ = true;
  }
  if (featuresDirty_)
    if (auto s = rebuildFeatures(); !s) return s;
  if (!mapDirty_) return core::Ok{};
  mapDirty_ = false;
  lastMapUpdate_s_ = clock_s_;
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
  if (isReplan && params_.replanFinalEpsilon >= 1.0) {
    lattice::PlannerParams p = stack_->profile().planner;
    p.finalEpsilon = std::max(p.finalEpsilon, params_.replanFinalEpsilon);
    lastResult_ = stack_->plan(start, *goal_, p);
  } else {
    lastResult_ = stack_->plan(start, *goal_);
  }
  ++plans_;
  NavStatus st = fromPlanner(lastResult_.status);
  // Solved / Approximate, or a timeout that still has a best-so-far plan.
  const bool usable = !lastResult_.plan.empty() && (st == NavStatus::Following || st == NavStatus::Timeout);
  if (usable) {
    lastPlan_s_ = clock_s_;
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
  if (mapDirty() && clock_s_ - lastMapUpdate_s_ >= params_.mapUpdatePeriod_s - 1e-9)
    if (auto s = refresh(); !s) {
      // A map that cannot be updated leaves the last master in place; keep following.
      status = NavStatus::ReplanFailed;
    }
  if (params_.replanPeriod_s > 0.0 && clock_s_ - lastPlan_s_ >= params_.replanPeriod_s - 1e-9 &&
      clock_s_ - lastReplan_s_ >= params_.minReplanInterval_s) {
    // The fixed-rate replan: what the robot has seen since the last plan may offer a better path.
    lastReplan_s_ = clock_s_;
    lastPlan_s_ = clock_s_;  // a failed try waits a period as well
    checkPending_ = false;
    status = planFrom(robotPose, true);
    if (status == NavStatus::Replanned) {
      ++replans_;
      ++periodicReplans_;
    } else {
      ++failedReplans_;
    }
  } else if (checkPending_ && clock_s_ - lastReplan_s_ >= params_.minReplanInterval_s) {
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
