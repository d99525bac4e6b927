#include "latnav/primitives/Nav2LatticeFormat.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/JsonNesting.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/core/Version.hpp"

namespace latnav::primitives {

namespace {

using Json = nlohmann::json;

//! Upper bound on num_of_headings: keeps a corrupt header from allocating gigabytes.
constexpr int kMaxHeadings = 1 << 16;
//! How far a last pose may lie off the grid, and trajectory_length off the poses' length [m].
constexpr double kGridTolerance_m = 1e-3;
constexpr double kLengthTolerance_m = 1e-3;
//! Nav2 generator inputs that a MotionPrimitiveSet does not carry; written as Nav2's defaults.
constexpr int kNav2StoppingThreshold = 5;
constexpr double kNav2TrajectoryDistinctnessRatio = 0.9;

//! Thrown inside this file only; parseNav2Lattice turns it into an Error.
struct ParseFailure {
  std::string message;
};

//! Six significant digits, as MotionPrimitiveSet::validate() prints numbers.

//! A JSON value for "got ..." in messages: compact, cut at 80 characters, with its type.
std::string describe(const Json& v) {
  std::string text = v.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return text + " (" + v.type_name() + ")";
}

std::string join(const std::string& path, const char* key) {
  return path.empty() ? std::string(key) : path + "." + key;
}

class Nav2Parser {
 public:
  explicit Nav2Parser(const std::string& source) : source_(source) {}

  MotionPrimitiveSet parse(std::string_view text) {
    if (const auto deep = core::jsonNestingExcess(text))
      throw ParseFailure{source_ + ":" + std::to_string(deep->line) + ":" + std::to_string(deep->column) +
                         ": JSON nested deeper than " + std::to_string(core::kMaxJsonDepth) +
                         " levels (a Nav2 lattice file nests 4)"};
    Json root;
    try {
      root = Json::parse(text.begin(), text.end());
    } catch (const Json::parse_error& e) {
      // e.what() is "[json.exception.parse_error.101] parse error at line 3, column 5: ...".
      std::string what = e.what();
      if (const std::size_t close = what.find("] "); what.starts_with("[json.") && close != std::string::npos)
        what = what.substr(close + 2);
      throw ParseFailure{source_ + ": invalid JSON: " + what};
    }
    if (!root.is_object()) fail("", "expected a JSON object at the top level, got " + describe(root));

    const Json& meta = object(root, "", "lattice_metadata");
    const std::string metaPath = "lattice_metadata";
    const std::string motionModel = string(meta, metaPath, "motion_model");
    if (motionModel != "diff" && motionModel != "ackermann" && motionModel != "omni")
      fail(join(metaPath, "motion_model"), "expected \"diff\", \"ackermann\" or \"omni\", got \"" + motionModel + "\"");
    const double turningRadius = number(meta, metaPath, "turning_radius");
    if (turningRadius < 0)
      fail(join(metaPath, "turning_radius"), "expected a radius >= 0 [m], got " + core::formatG(turningRadius));
    const double resolution = number(meta, metaPath, "grid_resolution");
    if (!(resolution > 0))
      fail(join(metaPath, "grid_resolution"), "expected a resolution > 0 [m], got " + core::formatG(resolution));
    const int headingCount = integer(meta, metaPath, "num_of_headings");
    if (headingCount < 1 || headingCount > kMaxHeadings)
      fail(join(metaPath, "num_of_headings"),
           "expected a count in [1, " + std::to_string(kMaxHeadings) + "], got " + std::to_string(headingCount));
    const HeadingSet headings = headingAngles(meta, metaPath, headingCount);

    const Json& list = array(root, "", "primitives");
    const int declared = integer(meta, metaPath, "number_of_trajectories");
    if (declared < 0 || static_cast<std::size_t>(declared) != list.size())
      fail(join(metaPath, "number_of_trajectories"),
           "says " + std::to_string(declared) + " but primitives has " + std::to_string(list.size()) + " entries");

    std::vector<MotionPrimitive> primitives;
    primitives.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) primitives.push_back(primitive(list[i], i, headings, resolution));

    MotionPrimitiveSet set(resolution, headings, std::move(primitives));
    set.minTurningRadius_m = turningRadius;
    set.motionModel = motionModel;
    set.source = source_;
    const core::Status valid = set.validate();
    if (!valid) throw ParseFailure{withJsonPath(valid.error().message)};
    return set;
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw ParseFailure{source_ + ": " + (path.empty() ? std::string() : path + ": ") + what};
  }

