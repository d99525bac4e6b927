// latnav bench with the baselines on the same problems, and its OMPL benchmark log
// (ompl_benchmark_statistics.py's input), read back by a small parser of the log's grammar.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "CliRun.hpp"

namespace {

namespace fs = std::filesystem;
using latnav::testing::runLatnav;

const fs::path kSource(LATNAV_SOURCE_DIR);

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

struct LogPlanner {
  std::string name;
  std::map<std::string, std::string> common;
  std::vector<std::pair<std::string, std::string>> properties;  // name, type
  std::vector<std::vector<std::string>> runs;
};

struct OmplLog {
  std::string version, experiment, host, date;
  long seed = -1;
  int runsPerPlanner = -1;
  std::vector<std::vector<std::string>> enums;
  std::vector<LogPlanner> planners;
};

// "<int> <rest>": the count, after checking the rest of the line.
int countLine(std::istream& in, const std::string& rest) {
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("end of log, expected '<n> " + rest + "'");
  const auto space = line.find(' ');
  if (space == std::string::npos || line.substr(space + 1) != rest)
    throw std::runtime_error("expected '<n> " + rest + "', got '" + line + "'");
  return std::stoi(line.substr(0, space));
}

std::string prefixed(std::istream& in, const std::string& prefix) {
  std::string line;
  if (!std::getline(in, line) || line.rfind(prefix, 0) != 0)
    throw std::runtime_error("expected '" + prefix + "...', got '" + line + "'");
  return line.substr(prefix.size());
}

void multiline(std::istream& in) {
  std::string line;
  if (!std::getline(in, line) || line != "<<<|") throw std::runtime_error("expected '<<<|', got '" + line + "'");
  while (std::getline(in, line) && line != "|>>>") {
  }
  if (line != "|>>>") throw std::runtime_error("unterminated <<<| block");
}

// The grammar of OMPL's benchmark documentation ("The benchmark logfile format").
OmplLog parseOmplLog(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  OmplLog log;
  log.version = prefixed(in, "OMPL version ");
  log.experiment = prefixed(in, "Experiment ");
  log.host = prefixed(in, "Running on ");
  log.date = prefixed(in, "Starting at ");
  multiline(in);  // setup
  multiline(in);  // cpu info
  log.seed = countLine(in, "is the random seed");
  std::string line;
  std::getline(in, line);
  if (line.find(" seconds per run") == std::string::npos) throw std::runtime_error("time limit: " + line);
  std::getline(in, line);
  if (line.find(" MB per run") == std::string::npos) throw std::runtime_error("memory limit: " + line);
  log.runsPerPlanner = countLine(in, "runs per planner");
  std::getline(in, line);
  if (line.find(" seconds spent to collect the data") == std::string::npos) throw std::runtime_error("total: " + line);
  const int enums = countLine(in, "enum types");
  for (int e = 0; e < enums; ++e) {
    std::getline(in, line);
    std::vector<std::string> values;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, '|');) values.push_back(v);
    log.enums.push_back(values);
  }
  const int planners = countLine(in, "planners");
  const std::set<std::string> types{"REAL", "INTEGER", "BOOLEAN", "ENUM", "STRING"};
  for (int p = 0; p < planners; ++p) {
    LogPlanner lp;
    if (!std::getline(in, lp.name) || lp.name.empty()) throw std::runtime_error("planner name missing");
    const int common = countLine(in, "common properties");
    for (int c = 0; c < common; ++c) {
      std::getline(in, line);
      const auto eq = line.find(" = ");
      if (eq == std::string::npos) throw std::runtime_error("common property without ' = ': " + line);
      lp.common[line.substr(0, eq)] = line.substr(eq + 3);
    }
    const int props = countLine(in, "properties for each run");
    for (int k = 0; k < props; ++k) {
      std::getline(in, line);
      const auto space = line.rfind(' ');
      if (space == std::string::npos || !types.count(line.substr(space + 1)))
        throw std::runtime_error("property without a type: " + line);
      lp.properties.push_back({line.substr(0, space), line.substr(space + 1)});
    }
    const int runs = countLine(in, "runs");
    for (int r = 0; r < runs; ++r) {
      std::getline(in, line);
      std::vector<std::string> values;
      std::size_t at = 0;
      for (std::size_t semi; (semi = line.find("; ", at)) != std::string::npos; at = semi + 2)
        values.push_back(line.substr(at, semi - at));
      if (at != line.size()) throw std::runtime_error("run line not ending in '; ': " + line);
      lp.runs.push_back(values);
    }
    if (!std::getline(in, line) || line != ".") throw std::runtime_error("planner block not ended by '.': " + line);
    log.planners.push_back(lp);
  }
  if (std::getline(in, line) && !line.empty()) throw std::runtime_error("text after the last planner: " + line);
  return log;
}

