#pragma once
// latnav demos extract and latnav bag scans: ROS 1 bags (latnav::rosbag) on the command line. In a
// build without the bag reader (LATNAV_WITH_ROSBAG off) the commands exist and say so.
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct BagCommands;
//! Registers `demos extract` and `bag scans` (and `bag topics`) on the app; the returned object
//! owns their options.
std::shared_ptr<BagCommands> addBagCommands(CLI::App& app);
//! Runs whichever of them was given; -1 when none was.
int runBagCommands(const BagCommands& commands, bool jsonOut);

}  // namespace latnav::app
