#pragma once
//! SiteRobot: the experiments' robot in one area of a simulated world, running the navigation
//! stack a real robot runs. One navstack::Navigator per profile (the baseline, the IOC planner,
//! further profiles) on the area's grid, all fed by the same simulated sensors while the robot
//! drives, whoever drives: LiDAR scans into every profile's log-odds layers, camera keyframes
//! through the ground projection into the feature maps of every profile with an ioc_reward layer
//! (perception::LiveFeatures, the code `latnav features build` uses), zones of danger as intel.
//! A profile's run is closed loop: Navigator::setGoal plans, then every control step
//! Navigator::tick (map updates, replanning when the path's cells change and at a fixed rate,
//! PathTracker commands) drives the simulated vehicle (driveClosedLoop), whose sensors feed the
//! navigators as it goes.
//!
//!   auto robot = SiteRobot::create(world, options, {baseline, ioc}, &learned).value();
//!   auto gt = robot.driveAlong(demonstratorPlan, setup.demonstrator.drive, seed).value();  // senses
//!   auto run = robot.navigate(1, start, goal, setup.demonstrator.drive, seed).value();     // IOC drives
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/navstack/Navigator.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/sim/Drive.hpp"
#include "latnav/sim/Sensors.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::experiments {

class SiteRobot {
 public:
  struct Options {
    core::GridGeometry geometry;          //!< the area's grid (maps, features, planning)
    sim::SensorRig rig;
    navstack::NavigatorParams navigator;  //!< tracker, replanning, map-update rate
    std::uint64_t sensorSeed = 0;         //!< the sensors' noise stream
    std::vector<sim::ZoneOfDanger> zones;      //!< given as intel from the start
  };
  //! How a drive's sensing reaches the navigators.
  enum class Sensing { All, None };

  //! One navigator per profile; those with an ioc_reward layer plan with `learned` (its feature
  //! set, weights) over the live features. Errors: a profile's stack, an ioc_reward profile
  //! without `learned`.
  //! `perProfile[k]`, when given and not nullptr, replaces `learned` for profile k.
  static core::Expected<SiteRobot> create(const sim::World& world, const Options& options,
                                          const std::vector<navstack::Profile>& profiles, const learn::Behaviour* learned,
                                          const std::vector<std::shared_ptr<const learn::Behaviour>>& perProfile = {});

  //! The demonstrator's (or any given) path driven by the path tracker, sensing live.
  core::Expected<sim::DriveResult> driveAlong(const std::vector<core::Pose2>& path, const sim::DriveParams& params,
                                         std::uint64_t seed, Sensing sensing = Sensing::All);

  struct Run {
    lattice::PlannerStatus plannerStatus = lattice::PlannerStatus::InvalidInput;
    std::string status;                   //!< planner, then drive status, in words
    std::vector<core::Pose2> plan;        //!< the first plan (dense poses); empty: none
    double planSeconds = 0.0, cost = std::nan("");
    std::optional<sim::DriveResult> drive;     //!< empty when there was no first plan
    std::size_t replans = 0;
  };
  //! Profile k's navigator drives from `start` (its heading) to `goal` (any heading, the
  //! profile's tolerance), closed loop.
  core::Expected<Run> navigate(std::size_t k, const core::Pose2& start, const core::Pose2& goal, const sim::DriveParams& params,
                               std::uint64_t seed, Sensing sensing = Sensing::All);

  //! The sensors along poses someone else drove (an operator's demonstration, at its own times,
  //! shifted to follow the robot's clock), into every navigator.
  core::Status senseTrajectory(const core::Trajectory& trajectory);

  std::size_t size() const { return navigators_.size(); }
  navstack::Navigator& navigator(std::size_t k) { return *navigators_[k]; }
  //! The binary maps and features of the first profile with perception (nullptr when none).
  const perception::LiveFeatures* features() const;
  const core::GridGeometry& geometry() const { return options_.geometry; }

 private:
  SiteRobot() = default;
  core::Status sense(const core::Pose2& pose, double t);
  const sim::World* world_ = nullptr;
  Options options_;
  std::vector<std::unique_ptr<navstack::Navigator>> navigators_;
  std::vector<bool> takesScans_;  //!< per navigator: its profile has a log_odds layer
  std::unique_ptr<sim::SensorStream> sensors_;
  std::mt19937_64 rng_;
  double clock_s_ = 0.0;  //!< the sensors' time: drives follow one another
};

//! Intel for the zones of danger (the `avoidance` feature).
perception::Intel zoneIntel(const std::vector<sim::ZoneOfDanger>& zones);

}  // namespace latnav::experiments
