// The paper suite over several seeds: seed lists, and the pooling on hand-made outcomes (no runs).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latnav/experiments/PaperSuite.hpp"

namespace latnav::experiments {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

RunRecord run(Driver driver) {
  RunRecord r;
  r.step.driver = driver;
  return r;
}

SiteResult site(const std::string& from, const std::string& to, double baselineMean, double iocMean) {
  SiteResult s;
  s.from = from;
  s.to = to;
  s.baseline.mean = baselineMean;
  s.ioc.mean = iocMean;
  s.runs = {run(Driver::GroundTruth), run(Driver::Ioc), run(Driver::Baseline)};
  return s;
}

ExperimentOutcome outcome(const std::string& name, std::vector<SiteResult> sites, double baselineAll, double iocAll) {
  ExperimentOutcome x;
  x.name = name;
  x.title = "Title of " + name;
  x.sites = std::move(sites);
  x.baselineMeanAll = baselineAll;
  x.iocMeanAll = iocAll;
  return x;
}

// Two seeds. edge_of_road_b: 2 sites on seed 1, 3 on seed 2 (the third with no IOC success);
// covert: IOC wins on seed 1 only; zod on seed 1 only (as if the world had no zone site on seed 2).
std::vector<SuiteReport> handMade() {
  SuiteReport one, two;
  auto b1 = outcome("edge_of_road_b", {site("D", "E", 3.0, 2.0), site("B", "I", 2.0, 2.5)}, 2.5, 2.25);
  b1.paper = {{"(D,E)", 4, 5.9, 5.6, 4.1, 3.6, 3.5, 3.2}, {"(B,I)", 4, 3.2, 3.7, 1.7, 4.2, 3.6, 2.3}};
  b1.sites[0].ioc.runsColliding = 1;
  auto b2 = outcome("edge_of_road_b", {site("F", "G", 4.0, 3.0), site("L", "M", 3.0, 2.0), site("P", "Q", 1.0, kNaN)},
                    2.9, 2.5);
  one.experiments.push_back(b1);
  two.experiments.push_back(b2);
  one.experiments.push_back(outcome("covert", {site("P", "Q", 5.0, 1.5)}, 5.0, 1.5));
  two.experiments.push_back(outcome("covert", {site("R", "S", 4.0, 4.5)}, 4.0, 4.5));
  auto z = outcome("zod", {site("Q", "U", 1.7, 1.6)}, 1.7, 1.6);
  z.sites[0].baseline.runsEnteringZones = 2;
  z.sites[0].baseline.runsColliding = 1;
  one.experiments.push_back(z);
  one.onlineRan = two.onlineRan = true;
  one.onlineImproved = true;
  one.onlineAvoidsZones = two.onlineAvoidsZones = true;
  one.onlineMarkdown = two.onlineMarkdown = "## On-line\n";
  one.seconds = 10.0;
  two.seconds = 20.0;
  // The order of experiments in a report does not matter.
  std::swap(two.experiments[0], two.experiments[1]);
  return {one, two};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(PaperSuiteSeedsTest, SeedSpreadIsTheSampleMeanAndStandardDeviationLeavingNaNOut) {
  auto s = seedSpread({2.0, 4.0, kNaN, 6.0});
  EXPECT_EQ(s.n, 3);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.stddev, 2.0);
  s = seedSpread({1.5});
  EXPECT_EQ(s.n, 1);
  EXPECT_DOUBLE_EQ(s.mean, 1.5);
  EXPECT_TRUE(std::isnan(s.stddev));
  s = seedSpread({kNaN});
  EXPECT_EQ(s.n, 0);
  EXPECT_TRUE(std::isnan(s.mean));
}

TEST(PaperSuiteSeedsTest, ParsesSeedListsAndNamesWhatIsWrong) {
  auto s = parseSeedList("1,2,3", "--seeds");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(*s, (std::vector<std::uint64_t>{1, 2, 3}));
  s = parseSeedList(" 7 , 0,18446744073709551615", "--seeds");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(*s, (std::vector<std::uint64_t>{7, 0, 18446744073709551615ull}));
  s = parseSeedList("4", "--seeds");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(*s, (std::vector<std::uint64_t>{4}));

  struct Bad {
    std::string text, part;
  };
  for (const Bad& bad :
       {Bad{"", "--seeds: entry 1 is empty"}, Bad{"1,,2", "--seeds: entry 2 is empty"},
        Bad{"1,2,", "--seeds: entry 3 is empty"}, Bad{"x", "--seeds: entry 1 'x' is not a seed"},
        Bad{"1,two", "--seeds: entry 2 'two' is not a seed"}, Bad{"1,-2", "entry 2 '-2' is not a seed"},
        Bad{"1.5", "entry 1 '1.5' is not a seed"}, Bad{"3,1,3", "--seeds: entry 3: seed 3 is given twice"},
        Bad{"18446744073709551616", "entry 1 '18446744073709551616' is out of range"}}) {
    SCOPED_TRACE(bad.text);
    s = parseSeedList(bad.text, "--seeds");
    ASSERT_FALSE(s);
    EXPECT_TRUE(contains(s.error().message, bad.part)) << s.error().message;
    EXPECT_TRUE(contains(s.error().message, "got '" + bad.text + "'")) << s.error().message;
  }
  s = parseSeedList("a", "--seeds");
  ASSERT_FALSE(s);
  EXPECT_TRUE(contains(s.error().message, "expected a comma-separated list of distinct seeds")) << s.error().message;
}

TEST(PaperSuiteSeedsTest, PoolsPerSeedRowsAcrossSeeds) {
  auto m = poolSeedReports({1, 2}, handMade(), true);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->seeds, (std::vector<std::uint64_t>{1, 2}));
  ASSERT_EQ(m->experiments.size(), 3u);  // the suite's order: edge_of_road_b, covert, zod
  EXPECT_EQ(m->experiments[0].name, "edge_of_road_b");
  EXPECT_EQ(m->experiments[1].name, "covert");
  EXPECT_EQ(m->experiments[2].name, "zod");
  EXPECT_DOUBLE_EQ(m->seconds, 30.0);

