#pragma once
//! Feasibility: kinematic checks of motion primitive sets and paths against a vehicle's limits
//! (minimum turning radius, reverse, turn in place, sideways motion, heading continuity). Every
//! violation is reported with where it happens, not just the first.
//!
//!   VehicleLimits car{.minTurningRadius_m = 2.0, .reverseAllowed = false, .turnInPlaceAllowed = false};
//!   FeasibilityReport report = checkPrimitiveSet(*set, car);
//!   if (!report.feasible()) std::cerr << report.summary() << "\n";
//!
//! Between consecutive poses a and b (segment length ds, yaw change dtheta, travel direction beta,
//! mid yaw m = a.theta + dtheta / 2, which is the chord direction of a circular arc):
//!   - InvalidPose: x, y (or theta, for paths with theta) is NaN or infinite; segments touching
//!     the pose are skipped;
//!   - TurnInPlace: ds <= kSamePoint_m and |dtheta| > 0, when turn in place is not allowed;
//!   - Reverse: beta more than 3 pi / 4 away from m (moving backwards), when reverse is not allowed;
//!   - Sideways: beta between pi / 4 and 3 pi / 4 away from m, when sideways motion is not allowed;
//!   - HeadingDiscontinuity: beta (or beta + pi when reversing) more than headingTolerance_rad
//!     away from m; or, with a turning radius limit, |dtheta| larger than the limit allows on ds by
//!     more than headingTolerance_rad (a yaw jump rather than a tight curve);
//!   - Curvature: |dtheta| / ds > (1 + curvatureTolerance) / minTurningRadius_m.
//! A path without theta gets its headings from the direction of travel (a turn of more than
//! pi / 2 between segments is a cusp: the vehicle reverses there), the heading of a pose being the
//! mean of its two segments' headings; its curvature is the Menger curvature of three consecutive
//! points (4 * area / product of the sides), reported at the middle point; cusps are not curvature.
#include <cstddef>
#include <string>
#include <vector>

#include "latnav/core/Pose2.hpp"
#include "latnav/primitives/MotionPrimitiveSet.hpp"

namespace latnav::primitives {

//! Two poses closer than this are at the same point (turn in place, or a repeated pose) [m].
inline constexpr double kSamePoint_m = 1e-6;

struct VehicleLimits {
  double minTurningRadius_m = 0.0;    //!< [m]; 0: any curvature
  bool reverseAllowed = true;
  bool turnInPlaceAllowed = true;
  bool sidewaysAllowed = false;
  double headingTolerance_rad = 0.2;  //!< heading continuity: pose yaw vs direction of travel [rad]
  double curvatureTolerance = 0.05;   //!< relative slack on 1 / minTurningRadius_m for discretisation
};

struct FeasibilityViolation {
  //! Collision: the footprint overlaps an obstacle (CollisionChecker, paths on a map).
  enum class Type { Curvature, Reverse, TurnInPlace, Sideways, HeadingDiscontinuity, InvalidPose, Collision };
  Type type = Type::InvalidPose;
  int primitiveId = -1;       //!< -1 for paths
  int startHeading = -1;      //!< -1 for paths
  //! For segment checks the pose that ends the offending segment (poseIndex - 1 -> poseIndex); for
  //! Menger curvature the middle point; for InvalidPose the pose itself.
  std::size_t poseIndex = 0;
  core::Pose2 pose;           //!< the pose at poseIndex
  double value = 0;           //!< what was measured: curvature [1/m] or angle [rad]
  double limit = 0;           //!< what it was compared with, same unit
  std::string message;        //!< names where (primitive id and start heading, or path index; x, y) and value vs limit
};

struct FeasibilityReport {
  std::vector<FeasibilityViolation> violations;
  bool feasible() const { return violations.empty(); }
  //! "feasible" or a count per type followed by the first messages, one a line.
  std::string summary() const;
};

//! Checks every primitive's poses. Per primitive and violation type one violation is reported,
//! the worst segment, its message saying on how many segments the type occurred.
FeasibilityReport checkPrimitiveSet(const MotionPrimitiveSet& set, const VehicleLimits& limits);

//! Checks a path; every offending segment (or point) is reported. With hasTheta false the poses'
//! theta is ignored and headings are estimated from the direction of travel.
FeasibilityReport checkPath(const std::vector<core::Pose2>& path, bool hasTheta, const VehicleLimits& limits);

//! "curvature", "reverse", "turn_in_place", "sideways", "heading_discontinuity", "invalid_pose", "collision".
const char* toString(FeasibilityViolation::Type type);

}  // namespace latnav::primitives
