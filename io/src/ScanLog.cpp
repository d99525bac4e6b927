#include "latnav/io/ScanLog.hpp"

#include <zlib.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <system_error>

#include "latnav/core/AtomicFile.hpp"
#include "TextLines.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::io {

namespace {
// Sensor positions: UTM-scale coordinates fit; anything beyond is a corrupted number.
constexpr double kMaxScanCoordinate_m = 1e7;
constexpr const char* kCoordinateText = "a finite position in metres within +-1e7";
}  // namespace

namespace {

constexpr double kDegree = core::kPi / 180.0;
constexpr long kMaxBeams = 1'000'000;  // more beams than any real scanner: a corrupt count

std::string quoted(std::string_view s) { return detail::quoted(s, 40); }

using detail::splitWhitespace;

void splitOn(std::string_view text, char sep, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = text.find(sep, b);
    if (e == std::string_view::npos) {
      out.push_back(text.substr(b));
      return;
    }
    out.push_back(text.substr(b, e - b));
    b = e + 1;
  }
}

using core::parseNumber;


// One CARMEN line being parsed: knows where it is, so every error names the place.
class LineParser {
 public:
  LineParser(const std::string& source, std::size_t lineNo, const std::vector<std::string_view>& tokens)
      : source_(source), lineNo_(lineNo), tokens_(tokens) {}

  std::string where() const { return source_ + ":" + std::to_string(lineNo_) + ": " + std::string(tokens_[0]); }

  core::Error error(std::size_t token, const std::string& field, const std::string& expected) const {
    const std::string actual = token < tokens_.size()
                                   ? quoted(tokens_[token])
                                   : "the end of the line after " + std::to_string(tokens_.size()) + " tokens";
    return core::makeError(where() + " field '" + field + "' (token " + std::to_string(token + 1) + "): expected " +
                           expected + ", got " + actual);
  }
  core::Error countError(std::size_t needed, const std::string& layout) const {
    return core::makeError(where() + ": expected " + std::to_string(needed) + " tokens (" + layout + "), got " +
                           std::to_string(tokens_.size()));
  }

  bool integer(std::size_t token, long& out) const { return token < tokens_.size() && parseNumber(tokens_[token], out); }
  bool number(std::size_t token, double& out) const { return token < tokens_.size() && parseNumber(tokens_[token], out); }
  bool finite(std::size_t token, double& out) const { return number(token, out) && std::isfinite(out); }
  bool coordinate(std::size_t token, double& out) const { return finite(token, out) && std::abs(out) <= kMaxScanCoordinate_m; }
  // A range: >= 0, or inf / nan for no return.
  bool range(std::size_t token, float& out) const {
    return token < tokens_.size() && parseNumber(tokens_[token], out) && !(out < 0.0f);
  }
  std::size_t size() const { return tokens_.size(); }

 private:
  const std::string& source_;
  std::size_t lineNo_;
  const std::vector<std::string_view>& tokens_;
};

std::string rangeField(std::size_t i) { return "r_" + std::to_string(i + 1); }

