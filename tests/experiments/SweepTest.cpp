// Experiment sweeps (experiments/Sweep.hpp): the spec and its errors, the cells, the cell result format,
// the bootstrap interval and the merge of finished cells, on hand-made outcomes (no runs). The
// backends (local processes, a Slurm cluster) are tested end to end by tests/experiments/slurm_sweep_test.sh.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/experiments/Sweep.hpp"

namespace latnav::experiments {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::string kRoot = LATNAV_SOURCE_DIR;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("latnav_sweep_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

core::Expected<SweepSpec> parse(const std::string& yaml) { return parseSweepSpec(yaml, "spec.yaml", kRoot, kRoot); }

std::string errorOf(const std::string& yaml) {
  auto s = parse(yaml);
  return s ? std::string("<accepted>") : s.error().message;
}

TEST(SweepSpecTest, TheAxesMultiplyFirstAxisSlowest) {
  auto spec = parse(
      "suite: paper\nquick: true\nseeds: \"1-3\"\nbehaviours: [covert, zod]\n"
      "axes:\n  l2: [0.1, 1]\n  iterations: [5, 10]\n");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->seeds, (std::vector<std::uint64_t>{1, 2, 3}));
  ASSERT_EQ(spec->variants.size(), 4u);
  EXPECT_EQ(spec->variants[0].label, "l2=0.1, iterations=5");
  EXPECT_EQ(spec->variants[1].label, "l2=0.1, iterations=10");
  EXPECT_EQ(spec->variants[2].label, "l2=1, iterations=5");
  EXPECT_EQ(*spec->variants[3].l2, 1.0);
  EXPECT_EQ(*spec->variants[3].iterations, 10);
  const auto cells = sweepCells(*spec);
  ASSERT_EQ(cells.size(), 4u * 2u * 3u);
  EXPECT_EQ(cells[0].name, "v0-covert-s1");
  EXPECT_EQ(cells[3].name, "v0-zod-s1");
  EXPECT_EQ(cells.back().name, "v3-zod-s3");
  const json o = json::parse(cells.back().options);
  EXPECT_EQ(o.at("l2").get<double>(), 1.0);
  EXPECT_EQ(o.at("iterations").get<int>(), 10);
  EXPECT_EQ(o.at("only"), json::array({"zod"}));
  EXPECT_EQ(o.at("root").get<std::string>(), fs::weakly_canonical(kRoot).string());
  EXPECT_TRUE(o.at("quick").get<bool>());
}

TEST(SweepSpecTest, DefaultsAreTheWholeSuiteAndEdgeOfRoadRunsBothEnvironments) {
  auto spec = parse("suite: paper\nseeds: [4]\n");
  ASSERT_TRUE(spec) << spec.error().message;
  EXPECT_EQ(spec->behaviours, (std::vector<std::string>{"edge_of_road", "covert", "zod", "online"}));
  ASSERT_EQ(spec->variants.size(), 1u);
  EXPECT_EQ(spec->variants[0].label, "defaults");
  const auto cells = sweepCells(*spec);
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_EQ(json::parse(cells[0].options).at("only"), json::array({"edge_of_road_a", "edge_of_road_b"}));
  EXPECT_TRUE(json::parse(cells[0].options).at("l2").is_null());
}

TEST(SweepSpecTest, EqualSpecsGiveEqualCellsAndAChangedAxisChangesThem) {
  const std::string a = "suite: paper\nseeds: [1]\nbehaviours: [covert]\naxes: {iterations: [5]}\n";
  const std::string b = "suite: paper\nseeds: [1]\nbehaviours: [covert]\naxes: {iterations: [6]}\n";
  EXPECT_EQ(sweepCells(*parse(a))[0].options, sweepCells(*parse(a))[0].options);
  EXPECT_NE(sweepCells(*parse(a))[0].options, sweepCells(*parse(b))[0].options);
}

TEST(SweepSpecTest, FeatureSetAndProfileAxesNameExistingFiles) {
  auto spec = parse(
      "suite: paper\nseeds: [1]\nbehaviours: [covert]\naxes:\n"
      "  features: [{}, {covert: features/standard.yaml}]\n  profiles: [[], [profiles/grid.yaml]]\n");
  ASSERT_TRUE(spec) << spec.error().message;
  ASSERT_EQ(spec->variants.size(), 4u);
  EXPECT_EQ(spec->variants[0].label, "features=suite, profiles=none");
  EXPECT_EQ(spec->variants[3].label, "features=covert:standard, profiles=grid");
  EXPECT_EQ(spec->variants[3].featureSets.at("covert"), fs::weakly_canonical(kRoot + "/features/standard.yaml").string());
  ASSERT_EQ(spec->variants[3].extraProfiles.size(), 1u);
}

TEST(SweepSpecTest, ErrorsNameTheFileTheLineAndTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"suite: paper\nseeds: [1]\ncolour: red\n", "spec.yaml:3: colour: unknown key 'colour'"},
      {"suite: demo\nseeds: [1]\n", "spec.yaml:1: suite: expected paper or custom, got 'demo'"},
      {"seeds: [1]\n", "missing key 'suite'"},
      {"suite: paper\n", "missing key 'seeds'"},
      {"suite: paper\nseeds: []\n", "spec.yaml:2: seeds: expected a list of distinct seeds"},
      {"suite: paper\nseeds: [1, 2, 1]\n", "seed 1 is given twice"},
      {"suite: paper\nseeds: \"5-2\"\n", "expected a list of distinct seeds (non-negative integers), e.g. [1, 2, 3] or \"1-10\" "
                                        "(a range FIRST-LAST, at most 100000 seeds), got '5-2'"},
      {"suite: paper\nseeds: [1]\nbehaviours: [covert, walk]\n",
       "spec.yaml:3: behaviours[1]: expected one of edge_of_road, covert, zod, online, got 'walk'"},
      {"suite: paper\nseeds: [1]\nbehaviours: [zod, zod]\n", "behaviours[1]: 'zod' is given twice"},
      {"suite: paper\nseeds: [1]\naxes:\n  l2: []\n", "spec.yaml:4: axes.l2: expected a non-empty list of values"},
      {"suite: paper\nseeds: [1]\naxes:\n  l2: [0.1, -1]\n", "axes.l2[1]: expected a ridge penalty in [0, 1e6], got '-1'"},
      {"suite: paper\nseeds: [1]\naxes:\n  l2: [.nan]\n", "axes.l2[0]: expected a ridge penalty in [0, 1e6], got '.nan'"},
      {"suite: paper\nseeds: [1]\naxes:\n  survey_m: [0.5]\n", "axes.survey_m[0]: expected 0 (no survey) or a lane spacing"},
      {"suite: paper\nseeds: [1]\naxes:\n  iterations: [0]\n", "axes.iterations[0]: expected an iteration count in [1, 100000]"},
      {"suite: paper\nseeds: [1]\naxes:\n  speed: [1]\n", "axes.speed: unknown key 'speed'"},
      {"suite: paper\nseeds: [1]\naxes:\n  features: [{walk: a.yaml}]\n",
       "axes.features[0].walk: expected a behaviour of the suite (edge_of_road, covert, zod), got 'walk'"},
      {"suite: paper\nseeds: [1]\naxes:\n  features: [{covert: no_such.yaml}]\n",
       "axes.features[0].covert: file 'no_such.yaml'"},
      {"suite: paper\nseeds: [1]\naxes:\n  root: [no_such_folder]\n", "axes.root[0]: folder 'no_such_folder'"},
      {"suite: paper\nseeds: [1]\ncustom: {world: w}\n", "spec.yaml:3: custom: only for suite: custom"},
      {"suite: custom\nseeds: [1]\n", "suite: custom needs a 'custom' mapping"},
      {"suite: custom\nseeds: [1]\nbehaviours: [covert]\ncustom: {}\n", "behaviours: only for suite: paper"},
      {"suite: paper\nseeds: [1]\nslurm: {cpus_per_task: 0}\n", "slurm.cpus_per_task: expected a CPU count in [1, 1024], got '0'"},
      {"suite: paper\nseeds: [1]\nslurm: {extra: [qos=normal]}\n", "expected sbatch options starting with --, got 'qos=normal'"},
      {"suite: paper\nseeds: [1\n", "spec.yaml:"},
  };
  for (const auto& [yaml, expected] : cases)
    EXPECT_NE(errorOf(yaml).find(expected), std::string::npos) << yaml << "\n -> " << errorOf(yaml);
}

