#pragma once
//! Navigator: the navigation stack as a robot (or the simulator) runs it. It owns a Stack (the
//! layered cost map, the primitives, the lattice environment) and a PathTracker; it takes sensor
//! input as it arrives, keeps the layers current, plans on request, replans when the map changes
//! along the current path, and turns the path into velocity commands.
//!
//!   auto nav = Navigator::create(loadProfile("profiles/baseline.yaml").value(),
//!                                {.geometry = core::GridGeometry{400, 400, 0.1, {0, 0}}}).value();
//!   nav.addScan(scan);                         // as scans arrive: marks the map dirty
//!   auto planned = nav.setGoal(robotPose, goal);   // plans now (planner budget of the profile)
//!   // or nav.setGoal(goal): from the last pose given to tick() / setPose()
//!   for (;;) {                                 // at the control rate
//!     Navigator::Command c = nav.tick(robotPose, measuredSpeed, 0.05);
//!     if (c.done) break;
//!     sendVelocity(c.v_mps, c.omega_radps);
//!   }
//!   drawGrid(*nav.master());  drawPath(nav.path());   // for pictures
//!
//! Map updates are lazy: addScan() only integrates the beams into every log_odds layer of the
//! profile (cost O(beam length)) and marks the map dirty; the next setGoal() / tick() / refresh()
//! recombines only the dirty windows (LayeredCostMap::updateDirty) and gives the lattice
//! environment the new master grid (its precomputed actions are kept).
//!
//! Replanning: when a path is planned, the navigator records, for every dense pose of the path,
//! the cells its footprint covers, and keeps the master grid the plan was made on. Each tick()
//! after a map update compares the current master with that grid on the cells ahead of the
//! tracker's progress point (minus `replanBehind_m`): a cell that became lethal under the
//! footprint, or a centre-line cell whose cost rose by more than `costRiseThreshold`, triggers a
//! replan from the robot's pose to the same goal. A successful replan replaces the path (and
//! restarts the tracker on it); a failed one keeps the old path and reports its status. Replans
//! are at most one per `minReplanInterval_s` of tick time (the sum of dt, never wall-clock).
//!
//! Learned costs: for a profile with an ioc_reward layer, setRewardFeatures() replaces the
//! layer's feature stack and setBehaviour() / setWeights() swap its weights atomically (the
//! on-line learner deploys new weights this way); both mark the whole map dirty. With
//! enablePerception() (a ground projection on the map's geometry and the behaviour's feature
//! set), addLabelImage() and setIntel() keep the site's binary maps in a perception::LiveFeatures
//! — the terrain classes from the projection, `obstacle` from the first log_odds layer's
//! occupancy, the intel features — and the reward layer's feature stack is brought up to date
//! lazily, before the next plan or map update, over the cells the new data changed (grown by the
//! blur kernels) only; the reward layer recomputes those cells only.
//!
//! Threading: a Navigator is driven from one thread. Errors never throw: they are core::Status
//! values naming the parameter and what was expected.
#include <cstddef>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/PathTracker.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/lattice/PlannerTypes.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/perception/GroundProjection.hpp"
#include "latnav/perception/Intel.hpp"
#include "latnav/perception/LiveFeatures.hpp"

namespace latnav::learn {
struct Behaviour;
class IocRewardLayer;
}  // namespace latnav::learn

