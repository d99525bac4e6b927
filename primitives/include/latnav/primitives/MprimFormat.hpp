#pragma once
//! SBPL `.mprim` motion primitive files: reading with line-precise error messages, and writing
//! in SBPL's own layout (so SBPL and latnav can exchange primitive sets).
//!
//!   Expected<MotionPrimitiveSetPtr> set = readMprimFile("pr2.mprim");
//!   if (!set) { std::cerr << set.error().message << "\n"; return 2; }  // "pr2.mprim:17: ..."
//!   Status s = writeMprimFile(**set, "copy.mprim");
//!
//! Layout, one item per line (blank lines are skipped):
//!   resolution_m: <m>                      [min_turning_radius_m: <m>]
//!   numberofangles: <n>                    [angle:<i> <rad>   for i = 0..n-1]
//!   totalnumberofprimitives: <count>
//!   then per primitive: primID:, startangle_c:, endpose_c: dx dy thetabin,
//!   additionalactioncostmult:, [turning_radius:], intermediateposes: k, k lines "x y theta".
//! Poses are metres from the start cell centre with absolute yaw; thetabin is absolute and may
//! lie outside [0, n) (SBPL writes -1 for a right turn from heading 0); it is wrapped.
//! For format dispatch by extension see readPrimitiveFile() in Nav2LatticeFormat.hpp.
#include <string>
#include <string_view>

#include "latnav/core/Expected.hpp"
#include "latnav/primitives/MotionPrimitiveSet.hpp"

namespace latnav::primitives {

//! Parses SBPL text. `sourceName` (usually the path) starts every error message, followed by
//! the line number, the primitive, what was expected and what was found. The result has passed
//! MotionPrimitiveSet::validate() with its default heading tolerance.
//! An angle table that equals HeadingSet::uniform(n) or HeadingSet::gridAligned(n) to the 8
//! printed decimals is read as that exact set.
core::Expected<MotionPrimitiveSet> parseMprim(std::string_view text, const std::string& sourceName);
core::Expected<MotionPrimitiveSetPtr> readMprimFile(const std::string& path);

//! SBPL text: poses with 4 decimals, resolution with 6. Sets with minTurningRadius_m or
//! non-uniform headings get SBPL's non-uniform variant (min_turning_radius_m, the angle table
//! with 8 decimals, turning_radius per primitive). SBPL itself reads additionalactioncostmult as
//! an integer; a fractional multiplier is written exactly but only latnav reads it back.
std::string formatMprim(const MotionPrimitiveSet& set);
//! Validates the set first (a file that would not load is not written), then writes atomically.
core::Status writeMprimFile(const MotionPrimitiveSet& set, const std::string& path);

}  // namespace latnav::primitives