SiteResult site(const std::string& from, const std::string& to, double baselineMean, double iocMean) {
  SiteResult s;
  s.from = from, s.to = to, s.distance_m = 61.25;
  s.baseline.mean = baselineMean, s.baseline.median = baselineMean, s.baseline.best = baselineMean / 2, s.baseline.runs = 4;
  s.ioc.mean = iocMean, s.ioc.median = kNaN, s.ioc.best = iocMean, s.ioc.runs = 4, s.ioc.failures = 1;
  s.baseline.runsEnteringZones = 2, s.baseline.zoneSamples = 17, s.ioc.runsColliding = 1;
  s.nearSolidCost = 3.3, s.farFromSolidCost = kNaN;
  return s;
}

ExperimentOutcome outcome(const std::string& name, double baselineMean, double iocMean) {
  ExperimentOutcome x;
  x.name = name;
  x.title = name + " title";
  x.behaviour = name == "zod" ? sim::DemoBehaviour::ZoneAvoidance : sim::DemoBehaviour::Covert;
  x.worldName = "B";
  x.sites = {site("C", "E", baselineMean, iocMean)};
  x.paper = {{"(P,Q)", 4, 4.5, 4.0, 3.0, 0.7, 0.6, 0.5}};
  x.baselineMeanAll = baselineMean;
  x.iocMeanAll = iocMean;
  x.iocBetter = iocMean < baselineMean;
  x.seconds = 12.5;
  return x;
}