core::Expected<LaserScan> parseFlaser(const LineParser& p, double maxRange_m) {
  long n = 0;
  if (!p.integer(1, n) || n < 0 || n > kMaxBeams)
    return p.error(1, "num_readings", "a beam count in [0, " + std::to_string(kMaxBeams) + "]");
  const auto beams = static_cast<std::size_t>(n);
  static const char* const kTail[] = {"x", "y", "theta", "odom_x", "odom_y", "odom_theta",
                                      "ipc_timestamp", "hostname", "logger_timestamp"};
  const std::size_t needed = 2 + beams + 9;
  const std::string layout = "FLASER n, " + std::to_string(beams) +
                             " ranges, x y theta odom_x odom_y odom_theta ipc_timestamp hostname logger_timestamp";
  if (p.size() < needed) {
    const std::size_t missing = p.size();
    const std::string field = missing < 2 + beams ? rangeField(missing - 2) : kTail[missing - 2 - beams];
    return p.error(missing, field, std::to_string(needed) + " tokens (" + layout + ")");
  }
  if (p.size() > needed) return p.countError(needed, layout);
  LaserScan s;
  s.ranges_m.resize(beams);
  for (std::size_t i = 0; i < beams; ++i)
    if (!p.range(2 + i, s.ranges_m[i])) return p.error(2 + i, rangeField(i), "a range in metres >= 0 (inf or nan: no return)");
  const std::size_t t = 2 + beams;
  double pose[6];
  for (std::size_t k = 0; k < 6; ++k) {
    const bool angle = k == 2 || k == 5;
    if (angle ? !p.finite(t + k, pose[k]) : !p.coordinate(t + k, pose[k]))
      return p.error(t + k, kTail[k], angle ? "a finite angle" : kCoordinateText);
  }
  if (!p.finite(t + 6, s.time_s)) return p.error(t + 6, "ipc_timestamp", "a finite time in seconds");
  double loggerTime = 0.0;
  if (!p.finite(t + 8, loggerTime)) return p.error(t + 8, "logger_timestamp", "a finite time in seconds");
  s.sensorPose = {pose[0], pose[1], pose[2]};
  s.angleMin_rad = -core::kPi / 2.0;
  if (beams == 180 || beams == 181) s.angleIncrement_rad = kDegree;
  else if (beams == 360 || beams == 361) s.angleIncrement_rad = 0.5 * kDegree;
  else s.angleIncrement_rad = beams > 1 ? core::kPi / static_cast<double>(beams - 1) : 0.0;
  s.rangeMax_m = maxRange_m;
  return s;
}

core::Expected<LaserScan> parseRobotLaser(const LineParser& p, double overrideMax_m) {
  long laserType = 0, remissionMode = 0;
  if (!p.integer(1, laserType)) return p.error(1, "laser_type", "an integer");
  double startAngle = 0, fov = 0, resolution = 0, maxRange = 0, accuracy = 0;
  if (!p.finite(2, startAngle)) return p.error(2, "start_angle", "a finite angle in radians");
  if (!p.finite(3, fov)) return p.error(3, "field_of_view", "a finite angle in radians");
  if (!p.finite(4, resolution)) return p.error(4, "angular_resolution", "a finite angle in radians");
  if (!p.finite(5, maxRange) || !(maxRange > 0)) return p.error(5, "maximum_range", "a range in metres > 0");
  if (!p.finite(6, accuracy)) return p.error(6, "accuracy", "a finite number");
  if (!p.integer(7, remissionMode)) return p.error(7, "remission_mode", "an integer");
  long n = 0;
  if (!p.integer(8, n) || n < 0 || n > kMaxBeams)
    return p.error(8, "num_readings", "a beam count in [0, " + std::to_string(kMaxBeams) + "]");
  const auto beams = static_cast<std::size_t>(n);
  LaserScan s;
  s.ranges_m.resize(beams);
  for (std::size_t i = 0; i < beams; ++i)
    if (!p.range(9 + i, s.ranges_m[i])) return p.error(9 + i, rangeField(i), "a range in metres >= 0 (inf or nan: no return)");
  const std::size_t r = 9 + beams;
  long m = 0;
  if (!p.integer(r, m) || m < 0 || m > kMaxBeams)
    return p.error(r, "num_remissions", "a remission count in [0, " + std::to_string(kMaxBeams) + "]");
  const auto remissions = static_cast<std::size_t>(m);
  static const char* const kTail[] = {"laser_pose_x", "laser_pose_y", "laser_pose_theta", "robot_pose_x",
                                      "robot_pose_y", "robot_pose_theta", "laser_tv", "laser_rv",
                                      "forward_safety_dist", "side_safety_dist", "turn_axis", "ipc_timestamp",
                                      "hostname", "logger_timestamp"};
  const std::size_t t = r + 1 + remissions;
  const std::size_t needed = t + 14;
  const std::string layout = "ROBOTLASER1 with " + std::to_string(beams) + " ranges and " + std::to_string(remissions) +
                             " remissions, then laser pose, robot pose, tv rv, safety distances, turn_axis, "
                             "ipc_timestamp hostname logger_timestamp";
  // Remissions are not kept, but a NaN or infinite one is a corrupted line all the same.
  for (std::size_t k = 0; k < remissions; ++k) {
    double v = 0;
    if (!p.finite(r + 1 + k, v)) return p.error(r + 1 + k, "remission_" + std::to_string(k + 1), "a finite number");
  }
  if (p.size() < needed) return p.error(p.size(), kTail[p.size() - t], std::to_string(needed) + " tokens (" + layout + ")");
  if (p.size() > needed) return p.countError(needed, layout);
  double v[11];
  for (std::size_t k = 0; k < 11; ++k) {
    const bool position = k == 0 || k == 1 || k == 3 || k == 4;
    if (position ? !p.coordinate(t + k, v[k]) : !p.finite(t + k, v[k]))
      return p.error(t + k, kTail[k], position ? kCoordinateText : "a finite number");
  }
  if (!p.finite(t + 11, s.time_s)) return p.error(t + 11, "ipc_timestamp", "a finite time in seconds");
  double loggerTime = 0.0;
  if (!p.finite(t + 13, loggerTime)) return p.error(t + 13, "logger_timestamp", "a finite time in seconds");
  s.sensorPose = {v[0], v[1], v[2]};
  s.angleMin_rad = startAngle;
  s.angleIncrement_rad = resolution;
  s.rangeMax_m = overrideMax_m > 0 ? overrideMax_m : maxRange;
  return s;
}

