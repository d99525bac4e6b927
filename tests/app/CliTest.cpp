// The latnav tool end to end: exit codes per status, JSON output, error messages.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "CliRun.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"

namespace {

namespace fs = std::filesystem;

using latnav::testing::CliRun;

CliRun latnav(const std::string& args) { return latnav::testing::runLatnav(args); }

std::string data() {
  const char* d = std::getenv("LATNAV_DATA");
  return d ? d : "";
}

fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "latnav_cli_test";
  fs::create_directories(dir);
  return dir / name;
}

TEST(Cli, VersionAndHelp) {
  CliRun v = latnav("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find(std::string("latnav ") + latnav::kVersion), std::string::npos) << v.out;
  for (const char* sub : {"plan", "primitives generate", "primitives check", "primitives convert", "feasibility", "bench",
                          "demo"}) {
    CliRun h = latnav(std::string(sub) + " --help");
    EXPECT_EQ(h.code, 0) << sub;
    EXPECT_NE(h.out.find("Usage"), std::string::npos) << sub << ": " << h.out;
  }
  CliRun bad = latnav("plan --no-such-option");
  EXPECT_EQ(bad.code, 2);
}

TEST(Cli, PlanSbplProblemWithJsonAndExitCodes) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset";
  const std::string env1 = data() + "/sbpl/nav3d/env1.cfg";
  CliRun ok = latnav("--json plan --sbpl-env " + env1 + " --mprim " + data() + "/sbpl/mprim/pr2.mprim --out " +
                  tmp("p.csv").string() + " --png " + tmp("p.png").string());
  ASSERT_EQ(ok.code, 0) << ok.out;
  auto j = nlohmann::json::parse(ok.out);
  EXPECT_EQ(j["status"], "solved");
  EXPECT_DOUBLE_EQ(j["cost"].get<double>(), 8348.0);
  EXPECT_EQ(j["latnav_version"], latnav::kVersion);
  EXPECT_TRUE(fs::exists(tmp("p.png")));
  std::ifstream csv(tmp("p.csv"));
  std::string first, header;
  std::getline(csv, first);
  std::getline(csv, header);
  EXPECT_NE(first.find("format_version 1"), std::string::npos) << first;
  EXPECT_EQ(header, "x,y,theta,primitive_id,cumulative_cost");

  CliRun none = latnav("plan --sbpl-env " + env1 + " --mprim " + data() + "/sbpl/mprim/unicycle_noturninplace.mprim");
  EXPECT_EQ(none.code, 6) << none.out;
  EXPECT_NE(none.out.find("no_path"), std::string::npos);

  CliRun off = latnav("plan --sbpl-env " + env1 + " --mprim " + data() + "/sbpl/mprim/pr2.mprim --goal 5,5,0");
  EXPECT_EQ(off.code, 2) << off.out;
  EXPECT_NE(off.out.find("off the map"), std::string::npos) << off.out;

  CliRun budget = latnav("plan --sbpl-env " + env1 + " --mprim " + data() + "/sbpl/mprim/pr2.mprim --max-expansions 5");
  EXPECT_EQ(budget.code, 3) << budget.out;

  CliRun mismatch = latnav("plan --sbpl-env " + env1 + " --mprim " + data() + "/sbpl/mprim/pr2_10cm.mprim");
  EXPECT_EQ(mismatch.code, 2);
  EXPECT_NE(mismatch.out.find("differs from the primitive set's resolution"), std::string::npos) << mismatch.out;
}

TEST(Cli, BadFilesGiveTheirErrors) {
  std::ofstream(tmp("bad.cfg")) << "discretization(cells): 2 2\ncellsize(meters): x\n";
  std::ofstream(tmp("ok.mprim")) << "resolution_m: 0.1\n";
  CliRun r = latnav("plan --sbpl-env " + tmp("bad.cfg").string() + " --mprim " + tmp("ok.mprim").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("bad.cfg:2: 'cellsize(meters):' value 1: expected a finite number, got 'x'"), std::string::npos)
      << r.out;
  CliRun missing = latnav("primitives check " + tmp("nope.json").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("nope.json"), std::string::npos) << missing.out;
}

