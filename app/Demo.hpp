#pragma once
//! The main job on an embedded default that needs no outside files: a seeded procedural site
//! (buildings, trees, rough ground with a traversal cost), a primitive set generated for a
//! differential-drive robot, plans across it with A*, weighted A* and ARA*, and the pictures,
//! plan CSVs and a results table (Markdown and JSON) in the output folder.
//!
//!   DemoOptions o; o.outputDir = "out/demo";
//!   auto report = runDemo(o);   // report->table is the Markdown table
//!
//! addDemoCommands / runDemoCommands put it on the command line as `latnav demo`.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <memory>
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"

namespace latnav::app {

struct DemoOptions {
  std::string outputDir = "out/demo";
  std::uint32_t seed = 7;
  double width_m = 60.0, height_m = 40.0, resolution_m = 0.1;
};

struct DemoReport {
  std::string table;      //!< Markdown
  std::string json;       //!< one object per planner run, as a JSON array
  bool allSolved = false;
};

//! The seeded site: costs >= 0, +inf for buildings and trees.
core::CostGrid makeDemoSite(const DemoOptions& options);
core::Expected<DemoReport> runDemo(const DemoOptions& options);

struct DemoCommands;
//! Registers `demo` on the app; the returned object owns its options.
std::shared_ptr<DemoCommands> addDemoCommands(CLI::App& app);
//! Runs it when it was given (the table, or with --json the runs, on standard output; exit code 1
//! when a plan was not solved); -1 otherwise.
int runDemoCommands(const DemoCommands& commands, bool jsonOut);

}  // namespace latnav::app
