#pragma once
//! Experiment sweeps: the paper suite (or a custom experiment) over seeds, behaviours and
//! parameter axes, cut into cells that run independently (as processes on this machine or as the
//! tasks of a Slurm job array), each writing its own result file atomically, merged by `collect`
//! into one report with statistics over seeds. `latnav experiment sweep|cell|collect`.
//!
//!   auto spec = loadSweepSpec("study.yaml", "/path/to/latnav").value();
//!   writeSweepPlan(spec, "out/study").value();          // out/study/sweep.json: every cell
//!   runSweepCell("out/study", 3).value();               // one cell (what an array task runs)
//!   auto merged = collectSweep("out/study").value();    // out/study/report.md, results.json, PNG
//!
//! A sweep folder holds:
//!  - sweep.json: the spec as read and the cells, each with the complete options it runs with
//!    (its key: two cells with the same key give the same numbers);
//!  - cells/NAME/result.json: a finished cell (format latnav_sweep_cell), written last, atomically
//!    (write, fsync, rename), so a cell killed at any point leaves none; failed.json when the cell
//!    ended with an error; report/: that run's own report, figures and behaviours;
//!  - logs/cell-N.log: each cell's output; slurm/: the batch script and the job ids submitted;
//!  - report.md, results.json, variantN/ (the pooled report of each parameter combination) and
//!    gap_intervals.png, written by collectSweep from whatever cells have finished.
//!
//! Spec (YAML; paths relative to the spec's folder):
//!
//!   suite: paper                 # paper | custom
//!   quick: false                 # the reduced suite
//!   seeds: [1, 2, 3]             # or "1-10"
//!   behaviours: [edge_of_road, covert, zod, online]   # cells per seed (paper; default all four)
//!   axes:                        # optional; the sweep runs their product (each entry one value)
//!     l2: [0.1, 1.0]             # the learner's ridge penalty
//!     survey_m: [0, 8]           # survey lane spacing (paper; 0: none)
//!     iterations: [150]          # L-BFGS iterations per behaviour
//!     train_time_s: [300]        # training time limit per behaviour
//!     profiles: [[], [profiles/grid.yaml]]   # extra planner profiles run beside IOC and baseline
//!     features: [{}, {covert: study/covert_r30.yaml}]  # paper: feature sets by behaviour; custom: paths
//!     root: [., study/root2]     # folders with profiles/, features/, sim/
//!   custom:                      # suite: custom (as `experiment run custom`)
//!     world: worlds/site1        # a folder written by `latnav sim world`
//!     features: features/covert.yaml
//!     behaviour: covert
//!     demos: ["T1:T2", "T3:T4"]
//!     demo_csv: []
//!     sites: ["A:B"]
//!     trials: 4
//!     name: custom
//!   slurm: {partition: batch, time: "02:00:00", mem: 4G, cpus_per_task: 1, max_parallel: 0,
//!           account: "", latnav: "", extra: ["--qos=normal"]}
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/experiments/PaperSuite.hpp"