  const auto& b = m->experiments[0];
  EXPECT_EQ(b.title, "Title of edge_of_road_b");
  ASSERT_EQ(b.rows.size(), 2u);
  EXPECT_EQ(b.rows[0].seed, 1u);
  EXPECT_DOUBLE_EQ(b.rows[0].gap, 0.25);
  EXPECT_EQ(b.rows[0].sitesIocLower, 1);
  EXPECT_EQ(b.rows[0].sites, 2);
  EXPECT_EQ(b.rows[0].iocRunsColliding, 1);
  EXPECT_EQ(b.rows[1].seed, 2u);
  EXPECT_NEAR(b.rows[1].gap, 0.4, 1e-12);
  EXPECT_EQ(b.rows[1].sitesIocLower, 2);  // the site without an IOC mean does not count
  EXPECT_EQ(b.rows[1].sites, 3);
  EXPECT_NEAR(b.baselineMean.mean, 2.7, 1e-12);
  EXPECT_NEAR(b.baselineMean.stddev, std::sqrt(0.08), 1e-12);
  EXPECT_NEAR(b.iocMean.mean, 2.375, 1e-12);
  EXPECT_NEAR(b.iocMean.stddev, std::sqrt(2 * 0.125 * 0.125), 1e-12);
  EXPECT_NEAR(b.gap.mean, 0.325, 1e-12);
  EXPECT_NEAR(b.gap.stddev, std::sqrt(2 * 0.075 * 0.075), 1e-12);
  EXPECT_EQ(b.gap.n, 2);
  EXPECT_DOUBLE_EQ(b.sitesIocLower.mean, 1.5);
  EXPECT_EQ(b.sitesIocLowerTotal, 3);
  EXPECT_EQ(b.sitesTotal, 5);
  EXPECT_DOUBLE_EQ(b.iocRunsColliding.mean, 0.5);
  EXPECT_TRUE(b.iocBelowOnEverySeed);
  EXPECT_EQ(b.seedsIocBelow, 2);