namespace latnav::navstack {

struct NavigatorParams {
  PathTrackerParams tracker{};
  //! A centre-line cell ahead whose cost rose by more than this since the plan triggers a replan
  //! (a footprint cell that became lethal always does). > 0; +inf: only lethal cells.
  double costRiseThreshold = 50.0;
  //! Cells up to this arc length behind the progress point are still checked [m], >= 0.
  double replanBehind_m = 0.0;
  //! Tick time between two replans [s], >= 0 (a failed replan waits as long before the next try).
  double minReplanInterval_s = 0.5;
  //! While following a path, a dirty map is recombined at most once per this much tick time [s],
  //! >= 0 (0: every tick). setGoal() and refresh() always bring it up to date.
  double mapUpdatePeriod_s = 0.0;
  //! Replan from the robot's pose at this fixed rate of tick time [s] as well as when the path's
  //! cells change, >= 0 (0: only when they change). The new plan replaces the path when it is
  //! found; otherwise the old one is kept.
  double replanPeriod_s = 0.0;
  //! With perception: cells the robot has no evidence of (no camera label, no LiDAR obstacle) cost
  //! the profile's unknown cost per metre instead of what an all-zero feature vector costs.
  bool unobservedUnknown = false;
  //! Replans (not the first plan of a goal) stop ARA* at this epsilon, >= 1 (0: the profile's
  //! final epsilon): a bounded-suboptimal replan is cheaper while the robot moves.
  double replanFinalEpsilon = 0.0;
  //! Names the offending field, what was expected and the value (tracker fields included).
  core::Status validate() const;
};

//! What the navigator is doing, as tick() and setGoal() report it.
enum class NavStatus {
  Idle,              //!< no goal
  Following,         //!< following a path to the goal
  Replanned,         //!< the map changed along the path: this tick replanned and follows the new path
  ReplanFailed,      //!< the map changed along the path and the replan failed: following the old path
  GoalReached,       //!< done: within the goal tolerance and stopped
  NoPath,            //!< setGoal: the planner found no path (nothing to follow)
  StartInCollision,  //!< setGoal: the robot's footprint is on a lethal cell
  GoalInCollision,   //!< setGoal: the goal's footprint is on a lethal cell
  Timeout,           //!< setGoal: the budget ran out; follows the best plan so far when there is one
  InvalidInput       //!< setGoal: a pose off the map or not finite
};
const char* toString(NavStatus s);

class Navigator {
 public:
  struct Command {
    double v_mps = 0.0;
    double omega_radps = 0.0;
    bool done = false;  //!< the goal is reached (or there is nothing to follow): v and omega are 0
    NavStatus status = NavStatus::Idle;
  };

  //! Builds the stack (buildStack's errors) and validates the parameters.
  static core::Expected<Navigator> create(const Profile& profile, const StackOptions& options,
                                          const NavigatorParams& params = {});

  // --- sensor input -------------------------------------------------------------------------
  //! Integrates one scan into every log_odds layer and marks the map dirty. Error: the profile
  //! has no log_odds layer (named with the profile's file).
  core::Status addScan(const io::LaserScan& scan);
  //! Needs enablePerception(): projects the image into the ground grid; the reward features are
  //! rebuilt before the next plan. Errors: no perception enabled, the projection's errors.
  core::Status addLabelImage(const perception::LabelImage& labels, const perception::CameraPose& pose);
  //! Replaces the intel (zones of danger, ...). Needs enablePerception().
  core::Status setIntel(const perception::Intel& intel);
  //! Keeps site maps for the profile's ioc_reward layer: `projection` must be on the map's
  //! geometry; `featureSet` is the behaviour's. Error: no ioc_reward layer, another geometry.
  core::Status enablePerception(perception::GroundProjection projection, perception::FeatureSet featureSet);

  // --- learned costs -------------------------------------------------------------------------
  //! The ioc_reward layer's feature stack (error: the profile has none; the layer's own errors).
  core::Status setRewardFeatures(std::shared_ptr<const perception::FeatureStack> features);
  //! New weights for the ioc_reward layer, swapped atomically; the map is recombined lazily.
  core::Status setBehaviour(const learn::Behaviour& behaviour);
  core::Status setWeights(std::vector<double> weights);
  //! A function that deploys new weights from ANY thread (e.g. learn::OnlineTrainer's deploy
  //! callback): the reward layer's atomic swap; the navigator notices it at its next tick or plan
  //! and recombines the map then. Valid while the navigator lives (it shares nothing else).
  //! Error: the profile has no ioc_reward layer.
  core::Expected<std::function<core::Status(std::vector<double>)>> weightDeployer();
  //! The ioc_reward layer's current weights (nullptr without one or before any).
  std::shared_ptr<const std::vector<double>> rewardWeights() const;
  //! Weight vectors deployed through weightDeployer() and taken up by the map so far.
  std::size_t deployedWeightCount() const { return deployedTaken_; }