  const Json& member(const Json& obj, const std::string& path, const char* key) const {
    const auto it = obj.find(key);
    if (it == obj.end())
      fail(path, std::string("missing key '") + key + "'" + (path.empty() ? " at the top level" : ""));
    return *it;
  }

  const Json& object(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = member(obj, path, key);
    if (!v.is_object()) fail(join(path, key), "expected an object, got " + describe(v));
    return v;
  }

  const Json& array(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = member(obj, path, key);
    if (!v.is_array()) fail(join(path, key), "expected an array, got " + describe(v));
    return v;
  }

  std::string string(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = member(obj, path, key);
    if (!v.is_string()) fail(join(path, key), "expected a string, got " + describe(v));
    return v.get<std::string>();
  }

  bool boolean(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = member(obj, path, key);
    if (!v.is_boolean()) fail(join(path, key), "expected true or false, got " + describe(v));
    return v.get<bool>();
  }

  double number(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = member(obj, path, key);
    if (!v.is_number()) fail(join(path, key), "expected a number, got " + describe(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(join(path, key), "expected a finite number, got " + describe(v));
    return d;
  }

  //! An integer, also written as an integral float (3.0).
  int integer(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = member(obj, path, key);
    constexpr double kMin = std::numeric_limits<int>::min();
    constexpr double kMax = std::numeric_limits<int>::max();
    const double d = v.is_number() ? v.get<double>() : 0.5;
    if (!v.is_number() || d != std::floor(d) || d < kMin || d > kMax)
      fail(join(path, key), "expected an integer, got " + describe(v));
    return static_cast<int>(d);
  }

  HeadingSet headingAngles(const Json& meta, const std::string& metaPath, int count) const {
    const std::string path = join(metaPath, "heading_angles");
    const Json& list = array(meta, metaPath, "heading_angles");
    if (list.size() != static_cast<std::size_t>(count))
      fail(metaPath, "num_of_headings is " + std::to_string(count) + " but heading_angles has " +
                         std::to_string(list.size()) + " entries");
    std::vector<double> angles;
    angles.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string at = path + "[" + std::to_string(i) + "]";
      if (!list[i].is_number() || !std::isfinite(list[i].get<double>()))
        fail(at, "expected an angle [rad], got " + describe(list[i]));
      // Tables in (-pi, pi] are the same headings; the set keeps [0, 2pi).
      const double a = core::normalizeAnglePositive(list[i].get<double>());
      if (!angles.empty() && a <= angles.back())
        fail(at, "expected headings in increasing order (modulo 2pi), got " + core::formatG(list[i].get<double>()) + " after " +
                     core::formatG(angles.back()));
      angles.push_back(a);
    }
    core::Expected<HeadingSet> headings = HeadingSet::fromAngles(std::move(angles));
    if (!headings) fail(path, headings.error().message);
    return std::move(headings).value();
  }

  MotionPrimitive primitive(const Json& entry, std::size_t index, const HeadingSet& headings, double resolution) {
    const std::string path = "primitives[" + std::to_string(index) + "]";
    if (!entry.is_object()) fail(path, "expected an object, got " + describe(entry));
    MotionPrimitive p;
    p.id = integer(entry, path, "trajectory_id");
    const int n = headings.count();
    p.startHeading = integer(entry, path, "start_angle_index");
    if (p.startHeading < 0 || p.startHeading >= n)
      fail(path,
           "start_angle_index " + std::to_string(p.startHeading) + " out of range [0, " + std::to_string(n) + ")");
    const std::string name =
        path + " (trajectory_id " + std::to_string(p.id) + ", start heading " + std::to_string(p.startHeading) + ")";
    const auto [it, inserted] = firstIndexOf_.try_emplace({p.startHeading, p.id}, index);
    if (!inserted)
      fail(name, "duplicate trajectory_id " + std::to_string(p.id) + " for start heading " +
                     std::to_string(p.startHeading) + " (first at primitives[" + std::to_string(it->second) + "])");
    origins_.push_back({p.id, p.startHeading, index});
    p.endHeading = integer(entry, path, "end_angle_index");
    if (p.endHeading < 0 || p.endHeading >= n)
      fail(name, "end_angle_index " + std::to_string(p.endHeading) + " out of range [0, " + std::to_string(n) + ")");
    p.nav2LeftTurn = boolean(entry, path, "left_turn");
    p.turningRadius_m = number(entry, path, "trajectory_radius");
    const double statedLength = number(entry, path, "trajectory_length");
    p.nav2ArcLength_m = number(entry, path, "arc_length");
    p.nav2StraightLength_m = number(entry, path, "straight_length");

    const Json& poses = array(entry, path, "poses");
    if (poses.empty()) fail(path + ".poses", "expected at least one pose [x, y, yaw], got []");
    p.poses.reserve(poses.size() + 1);
    p.poses.push_back({0.0, 0.0, headings.angle(p.startHeading)});
    for (std::size_t j = 0; j < poses.size(); ++j) {
      const Json& q = poses[j];
      const bool ok = q.is_array() && q.size() == 3 && std::all_of(q.begin(), q.end(), [](const Json& v) {
                        return v.is_number() && std::isfinite(v.get<double>());
                      });
      if (!ok) fail(path + ".poses[" + std::to_string(j) + "]", "expected [x, y, yaw] numbers, got " + describe(q));
      p.poses.push_back({q[0].get<double>(), q[1].get<double>(), q[2].get<double>()});
    }

    const core::Pose2& last = p.poses.back();
    const double cx = std::round(last.x / resolution);
    const double cy = std::round(last.y / resolution);
    if (std::fabs(cx) > kMaxCells || std::fabs(cy) > kMaxCells)
      fail(name, "last pose (" + core::formatG(last.x) + ", " + core::formatG(last.y) + ") is more than " + std::to_string(kMaxCells) +
                     " cells from the start");
    p.dx = static_cast<int>(cx);
    p.dy = static_cast<int>(cy);
    const double off = std::hypot(last.x - p.dx * resolution, last.y - p.dy * resolution);
    if (off > kGridTolerance_m)
      fail(name, "last pose (" + core::formatG(last.x) + ", " + core::formatG(last.y) + ") is not on the " + core::formatG(resolution) +
                     " m grid: the nearest cell (" + std::to_string(p.dx) + ", " + std::to_string(p.dy) + ") is at (" +
                     core::formatG(p.dx * resolution) + ", " + core::formatG(p.dy * resolution) + "), " + core::formatG(off) + " m away (tolerance " +
                     core::formatG(kGridTolerance_m) + " m)");

    computeDerivedFields(p);
    if (std::fabs(p.length_m - statedLength) > kLengthTolerance_m)
      fail(name, "trajectory_length says " + core::formatG(statedLength) + " m but the poses are " + core::formatG(p.length_m) +
                     " m long (from the origin through the last pose; tolerance " + core::formatG(kLengthTolerance_m) + " m)");
    return p;
  }

  //! validate() names a primitive as "<source>: primitive <id> (start heading <h>): ...";
  //! name it by its place in the JSON instead, as every other message does.
  std::string withJsonPath(const std::string& message) const {
    for (const Origin& o : origins_) {
      const std::string prefix =
          source_ + ": primitive " + std::to_string(o.id) + " (start heading " + std::to_string(o.startHeading) + "):";
      if (message.starts_with(prefix))
        return source_ + ": primitives[" + std::to_string(o.index) + "] (trajectory_id " + std::to_string(o.id) +
               ", start heading " + std::to_string(o.startHeading) + "):" + message.substr(prefix.size());
    }
    return message;
  }

  //! End offsets beyond this are corrupt data, not a lattice (and would overflow int).
  static constexpr double kMaxCells = 1e8;

  struct Origin {
    int id = 0;
    int startHeading = 0;
    std::size_t index = 0;
  };

  const std::string& source_;
  std::map<std::pair<int, int>, std::size_t> firstIndexOf_;  // (start heading, id) -> index
  std::vector<Origin> origins_;
};

std::string todayUtc() {
  const auto today = std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
  const std::chrono::year_month_day ymd{today};
  std::array<char, 16> buf{};
  std::snprintf(buf.data(), buf.size(), "%04d-%02u-%02u", static_cast<int>(ymd.year()),
                static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()));
  return buf.data();
}

//! Nav2's motion_model for a set that does not say (one from SBPL or the generator).
std::string guessMotionModel(const MotionPrimitiveSet& set) {
  bool inPlace = false;
  for (const MotionPrimitive& p : set.all()) {
    if (p.kind == PrimitiveKind::Sideways) return "omni";
    if (p.kind == PrimitiveKind::TurnInPlace) inPlace = true;
  }
  return inPlace ? "diff" : "ackermann";
}

double signedTurn(const MotionPrimitive& p) {
  double turn = 0.0;
  for (std::size_t i = 1; i < p.poses.size(); ++i)
    turn += core::normalizeAngle(p.poses[i].theta - p.poses[i - 1].theta);
  return turn;
}

std::string lowercaseExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

core::Error unknownExtension(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return core::makeError(path + ": unknown primitive file extension " +
                         (ext.empty() ? std::string("(none)") : "'" + ext + "'") +
                         ": expected .mprim (SBPL) or .json (Nav2 lattice)");
}

}  // namespace