TEST(SweepCellResultTest, TheSuiteReportsNumbersRoundTripBitForBit) {
  SuiteReport r;
  r.experiments = {outcome("covert", 0.1 + 0.2, 1.0 / 3.0), outcome("zod", 2.0, kNaN)};
  r.onlineRan = true, r.onlineImproved = false, r.onlineAvoidsZones = true, r.onlineMarkdown = "## On-line\n";
  r.seconds = 99.0;
  auto back = suiteReportFromJson(suiteReportJson(r), "r.json");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->experiments.size(), 2u);
  EXPECT_EQ(back->experiments[0].baselineMeanAll, 0.1 + 0.2);  // exact
  EXPECT_EQ(back->experiments[0].iocMeanAll, 1.0 / 3.0);
  EXPECT_TRUE(std::isnan(back->experiments[1].iocMeanAll));
  EXPECT_EQ(back->experiments[1].behaviour, sim::DemoBehaviour::ZoneAvoidance);
  const auto& s = back->experiments[0].sites.at(0);
  EXPECT_EQ(s.from, "C");
  EXPECT_EQ(s.ioc.failures, 1);
  EXPECT_TRUE(std::isnan(s.ioc.median));
  EXPECT_EQ(s.baseline.zoneSamples, 17u);
  EXPECT_EQ(s.baseline.runsEnteringZones, 2);
  EXPECT_EQ(back->experiments[0].paper.at(0).site, "(P,Q)");
  EXPECT_TRUE(back->onlineRan);
  EXPECT_FALSE(back->onlineImproved);
  // The pooled tables from the round-tripped reports are those from the originals.
  auto direct = poolSeedReports({7}, {r}, false);
  auto viaJson = poolSeedReports({7}, {*back}, false);
  ASSERT_TRUE(direct && viaJson);
  EXPECT_EQ(direct->resultsJson, viaJson->resultsJson);
  EXPECT_EQ(direct->markdown, viaJson->markdown);

  EXPECT_NE(suiteReportFromJson("{\"experiments\": 3}", "bad.json").error().message.find("bad.json: expected a suite report"),
            std::string::npos);
  EXPECT_NE(suiteReportFromJson(std::string(100, '[') + std::string(100, ']'), "deep.json")
                .error()
                .message.find("deep.json:1:65: nested deeper than 64 levels"),
            std::string::npos);
}

