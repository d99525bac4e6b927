#pragma once
//! `latnav bench`: scenario runs of the lattice planner, and of the baselines on the same
//! problems (issue 10), that write one JSON line per run (scenario, planner, epsilon, status,
//! cost, length, expansions, expansions per second, seconds, first solution seconds, peak
//! resident memory). Each run executes in a forked child so its peak memory is its own.
//! Scenarios needing ../shared/data are skipped, saying so, without it.
//!
//! Planners per scenario (BenchOptions::planners, ::profiles): "lattice" (the scenario's own
//! lattice search, as its name says), "grid" / "dijkstra" (baselines::GridPlanner), "rrtstar",
//! "bitstar", "prmstar" (baselines::OmplPlanner), and profiles, whose planner section (the lattice
//! planner or a baseline, with its settings) runs on the scenario's map, footprint, start and goal.
//!
//! With BenchOptions::omplLog the runs are also written in OMPL's benchmark log format
//! (ompl_benchmark_statistics.py, Planner Arena): one experiment per scenario, one block per
//! planner, the same values as the JSON lines.
//!
//!   BenchOptions o; o.dataDir = "/path/to/shared/data"; o.suite = "sbpl";
//!   o.planners = {"lattice", "grid", "rrtstar"}; o.omplLog = "bench.log";
//!   Status s = runBench(o, std::cout);
//!
//! addBenchCommands / runBenchCommands put it on the command line as `latnav bench`.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <ostream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"

namespace latnav::app {

struct BenchOptions {
  std::string dataDir;        //!< ../shared/data; empty: only the embedded scenarios
  std::string suite = "all";  //!< "sbpl", "willow", "demo" or "all"
  int repeat = 1;
  std::string filter;         //!< run only scenarios whose name contains this
  //! lattice, grid, dijkstra, rrtstar, bitstar, prmstar; empty (and no profiles): {"lattice"}.
  std::vector<std::string> planners;
  std::vector<std::string> profiles;  //!< profile YAMLs whose planners run on every scenario
  //! The baselines' time budget per run [s] (0: the grid search unbounded, OMPL 1 s). The lattice
  //! planner keeps its scenario's settings; profiles keep their own.
  double timeLimit_s = 0.0;
  std::uint64_t maxIterations = 0;  //!< OMPL planners: at most this many iterations (0: none)
  double turningRadius_m = 0.0;     //!< OMPL planners: the turning radius [m] (0: the scenario's)
  std::string omplSpace = "reeds_shepp";  //!< OMPL planners: dubins or reeds_shepp
  std::uint32_t seed = 1;           //!< OMPL's random seed (run r of a planner uses seed + r)
  //! Also write OMPL benchmark logs here: this file for one scenario; for several, one file per
  //! scenario beside it (FILE's stem, '.', the scenario's name with '/' and '+' as '_', '.log').
  std::string omplLog;
  //! One line before each run ("sbpl/env1+pr2/astar, lattice, run 1 of 1 (scenario 2 of 14)");
  //! may be empty. The CLI prints it on stderr, so stdout stays JSON lines.
  std::function<void(const std::string&)> progress;
  //! After each run (and each skipped one): runs done of all the runs selected (scenarios x
  //! planners x repeats); may be empty. The CLI draws it as a progress bar on a terminal.
  std::function<void(std::size_t done, std::size_t total)> progressCount;
};

//! Names of the scenarios in a suite (for --help and tests).
std::vector<std::string> benchScenarioNames(const std::string& suite);
//! Writes each line to `out` as its run ends, and to `copy` when given. Errors: a bad suite,
//! repeat, planner name, profile or OMPL space (named), an OMPL log that cannot be written.
core::Status runBench(const BenchOptions& options, std::ostream& out, std::ostream* copy = nullptr);

struct BenchCommands;
//! Registers `bench` on the app; the returned object owns its options.
std::shared_ptr<BenchCommands> addBenchCommands(CLI::App& app);
//! Runs it when it was given (data folder from --data, $LATNAV_DATA or ../shared/data; progress on
//! standard error unless the log level is error); -1 otherwise.
int runBenchCommands(const BenchCommands& commands, bool jsonOut);

}  // namespace latnav::app
