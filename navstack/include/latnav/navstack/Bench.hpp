#pragma once
//! `latnav bench`: scenario runs of the lattice planner that write one JSON line per run
//! (scenario, planner, epsilon, status, cost, expansions, expansions per second, seconds, first
//! solution seconds, peak resident memory). Each run executes in a forked child so its peak
//! memory is its own. Scenarios needing ../shared/data are skipped, saying so, without it.
//!
//!   BenchOptions o; o.dataDir = "/path/to/shared/data"; o.suite = "sbpl";
//!   Status s = runBench(o, std::cout);
#include <ostream>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"

namespace latnav::navstack {

struct BenchOptions {
  std::string dataDir;        //!< ../shared/data; empty: only the embedded scenarios
  std::string suite = "all";  //!< "sbpl", "willow", "demo" or "all"
  int repeat = 1;
  std::string filter;         //!< run only scenarios whose name contains this
};

//! Names of the scenarios in a suite (for --help and tests).
std::vector<std::string> benchScenarioNames(const std::string& suite);
//! Writes each line to `out` as its run ends, and to `copy` when given.
core::Status runBench(const BenchOptions& options, std::ostream& out, std::ostream* copy = nullptr);

}  // namespace latnav::navstack