  // --- planning and control ------------------------------------------------------------------
  //! Brings the map up to date and plans from `start` to `goal` within the profile's planner
  //! budget. On success (Solved, Approximate, or Timeout with a plan) the tracker follows the new
  //! path; otherwise the navigator keeps no path and reports the status (Idle until a new goal).
  NavStatus setGoal(const core::Pose2& start, const core::Pose2& goal);
  //! The same from the last robot pose given to tick() or setPose(); InvalidInput (lastResult()
  //! says why) when none was given yet.
  NavStatus setGoal(const core::Pose2& goal);
  //! Records the robot's pose without a control step (e.g. from localisation before the first goal).
  void setPose(const core::Pose2& robotPose) { pose_ = robotPose; }
  //! Drops the goal and the path.
  void cancel();
  //! One control step (dt [s] > 0): updates the map if dirty, checks the path ahead for cells
  //! that became lethal or much costlier (then replans from `robotPose`), and returns the
  //! tracker's command. Without a path: a stop command with done = true.
  Command tick(const core::Pose2& robotPose, double speed_mps, double dt_s);
  //! Recombines the dirty layers and hands the new master to the planner's environment now.
  core::Status refresh();

  // --- state, for drawing and logs -----------------------------------------------------------
  const lattice::Plan& plan() const { return plan_; }
  const std::vector<core::Pose2>& path() const { return plan_.densePoses; }
  bool hasPath() const { return !plan_.empty(); }
  const std::optional<core::Pose2>& goal() const { return goal_; }
  std::shared_ptr<const core::CostGrid> master() const;
  costlayers::LayeredCostMap& costMap() { return stack_->costMap(); }
  Stack& stack() { return *stack_; }
  const PathTracker& tracker() const { return tracker_; }
  std::size_t replanCount() const { return replans_; }
  std::size_t failedReplanCount() const { return failedReplans_; }
  std::size_t planCount() const { return plans_; }
  const lattice::PlanResult& lastResult() const { return lastResult_; }
  NavStatus lastStatus() const { return lastStatus_; }
  bool mapDirty() const { return mapDirty_ || featuresDirty_ || deployed_->load() != deployedTaken_; }
  //! The first path cell (world centre) that triggered the last replan, for logs and tests.
  const std::optional<core::Point2>& lastTrigger() const { return lastTrigger_; }
  //! Replans made at the fixed rate (replanPeriod_s), included in replanCount().
  std::size_t periodicReplanCount() const { return periodicReplans_; }
  //! The site's binary maps and features (enablePerception); nullptr without perception.
  const perception::LiveFeatures* features() const { return live_.get(); }

 private:
  Navigator() = default;
  struct PathCell {
    double s = 0.0;          //!< arc length of the dense pose that covers the cell [m]
    std::uint32_t cell = 0;  //!< master index
    bool centre = false;     //!< the cell under the pose itself (cost-rise check)
  };
  NavStatus planFrom(const core::Pose2& start, bool isReplan);
  void adoptPlan(lattice::Plan plan);
  bool pathBlocked();
  core::Status rebuildFeatures();

  std::unique_ptr<Stack> stack_;
  NavigatorParams params_{};
  PathTracker tracker_{};
  learn::IocRewardLayer* reward_ = nullptr;
  std::vector<std::size_t> logOddsLayers_;

  std::unique_ptr<perception::LiveFeatures> live_;
  bool rewardHasLiveStack_ = false;  //!< the reward layer holds live_'s stack

  std::optional<core::Pose2> goal_;
  std::optional<core::Pose2> pose_;  //!< the last robot pose given
  lattice::Plan plan_;
  std::shared_ptr<const core::CostGrid> planGrid_;  //!< the master the plan was made on
  std::vector<PathCell> pathCells_;
  lattice::PlanResult lastResult_{};
  NavStatus lastStatus_ = NavStatus::Idle;
  std::optional<core::Point2> lastTrigger_;
  bool mapDirty_ = false;
  bool featuresDirty_ = false;
  //! Set by weightDeployer()'s function (other threads), taken by refresh().
  std::shared_ptr<std::atomic<std::size_t>> deployed_ = std::make_shared<std::atomic<std::size_t>>(0);
  std::size_t deployedTaken_ = 0;
  bool checkPending_ = false;  //!< the master changed since the last path check
  double clock_s_ = 0.0;
  double lastReplan_s_ = -1e300;
  double lastMapUpdate_s_ = -1e300;
  double lastPlan_s_ = 0.0;  //!< tick time of the last plan adopted (fixed-rate replanning)
  std::size_t replans_ = 0, failedReplans_ = 0, plans_ = 0, periodicReplans_ = 0;
};

}  // namespace latnav::navstack