std::size_t column(const LogPlanner& p, const std::string& name) {
  for (std::size_t i = 0; i < p.properties.size(); ++i)
    if (p.properties[i].first == name) return i;
  return p.properties.size();
}

TEST(BenchCli, BaselinesOnTheSameProblemWithAnOmplLog) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_bench_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path jsonl = dir / "runs.jsonl", log = dir / "bench.log";
  const auto r = runLatnav("bench --suite demo --filter demo/astar --data '' --planners lattice,rrtstar --profiles " +
                           q(kSource / "profiles" / "grid.yaml") +
                           " --repeat 2 --time-limit 0.3 --max-iterations 400 --out " + q(jsonl) + " --ompl-log " + q(log));
  ASSERT_EQ(r.code, 0) << r.out;

  // The JSON lines: per planner two runs on the same problem.
  std::map<std::string, std::vector<nlohmann::json>> lines;
  {
    std::ifstream in(jsonl);
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      EXPECT_EQ(j["scenario"], "demo/astar");
      lines[j["planner"].get<std::string>()].push_back(j);
    }
  }
  ASSERT_EQ(lines.size(), 3u);
  for (const char* name : {"lattice", "rrtstar", "grid"}) ASSERT_EQ(lines[name].size(), 2u) << name;
  // Progress (stderr is no terminal here): plain lines, a count per run of the 6 (1 scenario x 3
  // planners x 2 repeats), no bar or terminal codes.
  EXPECT_NE(r.out.find("bench: 1/6 16 %, about "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bench: 6/6 100 %, done in "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("\033["), std::string::npos) << r.out;
  for (const char* name : {"lattice", "grid"})
    for (const auto& j : lines[name]) {
      EXPECT_EQ(j["status"], "solved") << j.dump();
      EXPECT_GT(j["cost"].get<double>(), 0.0);
      EXPECT_GT(j["length_m"].get<double>(), 0.0);
    }

  OmplLog parsed;
  try {
    parsed = parseOmplLog(log);
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
  EXPECT_FALSE(parsed.version.empty());
  EXPECT_EQ(parsed.experiment, "demo/astar");
  EXPECT_EQ(parsed.runsPerPlanner, 2);
  ASSERT_EQ(parsed.enums.size(), 1u);
  ASSERT_GE(parsed.enums[0].size(), 2u);
  EXPECT_EQ(parsed.enums[0][0], "status");
  ASSERT_EQ(parsed.planners.size(), 3u);  // one block per planner, in the order given
  EXPECT_EQ(parsed.planners[0].name, "lattice");
  EXPECT_EQ(parsed.planners[1].name, "rrtstar");
  EXPECT_EQ(parsed.planners[2].name, "grid");
  for (const auto& p : parsed.planners) {
    ASSERT_EQ(p.runs.size(), 2u) << p.name;
    const std::size_t cost = column(p, "solution cost"), time = column(p, "time"), solved = column(p, "solved"),
                      status = column(p, "status");
    ASSERT_LT(cost, p.properties.size());
    ASSERT_LT(time, p.properties.size());
    ASSERT_LT(solved, p.properties.size());
    ASSERT_LT(status, p.properties.size());
    EXPECT_EQ(p.properties[solved].second, "BOOLEAN");
    EXPECT_EQ(p.properties[status].second, "ENUM");
    for (std::size_t k = 0; k < p.runs.size(); ++k) {
      const auto& run = p.runs[k];
      ASSERT_EQ(run.size(), p.properties.size()) << p.name << " run " << k;
      const auto& j = lines[p.name][k];
      // The same values as the JSON line.
      if (j["cost"].is_number())
        EXPECT_DOUBLE_EQ(std::stod(run[cost]), j["cost"].get<double>()) << p.name;
      else
        EXPECT_EQ(run[cost], "") << p.name;
      EXPECT_DOUBLE_EQ(std::stod(run[time]), j["seconds"].get<double>()) << p.name;
      const int statusIndex = std::stoi(run[status]);
      ASSERT_GE(statusIndex, 0);
      ASSERT_LT(static_cast<std::size_t>(statusIndex) + 1, parsed.enums[0].size());
      EXPECT_EQ(parsed.enums[0][static_cast<std::size_t>(statusIndex) + 1], j["status"].get<std::string>()) << p.name;
      const bool hasPath = j["status"] == "solved" || j["status"] == "approximate";
      EXPECT_EQ(run[solved], hasPath ? "1" : "0") << p.name;
    }
  }
  fs::remove_all(dir);
}

TEST(BenchCli, BadPlannersAreNamed) {
  auto r = runLatnav("bench --suite demo --data '' --planners lattice,dstar");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--planners: expected lattice, grid, dijkstra, rrtstar, bitstar or prmstar, got 'dstar'"),
            std::string::npos)
      << r.out;
  r = runLatnav("bench --suite demo --data '' --planners grid --profiles " + q(kSource / "profiles" / "grid.yaml"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("planner 'grid' given twice"), std::string::npos) << r.out;
  r = runLatnav("bench --suite demo --data '' --planners prmstar --ompl-space dubins");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--ompl-space dubins: prmstar needs the reeds_shepp space"), std::string::npos) << r.out;
  r = runLatnav("bench --suite demo --filter no-such-scenario --ompl-log /tmp/never.log");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bench: no scenario of suite 'demo' matches --filter 'no-such-scenario'"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists("/tmp/never.log"));
}

// Issue 19's budget cases as a kept bench suite: Willow 4x with A* and 0.2 s, env2 with 0.02 s,
// an 800 x 800 training with 2 s. Each line reports the budget, the wall time, their ratio and the
// status; asserted is behaviour (the budget ran out and a result came back), never wall time.
TEST(BenchCli, TheBudgetSuiteReportsBudgetWallTimeRatioAndStatus) {
  const char* env = std::getenv("LATNAV_DATA");
  const char* data = env && *env ? env : nullptr;
  const std::string dataArg = data ? q(data) : std::string("''");
  const auto r = runLatnav("--log-level error bench --suite budget --data " + dataArg);
  ASSERT_EQ(r.code, 0) << r.out;
  std::map<std::string, nlohmann::json> lines;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;
    const auto j = nlohmann::json::parse(line);
    lines[j["scenario"].get<std::string>()] = j;
  }
  ASSERT_EQ(lines.size(), 4u) << r.out;
  for (const auto& [name, j] : lines) {
    EXPECT_FALSE(j.contains("error")) << j.dump();
    if (j.contains("skipped")) {
      EXPECT_TRUE(data == nullptr) << j.dump();  // only the scenarios on ../shared/data, without it
      continue;
    }
    for (const char* k : {"budget_s", "wall_s", "ratio"}) ASSERT_TRUE(j[k].is_number()) << k << " " << j.dump();
    EXPECT_GT(j["budget_s"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(j["ratio"].get<double>(), j["wall_s"].get<double>() / j["budget_s"].get<double>());
    ASSERT_TRUE(j["within_budget"].is_boolean()) << j.dump();
    EXPECT_EQ(j["budget_status"], j["status"]) << j.dump();
  }
  // 640,000 cells cannot be trained in 2 s: the budget ends it, with the weights it has.
  const auto& train = lines["budget/train800x800-2s"];
  EXPECT_EQ(train["status"], "deadline") << train.dump();
  EXPECT_EQ(train["weights"], 5) << train.dump();  // road, road blur, grass, grass blur, bias
  EXPECT_EQ(train["budget_s"], 2.0);
  if (data) {
    // Willow 4x: the heuristic's Dijkstra over 5.5 M cells alone is past 0.2 s; the planner stops.
    const auto& willow = lines["budget/willow4x+pr2/astar-0.2s"];
    EXPECT_EQ(willow["status"], "timeout") << willow.dump();
    EXPECT_EQ(willow["budget_s"], 0.2);
    for (const char* name : {"budget/env2+pr2_10cm/astar-0.02s", "budget/env2+pr2_10cm/arastar3-0.02s"}) {
      const auto& env2 = lines[name];
      // A result either way: solved within the budget, or the budget ran out.
      EXPECT_TRUE(env2["status"] == "timeout" || env2["status"] == "solved") << env2.dump();
      if (env2["status"] == "solved") {
        EXPECT_GT(env2["result_poses"].get<int>(), 1) << env2.dump();
      }
    }
  }
}

}  // namespace