bool sameRanges(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

}  // namespace

bool LaserScan::operator==(const LaserScan& o) const {
  return time_s == o.time_s && sensorPose.x == o.sensorPose.x && sensorPose.y == o.sensorPose.y &&
         sensorPose.theta == o.sensorPose.theta && angleMin_rad == o.angleMin_rad &&
         angleIncrement_rad == o.angleIncrement_rad && rangeMax_m == o.rangeMax_m && sameRanges(ranges_m, o.ranges_m);
}

core::Expected<std::string> readMaybeCompressedFile(const std::string& path) {
  errno = 0;
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) {
    const int e = errno;
    return core::makeError(path + ": cannot open (" + (e != 0 ? std::strerror(e) : "out of memory") + ")");
  }
  std::string out;
  std::array<char, 1 << 16> buf{};
  for (;;) {
    const int n = gzread(f, buf.data(), static_cast<unsigned>(buf.size()));
    if (n < 0) {
      int code = 0;
      const std::string why = gzerror(f, &code);
      gzclose(f);
      return core::makeError(path + ": cannot read (" + (code == Z_ERRNO ? std::strerror(errno) : why) + ")");
    }
    if (n == 0) break;
    out.append(buf.data(), static_cast<std::size_t>(n));
  }
  gzclose(f);
  return out;
}

