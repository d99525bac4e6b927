#pragma once
//! Drive: the executor of ../shared/DESIGN.md "Simulation": a kinematic unicycle (differential /
//! skid-steer) driven along a path by navstack::PathTracker, with seeded steering and speed
//! noise. The executed trajectory, sampled at a fixed log rate like a GPS log, is what MHD
//! measures, not the plan.
//!
//!   DriveParams p;  p.steeringNoise_radps = 0.05;
//!   Expected<DriveResult> r = drive(world, path, p, /*seed=*/7);
//!   if (r && r->reachedGoal) writeTrajectoryCsv(r->trajectory, "executed.csv").value();
//!
//! Model: state (x, y, theta, v); each step of dt_s the tracker's command (v, omega) is applied
//! with noise: omega += b_omega, v += b_v, where b_omega and b_v are Ornstein-Uhlenbeck processes
//! (stationary standard deviations steeringNoise_radps and speedNoise_mps, correlation time
//! noiseCorrelation_s) drawn from one std::mt19937_64 seeded by the caller: same seed, same
//! trajectory bit for bit. Pose integrated with the midpoint heading. The start pose is the
//! path's first pose (its heading; or the first segment's direction when the path has one point
//! repeated). Log samples at t = k / logRate_hz are interpolated between steps; the final pose is
//! appended at its own time when it is not on the grid of log times.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/PathTracker.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::sim {

struct DriveParams {
  double dt_s = 0.05;                 //!< integration and control step [s], > 0
  double logRate_hz = 5.0;            //!< the executed trajectory's sample rate [Hz], > 0, <= 1 / dt_s
  double steeringNoise_radps = 0.05;  //!< sigma of the yaw-rate disturbance [rad/s], >= 0
  double speedNoise_mps = 0.02;       //!< sigma of the speed disturbance [m/s], >= 0
  double noiseCorrelation_s = 1.0;    //!< correlation time of both disturbances [s], > 0
  double timeLimit_s = 600.0;         //!< give up after this much simulated time [s], > 0
  navstack::PathTrackerParams tracker;

  //! Names the offending field, what was expected and the value.
  core::Status validate() const;
};

struct DriveResult {
  core::Trajectory trajectory;      //!< t, x, y, theta at logRate_hz (times from 0)
  bool reachedGoal = false;
  double length_m = 0.0;            //!< distance driven (integrated)
  double duration_s = 0.0;          //!< simulated time
  std::size_t zoneSamples = 0;      //!< trajectory samples inside a zone of danger
  std::size_t collisionSamples = 0; //!< trajectory samples on non-drivable terrain or off the map
  std::string status;               //!< "reached the goal ..." or why not
};

//! Called with the start pose at t = 0 and after every step with the new pose (the robot's
//! sensors); an error stops the drive and is returned.
using DriveObserver = std::function<core::Status(const core::Pose2& pose, double t_s)>;

//! Errors: invalid parameters, an empty path or non-finite poses, the observer's errors. A time
//! limit is not an error: the result has reachedGoal = false, the partial trajectory and the status.
core::Expected<DriveResult> drive(const World& world, const std::vector<core::Pose2>& path, const DriveParams& params,
                                  std::uint64_t seed, const DriveObserver& observer = {});

//! One control step's command to the simulated vehicle.
struct DriveCommand {
  double v_mps = 0.0;
  double omega_radps = 0.0;
  bool done = false;     //!< stop driving now
  bool reached = true;   //!< with done: the goal was reached (false: the controller gave up)
};
//! The closed loop's controller, called every step with the measured pose and speed, the time of
//! the step's start and dt (e.g. navstack::Navigator::tick).
using DriveController = std::function<DriveCommand(const core::Pose2& pose, double speed_mps, double t_s, double dt_s)>;
//! The simulated vehicle in a closed loop: from `start`, each step of dt the controller's command
//! is applied with drive()'s noise model and logging; the observer sees every pose. drive() is
//! this loop with a PathTracker as the controller. `goal` is only used for the status text.
//! Errors: invalid parameters, a non-finite start, the observer's errors.
core::Expected<DriveResult> driveClosedLoop(const World& world, const core::Pose2& start, core::Point2 goal,
                                            const DriveParams& params, std::uint64_t seed,
                                            const DriveController& controller, const DriveObserver& observer = {});

//! Counts samples in zones and on non-drivable terrain (as drive() does).
void countSamples(const World& world, const std::vector<core::Pose2>& poses, std::size_t& zoneSamples,
                  std::size_t& collisionSamples);

//! CSV `t,x,y,theta` (the columns present: t when times are given, theta when hasTheta) with
//! round-trip precision, readable by core::readTrajectoryCsv; written atomically.
std::string formatTrajectoryCsv(const core::Trajectory& trajectory);
core::Status writeTrajectoryCsv(const core::Trajectory& trajectory, const std::string& path);

}  // namespace latnav::sim
