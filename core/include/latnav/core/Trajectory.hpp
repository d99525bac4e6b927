#pragma once
//! Trajectories as CSV with a header: `t,x,y,theta` (t and theta optional), metres and radians.
//! Extra columns are ignored; missing x or y columns, non-numbers and NaN are errors naming file,
//! line and column.
//!
//!   Expected<Trajectory> gt = readTrajectoryCsv("gt.csv");
//!   for (const auto& p : gt->poses) ...
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"

namespace latnav::core {

struct Trajectory {
  std::vector<Pose2> poses;
  std::vector<double> times;  //!< empty when the file has no t column
  bool hasTheta = false;
};

Expected<Trajectory> readTrajectoryCsv(const std::string& path);
Expected<Trajectory> parseTrajectoryCsv(const std::string& text, const std::string& sourceName);

}  // namespace latnav::core