  // Per table row: the same index of each seed's table.
  ASSERT_EQ(b.siteRows.size(), 3u);
  EXPECT_EQ(b.siteRows[0].paperSite, "(D,E)");
  EXPECT_EQ(b.siteRows[0].sitesHere, (std::vector<std::string>{"(D,E)", "(F,G)"}));
  EXPECT_EQ(b.siteRows[0].seedsWithRow, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(b.siteRows[2].seedsWithRow, (std::vector<std::uint64_t>{2}));
  EXPECT_EQ(b.siteRows[0].seeds, 2);
  EXPECT_DOUBLE_EQ(b.siteRows[0].baseline.mean, 3.5);
  EXPECT_NEAR(b.siteRows[0].baseline.stddev, std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(b.siteRows[0].ioc.mean, 2.5);
  EXPECT_EQ(b.siteRows[0].seedsIocLower, 2);
  EXPECT_DOUBLE_EQ(b.siteRows[1].ioc.mean, 2.25);
  EXPECT_EQ(b.siteRows[1].seedsIocLower, 1);
  EXPECT_EQ(b.siteRows[2].paperSite, "");
  EXPECT_EQ(b.siteRows[2].seeds, 1);
  EXPECT_DOUBLE_EQ(b.siteRows[2].baseline.mean, 1.0);
  EXPECT_TRUE(std::isnan(b.siteRows[2].baseline.stddev));
  EXPECT_EQ(b.siteRows[2].ioc.n, 0);
  EXPECT_EQ(b.siteRows[2].seedsIocLower, 0);

  const auto& c = m->experiments[1];
  EXPECT_FALSE(c.iocBelowOnEverySeed);
  EXPECT_EQ(c.seedsIocBelow, 1);
  EXPECT_DOUBLE_EQ(c.gap.mean, 1.5);
  EXPECT_NEAR(c.gap.stddev, std::sqrt(8.0), 1e-12);

  const auto& z = m->experiments[2];
  ASSERT_EQ(z.rows.size(), 1u);
  EXPECT_EQ(z.rows[0].seed, 1u);
  EXPECT_EQ(z.rows[0].baselineRunsEnteringZones, 2);
  EXPECT_EQ(z.rows[0].iocRunsEnteringZones, 0);
  EXPECT_TRUE(std::isnan(z.gap.stddev));

  EXPECT_EQ(m->solidContactsIoc, 1);
  EXPECT_EQ(m->solidContactsBaseline, 1);
  EXPECT_EQ(m->zoneEntriesIoc, 0);
  EXPECT_EQ(m->zoneEntriesBaseline, 2);
  ASSERT_EQ(m->online.size(), 2u);
  EXPECT_TRUE(m->online[0].improved);
  EXPECT_FALSE(m->online[1].improved);
  EXPECT_TRUE(m->online[1].avoidsZones);
}

TEST(PaperSuiteSeedsTest, PooledMarkdownStatesTheTablesAndTargets) {
  auto m = poolSeedReports({1, 2}, handMade(), true);
  ASSERT_TRUE(m) << m.error().message;
  const std::string& md = m->markdown;
  for (const std::string& part : {
           std::string("# latnav: the paper's experiments in simulation, pooled over 2 seeds"),
           std::string("`seed1/report.md`, `seed2/report.md`"),
           std::string("## Targets"),
           std::string("- edge_of_road_b: IOC's mean below the baseline's on every seed: yes (2 of 2 seeds)"),
           std::string("- covert: IOC's mean below the baseline's on every seed: **no** (1 of 2 seeds; not on seed 2)"),
           std::string("- covert: pooled gap baseline − IOC 1.500 ± 2.828 m"),
           std::string("- edge_of_road_b: IOC lower at 3 of 5 sites, pooled over seeds"),
           std::string("all experiments and seeds): IOC 1, baseline 1"),
           std::string("zone of danger, all experiments and seeds): IOC 0, baseline 2"),
           std::string("on 1 of 2 seeds; zone tests clear of every zone on 2 of 2 seeds"),
           std::string("## Title of edge_of_road_b"),
           std::string("| 1 | 2.500 | 2.250 | 0.250 | 1 / 2 | 1 / 0 | 0 / 0 |"),
           std::string("| 2 | 2.900 | 2.500 | 0.400 | 2 / 3 | 0 / 0 | 0 / 0 |"),
           std::string("| pooled (2 seeds) | 2.700 ± 0.283 | 2.375 ± 0.177 | 0.325 ± 0.106 | 3 / 5 | 0.500 ± 0.707 / "
                       "0.000 ± 0.000 |"),
           std::string("| 1 | (D,E) | 1: (D,E), 2: (F,G) | 2 | 3.500 ± 0.707 | 2.500 ± 0.707 | 2 of 2 |"),
           std::string("| 3 | - | 2: (P,Q) | 1 | 1.000 | -- | 0 of 1 |"),
           std::string("| pooled (1 seed) | 1.700 | 1.600 | 0.100 | 1 / 1 |"),
           std::string("| 2 | yes | **no** | yes |"),
       })
    EXPECT_TRUE(contains(md, part)) << "missing: " << part << "\n" << md;
}

TEST(PaperSuiteSeedsTest, PooledJsonHoldsTheSameNumbers) {
  auto m = poolSeedReports({1, 2}, handMade(), false);
  ASSERT_TRUE(m) << m.error().message;
  const auto j = nlohmann::json::parse(m->resultsJson);
  EXPECT_EQ(j["format"], "latnav_experiment_seeds_report");
  EXPECT_EQ(j["format_version"], 1);
  EXPECT_EQ(j["seeds"].get<std::vector<std::uint64_t>>(), (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(j["quick"], false);
  EXPECT_EQ(j["seed_reports"][1], "seed2/results.json");
  ASSERT_EQ(j["experiments"].size(), 3u);
  const auto& b = j["experiments"][0];
  EXPECT_EQ(b["name"], "edge_of_road_b");
  ASSERT_EQ(b["seeds"].size(), 2u);
  EXPECT_EQ(b["seeds"][1]["seed"], 2);
  EXPECT_EQ(b["seeds"][1]["sites_ioc_lower"], 2);
  EXPECT_EQ(b["seeds"][1]["sites"], 3);
  EXPECT_NEAR(b["seeds"][1]["gap"].get<double>(), 0.4, 1e-12);
  EXPECT_EQ(b["seeds"][0]["ioc_runs_colliding"], 1);
  EXPECT_NEAR(b["pooled"]["gap"]["mean"].get<double>(), 0.325, 1e-12);
  EXPECT_NEAR(b["pooled"]["gap"]["stddev"].get<double>(), std::sqrt(2 * 0.075 * 0.075), 1e-12);
  EXPECT_EQ(b["pooled"]["gap"]["n"], 2);
  EXPECT_EQ(b["pooled"]["sites_ioc_lower_total"], 3);
  EXPECT_EQ(b["pooled"]["sites_total"], 5);
  EXPECT_EQ(b["pooled"]["ioc_below_on_every_seed"], true);
  ASSERT_EQ(b["site_rows"].size(), 3u);
  EXPECT_EQ(b["site_rows"][0]["row"], 1);
  EXPECT_EQ(b["site_rows"][0]["paper_site"], "(D,E)");
  EXPECT_DOUBLE_EQ(b["site_rows"][0]["baseline_mean"]["mean"].get<double>(), 3.5);
  EXPECT_TRUE(b["site_rows"][2]["paper_site"].is_null());
  EXPECT_EQ(b["site_rows"][2]["seeds_with_row"][0], 2);
  EXPECT_EQ(b["site_rows"][2]["sites_here"][0], "(P,Q)");
  EXPECT_TRUE(b["site_rows"][2]["ioc_mean"]["mean"].is_null());
  EXPECT_TRUE(b["site_rows"][2]["baseline_mean"]["stddev"].is_null());
  EXPECT_EQ(b["site_rows"][2]["ioc_mean"]["n"], 0);
  const auto& t = j["targets"];
  EXPECT_EQ(t["ioc_below_on_every_seed"]["edge_of_road_b"], true);
  EXPECT_EQ(t["ioc_below_on_every_seed"]["covert"], false);
  EXPECT_EQ(t["ioc_below_on_every_seed"]["zod"], true);
  EXPECT_DOUBLE_EQ(t["covert_gap"]["mean"].get<double>(), 1.5);
  EXPECT_EQ(t["edge_of_road_b_sites"]["ioc_lower"], 3);
  EXPECT_EQ(t["edge_of_road_b_sites"]["total"], 5);
  EXPECT_EQ(t["solid_contacts"]["ioc"], 1);
  EXPECT_EQ(t["solid_contacts"]["baseline"], 1);
  EXPECT_EQ(t["zone_entries"]["baseline"], 2);
  EXPECT_EQ(t["online"]["improved"], 1);
  EXPECT_EQ(t["online"]["avoids_zones"], 2);
  ASSERT_EQ(j["online"].size(), 2u);
  EXPECT_EQ(j["online"][0]["seed"], 1);
  EXPECT_EQ(j["online"][0]["improved"], true);
}

TEST(PaperSuiteSeedsTest, OnlineLeftOutWhenNotAskedFor) {
  auto reports = handMade();
  for (auto& r : reports) r.onlineRan = false, r.onlineMarkdown.clear();
  auto m = poolSeedReports({1, 2}, reports, true);
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_TRUE(m->online.empty());
  EXPECT_FALSE(contains(m->markdown, "On-line"));
  EXPECT_FALSE(nlohmann::json::parse(m->resultsJson)["targets"].contains("online"));
}

TEST(PaperSuiteSeedsTest, BadSeedsAreNamed) {
  auto m = poolSeedReports({}, {}, true);
  ASSERT_FALSE(m);
  EXPECT_TRUE(contains(m.error().message, "expected at least one seed")) << m.error().message;
  m = poolSeedReports({1, 2, 3}, handMade(), true);
  ASSERT_FALSE(m);
  EXPECT_TRUE(contains(m.error().message, "(3 seeds), got 2 reports")) << m.error().message;
  m = poolSeedReports({4, 4}, handMade(), true);
  ASSERT_FALSE(m);
  EXPECT_TRUE(contains(m.error().message, "expected distinct seeds, got seed 4 twice in 4,4")) << m.error().message;

  SuiteOptions o;
  o.root = LATNAV_SOURCE_DIR;
  auto r = runPaperSuiteSeeds(o, {1, 1});
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.error().message, "got seed 1 twice")) << r.error().message;
  r = runPaperSuiteSeeds(o, {});
  ASSERT_FALSE(r);
  // A seed's suite that fails is named (here at once: an unknown experiment), and nothing is written.
  const fs::path out = fs::temp_directory_path() / ("latnav_seeds_bad_" + std::to_string(::getpid()));
  fs::remove_all(out);
  o.out = out.string();
  o.only = {"nonsense"};
  r = runPaperSuiteSeeds(o, {3, 5});
  ASSERT_FALSE(r);
  EXPECT_TRUE(contains(r.error().message, "seed 3: experiment 'nonsense' is not one of")) << r.error().message;
  EXPECT_FALSE(fs::exists(out / "report.md"));
  fs::remove_all(out);
}

// The one run here (covert only, --quick, one seed: a few seconds): each seed's suite in its own
// folder, the pooled report beside them, progress lines prefixed with the seed.
TEST(PaperSuiteSeedsTest, WritesEachSeedsFolderAndThePooledFiles) {
  const fs::path out = fs::temp_directory_path() / ("latnav_seeds_run_" + std::to_string(::getpid()));
  fs::remove_all(out);
  SuiteOptions o;
  o.root = LATNAV_SOURCE_DIR;
  o.out = out.string();
  o.quick = true;
  o.only = {"covert"};
  std::vector<std::string> lines;
  o.progress = [&](const std::string& line) { lines.push_back(line); };
  auto m = runPaperSuiteSeeds(o, {2});
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_TRUE(fs::exists(out / "seed2" / "report.md"));
  EXPECT_TRUE(fs::exists(out / "seed2" / "results.json"));
  EXPECT_TRUE(fs::exists(out / "seed2" / "covert_site1.png"));
  ASSERT_TRUE(fs::exists(out / "report.md"));
  ASSERT_TRUE(fs::exists(out / "results.json"));
  std::ifstream f(out / "results.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["format"], "latnav_experiment_seeds_report");
  ASSERT_EQ(j["experiments"].size(), 1u);
  EXPECT_EQ(j["experiments"][0]["name"], "covert");
  ASSERT_EQ(m->experiments.size(), 1u);
  ASSERT_EQ(m->experiments[0].rows.size(), 1u);
  EXPECT_EQ(m->experiments[0].rows[0].seed, 2u);
  EXPECT_EQ(m->experiments[0].rows[0].sites, 1);
  std::ifstream seedFile(out / "seed2" / "results.json");
  const auto js = nlohmann::json::parse(seedFile);
  EXPECT_EQ(js["seed"], 2);
  EXPECT_DOUBLE_EQ(m->experiments[0].rows[0].iocMean, js["experiments"][0]["ioc_mean_all"].get<double>());
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front().rfind("seed 2 (1 of 1)", 0), 0u) << lines.front();
  for (const auto& line : lines) EXPECT_EQ(line.rfind("seed 2", 0), 0u) << line;
  fs::remove_all(out);
}

}  // namespace
}  // namespace latnav::experiments