// A further profile's (e.g. ioc_lattice) mean MHD pooled across seeds, with the seeds where it is
// at most IOC's, in the markdown and the JSON.
TEST(SweepCellResultTest, FurtherProfilesArePooledAcrossSeeds) {
  std::vector<SuiteReport> reports(3);
  const double extras[] = {0.5, 2.0, 1.0};  // IOC 1.0 on every seed: at most IOC's on seeds 1 and 3
  for (std::size_t i = 0; i < reports.size(); ++i) {
    auto x = outcome("covert", 3.0, 1.0);
    x.extraNames = {"ioc_lattice"};
    x.extraMeanAll = {extras[i]};
    reports[i].experiments = {x};
  }
  auto m = poolSeedReports({1, 2, 3}, reports, false);
  ASSERT_TRUE(m) << m.error().message;
  ASSERT_EQ(m->experiments.size(), 1u);
  ASSERT_EQ(m->experiments[0].extras.size(), 1u);
  const auto& e = m->experiments[0].extras[0];
  EXPECT_EQ(e.profile, "ioc_lattice");
  EXPECT_EQ(e.seeds, 3);
  EXPECT_EQ(e.seedsBelowIoc, 2);
  EXPECT_DOUBLE_EQ(e.mean.mean, 3.5 / 3.0);
  EXPECT_NEAR(e.mean.stddev, std::sqrt(((0.5 - 3.5 / 3) * (0.5 - 3.5 / 3) + (2.0 - 3.5 / 3) * (2.0 - 3.5 / 3) +
                                        (1.0 - 3.5 / 3) * (1.0 - 3.5 / 3)) / 2.0), 1e-12);
  EXPECT_NE(m->markdown.find("| ioc_lattice | 3 |"), std::string::npos) << m->markdown;
  EXPECT_NE(m->markdown.find("| 2 of 3 seeds |"), std::string::npos) << m->markdown;
  const auto j = nlohmann::json::parse(m->resultsJson);
  EXPECT_EQ(j["experiments"][0]["extra_profiles"][0]["profile"], "ioc_lattice");
  EXPECT_EQ(j["experiments"][0]["extra_profiles"][0]["seeds_at_most_ioc"], 2);
}

