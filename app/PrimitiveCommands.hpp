#pragma once
// latnav primitives (generate, check, convert), vehicle show and feasibility on the command line.
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct PrimitiveCommands;
//! Registers the commands on the app; the returned object owns their options.
std::shared_ptr<PrimitiveCommands> addPrimitiveCommands(CLI::App& app);
//! Runs whichever of them was given; -1 when none was.
int runPrimitiveCommands(const PrimitiveCommands& commands, bool jsonOut);

}  // namespace latnav::app
