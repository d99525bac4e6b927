// latnav: the command-line tool. The global options and the dispatch here; each command in its
// own file (ProfileCommands, Bench, Demo, PlanCommands, PrimitiveCommands, MapCommands,
// LearnCommands, SimCommands, SweepCommands, BagCommands, CostmapCommands), exit codes and fail()
// in CliSupport.hpp. See docs/cli.md.
#include <CLI/CLI.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <exception>
#include <iostream>
#include <string>
#include <string_view>

#include "latnav/core/Log.hpp"
#include "latnav/core/Version.hpp"
#include "BagCommands.hpp"
#include "Bench.hpp"
#include "CliSupport.hpp"
#include "CostmapCommands.hpp"
#include "Demo.hpp"
#include "LearnCommands.hpp"
#include "MapCommands.hpp"
#include "PlanCommands.hpp"
#include "PrimitiveCommands.hpp"
#include "ProfileCommands.hpp"
#include "SimCommands.hpp"
#include "SweepCommands.hpp"

using namespace latnav;

namespace {

using app::fail;
using app::kExitInvalid;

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

  // Registered in the order --help lists them.
  const auto profileCommands = app::addProfileCommands(app);
  const auto benchCommands = app::addBenchCommands(app);
  const auto demoCommands = app::addDemoCommands(app);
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
    if (const int code = app::runProfileCommands(*profileCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runBenchCommands(*benchCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runDemoCommands(*demoCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runPlanCommands(*planCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runPrimitiveCommands(*primitiveCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runMapCommands(*mapCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runLearnCommands(*learnCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runSimCommands(*simCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runSweepCommands(*sweepCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runBagCommands(*bagCommands, jsonOut); code >= 0) return code;
    if (const int code = app::runCostmapCommands(*costmapCommands, jsonOut); code >= 0) return code;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  return kExitInvalid;
}
