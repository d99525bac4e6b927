#pragma once
//! PathTracker: pure pursuit with a velocity profile, for a unicycle (differential / skid-steer)
//! vehicle: the simulator's executor (sim/Drive.hpp) and usable on a real robot. setPath()
//! precomputes arc length and a speed profile (curvature limit v <= sqrt(a_lat / |kappa|),
//! decelerating to a stop at the goal); update() is allocation-free and called at the control
//! rate with the measured pose and speed.
//!
//!   PathTracker tracker(PathTrackerParams{.maxSpeed_mps = 1.5});
//!   if (auto s = tracker.setPath(plan); !s) return s.error();
//!   for (;;) {
//!     PathTracker::Command c = tracker.update(robotPose, measuredSpeed, 0.05);
//!     if (c.done) break;
//!     sendVelocity(c.v_mps, c.omega_radps);
//!   }
//!
//! Progress along the path is monotone: the closest point is searched from the last progress
//! point forward within `searchWindow_m` of arc length, so a path that loops back on itself is
//! followed in order. The lookahead distance is clamp(lookaheadGain_s * v, lookahead_m,
//! maxLookahead_m); the commanded curvature is 2 sin(alpha) / L towards the lookahead point.
//! Commands honour maxSpeed, maxAccel / maxDecel (relative to the measured speed), maxYawRate and
//! maxLateralAccel (|v * omega|) exactly.
#include <cstddef>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"

namespace latnav::navstack {

struct PathTrackerParams {
  double lookahead_m = 1.0;           //!< minimum lookahead distance [m], > 0
  double lookaheadGain_s = 1.0;       //!< lookahead = clamp(gain * v, lookahead_m, maxLookahead_m) [s], >= 0
  double maxLookahead_m = 2.5;        //!< [m], >= lookahead_m
  double maxSpeed_mps = 1.0;          //!< > 0
  double minSpeed_mps = 0.1;          //!< creep speed near the goal so the robot never stalls short of it, in [0, maxSpeed]
  double maxAccel_mps2 = 0.5;         //!< > 0
  double maxDecel_mps2 = 1.0;         //!< > 0
  double maxYawRate_radps = 1.0;      //!< > 0
  double maxLateralAccel_mps2 = 0.5;  //!< > 0: curvature speed limit
  double goalTolerance_m = 0.3;       //!< done within this distance of the last path point, > 0
  double stopSpeed_mps = 0.15;        //!< done only at or below this speed (or past the goal), > 0
  double searchWindow_m = 3.0;        //!< arc length searched ahead of the progress point [m], > 0
  double rotateInPlace_rad = 1.6;     //!< turn on the spot when the lookahead point lies further off the heading; 0: never
  double curvatureWindow_m = 0.5;     //!< half-width of the arc used to estimate the path's curvature [m], > 0

  //! Every bound is named with its value when violated.
  core::Status validate() const;
};

class PathTracker {
 public:
  struct Command {
    double v_mps = 0.0;
    double omega_radps = 0.0;
    bool done = false;  //!< within goal tolerance and stopped (or no path): v and omega are 0
  };

  PathTracker() = default;
  explicit PathTracker(const PathTrackerParams& params) : params_(params) {}

  //! Errors: invalid parameters, an empty path, a non-finite coordinate (index named).
  //! Consecutive duplicate points are dropped. Resets progress.
  core::Status setPath(const std::vector<core::Pose2>& path);
  const PathTrackerParams& params() const { return params_; }

  //! One control step; dt [s] > 0 (a non-positive or non-finite dt gives a stop command).
  Command update(const core::Pose2& robot, double currentSpeed_mps, double dt_s);

  //! Arc length of the path [m], of the progress point [m], and what remains to the goal.
  double pathLength() const { return s_.empty() ? 0.0 : s_.back(); }
  double progress() const { return progressS_; }
  double remaining() const { return pathLength() - progressS_; }
  //! Distance from the last robot pose given to update() to the path (cross-track error) [m].
  double crossTrackError() const { return crossTrack_; }
  bool hasPath() const { return !pts_.empty(); }

 private:
  core::Point2 pointAt(double s, std::size_t hint) const;
  double profileAt(double s, std::size_t seg) const;

  PathTrackerParams params_{};
  std::vector<core::Point2> pts_;
  std::vector<double> s_;        //!< cumulative arc length per point
  std::vector<double> vProfile_; //!< speed limit per point (curvature, stop at goal)
  std::size_t progressSeg_ = 0;  //!< segment [i, i+1] holding the progress point
  double progressS_ = 0.0;
  double crossTrack_ = 0.0;
  bool done_ = false;
};

}  // namespace latnav::navstack
