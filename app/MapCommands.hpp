#pragma once
// latnav map build and features build on the command line.
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct MapCommands;
//! Registers the commands on the app; the returned object owns their options.
std::shared_ptr<MapCommands> addMapCommands(CLI::App& app);
//! Runs whichever of them was given; -1 when none was.
int runMapCommands(const MapCommands& commands, bool jsonOut);

}  // namespace latnav::app
