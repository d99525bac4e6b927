#pragma once
//! Nav2 Smac lattice primitive JSON files (nav2_smac_planner's lattice generator output):
//! reading with error messages that name the JSON path, and writing in the same schema.
//! Also the format dispatch by file extension, readPrimitiveFile() / writePrimitiveFile().
//!
//!   Expected<MotionPrimitiveSetPtr> set = readPrimitiveFile("5cm_1m_turning_radius_diff.json");
//!   if (!set) { std::cerr << set.error().message << "\n"; return 2; }  // "...: primitives[7]: ..."
//!   Status s = writeNav2LatticeFile(**set, "copy.json");
//!
//! Nav2 poses are relative to the start position with world-aligned axes and absolute yaw, and
//! omit the origin pose: reading prepends (0, 0, heading_angles[start_angle_index]) so that
//! MotionPrimitive::poses starts at the origin; writing drops it again. Field mapping:
//! trajectory_radius -> turningRadius_m; arc_length, straight_length, left_turn -> nav2* fields;
//! motion_model -> set.motionModel; turning_radius -> set.minTurningRadius_m.
#include <string>
#include <string_view>

#include "latnav/core/Expected.hpp"
#include "latnav/primitives/MotionPrimitiveSet.hpp"
#include "latnav/primitives/MprimFormat.hpp"

namespace latnav::primitives {

//! Parses Nav2 lattice JSON. Errors start with `sourceName` and the JSON path
//! (e.g. "primitives[7].poses[3]"), then the expected and the actual value. Checks beyond
//! MotionPrimitiveSet::validate(): the last pose lies on the grid (1e-3 m), trajectory_length
//! agrees with the poses' length including the segment from the origin (1e-3 m),
//! num_of_headings and number_of_trajectories agree with the arrays.
core::Expected<MotionPrimitiveSet> parseNav2Lattice(std::string_view text, const std::string& sourceName);
core::Expected<MotionPrimitiveSetPtr> readNav2LatticeFile(const std::string& path);

//! Nav2 JSON (version 1.0, today's UTC date, "generator": "latnav <version>"). heading_angles is
//! the set's table. stopping_threshold and trajectory_distinctness_ratio are generator inputs a
//! MotionPrimitiveSet does not carry: Nav2's defaults (5, 0.9) are written. A primitive without
//! Nav2 fields (arc_length = straight_length = 0 but a positive length, e.g. from SBPL) gets
//! them derived: straight_length = length when it does not turn, else arc_length = length, and
//! left_turn from the sign of its heading change.
std::string formatNav2Lattice(const MotionPrimitiveSet& set);
//! Validates the set first (a file that would not load is not written), then writes atomically.
core::Status writeNav2LatticeFile(const MotionPrimitiveSet& set, const std::string& path);

//! Picks the format by extension (.mprim / .json, any letter case); error for anything else.
core::Expected<MotionPrimitiveSetPtr> readPrimitiveFile(const std::string& path);
core::Status writePrimitiveFile(const MotionPrimitiveSet& set, const std::string& path);

}  // namespace latnav::primitives