core::Expected<ScanLogData> parseCarmenLog(std::string_view text, const std::string& source,
                                           const CarmenReadOptions& options) {
  if (!(options.maxRange_m >= 0) || !std::isfinite(options.maxRange_m))
    return core::makeError(source + ": max range: expected a range in metres >= 0 (0: the log's), got " +
                           std::to_string(options.maxRange_m));
  ScanLogData log;
  log.source = source;
  double flaserMax_m = kDefaultCarmenMaxRange_m;
  std::vector<std::string_view> tokens;
  std::size_t lineNo = 0;
  std::size_t pos = 0;
  std::string_view line;
  while (detail::nextLine(text, pos, lineNo, line)) {
    splitWhitespace(line, tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const LineParser p(source, lineNo, tokens);
    if (tokens[0] == "FLASER") {
      auto s = parseFlaser(p, options.maxRange_m > 0 ? options.maxRange_m : flaserMax_m);
      if (!s) return s.error();
      log.scans.push_back(std::move(*s));
    } else if (tokens[0] == "ROBOTLASER1") {
      auto s = parseRobotLaser(p, options.maxRange_m);
      if (!s) return s.error();
      log.scans.push_back(std::move(*s));
    } else {
      if (tokens[0] == "PARAM" && tokens.size() >= 3 && tokens[1] == "robot_front_laser_max") {
        double v = 0;
        if (!p.finite(2, v) || !(v > 0)) return p.error(2, "robot_front_laser_max", "a range in metres > 0");
        flaserMax_m = v;
      }
      ++log.skippedLines;
    }
  }
  return log;
}

core::Expected<ScanLogData> readCarmenLog(const std::string& path, const CarmenReadOptions& options) {
  auto text = readMaybeCompressedFile(path);
  if (!text) return text.error();
  return parseCarmenLog(*text, path, options);
}

core::Expected<ScanLogData> parseScanCsv(std::string_view text, const std::string& source) {
  ScanLogData log;
  log.source = source;
  static const char* const kFields[] = {"t", "x", "y", "theta", "angle_min", "angle_increment", "range_max", "ranges"};
  std::vector<std::string_view> fields, ranges;
  std::size_t lineNo = 0, pos = 0;
  bool sawVersion = false, sawHeader = false;
  std::string_view line;
  while (detail::nextLine(text, pos, lineNo, line)) {
    const std::string at = source + ":" + std::to_string(lineNo) + ": ";
    if (!sawVersion) {
      if (line != kScanCsvVersionLine) {
        constexpr std::string_view kPrefix = "# latnav scan csv format_version ";
        if (line.substr(0, kPrefix.size()) == kPrefix)
          return core::makeError(at + "unsupported scan CSV version: expected format_version 1, got " +
                                 quoted(line.substr(kPrefix.size())));
        return core::makeError(at + "expected the version line " + quoted(kScanCsvVersionLine) + ", got " + quoted(line));
      }
      sawVersion = true;
      continue;
    }
    if (line.empty() || line[0] == '#') continue;
    if (!sawHeader) {
      if (line != kScanCsvHeader)
        return core::makeError(at + "expected the header " + quoted(kScanCsvHeader) + ", got " + quoted(line));
      sawHeader = true;
      continue;
    }
    splitOn(line, ',', fields);
    if (fields.size() != 8)
      return core::makeError(at + "expected 8 comma-separated fields (" + std::string(kScanCsvHeader) + "), got " +
                             std::to_string(fields.size()));
    double v[7];
    for (std::size_t k = 0; k < 7; ++k) {
      if (!parseNumber(fields[k], v[k]) || !std::isfinite(v[k]))
        return core::makeError(at + "field '" + kFields[k] + "' (column " + std::to_string(k + 1) +
                               "): expected a finite number, got " + quoted(fields[k]));
    }
    for (std::size_t k : {1u, 2u})
      if (std::abs(v[k]) > kMaxScanCoordinate_m)
        return core::makeError(at + "field '" + kFields[k] + "' (column " + std::to_string(k + 1) + "): expected " +
                               kCoordinateText + ", got " + quoted(fields[k]));
    if (!(v[6] > 0))
      return core::makeError(at + "field 'range_max' (column 7): expected a range in metres > 0, got " + quoted(fields[6]));
    LaserScan s;
    s.time_s = v[0];
    s.sensorPose = {v[1], v[2], v[3]};
    s.angleMin_rad = v[4];
    s.angleIncrement_rad = v[5];
    s.rangeMax_m = v[6];
    if (!fields[7].empty()) {
      splitOn(fields[7], ';', ranges);
      s.ranges_m.resize(ranges.size());
      for (std::size_t i = 0; i < ranges.size(); ++i)
        if (!parseNumber(ranges[i], s.ranges_m[i]) || s.ranges_m[i] < 0.0f)
          return core::makeError(at + "field 'ranges' (column 8), range " + std::to_string(i + 1) +
                                 ": expected a range in metres >= 0 (inf or nan: no return), got " + quoted(ranges[i]));
    }
    // A last row without its line end whose beam count differs from the row before: the file was
    // cut off mid-row (a copy or a write that did not finish), not a shorter scan.
    if (pos >= text.size() && !text.empty() && text.back() != '\n' && !log.scans.empty() &&
        log.scans.back().ranges_m.size() != s.ranges_m.size())
      return core::makeError(at + "the last row has " + std::to_string(s.ranges_m.size()) + " ranges where the row before has " +
                             std::to_string(log.scans.back().ranges_m.size()) +
                             " and no line end: the file looks cut off (expected complete rows, each ending in a newline)");
    log.scans.push_back(std::move(s));
  }
  if (!sawVersion) return core::makeError(source + ": empty file: expected the version line " + quoted(kScanCsvVersionLine));
  if (!sawHeader) return core::makeError(source + ": expected the header " + quoted(kScanCsvHeader) + ", got the end of the file");
  return log;
}

core::Expected<ScanLogData> readScanCsv(const std::string& path) {
  auto text = readMaybeCompressedFile(path);
  if (!text) return text.error();
  return parseScanCsv(*text, path);
}

std::string formatScanCsv(const ScanLogData& log) {
  std::string out;
  out.reserve(64 + log.scans.size() * 96 + (log.scans.empty() ? 0 : log.scans.size() * log.scans[0].ranges_m.size() * 6));
  out += kScanCsvVersionLine;
  out += "\n";
  out += kScanCsvHeader;
  out += "\n";
  for (const LaserScan& s : log.scans) {
    for (double v : {s.time_s, s.sensorPose.x, s.sensorPose.y, s.sensorPose.theta, s.angleMin_rad, s.angleIncrement_rad,
                     s.rangeMax_m}) {
      core::appendExact(out, v);
      out += ',';
    }
    for (std::size_t i = 0; i < s.ranges_m.size(); ++i) {
      if (i > 0) out += ';';
      core::appendExact(out, s.ranges_m[i]);
    }
    out += '\n';
  }
  return out;
}

core::Status writeScanCsv(const ScanLogData& log, const std::string& path) {
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    const LaserScan& s = log.scans[i];
    for (double v : {s.time_s, s.sensorPose.x, s.sensorPose.y, s.sensorPose.theta, s.angleMin_rad, s.angleIncrement_rad})
      if (!std::isfinite(v))
        return core::makeError(path + ": scan " + std::to_string(i + 1) + " of " + std::to_string(log.scans.size()) +
                               ": expected a finite time, pose and angles, got " + std::to_string(v));
    if (!(s.rangeMax_m > 0) || !std::isfinite(s.rangeMax_m))
      return core::makeError(path + ": scan " + std::to_string(i + 1) + " of " + std::to_string(log.scans.size()) +
                             ": expected a finite range max > 0, got " + std::to_string(s.rangeMax_m));
  }
  return core::writeFileAtomic(path, formatScanCsv(log));
}