// Issue 19: numbers on the command line. NaN and infinities are refused for every option in
// one place (CLI11's range checks let NaN through), counts and seeds must be whole numbers >= 0
// (CLI11 wrapped -1 around to 2^64 - 1), and a goal tolerance beyond the map takes in the map.
TEST(Cli, NumbersOnTheCommandLineAreChecked) {
  const std::string prims = tmp("numbers_car.json").string();
  ASSERT_EQ(latnav("primitives generate --model car --resolution 0.1 --headings 16 --turning-radius 1 --out " + prims).code, 0);
  const std::string plan = "plan --map " + std::string(LATNAV_SOURCE_DIR) + "/examples/maps/campus.yaml --primitives " +
                           prims + " --start 5,5,0 --goal 10,10,0";
  const CliRun solved = latnav(plan);
  ASSERT_EQ(solved.code, 0) << solved.out;
  // The status line says the message only where it adds to the status (not "solved (solved)").
  EXPECT_NE(solved.out.find("status: solved\n"), std::string::npos) << solved.out;
  EXPECT_EQ(solved.out.find("(solved)"), std::string::npos) << solved.out;
  for (const auto& [flag, value] : {std::pair{"--time-limit", "nan"}, std::pair{"--epsilon", "inf"},
                                    std::pair{"--goal-tolerance", "-Infinity"}, std::pair{"--time-limit", "1e400"}}) {
    CliRun r = latnav(plan + " " + flag + " " + value);
    EXPECT_EQ(r.code, 2) << flag << " " << value << ": " << r.out;
    EXPECT_NE(r.out.find(std::string(flag) + ": expected a finite number, got " + value), std::string::npos) << r.out;
  }
  CliRun wrapped = latnav(plan + " --max-expansions -1");
  EXPECT_EQ(wrapped.code, 2) << wrapped.out;
  EXPECT_NE(wrapped.out.find("expected a whole number >= 0"), std::string::npos) << wrapped.out;
  CliRun seed = latnav("sim world --kind village --seed -3 --out " + tmp("numbers_world").string());
  EXPECT_EQ(seed.code, 2) << seed.out;
  EXPECT_NE(seed.out.find("--seed"), std::string::npos) << seed.out;
  CliRun feas = latnav("feasibility --primitives " + prims + " --min-turning-radius nan");
  EXPECT_EQ(feas.code, 2) << feas.out;
  // A tolerance wider than the map: every cell is a goal, the start among them (was "goal in collision").
  CliRun wide = latnav(plan + " --goal-tolerance 1e308");
  EXPECT_EQ(wide.code, 0) << wide.out;
  EXPECT_NE(wide.out.find("status: solved"), std::string::npos) << wide.out;
  // Output folders are made as `mkdir -p` would (was "cannot create '.../.car.json.tmp.N'").
  fs::remove_all(tmp("numbers_new"));
  const std::string nested = (tmp("numbers_new") / "a" / "car.json").string();
  CliRun made = latnav("primitives generate --model car --resolution 0.1 --headings 16 --turning-radius 1 --out " + nested);
  EXPECT_EQ(made.code, 0) << made.out;
  EXPECT_TRUE(fs::exists(nested));
}

// Issue 18: plan --json carries the path (a pose per state) and its length, beside cost and status.
TEST(Cli, PlanJsonCarriesThePosesAndLength) {
  const std::string prims = tmp("json_car.json").string();
  ASSERT_EQ(latnav("primitives generate --model car --resolution 0.1 --headings 16 --turning-radius 1 --out " + prims).code, 0);
  CliRun r = latnav("plan --map " + std::string(LATNAV_SOURCE_DIR) + "/examples/maps/campus.yaml --primitives " + prims +
                    " --start 5,5,0 --goal 10,10,0 --json --log-level error");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  const auto& poses = j.at("poses");
  ASSERT_GE(poses.size(), 2u);
  EXPECT_EQ(poses.size(), j.at("states").get<std::size_t>());
  EXPECT_NEAR(poses.front().at(0).get<double>(), 5.0, 0.1);
  EXPECT_NEAR(poses.back().at(1).get<double>(), 10.0, 0.1);
  // At least the straight line (7.07 m), and no more than the cost allows (base cost 1 per metre).
  EXPECT_GE(j.at("length_m").get<double>(), 7.0);
  EXPECT_LE(j.at("length_m").get<double>(), j.at("cost").get<double>() + 1e-9);
}

// Issue 18: with --json (anywhere on the line) an error is also one JSON document on standard
// output, the message and the exit code, beside the usual "latnav: error:" line on stderr.
TEST(Cli, JsonErrorsAreAnEnvelopeOnStandardOutput) {
  auto envelope = [](const CliRun& r) {
    const auto at = r.out.find("{\"command\"");
    if (at == std::string::npos) return nlohmann::json();
    return nlohmann::json::parse(r.out.substr(at, r.out.find('\n', at) - at));
  };
  CliRun bad = latnav("plan --map " + tmp("no_such_map.yaml").string() + " --primitives x.mprim --start 1,1,0 --goal 2,2,0 --json");
  EXPECT_EQ(bad.code, 2) << bad.out;
  const auto j = envelope(bad);
  ASSERT_TRUE(j.is_object()) << bad.out;
  EXPECT_EQ(j.at("error").at("exit_code"), 2);
  EXPECT_EQ(j.at("latnav_version"), latnav::kVersion);
  EXPECT_EQ(j.at("command"), "plan");
  const std::string message = j.at("error").at("message");
  EXPECT_NE(message.find("no_such_map.yaml"), std::string::npos) << message;
  EXPECT_NE(bad.out.find("latnav: error: " + message), std::string::npos) << bad.out;
  // Usage errors too, and --json before the subcommand works as before.
  CliRun usage = latnav("--json plan --no-such-option");
  EXPECT_EQ(usage.code, 2);
  EXPECT_NE(envelope(usage).at("error").at("message").get<std::string>().find("--no-such-option"), std::string::npos)
      << usage.out;
  // Without --json: no JSON.
  CliRun plain = latnav("plan --no-such-option");
  EXPECT_EQ(plain.out.find("{\"command\""), std::string::npos) << plain.out;
}

