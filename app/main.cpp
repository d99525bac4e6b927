// latnav: the command-line tool. The global options, profile check, bench and demo here; each
// other command in its own file (PlanCommands, PrimitiveCommands, MapCommands, LearnCommands,
// SimCommands, SweepCommands, BagCommands, CostmapCommands), exit codes and fail() in
// CliSupport.hpp. See docs/cli.md.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "Bench.hpp"
#include "Demo.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/Log.hpp"
#include "latnav/core/Progress.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/lattice/PlannerTypes.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"
#include "latnav/primitives/Vehicle.hpp"
#include "BagCommands.hpp"
#include "CliSupport.hpp"
#include "CostmapCommands.hpp"
#include "LearnCommands.hpp"
#include "MapCommands.hpp"
#include "PlanCommands.hpp"
#include "PrimitiveCommands.hpp"
#include "SimCommands.hpp"
#include "SweepCommands.hpp"

using namespace latnav;
using json = nlohmann::json;

namespace {

using app::fail;
using app::kExitInfeasible;
using app::kExitInvalid;
using app::kExitOk;

// The subcommands chosen, their names joined: "map build", "experiment sweep run".
std::string selectedCommand(const CLI::App& app) {
  std::string name;
  for (const CLI::App* at = &app; !at->get_subcommands().empty();) {
    at = at->get_subcommands().front();
    name += (name.empty() ? "" : " ") + at->get_name();
  }
  return name;
}

}  // namespace

