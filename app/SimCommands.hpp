#pragma once
// latnav sim (worlds, the demonstrator's drives), latnav compare (two profiles on one task) and latnav
// experiment (the paper's experiments).
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct SimCommands;
//! Registers `sim world`, `sim drive`, `compare` and `experiment run` on the app.
std::shared_ptr<SimCommands> addSimCommands(CLI::App& app);
//! Runs whichever of them was given; -1 when none was.
int runSimCommands(const SimCommands& commands, bool jsonOut);

}  // namespace latnav::app
