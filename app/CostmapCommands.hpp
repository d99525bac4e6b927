#pragma once
// latnav costmap export: a profile's master cost (or some of its layers, or the learned cost
// alone) as a ROS map_server YAML + PGM in Nav2 costmap_2d's 0-255 codes (docs/nav2.md).
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct CostmapCommands;
//! Registers `costmap export` on the app; the returned object owns its options.
std::shared_ptr<CostmapCommands> addCostmapCommands(CLI::App& app);
//! Runs it when it was given; -1 otherwise.
int runCostmapCommands(const CostmapCommands& commands, bool jsonOut);

}  // namespace latnav::app