core::Expected<MotionPrimitiveSet> parseNav2Lattice(std::string_view text, const std::string& sourceName) {
  try {
    Nav2Parser parser(sourceName);
    return parser.parse(text);
  } catch (const ParseFailure& failure) {
    return core::makeError(failure.message);
  } catch (const std::exception& e) {  // nlohmann or bad_alloc: never let a library exception escape
    return core::makeError(sourceName + ": " + e.what());
  }
}

core::Expected<MotionPrimitiveSetPtr> readNav2LatticeFile(const std::string& path) {
  core::Expected<std::string> text = core::readFile(path);
  if (!text) return text.error();
  core::Expected<MotionPrimitiveSet> set = parseNav2Lattice(*text, path);
  if (!set) return set.error();
  return std::make_shared<const MotionPrimitiveSet>(std::move(set).value());
}

std::string formatNav2Lattice(const MotionPrimitiveSet& set) {
  using OrderedJson = nlohmann::ordered_json;
  OrderedJson meta;
  meta["motion_model"] = set.motionModel.empty() ? guessMotionModel(set) : set.motionModel;
  meta["turning_radius"] = set.minTurningRadius_m.value_or(0.0);
  meta["grid_resolution"] = set.resolution();
  meta["stopping_threshold"] = kNav2StoppingThreshold;
  meta["num_of_headings"] = set.headingCount();
  meta["trajectory_distinctness_ratio"] = kNav2TrajectoryDistinctnessRatio;
  meta["heading_angles"] = set.headings().angles();
  meta["number_of_trajectories"] = set.size();

  OrderedJson primitives = OrderedJson::array();
  for (const MotionPrimitive& p : set.all()) {
    double arc = p.nav2ArcLength_m;
    double straight = p.nav2StraightLength_m;
    bool left = p.nav2LeftTurn;
    if (arc == 0.0 && straight == 0.0 && p.length_m > 1e-9) {  // no Nav2 fields: derive them
      const bool turns = p.turn_rad > 1e-6;
      arc = turns ? p.length_m : 0.0;
      straight = turns ? 0.0 : p.length_m;
      left = signedTurn(p) > 0;
    }
    OrderedJson poses = OrderedJson::array();
    for (std::size_t i = 1; i < p.poses.size(); ++i)  // Nav2 leaves out the origin pose
      poses.push_back({p.poses[i].x, p.poses[i].y, p.poses[i].theta});
    OrderedJson entry;
    entry["trajectory_id"] = p.id;
    entry["start_angle_index"] = p.startHeading;
    entry["end_angle_index"] = p.endHeading;
    entry["left_turn"] = left;
    entry["trajectory_radius"] = std::fabs(p.turningRadius_m);  // SBPL signs it by turn direction
    entry["trajectory_length"] = p.length_m;
    entry["arc_length"] = arc;
    entry["straight_length"] = straight;
    entry["poses"] = std::move(poses);
    primitives.push_back(std::move(entry));
  }

  OrderedJson root;
  root["version"] = 1.0;
  root["date_generated"] = todayUtc();
  root["generator"] = std::string("latnav ") + kVersion;
  root["lattice_metadata"] = std::move(meta);
  root["primitives"] = std::move(primitives);
  return root.dump(1, '\t', false, OrderedJson::error_handler_t::replace) + "\n";
}

core::Status writeNav2LatticeFile(const MotionPrimitiveSet& set, const std::string& path) {
  const core::Status valid = set.validate();
  if (!valid) return core::makeError("not writing '" + path + "': " + valid.error().message);
  return core::writeFileAtomic(path, formatNav2Lattice(set));
}

core::Expected<MotionPrimitiveSetPtr> readPrimitiveFile(const std::string& path) {
  const std::string ext = lowercaseExtension(path);
  if (ext == ".mprim") return readMprimFile(path);
  if (ext == ".json") return readNav2LatticeFile(path);
  return unknownExtension(path);
}

core::Status writePrimitiveFile(const MotionPrimitiveSet& set, const std::string& path) {
  const std::string ext = lowercaseExtension(path);
  if (ext == ".mprim") return writeMprimFile(set, path);
  if (ext == ".json") return writeNav2LatticeFile(set, path);
  return unknownExtension(path);
}

}  // namespace latnav::primitives
