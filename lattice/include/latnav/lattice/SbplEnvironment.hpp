#pragma once
//! Reader for SBPL's x-y-theta lattice environment `.cfg` files (`discretization(cells):`,
//! `obsthresh:`, `cost_inscribed_thresh:`, `cost_possibly_circumscribed_thresh:`,
//! `cellsize(meters):`, `nominalvel(mpersecs):`, `timetoturn45degsinplace(secs):`,
//! `start(meters,rads):`, `end(meters,rads):`, `environment:` then H rows of W integers, row = y).
//! Errors name the file, the line, the key, what was expected and what was found.
//!
//!   auto env = readSbplEnvironment("env1.cfg").value();
//!   auto lattice = LatticeEnvironment::create(env.costs, prims, {}, CostMode::sbplMode(env.params));
#include <memory>
#include <string>
#include <string_view>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/lattice/LatticeEnvironment.hpp"

namespace latnav::lattice {

struct SbplEnvironmentFile {
  std::shared_ptr<core::CostGrid> costs;  //!< cell values 0..255 as float, origin (0, 0)
  SbplCostParams params;
  int numThetaDirs = 16;                  //!< NumThetaDirs: (16 when absent)
  core::Pose2 start;                      //!< [m, rad]
  core::Pose2 goal;                       //!< [m, rad]
  std::string source;
};

core::Expected<SbplEnvironmentFile> parseSbplEnvironment(std::string_view text, const std::string& sourceName);
core::Expected<SbplEnvironmentFile> readSbplEnvironment(const std::string& path);

}  // namespace latnav::lattice
