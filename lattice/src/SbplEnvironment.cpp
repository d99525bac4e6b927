#include "latnav/lattice/SbplEnvironment.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/GridLimits.hpp"

namespace latnav::lattice {

namespace {
// Headings: SBPL uses 16; a 32-bit int of them is far past anything plannable.
constexpr int kMaxSbplThetaDirs = 1 << 16;

struct Token {
  std::string_view text;
  int line;
};

std::vector<Token> tokenize(std::string_view text) {
  std::vector<Token> out;
  int line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
    } else {
      const std::size_t b = i;
      while (i < text.size() && text[i] != ' ' && text[i] != '\t' && text[i] != '\r' && text[i] != '\n') ++i;
      out.push_back({text.substr(b, i - b), line});
    }
  }
  return out;
}

bool toDouble(std::string_view s, double& v) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v);
}
bool toInt(std::string_view s, long& v) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}
}  // namespace

core::Expected<SbplEnvironmentFile> parseSbplEnvironment(std::string_view text, const std::string& src) {
  const auto tokens = tokenize(text);
  std::size_t i = 0;
  auto at = [&](int line) { return src + ":" + std::to_string(line) + ": "; };
  auto numbers = [&](const Token& key, int count, std::vector<double>& out) -> core::Status {
    out.clear();
    for (int k = 0; k < count; ++k) {
      if (i >= tokens.size())
        return core::makeError(at(key.line) + "'" + std::string(key.text) + "' expects " + std::to_string(count) +
                               " numbers, the file ends after " + std::to_string(k));
      double v;
      if (!toDouble(tokens[i].text, v))
        return core::makeError(at(tokens[i].line) + "'" + std::string(key.text) + "' value " + std::to_string(k + 1) +
                               ": expected a finite number, got '" + std::string(tokens[i].text) + "'");
      out.push_back(v);
      ++i;
    }
    return core::Ok{};
  };
  SbplEnvironmentFile env;
  env.source = src;
  long width = -1, height = -1;
  double cellSize = -1;
  bool haveStart = false, haveGoal = false, haveEnv = false;
  std::vector<double> v;
  while (i < tokens.size()) {
    const Token key = tokens[i++];
    const std::string k(key.text);
    if (k == "discretization(cells):") {
      if (auto s = numbers(key, 2, v); !s) return s.error();
      // Checked as doubles first: converting one beyond long's range is undefined (found by fuzzing).
      // The limit is every grid's from a file (far more than any SBPL environment: cubicle has 206,228).
      if (!(v[0] >= 1 && v[1] >= 1) || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
        return core::makeError(at(key.line) + "discretization(cells): expected two positive integers, got " +
                               core::formatG(v[0], 17) + " " + core::formatG(v[1], 17));
      if (const std::string p = core::gridCellLimitProblem(v[0], v[1]); !p.empty())
        return core::makeError(at(key.line) + "discretization(cells): " + p);
      width = static_cast<long>(v[0]);
      height = static_cast<long>(v[1]);
    } else if (k == "NumThetaDirs:") {
      if (auto s = numbers(key, 1, v); !s) return s.error();
      if (!(v[0] >= 1 && v[0] <= kMaxSbplThetaDirs) || v[0] != std::floor(v[0]))
        return core::makeError(at(key.line) + "NumThetaDirs: expected an integer in [1, " +
                               std::to_string(kMaxSbplThetaDirs) + "], got " + std::to_string(v[0]));
      env.numThetaDirs = static_cast<int>(v[0]);
    } else if (k == "obsthresh:" || k == "cost_inscribed_thresh:" || k == "cost_possibly_circumscribed_thresh:") {
      if (auto s = numbers(key, 1, v); !s) return s.error();
      if (v[0] < 0 || v[0] > 255) return core::makeError(at(key.line) + k + " expected 0..255, got " + std::to_string(v[0]));
      (k == "obsthresh:" ? env.params.obstacleThreshold
       : k == "cost_inscribed_thresh:" ? env.params.inscribedThreshold
                                       : env.params.possiblyCircumscribedThreshold) = static_cast<float>(v[0]);
    } else if (k == "cellsize(meters):") {
      if (auto s = numbers(key, 1, v); !s) return s.error();
      cellSize = v[0];
      if (!(cellSize > 0)) return core::makeError(at(key.line) + "cellsize(meters): expected > 0, got " + std::to_string(cellSize));
    } else if (k == "nominalvel(mpersecs):") {
      if (auto s = numbers(key, 1, v); !s) return s.error();
      if (!(v[0] > 0)) return core::makeError(at(key.line) + "nominalvel(mpersecs): expected > 0, got " + std::to_string(v[0]));
      env.params.nominalVelocity_mps = v[0];
    } else if (k == "timetoturn45degsinplace(secs):") {
      if (auto s = numbers(key, 1, v); !s) return s.error();
      if (!(v[0] > 0))
        return core::makeError(at(key.line) + "timetoturn45degsinplace(secs): expected > 0, got " + std::to_string(v[0]));
      env.params.timeToTurn45_s = v[0];
    } else if (k == "start(meters,rads):" || k == "end(meters,rads):") {
      if (auto s = numbers(key, 3, v); !s) return s.error();
      (k == "start(meters,rads):" ? env.start : env.goal) = core::Pose2{v[0], v[1], v[2]};
      (k == "start(meters,rads):" ? haveStart : haveGoal) = true;
    } else if (k == "environment:") {
      if (width < 0 || cellSize < 0)
        return core::makeError(at(key.line) + "'environment:' must come after 'discretization(cells):' and 'cellsize(meters):'");
      core::GridGeometry geo{static_cast<int>(width), static_cast<int>(height), cellSize, {0.0, 0.0}};
      env.costs = std::make_shared<core::CostGrid>(geo, 0.0f);
      const std::size_t cells = geo.cellCount();
      for (std::size_t c = 0; c < cells; ++c) {
        if (i >= tokens.size())
          return core::makeError(src + ": environment: expected " + std::to_string(width) + " x " + std::to_string(height) +
                                 " = " + std::to_string(cells) + " cell values, the file ends after " + std::to_string(c) +
                                 " (row " + std::to_string(c / static_cast<std::size_t>(width)) + ")");
        long value;
        if (!toInt(tokens[i].text, value) || value < 0 || value > 255)
          return core::makeError(at(tokens[i].line) + "environment: cell (" + std::to_string(c % static_cast<std::size_t>(width)) +
                                 ", " + std::to_string(c / static_cast<std::size_t>(width)) +
                                 "): expected an integer 0..255, got '" + std::string(tokens[i].text) + "'");
        (*env.costs)[c] = static_cast<float>(value);
        ++i;
      }
      haveEnv = true;
      if (i < tokens.size())
        return core::makeError(at(tokens[i].line) + "unexpected '" + std::string(tokens[i].text) + "' after the " +
                               std::to_string(cells) + " environment values");
    } else {
      return core::makeError(at(key.line) + "unknown key '" + k +
                             "' (expected discretization(cells):, NumThetaDirs:, obsthresh:, cost_inscribed_thresh:, "
                             "cost_possibly_circumscribed_thresh:, cellsize(meters):, nominalvel(mpersecs):, "
                             "timetoturn45degsinplace(secs):, start(meters,rads):, end(meters,rads): or environment:)");
    }
  }
  if (!haveEnv) return core::makeError(src + ": missing 'environment:' section");
  if (!haveStart) return core::makeError(src + ": missing 'start(meters,rads):'");
  if (!haveGoal) return core::makeError(src + ": missing 'end(meters,rads):'");
  return env;
}

core::Expected<SbplEnvironmentFile> readSbplEnvironment(const std::string& path) {
  auto text = core::readFile(path);
  if (!text) return text.error();
  return parseSbplEnvironment(*text, path);
}

}  // namespace latnav::lattice
