#pragma once
//! MotionPrimitiveSet: immutable motion primitives of an x-y-heading lattice, loaded from SBPL
//! `.mprim` or Nav2 lattice JSON, or generated for a vehicle. Shared as
//! `std::shared_ptr<const MotionPrimitiveSet>`.
//!
//!   auto set = readMprimFile("pr2.mprim").value();          // see MprimFormat.hpp
//!   for (const MotionPrimitive& p : set->primitivesFrom(3)) use(p.dx, p.dy, p.endHeading);
//!   Status ok = set->validate();
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/primitives/HeadingSet.hpp"

namespace latnav::primitives {

enum class PrimitiveKind : unsigned char { Straight, Turn, TurnInPlace, Reverse, Sideways };
const char* toString(PrimitiveKind kind);

struct MotionPrimitive {
  int id = 0;                    //!< SBPL primID / Nav2 trajectory_id (unique per start heading)
  int startHeading = 0;          //!< heading bin at the start
  int endHeading = 0;            //!< heading bin at the end (absolute, wrapped into [0, n))
  int dx = 0;                    //!< end offset [cells]
  int dy = 0;                    //!< end offset [cells]
  double costMultiplier = 1.0;   //!< SBPL additionalactioncostmult
  double turningRadius_m = 0.0;  //!< 0: straight or in place (SBPL non-uniform / Nav2 field)
  //! Poses relative to the start cell centre, world-aligned axes, absolute yaw [m, rad].
  //! The first pose is the start (0, 0, startAngle), the last lands on (dx, dy) * resolution.
  std::vector<core::Pose2> poses;
  double length_m = 0.0;         //!< arc length along the poses [m]
  double turn_rad = 0.0;         //!< total absolute heading change along the poses [rad]
  PrimitiveKind kind = PrimitiveKind::Straight;
  //! Nav2 fields kept for round trips (0 when unknown).
  double nav2ArcLength_m = 0.0;
  double nav2StraightLength_m = 0.0;
  bool nav2LeftTurn = false;
};

//! Arc length and heading change of a pose sequence, kind from its geometry.
void computeDerivedFields(MotionPrimitive& p);

class MotionPrimitiveSet {
 public:
  MotionPrimitiveSet(double resolution_m, HeadingSet headings, std::vector<MotionPrimitive> primitives);

  double resolution() const { return resolution_m_; }
  const HeadingSet& headings() const { return headings_; }
  int headingCount() const { return headings_.count(); }
  //! All primitives, grouped by start heading (ascending), in file order within a heading.
  const std::vector<MotionPrimitive>& all() const { return primitives_; }
  std::span<const MotionPrimitive> primitivesFrom(int heading) const;
  std::size_t size() const { return primitives_.size(); }
  //! Global index of the first primitive of a heading in all().
  std::size_t firstIndex(int heading) const { return offsets_[static_cast<std::size_t>(heading)]; }

  //! Optional metadata carried by the formats.
  std::optional<double> minTurningRadius_m;  //!< SBPL non-uniform header / Nav2 turning_radius
  std::string motionModel;                   //!< Nav2 motion_model ("diff", "ackermann", "omni") or ""
  std::string source;                        //!< file it came from, for messages

  //! Structural checks: every heading has primitives, first pose at the origin with the start
  //! heading, last pose on the end offset (1e-3 m) and within `headingTolerance_rad` of the end
  //! bin angle, lengths agree with the poses, heading continuity between consecutive poses.
  //! The error names the primitive (start heading, id), the expected and the actual value.
  core::Status validate(double headingTolerance_rad = 0.125) const;

 private:
  double resolution_m_;
  HeadingSet headings_;
  std::vector<MotionPrimitive> primitives_;
  std::vector<std::size_t> offsets_;  // size headingCount + 1
};

using MotionPrimitiveSetPtr = std::shared_ptr<const MotionPrimitiveSet>;

}  // namespace latnav::primitives
