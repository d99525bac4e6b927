#pragma once
// latnav plan: the lattice planner and the baselines on the command line.
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct PlanCommands;
//! Registers the commands on the app; the returned object owns their options.
std::shared_ptr<PlanCommands> addPlanCommands(CLI::App& app);
//! Runs whichever of them was given; -1 when none was.
int runPlanCommands(const PlanCommands& commands, bool jsonOut);

}  // namespace latnav::app
