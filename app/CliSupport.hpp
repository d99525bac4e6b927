#pragma once
//! What every latnav subcommand shares: the exit codes (docs/cli.md, "Exit codes") and the one way
//! an error reaches the user, "latnav: error: <message>" on stderr with exit code 2.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/Version.hpp"

namespace latnav::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitApproximate = 1;
inline constexpr int kExitInvalid = 2;
inline constexpr int kExitTimeout = 3;
inline constexpr int kExitStartInCollision = 4;
inline constexpr int kExitGoalInCollision = 5;
inline constexpr int kExitNoPath = 6;
inline constexpr int kExitInfeasible = 7;

//! On with --json (main sets it once the options are parsed): every error is then also one JSON
//! document on standard output, {"latnav_version", "command", "error": {"message", "exit_code"}},
//! so a script reading --json output always gets a document, success or not.
inline bool& jsonErrors() {
  static bool on = false;
  return on;
}

//! The command being run, its words as typed: "plan", "map build", "experiment sweep run" (main
//! sets it once the options are parsed; empty before).
inline std::string& commandName() {
  static std::string name;
  return name;
}

//! The --json envelope, one for every document latnav prints: `body` (an object) with
//! "latnav_version" and "command" added. Errors add "error" (errorJson); successes their own keys.
inline nlohmann::json enveloped(nlohmann::json body) {
  body["latnav_version"] = kVersion;
  body["command"] = commandName();
  return body;
}

//! A command's --json result on standard output, in the envelope; indent -1: on one line (the
//! commands that print one document per finished item).
inline void printJson(const nlohmann::json& body, int indent = 2) { std::cout << enveloped(body).dump(indent) << "\n"; }

//! The error as JSON text (the --json error envelope).
inline std::string errorJson(const std::string& message, int code) {
  return enveloped(nlohmann::json{{"error", {{"message", message}, {"exit_code", code}}}}).dump();
}

//! Prints the error ("latnav: error: ..." on standard error; with --json also the envelope on
//! standard output) and returns `code`: `return fail("--x: expected ..., got ...");`
inline int fail(const std::string& message, int code = kExitInvalid) {
  std::cerr << "latnav: error: " << message << "\n";
  if (jsonErrors()) std::cout << errorJson(message, code) << "\n";
  return code;
}

//! For counts, seeds and caps read into unsigned fields, where CLI11 would wrap "-1" around:
//! `->check(kWholeNumber)` refuses anything but digits ("expected a whole number >= 0, got -1").
inline const CLI::Validator kWholeNumber(
    [](std::string& s) -> std::string {
      if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 18)
        return "expected a whole number >= 0 (at most 18 digits), got " + s;
      return {};
    },
    "N>=0");

//! The first value given on the command line (in the parsed subcommands) that reads as a number
//! but is not finite: "nan", "inf", "-infinity", "1e400" (which overflows). No option of latnav
//! takes such a value, and CLI11's range checks let NaN through, so the CLI refuses them all in
//! one place: "--time-limit: expected a finite number, got nan".
inline std::optional<std::string> nonFiniteOption(const CLI::App& app) {
  for (const CLI::Option* opt : app.get_options()) {
    if (opt->count() == 0) continue;
    for (const std::string& r : opt->results()) {
      if (r.empty()) continue;
      errno = 0;
      char* end = nullptr;
      const double v = std::strtod(r.c_str(), &end);
      if (end == r.c_str() + r.size() && (!std::isfinite(v) || errno == ERANGE) && !(errno == ERANGE && v == 0.0))
        return opt->get_name() + ": expected a finite number, got " + r;
    }
  }
  for (const CLI::App* sub : app.get_subcommands())
    if (auto bad = nonFiniteOption(*sub)) return bad;
  return std::nullopt;
}

//! "1.5,-2,3" as numbers (any count; "" is none); nullopt when an entry is not a number, or the
//! text ends in a comma. NaN and infinities are numbers here: callers say what range they take.
inline std::optional<std::vector<double>> numberList(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) return std::nullopt;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  if (!text.empty() && text.back() == ',') return std::nullopt;
  return v;
}

// "x,y,theta" -> Pose2; error names the option and the text.
inline core::Expected<core::Pose2> parsePose(const std::string& option, const std::string& text) {
  const auto numbers = numberList(text);
  if (!numbers) return core::makeError(option + ": expected x,y[,theta] numbers, got '" + text + "'");
  const std::vector<double>& v = *numbers;
  if (v.size() < 2 || v.size() > 3) return core::makeError(option + ": expected x,y[,theta], got '" + text + "'");
  for (const double x : v)
    if (!std::isfinite(x)) return core::makeError(option + ": expected finite numbers, got '" + text + "'");
  return core::Pose2{v[0], v[1], v.size() == 3 ? v[2] : 0.0};
}

//! The folder with profiles/, features/ and sim/demonstrator.yaml: --root, else the source tree
//! the binary was built in, else the installed share folder, else the working directory.
inline std::string findRoot(const std::string& given) {
  namespace fs = std::filesystem;
  if (!given.empty()) return given;
  for (const fs::path& p : {fs::path(LATNAV_SOURCE_ROOT), fs::path(LATNAV_SHARE_ROOT), fs::current_path()})
    if (fs::exists(p / "sim" / "demonstrator.yaml") && fs::exists(p / "profiles" / "ioc.yaml")) return p.string();
  return ".";
}

}  // namespace latnav::app
