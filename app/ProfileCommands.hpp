#pragma once
// latnav profile check: a navigation profile validated, every problem named by file, line and key.
#include <CLI/CLI.hpp>

#include <memory>

namespace latnav::app {

struct ProfileCommands;
//! Registers `profile check` on the app; the returned object owns its options.
std::shared_ptr<ProfileCommands> addProfileCommands(CLI::App& app);
//! Runs it when it was given; -1 otherwise.
int runProfileCommands(const ProfileCommands& commands, bool jsonOut);

}  // namespace latnav::app