namespace latnav::experiments {

//! One combination of the parameter axes (unset: the suite's default).
struct SweepVariant {
  std::optional<double> l2, survey_m, trainTime_s;
  std::optional<int> iterations;
  std::vector<std::string> extraProfiles;         //!< absolute paths
  std::map<std::string, std::string> featureSets;  //!< paper: behaviour -> file; custom: "custom" -> file
  std::string root;                               //!< absolute; the sweep's default root when not an axis
  std::string label;                              //!< "l2=1, survey_m=8", or "defaults"
};

//! How `--backend slurm` asks for each array task.
struct SlurmSettings {
  std::string partition, time = "02:00:00", mem = "4G", account;
  std::string latnav;  //!< the latnav binary the tasks run ("" : this binary)
  int cpusPerTask = 1;
  int maxParallel = 0;  //!< array throttle (%N); 0: none
  std::vector<std::string> extra;  //!< further #SBATCH lines' options, e.g. "--qos=normal"
};

struct SweepSpec {
  std::string file;  //!< where it was read from (messages)
  bool custom = false;
  bool quick = false;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> behaviours;  //!< paper: edge_of_road, covert, zod, online; custom: {"custom"}
  std::vector<SweepVariant> variants;   //!< the product of the axes, first axis slowest
  CustomExperimentOptions customOptions;  //!< custom: paths absolute; seed, out, root, progress unset
  SlurmSettings slurm;
};

//! Reads and checks a spec. Errors name the file, line and key, what was expected and what was
//! found: unknown keys, a suite other than paper/custom, no seeds or a repeated seed, an empty
//! axis, an unknown behaviour, a feature set or root that does not exist, custom keys with
//! suite: paper and the reverse. `defaultRoot`: latnav's folder (profiles/, features/, sim/)
//! when the spec has no root axis.
core::Expected<SweepSpec> loadSweepSpec(const std::string& file, const std::string& defaultRoot);
core::Expected<SweepSpec> parseSweepSpec(const std::string& yamlText, const std::string& source,
                                         const std::string& baseDir, const std::string& defaultRoot);

//! One independent run: a seed, a behaviour (paper: the experiments it names; custom: the
//! experiment) and a variant. `options` is everything it runs with (JSON text, canonical):
//! equal options give equal numbers.
struct SweepCell {
  std::size_t index = 0, variant = 0;
  std::uint64_t seed = 0;
  std::string behaviour;
  std::string name;     //!< "v0-covert-s2": its folder under cells/
  std::string options;  //!< JSON
};

//! Variant-major, then behaviour, then seed (a cancelled sweep has whole variants done first).
std::vector<SweepCell> sweepCells(const SweepSpec& spec);

//! What sweep.json holds.
struct SweepPlan {
  std::string specFile;
  bool quick = false, custom = false;
  std::vector<std::string> variantLabels;
  std::vector<SweepCell> cells;
  SlurmSettings slurm;
};

//! Writes `dir`/sweep.json (atomically) and the folders; an existing sweep.json is replaced
//! (results whose options differ from the new cells' are then stale: collect ignores them).
core::Expected<SweepPlan> writeSweepPlan(const SweepSpec& spec, const std::string& dir);
core::Expected<SweepPlan> readSweepPlan(const std::string& dir);

enum class CellState { Pending, Finished, Failed, Stale };
const char* toString(CellState s);
//! Per cell: Finished when cells/NAME/result.json parses, is complete and has the cell's
//! options; Stale when it has other options; Failed when failed.json is there (and no result);
//! Pending otherwise (never run, running, or killed: a killed cell leaves no result.json).
std::vector<CellState> sweepCellStates(const std::string& dir, const SweepPlan& plan);

//! Runs cell `index` of the sweep in `dir`: the suite (or custom experiment) with the cell's
//! options, its report under cells/NAME/report/, then cells/NAME/result.json, written last and
//! atomically. On an error writes failed.json with the message and returns the error.
struct CellRun {
  double seconds = 0.0;
  double startedUnix = 0.0, finishedUnix = 0.0;
};
core::Expected<CellRun> runSweepCell(const std::string& dir, std::size_t index,
                                     const std::function<void(const std::string&)>& progress = {});

//! The suite report's numbers (what poolSeedReports reads, and each site's summaries) as JSON,
//! and back: the cell result files. NaN is written null. Exact: doubles round-trip bit for bit.
std::string suiteReportJson(const SuiteReport& report);
core::Expected<SuiteReport> suiteReportFromJson(const std::string& text, const std::string& source);

//! Percentile bootstrap interval of the mean of `values` (NaN left out): `resamples` draws with
//! replacement from a generator seeded with `seed` (deterministic). n = 1: the value itself;
//! n = 0: NaN.
struct MeanInterval {
  double mean = std::nan(""), lo = std::nan(""), hi = std::nan("");
  int n = 0;
};
MeanInterval bootstrapMeanInterval(const std::vector<double>& values, int resamples = 10000,
                                   std::uint64_t seed = 20180101, double level = 0.95);

//! Statistics of one experiment in one variant over seeds: the gap baseline - IOC per seed
//! (ExperimentOutcome::*MeanAll), its spread and interval, the seeds where IOC wins, the paper's
//! gap (mean over the paper's rows of baseline mean - IOC mean; NaN when it has none), and the
//! same per table row (site k).
struct GapStatistics {
  std::string experiment, title;
  std::vector<std::uint64_t> seeds;
  std::vector<double> gaps;  //!< parallel to seeds
  SeedSpread spread;
  MeanInterval interval;
  int seedsIocWins = 0;
  double paperGap = std::nan("");
  struct Row {
    std::size_t index = 0;
    std::string paperSite;
    std::vector<double> gaps;
    MeanInterval interval;
    int seedsIocWins = 0;
    double paperGap = std::nan("");
  };
  std::vector<Row> rows;
};
std::vector<GapStatistics> gapStatistics(const std::vector<std::uint64_t>& seeds,
                                         const std::vector<SuiteReport>& reports);

struct SweepCollection {
  std::size_t finished = 0, failed = 0, pending = 0, stale = 0;
  std::vector<std::string> failures;  //!< "v0-covert-s2: message"
  struct Variant {
    std::string label;
    std::vector<std::uint64_t> seeds;  //!< the seeds with at least one finished cell
    std::optional<MultiSeedReport> pooled;
    std::vector<GapStatistics> statistics;
  };
  std::vector<Variant> variants;
  double cellSeconds = 0.0;  //!< the finished cells' run times, summed
  std::string markdown, resultsJson;
};

//! Merges the finished cells: per variant, each seed's experiments from its cells, pooled
//! (poolSeedReports: the tables `experiment run paper --seeds` writes) into `dir`/variantN/, and
//! the statistics; `dir`/report.md, results.json (format latnav_sweep_report) and
//! gap_intervals.png. Unfinished cells are listed, not an error; no finished cell at all is one.
core::Expected<SweepCollection> collectSweep(const std::string& dir);

}  // namespace latnav::experiments
