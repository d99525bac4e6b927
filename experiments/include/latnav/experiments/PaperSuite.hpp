#pragma once
//! The paper's experiments (Wigness et al. §5) in the simulator, with its protocol, and a report
//! folder with markdown tables in the layout of its Tables 2, 3, 4 and 6 (the paper's numbers
//! beside the reproduced ones), PNG figures and a JSON record. `latnav experiment run paper`.
//!
//!   SuiteOptions o;  o.root = ".";  o.out = "out/experiments";  o.quick = true;
//!   auto report = runPaperSuite(o).value();   // report.markdown, files under o.out
//!   auto pooled = runPaperSuiteSeeds(o, {1, 2, 3}).value();  // o.out/seed1/..., o.out/report.md pooled
//!
//! Experiments (names for SuiteOptions::only):
//!  - edge_of_road_a: 6 demonstrations in environment A's training area (feature set
//!    features/edge_of_road.yaml); test site (A, B) at about twice the training distance, 7 trials;
//!  - edge_of_road_b: the same learned behaviour in environment B, at 9 sites of 60-250 m, 4 trials;
//!  - covert: 4 covert demonstrations in B's training area (features/covert.yaml); 1 site, 4 trials;
//!  - zod: 12 zone-avoidance demonstrations in B's training area (features/standard.yaml, zones of
//!    danger as intel); 3 sites whose plain edge-of-road route crosses a zone, 4 trials;
//!  - online: the paper's §6 scenario (experiments/Online.hpp) in a village world: random weights, three
//!    edge-of-road demonstrations, a test, a fourth, a test, zones appear, two demonstrations
//!    around them, two tests; retraining warm-started after each demonstration.
//! Sites are drawn from the world's lettered waypoints (outside the training area) by a seeded
//! shuffle; the paper's site names label the rows they stand in for. --quick: smaller worlds at
//! 0.2 m, fewer sites and 2 trials per site, 40 training iterations (150 in the full suite).
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/experiments/Experiment.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::experiments {

struct SuiteOptions {
  std::string root = ".";   //!< latnav's source or share folder (profiles/, features/, sim/)
  std::string out;          //!< report folder ("" writes nothing)
  bool quick = false;
  std::uint64_t seed = 1;
  std::vector<std::string> only;  //!< experiment names; empty: all
  std::optional<double> l2;       //!< the learner's ridge penalty (default ExperimentSetup's)
  std::optional<int> trainIterations;  //!< L-BFGS iterations per behaviour (default 40 quick, 150)
  std::optional<double> surveyLaneSpacing_m;  //!< ExperimentSetup::surveyLaneSpacing_m (default the suite's)
  std::optional<double> trainTimeLimit_s;  //!< default 300 s; training is bounded by iterations (40 quick, 150)
  //! Train the lattice learner (learn/LatticeMaxEnt.hpp, issue 23) in every experiment too, warm
  //! started from the grid learner's weights, and run its behaviour as one more profile
  //! (`ioc_lattice`, the IOC profile with it). keep_right always does.
  bool lattice = false;
  //! The lattice learner's cost floor c_min per cell length (LatticeModelOptions::minStepCost;
  //! default the grid learner's 3). A floor that makes the model ill posed is an error naming it.
  std::optional<double> latticeMinStepCost;
  //! Further profiles (e.g. profiles/grid.yaml): per trial a run of each after the paper's three
  //! (ExperimentSetup::extraProfiles), a row per profile in each report table, a colour in the figures.
  std::vector<std::string> extraProfiles;
  //! Feature sets in place of the suite's (root/features/edge_of_road.yaml, covert.yaml,
  //! standard.yaml), by behaviour: "edge_of_road" (experiments A and B), "covert", "zod".
  //! A sweep's feature-set and radius axis (experiments/Sweep.hpp). Unknown behaviours are errors.
  std::map<std::string, std::string> featureSets;
  std::function<void(const std::string&)> progress;  //!< one line per step (may be empty)
  //! After each step of the suite (a training, a test site with its trials, the on-line scenario):
  //! steps done of the steps planned (may be empty). The total is known up front from the
  //! experiments chosen and their site counts, and shrinks when a world offers fewer sites.
  std::function<void(std::size_t done, std::size_t total)> progressCount;
};

//! One row of a paper table: its site and numbers (NaN where the paper gives none).
struct PaperRow {
  std::string site;
  int trials = 4;
  double baselineMean, baselineMedian, baselineBest, iocMean, iocMedian, iocBest;
};

struct ExperimentOutcome {
  std::string name, title;
  sim::DemoBehaviour behaviour = sim::DemoBehaviour::EdgeOfRoad;
  std::string worldName;  //!< "A" or "B"
  std::vector<SiteResult> sites;
  std::vector<PaperRow> paper;  //!< parallel to sites where the paper has a row
  TrainedBehaviour trained;
  double seconds = 0.0;
  //! Headline checks: IOC mean below the baseline's over all sites (edge of road, covert);
  //! IOC never in a zone while the baseline enters one (zod).
  bool iocBetter = false;
  bool iocAvoidsZones = false;
  bool baselineEntersZone = false;
  double iocMeanAll = 0.0, baselineMeanAll = 0.0;
  //! The extra profiles' names and mean MHD over all sites (NaN when none succeeded), in order.
  std::vector<std::string> extraNames;
  std::vector<double> extraMeanAll;
  //! keep_right (issue 23): per driver ("gt", the IOC profile, the baseline, each extra), the
  //! share of executed samples with a road side that are on the right of the direction of
  //! travel (the demonstrator's rule, sim/Demonstrator.hpp DirectionalCost::rightSide).
  struct SideShare {
    std::string driver;
    std::size_t samples = 0, right = 0;
    double fraction() const { return samples ? static_cast<double>(right) / static_cast<double>(samples) : std::nan(""); }
  };
  std::vector<SideShare> rightSide;
};

struct SuiteReport {
  std::vector<ExperimentOutcome> experiments;
  //! The on-line experiment (paper §6; experiments/Online.hpp): its table, and whether its headline held
  //! (MHD after the 4th demonstration below that after the 3rd; zone tests in no zone).
  std::string onlineMarkdown;
  bool onlineRan = false, onlineImproved = false, onlineAvoidsZones = false;
  std::string markdown;
  double seconds = 0.0;
};

core::Expected<SuiteReport> runPaperSuite(const SuiteOptions& options);

//! Mean and spread across seeds of one per-seed number; NaN values (no successful run) are left
//! out and `n` says how many were pooled. `stddev` is the sample standard deviation (n - 1);
//! NaN when n < 2, `mean` NaN when n == 0.
struct SeedSpread {
  double mean = std::nan(""), stddev = std::nan("");
  int n = 0;
};
SeedSpread seedSpread(const std::vector<double>& values);

//! One seed's row of an experiment's pooled table (from that seed's ExperimentOutcome).
struct SeedRow {
  std::uint64_t seed = 0;
  double baselineMean = std::nan(""), iocMean = std::nan("");  //!< ExperimentOutcome::*MeanAll [m]
  double gap = std::nan("");                                   //!< baselineMean - iocMean [m]
  int sitesIocLower = 0;                                       //!< sites where the IOC mean is below the baseline mean
  int sites = 0;
  int iocRunsColliding = 0, baselineRunsColliding = 0;  //!< SiteResult::Summary::runsColliding, summed over sites
  int iocRunsEnteringZones = 0, baselineRunsEnteringZones = 0;
};

//! One table row index (site k of the experiment) pooled across the seeds that have it.
struct PooledSiteRow {
  std::size_t index = 0;                    //!< 0-based row of the experiment's table
  std::string paperSite;                    //!< the paper's site name for the row, "" when none
  std::vector<std::uint64_t> seedsWithRow;  //!< the seeds whose table has the row, in SeedRow order
  std::vector<std::string> sitesHere;       //!< parallel to seedsWithRow: that seed's site, "(D,E)"
  SeedSpread baseline, ioc;                 //!< across seeds of SiteResult::Summary::mean
  int seedsIocLower = 0, seeds = 0;
};

//! A further profile's (SuiteOptions::extraProfiles, or ioc_lattice) mean MHD across seeds.
struct PooledExtra {
  std::string profile;
  SeedSpread mean;        //!< across seeds of ExperimentOutcome::extraMeanAll
  int seedsBelowIoc = 0;  //!< seeds where its mean is at most IOC's (both finite)
  int seeds = 0;          //!< seeds that ran it
};

struct PooledExperiment {
  std::string name, title;
  std::vector<PooledExtra> extras;  //!< in the order the first seed ran them
  std::vector<SeedRow> rows;  //!< one per seed that ran the experiment, in the seeds' order
  SeedSpread baselineMean, iocMean, gap, sitesIocLower, iocRunsColliding, baselineRunsColliding, iocRunsEnteringZones,
      baselineRunsEnteringZones;
  int sitesIocLowerTotal = 0, sitesTotal = 0;  //!< summed over seeds
  std::vector<PooledSiteRow> siteRows;
  //! The IOC mean below the baseline's (both finite) on every seed that ran the experiment.
  bool iocBelowOnEverySeed = false;
  int seedsIocBelow = 0;
};

struct OnlineSeedRow {
  std::uint64_t seed = 0;
  bool ran = false, improved = false, avoidsZones = false;
};

//! `latnav experiment run paper --seeds 1,2,3`: the suite once per seed, pooled.
struct MultiSeedReport {
  std::vector<std::uint64_t> seeds;
  std::vector<PooledExperiment> experiments;            //!< edge_of_road_a, edge_of_road_b, covert, zod: those that ran
  std::vector<OnlineSeedRow> online;                    //!< one per seed where the on-line experiment was asked for
  int solidContactsIoc = 0, solidContactsBaseline = 0;  //!< runs touching a solid cell, all experiments and seeds
  int zoneEntriesIoc = 0, zoneEntriesBaseline = 0;      //!< runs entering a zone, all experiments and seeds
  std::string markdown;                                 //!< the pooled report (report.md)
  std::string resultsJson;                              //!< results.json (format latnav_experiment_seeds_report)
  double seconds = 0.0;                                 //!< all seeds together
};

//! The pooling alone (no runs, no files): per experiment a row per seed and the pooled rows,
//! per site row the spread across seeds, the on-line experiment per seed, the targets, the
//! markdown and the JSON. `reports[i]` is seed `seeds[i]`'s suite; the reports' heavy parts (maps,
//! trajectories) are not read. Errors: no seeds, a count that differs from the reports', a seed
//! given twice.
core::Expected<MultiSeedReport> poolSeedReports(const std::vector<std::uint64_t>& seeds,
                                                const std::vector<SuiteReport>& reports, bool quick);

//! runPaperSuite once per seed, `base` with seed = N and out = `base.out`/seedN (each seed's full
//! report, figures and JSON in its own folder), then poolSeedReports, writing `base.out`/report.md
//! and results.json (none when base.out is ""). base.seed is ignored. Progress lines are the
//! suite's, each prefixed "seed N: ". Only a light copy of each seed's report is kept between seeds
//! (no maps or trajectories). Errors: no seeds, a duplicate seed, a seed's suite failing (named).
//!
//!   auto pooled = runPaperSuiteSeeds(options, {1, 2, 3}).value();  // pooled.markdown, files under options.out
core::Expected<MultiSeedReport> runPaperSuiteSeeds(const SuiteOptions& base, const std::vector<std::uint64_t>& seeds);

//! "1,2,3" as seeds, for `option` (its name in messages, e.g. "--seeds"). Errors name the option,
//! the entry and what was expected: an empty entry, a non-number, out of range, a seed given twice.
core::Expected<std::vector<std::uint64_t>> parseSeedList(const std::string& text, const std::string& option);

//! A user's own experiment: a world (a folder written by `latnav sim world`, generated or
//! imported), demonstrations as waypoint pairs the demonstrator drives and/or trajectory CSVs of
//! the user's own (in the world's frame), a feature set, sites (waypoint pairs) and the trial
//! count; the same protocol and report as the paper suite.
struct CustomExperimentOptions {
  std::string root = ".";
  std::string out;
  std::string world;       //!< world folder
  std::string featureSet;  //!< feature set YAML
  std::string name = "custom";
  sim::DemoBehaviour behaviour = sim::DemoBehaviour::EdgeOfRoad;  //!< the demonstrator's (ground truth, pairs)
  std::vector<std::pair<std::string, std::string>> demoPairs;
  std::vector<std::string> demoFiles;
  std::vector<std::pair<std::string, std::string>> sites;
  int trials = 4;
  std::uint64_t seed = 1;
  int trainIterations = 150;
  std::vector<std::string> extraProfiles;  //!< as SuiteOptions::extraProfiles
  std::function<void(const std::string&)> progress;
  //! After the training and after each site: steps done of 1 + sites (may be empty).
  std::function<void(std::size_t done, std::size_t total)> progressCount;
};
core::Expected<SuiteReport> runCustomExperiment(const CustomExperimentOptions& options);

//! Sites for a world: pairs of lettered waypoints outside the training area, straight-line
//! distance in [minDistance_m, maxDistance_m], in a seeded order.
std::vector<std::pair<std::string, std::string>> candidateSites(const sim::World& world, double minDistance_m,
                                                                double maxDistance_m, std::uint64_t seed);

}  // namespace latnav::experiments