int main(int argc, char** argv) {
  // OpenCV's own decoder warnings ("imread_(...): can't read header") would print beside latnav's
  // message for the same file; latnav reports unreadable images itself, naming the file.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"latnav: lattice planning with costs learned from demonstrations"};
  app.set_version_flag("--version", std::string("latnav ") + kVersion);
  app.require_subcommand(1);
  // Global options (--json, --log-level) anywhere on the line: `latnav plan ... --json` too.
  app.fallthrough();
  std::string logLevel = "warn";
  bool jsonOut = false;
  app.add_option("--log-level", logLevel, "error, warn, info or debug")->capture_default_str();
  app.add_flag("--json", jsonOut, "machine-readable JSON results on standard output");
  app.footer("Exit codes: 0 solved/ok, 1 approximate, 2 invalid input, 3 timeout, 4 start in collision, "
             "5 goal in collision, 6 no path, 7 infeasible (feasibility). See docs/cli.md.");

  // profile
  std::string profileFile;
  auto* prof = app.add_subcommand("profile", "navigation profiles");
  prof->require_subcommand(1);
  auto* profCheck = prof->add_subcommand("check", "validate a profile; names every problem by file, line and key");
  profCheck->add_option("file", profileFile, "profile YAML")->required();

  // bench
  app::BenchOptions bo;
  auto* bench = app.add_subcommand("bench", "run benchmark scenarios, one JSON line per run");
  bench->add_option("--data", bo.dataDir, "../shared/data (default: $LATNAV_DATA)");
  bench->add_option("--suite", bo.suite, "all, sbpl, willow, demo or budget")->capture_default_str();
  bench->add_option("--filter", bo.filter, "only scenarios whose name contains this");
  bench->add_option("--repeat", bo.repeat, "runs per scenario and planner")->check(app::kWholeNumber)->capture_default_str();
  std::string benchOut, benchPlanners;
  bench->add_option("--out", benchOut, "also append the JSON lines to this file");
  bench->add_option("--planners", benchPlanners,
                    "comma-separated planners on every scenario's problem: lattice (the scenario's own search), grid, "
                    "dijkstra, rrtstar, bitstar, prmstar (default: lattice)");
  bench->add_option("--profiles", bo.profiles, "profile YAMLs whose planner (lattice or baseline) runs on every scenario");
  bench->add_option("--time-limit", bo.timeLimit_s, "the baselines' time budget per run [s] (0: grid unbounded, OMPL 1 s)")
      ->capture_default_str();
  bench->add_option("--max-iterations", bo.maxIterations, "OMPL planners: iterations at most (0: none)")->check(app::kWholeNumber)->capture_default_str();
  bench->add_option("--turning-radius", bo.turningRadius_m, "OMPL planners: turning radius [m] (0: the scenario's)")
      ->capture_default_str();
  bench->add_option("--ompl-space", bo.omplSpace, "OMPL planners: dubins or reeds_shepp")->capture_default_str();
  bench->add_option("--seed", bo.seed, "OMPL's random seed (run r uses seed + r)")->check(app::kWholeNumber)->capture_default_str();
  bench->add_option("--ompl-log", bo.omplLog,
                    "also write OMPL benchmark logs (ompl_benchmark_statistics.py, Planner Arena): this file, or "
                    "one per scenario beside it (FILE's stem.SCENARIO.log) when several run");

  // demo
  app::DemoOptions dem;
  auto* demo = app.add_subcommand("demo", "the main job on an embedded site: plans, pictures, tables");
  demo->add_option("--out", dem.outputDir, "output folder")->capture_default_str();
  demo->add_option("--seed", dem.seed, "site seed")->check(app::kWholeNumber)->capture_default_str();

  const auto planCommands = app::addPlanCommands(app);
  const auto primitiveCommands = app::addPrimitiveCommands(app);
  const auto mapCommands = app::addMapCommands(app);
  const auto learnCommands = app::addLearnCommands(app);
  const auto simCommands = app::addSimCommands(app);
  const auto sweepCommands = app::addSweepCommands(*app.get_subcommand("experiment"));
  const auto bagCommands = app::addBagCommands(app);
  const auto costmapCommands = app::addCostmapCommands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e) == 0 ? 0 : kExitInvalid;
    // --json anywhere on the line: the usage error as the JSON error envelope too.
    app::commandName() = selectedCommand(app);
    if (code != 0 && std::any_of(argv + 1, argv + argc, [](const char* a) { return std::string_view(a) == "--json"; }))
      std::cout << app::errorJson(e.what(), code) << "\n";
    return code;
  }
  app::jsonErrors() = jsonOut;
  app::commandName() = selectedCommand(app);
  if (auto bad = app::nonFiniteOption(app)) return fail(*bad);
  core::LogLevel level;
  if (!core::parseLogLevel(logLevel, level)) return fail("--log-level: expected error, warn, info or debug, got '" + logLevel + "'");
  core::setLogLevel(level);

  try {
    if (const int code = app::runPlanCommands(*planCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runPrimitiveCommands(*primitiveCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runMapCommands(*mapCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runLearnCommands(*learnCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runSimCommands(*simCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runSweepCommands(*sweepCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runBagCommands(*bagCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runCostmapCommands(*costmapCommands, jsonOut); code >= 0) return code;
    if (*profCheck) {
      auto p = navstack::loadProfile(profileFile);
      if (!p) return fail(p.error().message);
      if (jsonOut) {
        json layers = json::array();
        for (const auto& l : p->layers) layers.push_back({{"name", l.name}, {"type", l.type}});
        json j{{"latnav_version", kVersion}, {"profile", p->name}, {"valid", true}, {"layers", layers},
               {"notes", p->notes}, {"footprint_vertices", p->footprint.vertices().size()}};
        if (p->vehicle)
          j["vehicle"] = {{"name", p->vehicle->name}, {"urdf", p->vehicle->urdfPath},
                          {"limits", p->vehicle->limitsPath}, {"drive", primitives::toString(p->vehicle->drive)}};
        if (p->generate)
          j["primitives"] = {{"model", primitives::toString(p->generate->model)},
                             {"turning_radius_m", p->generate->turningRadius_m}};
        app::printJson(j);
      } else {
        std::cout << profileFile << ": profile '" << p->name << "' is valid: " << p->layers.size() << " layers (";
        for (std::size_t i = 0; i < p->layers.size(); ++i) std::cout << (i ? ", " : "") << p->layers[i].name;
        std::cout << "), planner " << lattice::toString(p->planner.algorithm) << "\n";
        if (p->vehicle)
          std::cout << "vehicle: " << p->vehicle->name << " (" << primitives::toString(p->vehicle->drive) << ", from "
                    << p->vehicle->urdfPath << "): footprint of " << p->footprint.vertices().size() << " vertices"
                    << (p->generate ? std::string(", primitives ") + primitives::toString(p->generate->model) +
                                          " at turning radius " + core::formatG(p->generate->turningRadius_m) + " m"
                                    : std::string())
                    << "\n";
        for (const std::string& note : p->notes) std::cout << "note: " << note << "\n";
      }
      return kExitOk;
    }
    if (*bench) {
      if (bo.dataDir.empty()) {
        if (const char* d = std::getenv("LATNAV_DATA")) {
          bo.dataDir = d;
        } else {
          // The documented layout: ../shared/data beside the clone (or beside the working directory).
          namespace stdfs = std::filesystem;
          for (const stdfs::path& p : {stdfs::path(LATNAV_SOURCE_ROOT) / ".." / "shared" / "data",
                                       stdfs::path("..") / "shared" / "data"})
            if (stdfs::exists(p / "sbpl" / "mprim" / "pr2.mprim")) {
              bo.dataDir = stdfs::weakly_canonical(p).string();
              core::logInfo("bench: data from " + bo.dataDir + " (no --data, no LATNAV_DATA)");
              break;
            }
        }
      }
      std::ofstream file;
      if (!benchOut.empty()) {
        file.open(benchOut, std::ios::app);
        if (!file) return fail("--out: cannot open '" + benchOut + "' for appending");
      }
      bo.planners.clear();
      for (std::size_t at = 0; !benchPlanners.empty() && at <= benchPlanners.size();) {
        const std::size_t comma = std::min(benchPlanners.find(',', at), benchPlanners.size());
        const std::string name = benchPlanners.substr(at, comma - at);
        if (name.empty()) return fail("--planners: expected comma-separated planner names, got '" + benchPlanners + "'");
        bo.planners.push_back(name);
        at = comma + 1;
      }
      // Progress on stderr (stdout holds the JSON lines): a bar on a terminal, plain lines otherwise.
      core::Progress progress(std::cerr, "bench", core::Progress::stderrIsTerminal());
      if (level != core::LogLevel::Error) {
        bo.progress = [&](const std::string& m) { progress.message("bench: " + m); };
        bo.progressCount = [&](std::size_t done, std::size_t total) { progress.count(done, total); };
      }
      auto s = app::runBench(bo, std::cout, benchOut.empty() ? nullptr : &file);
      progress.finish();
      return s ? kExitOk : fail(s.error().message);
    }
    if (*demo) {
      auto report = app::runDemo(dem);
      if (!report) return fail(report.error().message);
      std::cout << (jsonOut ? report->json : report->table) << "\n";
      if (!jsonOut) std::cout << "pictures, plans and tables in " << dem.outputDir << "/\n";
      return report->allSolved ? kExitOk : 1;
    }
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return kExitInvalid;
}
