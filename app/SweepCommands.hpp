#pragma once
// latnav experiment sweep | cell | collect: experiment sweeps over seeds, behaviours and parameter
// axes, run as processes on this machine or as a Slurm job array (experiments/Sweep.hpp).
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct SweepCommands;
//! Registers `sweep`, `cell` and `collect` under `experiment`.
std::shared_ptr<SweepCommands> addSweepCommands(CLI::App& experiment);
//! Runs whichever of them was given; -1 when none was.
int runSweepCommands(const SweepCommands& commands, bool jsonOut);

}  // namespace latnav::app
