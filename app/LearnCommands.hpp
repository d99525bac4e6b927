#pragma once
// latnav train and latnav behaviour: the MaxEnt IOC learner on the command line.
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct LearnCommands;
//! Registers `train` and `behaviour map` on the app; the returned object owns their options.
std::shared_ptr<LearnCommands> addLearnCommands(CLI::App& app);
//! Runs whichever of them was given; -1 when none was.
int runLearnCommands(const LearnCommands& commands, bool jsonOut);

}  // namespace latnav::app