TEST(SweepStatisticsTest, TheBootstrapIntervalIsThePercentilesOfResampledMeans) {
  // Two values: resampled means 0, 1, 2 with chances 1/4, 1/2, 1/4: the 2.5 % and 97.5 % points are 0 and 2.
  auto two = bootstrapMeanInterval({0.0, 2.0});
  EXPECT_EQ(two.n, 2);
  EXPECT_DOUBLE_EQ(two.mean, 1.0);
  EXPECT_DOUBLE_EQ(two.lo, 0.0);
  EXPECT_DOUBLE_EQ(two.hi, 2.0);
  // Deterministic for a seed; within the values' range; brackets the mean; NaN left out.
  const std::vector<double> v = {1.0, 2.0, 3.0, 10.0, kNaN};
  auto a = bootstrapMeanInterval(v, 5000, 3), b = bootstrapMeanInterval(v, 5000, 3);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_EQ(a.n, 4);
  EXPECT_DOUBLE_EQ(a.mean, 4.0);
  EXPECT_LT(a.lo, a.mean);
  EXPECT_GT(a.hi, a.mean);
  EXPECT_GE(a.lo, 1.0);
  EXPECT_LE(a.hi, 10.0);
  // Equal values: no spread; one value: the value; none: NaN.
  auto same = bootstrapMeanInterval({1.5, 1.5, 1.5});
  EXPECT_DOUBLE_EQ(same.lo, 1.5);
  EXPECT_DOUBLE_EQ(same.hi, 1.5);
  auto one = bootstrapMeanInterval({2.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.lo, 2.5);
  auto none = bootstrapMeanInterval({kNaN});
  EXPECT_EQ(none.n, 0);
  EXPECT_TRUE(std::isnan(none.mean));
}

TEST(SweepStatisticsTest, GapsPerSeedPerRowAndThePapersGap) {
  SuiteReport s1, s2;
  s1.experiments = {outcome("covert", 4.0, 1.0)};
  s2.experiments = {outcome("covert", 2.0, 2.5)};
  const auto stats = gapStatistics({1, 2}, {s1, s2});
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].experiment, "covert");
  EXPECT_EQ(stats[0].gaps, (std::vector<double>{3.0, -0.5}));
  EXPECT_EQ(stats[0].seedsIocWins, 1);
  EXPECT_DOUBLE_EQ(stats[0].spread.mean, 1.25);
  EXPECT_DOUBLE_EQ(stats[0].interval.lo, -0.5);
  EXPECT_DOUBLE_EQ(stats[0].interval.hi, 3.0);
  EXPECT_DOUBLE_EQ(stats[0].paperGap, 4.5 - 0.7);
  ASSERT_EQ(stats[0].rows.size(), 1u);
  EXPECT_EQ(stats[0].rows[0].paperSite, "(P,Q)");
  EXPECT_EQ(stats[0].rows[0].gaps, (std::vector<double>{3.0, -0.5}));
}

//! Writes cell `c`'s result as runSweepCell does, with `options` (the cell's own, or others: stale).
void writeResult(const fs::path& dir, const SweepCell& c, const std::string& options, const SuiteReport& r) {
  const json j{{"format", "latnav_sweep_cell"}, {"format_version", 1}, {"cell", c.name}, {"index", c.index},
               {"options", json::parse(options)}, {"seconds", 10.0}, {"report", json::parse(suiteReportJson(r))}};
  ASSERT_TRUE(core::writeFileAtomic((dir / "cells" / c.name / "result.json").string(), j.dump()));
}

