#pragma once
//! PrimitiveGenerator: builds a motion primitive set for a vehicle from Dubins and Reeds-Shepp
//! curves (OMPL, kept inside the .cpp), with every end pose exactly on the lattice.
//!
//!   GeneratorParams params;  params.model = DriveModel::CarForward;  params.turningRadius_m = 1.5;
//!   core::Expected<MotionPrimitiveSet> set = generatePrimitives(params);
//!   if (!set) std::cerr << set.error().message << "\n";
//!
//! What each start heading gets (ids 0.. in this order, per start heading):
//!   - a short straight: the smallest lattice step along the heading ((1,0), (2,1), (1,1) ... for
//!     16 grid-aligned headings), and a longer straight: the multiple of that step (>= 2) whose
//!     length is closest to the +-1 turns' length, if it fits within maxLength;
//!   - turns to the adjacent headings (+1 bin left, -1 bin right) and, if one fits within maxLength,
//!     to +-2 bins. A turn is a simple forward Dubins curve (turns one way only, total heading change
//!     equal to the bin difference, no loops) from (0, 0, angle(start)) to exactly
//!     (dx * res, dy * res, angle(end)). End cells are searched within maxLength. Preferred: the
//!     shortest "single arc plus straight" (Nav2 style: the arc's radius r >= turningRadius_m is set by
//!     the cell, so the curve is the Dubins word with one arc of zero length, in a Dubins space of
//!     radius r). If no cell admits one, the shortest simple OMPL Dubins path at turningRadius_m
//!     (two arcs and a straight) is taken. No ±1 turn for a heading is an error naming the heading,
//!     the radius and maxLength;
//!   - Differential: turn in place to +-1 bins (zero length; poses at the origin, heading steps
//!     <= kTurnInPlaceStep_rad), cost turnInPlaceCostMultiplier;
//!   - Differential and DifferentialNoTurnInPlace: a short backward straight (a differential drive
//!     can back up, as in SBPL's unicycle sets), cost reverseCostMultiplier;
//!   - ReedsShepp: reverse counterparts of the short straight and of every turn (kind Reverse): the
//!     forward primitive of the opposite heading driven backwards, sampled along a backward
//!     Reeds-Shepp path of the same radius; cost reverseCostMultiplier (times turnCostMultiplier for
//!     reverse turns);
//!   - CarForward: forward only.
//! Poses are sampled along the OMPL curve every <= poseSpacing_m; the first pose is exactly
//! (0, 0, angle(start)), the last exactly (dx * res, dy * res, angle(end)); yaws lie in [0, 2 pi).
//!
//! Uniform headings (gridAlignedHeadings = false, e.g. 22.5 deg steps): turns still end exactly on an end
//! bin angle, but a straight along 22.5 deg cannot end on a cell. Rule: a straight goes to the
//! smallest cell whose direction is within uniformEndTolerance_rad of the heading; all its poses,
//! the first and the last included, carry the direction actually travelled (atan2(dy, dx)), and its
//! end heading bin is the nearest bin (the start bin). So the set validates with
//! MotionPrimitiveSet::validate(uniformEndTolerance_rad), and a planner chaining primitives sees a
//! yaw jump of at most uniformEndTolerance_rad where a straight meets the next primitive.
#include <string>
#include <string_view>

#include "latnav/core/Expected.hpp"
#include "latnav/primitives/Feasibility.hpp"
#include "latnav/primitives/MotionPrimitiveSet.hpp"

namespace latnav::primitives {

//! Largest heading step between the poses of a turn-in-place primitive [rad].
inline constexpr double kTurnInPlaceStep_rad = 0.1;

enum class DriveModel { Differential, DifferentialNoTurnInPlace, CarForward, ReedsShepp };

//! "diff", "diff_no_turn_in_place", "car", "reeds_shepp".
const char* toString(DriveModel model);
//! Inverse of toString; the error lists the valid names.
core::Expected<DriveModel> parseDriveModel(std::string_view name);

struct GeneratorParams {
  double resolution_m = 0.05;       //!< lattice cell size [m/cell]
  int headingCount = 16;            //!< number of heading bins
  bool gridAlignedHeadings = true;  //!< HeadingSet::gridAligned(n) (n a multiple of 8); false: uniform(n), n even >= 4
  //! Uniform headings only: how far a straight's travelled direction may sit from its bin angle
  //! [rad], in (0, pi / headingCount] (see the header comment).
  double uniformEndTolerance_rad = 0.12;
  double turningRadius_m = 1.0;     //!< minimum turning radius of the curves [m], > 0
  //! Longest primitive [m]; 0: automatic, max(3 * turningRadius_m, 10 * resolution_m).
  double maxLength_m = 0.0;
  DriveModel model = DriveModel::Differential;
  double poseSpacing_m = 0.0;       //!< spacing of poses along each curve [m]; 0: resolution_m / 2
  //! SBPL additionalactioncostmult style multipliers (integers are fine), > 0.
  double turnInPlaceCostMultiplier = 1.0;
  double reverseCostMultiplier = 2.0;
  double turnCostMultiplier = 1.0;
};

//! Checks every field; the error names the field, the expected and the actual value, e.g.
//! "turningRadius_m: expected > 0, got -1".
core::Status validate(const GeneratorParams& params);

//! maxLength_m with the automatic value resolved [m].
double effectiveMaxLength(const GeneratorParams& params);
//! poseSpacing_m with the automatic value resolved [m].
double effectivePoseSpacing(const GeneratorParams& params);

//! The limits a set generated with `params` is meant to satisfy: its turning radius, reverse
//! unless CarForward, turn in place only for Differential, no sideways motion.
VehicleLimits vehicleLimitsFor(const GeneratorParams& params);

//! The primitive set (see the header comment). The set passes MotionPrimitiveSet::validate()
//! (with uniformEndTolerance_rad for uniform headings) and carries minTurningRadius_m,
//! motionModel ("diff" or "ackermann") and source ("generated <model>").
core::Expected<MotionPrimitiveSet> generatePrimitives(const GeneratorParams& params);

}  // namespace latnav::primitives