core::Expected<ScanLogData> readScanLog(const std::string& path, const CarmenReadOptions& options) {
  if (!(options.maxRange_m >= 0) || !std::isfinite(options.maxRange_m))
    return core::makeError(path + ": max range: expected a range in metres >= 0 (0: the log's), got " +
                           std::to_string(options.maxRange_m));
  auto text = readMaybeCompressedFile(path);
  if (!text) return text.error();
  constexpr std::string_view kCsvPrefix = "# latnav scan csv";
  if (std::string_view(*text).substr(0, kCsvPrefix.size()) == kCsvPrefix) {
    auto log = parseScanCsv(*text, path);
    if (!log) return log;
    if (options.maxRange_m > 0)
      for (LaserScan& s : log->scans) s.rangeMax_m = options.maxRange_m;
    return log;
  }
  return parseCarmenLog(*text, path, options);
}

core::Expected<ScanLogData> readScanLogs(const std::vector<std::string>& paths, const CarmenReadOptions& options) {
  ScanLogData all;
  for (const std::string& path : paths) {
    auto log = readScanLog(path, options);
    if (!log) return log.error();
    all.source += (all.source.empty() ? "" : " + ") + log->source;
    all.skippedLines += log->skippedLines;
    all.scans.insert(all.scans.end(), std::make_move_iterator(log->scans.begin()),
                     std::make_move_iterator(log->scans.end()));
  }
  return all;
}

}  // namespace latnav::io