// One envelope for every --json document: successes carry the version and the command (its words
// as typed) beside their own keys, as errors do beside "error".
TEST(Cli, JsonSuccessesShareTheErrorsEnvelope) {
  const std::string mprim = tmp("envelope.mprim").string();
  ASSERT_EQ(latnav("primitives generate --model car --resolution 0.1 --headings 16 --turning-radius 0.5 --out " + mprim).code, 0);
  const std::string profile = std::string(LATNAV_SOURCE_DIR) + "/profiles/baseline.yaml";
  const std::vector<std::pair<std::string, std::string>> runs{
      {"primitives check", "--json primitives check " + mprim},
      {"profile check", "--json profile check " + profile},
      {"plan", "--json plan --profile " + profile + " --start 3,3,0 --goal 57,37,1.5708 --time-limit 0"},
      {"map build", "--json map build --scans " + std::string(LATNAV_SOURCE_DIR) +
                        "/tests/data/carmen/flaser_small.log --resolution 0.1 --out " + tmp("envelope.yaml").string()}};
  for (const auto& [command, args] : runs) {
    const CliRun r = latnav(args);
    ASSERT_EQ(r.code, 0) << args << "\n" << r.out;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("command"), command) << r.out;
    EXPECT_EQ(j.at("latnav_version"), latnav::kVersion) << r.out;
    EXPECT_FALSE(j.contains("error")) << r.out;
  }
}

TEST(Cli, GenerateCheckConvertAndFeasibility) {
  const std::string json = tmp("gen.json").string(), mprim = tmp("gen.mprim").string();
  CliRun g = latnav("primitives generate --model car --resolution 0.1 --headings 16 --turning-radius 0.5 --out " + json);
  ASSERT_EQ(g.code, 0) << g.out;
  auto set = latnav::primitives::readPrimitiveFile(json);
  ASSERT_TRUE(set) << set.error().message;
  EXPECT_EQ((*set)->headingCount(), 16);
  CliRun c = latnav("primitives convert " + json + " " + mprim);
  ASSERT_EQ(c.code, 0) << c.out;
  CliRun chk = latnav("--json primitives check " + mprim);
  ASSERT_EQ(chk.code, 0) << chk.out;
  EXPECT_EQ(nlohmann::json::parse(chk.out)["primitives"].get<std::size_t>(), (*set)->size());
  // A car set is feasible at its own radius and not at twice it.
  EXPECT_EQ(latnav("feasibility --primitives " + mprim + " --min-turning-radius 0.5 --no-turn-in-place").code, 0);
  CliRun tight = latnav("--json feasibility --primitives " + mprim + " --min-turning-radius 1.0");
  EXPECT_EQ(tight.code, 7) << tight.out;
  auto v = nlohmann::json::parse(tight.out);
  EXPECT_FALSE(v["feasible"].get<bool>());
  EXPECT_EQ(v["violations"][0]["type"], "curvature");
  // A path that reverses, for a vehicle that cannot.
  std::ofstream(tmp("path.csv")) << "x,y,theta\n0,0,0\n0.1,0,0\n0.2,0,0\n0.1,0,0\n0,0,0\n";
  CliRun rev = latnav("feasibility --path " + tmp("path.csv").string() + " --no-reverse");
  EXPECT_EQ(rev.code, 7) << rev.out;
  EXPECT_NE(rev.out.find("reverse"), std::string::npos) << rev.out;
}

TEST(Cli, BenchWritesJsonLines) {
  CliRun b = latnav("bench --suite demo --filter demo/astar --data ''");
  ASSERT_EQ(b.code, 0) << b.out;
  std::istringstream lines(b.out);
  std::string line;
  int runs = 0, progress = 0, counts = 0;
  while (std::getline(lines, line)) {
    // stderr is merged here (no terminal): per run a line "bench: <scenario>, <planner>, run k of
    // n ..." before it and a count line "bench: 1/1 100 %, done in ..." after it.
    if (line.rfind("bench: 1/1 100 %, done in ", 0) == 0) {
      ++counts;
      continue;
    }
    if (line.rfind("bench: ", 0) == 0) {
      EXPECT_NE(line.find("demo/astar, lattice, run 1 of 1 (scenario 1 of 1)"), std::string::npos) << line;
      ++progress;
      continue;
    }
    auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["status"], "solved") << line;
    EXPECT_GT(j["expansions"].get<double>(), 0);
    EXPECT_GT(j["peak_rss_mb"].get<double>(), 0);
    ++runs;
  }
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(progress, 1);
  EXPECT_EQ(counts, 1);
}

}  // namespace