TEST(SweepCollectTest, FinishedCellsAreMergedPerSeedAndTheRestListed) {
  const fs::path dir = scratch("collect");
  auto spec = parse("suite: paper\nseeds: [1, 2]\nbehaviours: [covert, zod]\n");
  ASSERT_TRUE(spec);
  auto plan = writeSweepPlan(*spec, dir.string());
  ASSERT_TRUE(plan) << plan.error().message;
  ASSERT_EQ(plan->cells.size(), 4u);  // v0-covert-s1, v0-covert-s2, v0-zod-s1, v0-zod-s2
  auto states = sweepCellStates(dir.string(), *plan);
  for (auto s : states) EXPECT_EQ(s, CellState::Pending);
  auto nothing = collectSweep(dir.string());
  ASSERT_FALSE(nothing);
  EXPECT_NE(nothing.error().message.find("no finished cell to collect (4 pending, 0 failed, 0 stale)"), std::string::npos)
      << nothing.error().message;

  SuiteReport c1, c2, z1;
  c1.experiments = {outcome("covert", 4.0, 1.0)};
  c2.experiments = {outcome("covert", 2.0, 2.5)};
  z1.experiments = {outcome("zod", 3.0, 1.0)};
  for (const auto& c : plan->cells) fs::create_directories(dir / "cells" / c.name);
  writeResult(dir, plan->cells[0], plan->cells[0].options, c1);
  writeResult(dir, plan->cells[1], plan->cells[1].options, c2);
  // Cell 2's result was made with other options (an earlier spec): stale, not taken.
  json other = json::parse(plan->cells[2].options);
  other["l2"] = 5.0;
  writeResult(dir, plan->cells[2], other.dump(), z1);
  ASSERT_TRUE(core::writeFileAtomic((dir / "cells" / plan->cells[3].name / "failed.json").string(),
                                    R"({"error": "zod: no site whose route meets a zone"})"));
  // A temporary file a killed writer left beside result.json is no result.
  std::ofstream(dir / "cells" / plan->cells[2].name / ".result.json.tmp.123") << "{\"format\": \"latnav_sw";

  states = sweepCellStates(dir.string(), *plan);
  EXPECT_EQ(states, (std::vector<CellState>{CellState::Finished, CellState::Finished, CellState::Stale, CellState::Failed}));
  auto merged = collectSweep(dir.string());
  ASSERT_TRUE(merged) << merged.error().message;
  EXPECT_EQ(merged->finished, 2u);
  EXPECT_EQ(merged->stale, 1u);
  EXPECT_EQ(merged->failed, 1u);
  ASSERT_EQ(merged->failures.size(), 1u);
  EXPECT_EQ(merged->failures[0], "v0-zod-s2: zod: no site whose route meets a zone");
  ASSERT_EQ(merged->variants.size(), 1u);
  EXPECT_EQ(merged->variants[0].seeds, (std::vector<std::uint64_t>{1, 2}));
  ASSERT_EQ(merged->variants[0].statistics.size(), 1u);  // covert only: the zod cells did not finish
  EXPECT_EQ(merged->variants[0].statistics[0].gaps, (std::vector<double>{3.0, -0.5}));
  // The variant's pooled tables are those of poolSeedReports on the same reports.
  auto direct = poolSeedReports({1, 2}, {c1, c2}, false);
  ASSERT_TRUE(direct);
  ASSERT_TRUE(merged->variants[0].pooled);
  EXPECT_EQ(merged->variants[0].pooled->resultsJson, direct->resultsJson);
  std::ifstream pooledFile(dir / "variant0" / "results.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(pooledFile), {}), direct->resultsJson);
  EXPECT_TRUE(fs::is_regular_file(dir / "report.md"));
  EXPECT_GT(fs::file_size(dir / "gap_intervals.png"), 1000u);
  EXPECT_NE(merged->markdown.find("| covert | 2 | 1.250 ± 2.475 | [-0.500, 3.000] | 1 of 2 | 3.800 |"), std::string::npos)
      << merged->markdown;
  EXPECT_NE(merged->markdown.find("- failed: v0-zod-s2: zod: no site whose route meets a zone"), std::string::npos);
  const json results = json::parse(std::ifstream(dir / "results.json"));
  EXPECT_EQ(results.at("format"), "latnav_sweep_report");
  EXPECT_EQ(results.at("variants").at(0).at("experiments").at(0).at("seeds_ioc_wins"), 1);
  fs::remove_all(dir);
}

TEST(SweepCellTest, AnIndexOutsideTheSweepAndAFolderWithoutOneAreErrors) {
  const fs::path dir = scratch("cell");
  auto none = runSweepCell(dir.string(), 0);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("not a sweep folder (no sweep.json"), std::string::npos) << none.error().message;
  auto spec = parse("suite: paper\nseeds: [1]\nbehaviours: [covert]\n");
  ASSERT_TRUE(writeSweepPlan(*spec, dir.string()));
  auto out = runSweepCell(dir.string(), 1);
  ASSERT_FALSE(out);
  EXPECT_NE(out.error().message.find("cell 1: expected an index in [0, 1)"), std::string::npos) << out.error().message;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace latnav::experiments
