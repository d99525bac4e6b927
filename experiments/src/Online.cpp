#include "latnav/experiments/Online.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/JsonNesting.hpp"
#include "latnav/core/Log.hpp"
#include "latnav/core/Metrics.hpp"
#include "latnav/core/PathTracker.hpp"
#include "latnav/experiments/SiteRobot.hpp"
#include "latnav/learn/Demonstration.hpp"
#include "latnav/learn/DemonstrationStore.hpp"
#include "latnav/learn/OnlineTrainer.hpp"
#include "latnav/learn/SiteFeatures.hpp"
#include "latnav/sim/Demonstrator.hpp"
#include "latnav/sim/Drive.hpp"

namespace latnav::experiments {

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::uint64_t subSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::vector<core::Point2> points(const std::vector<core::Pose2>& poses) {
  std::vector<core::Point2> out;
  out.reserve(poses.size());
  for (const auto& p : poses) out.push_back({p.x, p.y});
  return out;
}

double mhd(const core::Trajectory& a, const core::Trajectory& b) {
  return core::resampledModifiedHausdorff(a.poses, b.poses);
}

double headingTo(core::Point2 a, core::Point2 b) {
  return (a.x == b.x && a.y == b.y) ? 0.0 : std::atan2(b.y - a.y, b.x - a.x);
}

// ---- JSON fields -------------------------------------------------------------------------------

core::Error lineError(const std::string& source, std::size_t line, const std::string& what) {
  return core::makeError(source + ":" + std::to_string(line) + ": " + what);
}

core::Expected<double> number(const json& j, const char* key, const std::string& source, std::size_t line) {
  if (!j.contains(key)) return lineError(source, line, std::string("missing \"") + key + "\" (expected a number)");
  const auto& v = j.at(key);
  if (!v.is_number()) return lineError(source, line, std::string("\"") + key + "\": expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) return lineError(source, line, std::string("\"") + key + "\": expected a finite number, got " + v.dump());
  return x;
}

core::Expected<bool> trigger(const json& j, const char* key, const std::string& source, std::size_t line) {
  if (!j.contains(key)) return lineError(source, line, std::string("missing \"") + key + "\" (expected 0 or 1)");
  const auto& v = j.at(key);
  if (v.is_boolean()) return v.get<bool>();
  // As 64-bit: get<int>() would narrow 4294967297 to 1.
  if (v.is_number_integer() && (v.get<std::int64_t>() == 0 || v.get<std::int64_t>() == 1)) return v.get<std::int64_t>() == 1;
  return lineError(source, line, std::string("\"") + key + "\": expected 0 or 1 (or true / false), got " + v.dump());
}

core::Status onlyKeys(const json& j, std::initializer_list<const char*> keys, const std::string& source, std::size_t line) {
  for (const auto& item : j.items()) {
    const std::string& k = item.key();
    if (std::none_of(keys.begin(), keys.end(), [&](const char* x) { return k == x; }))
      return lineError(source, line, "unknown key \"" + k + "\"");
  }
  return core::Ok{};
}

// ---- maps --------------------------------------------------------------------------------------

//! The part of the whole-area maps on `g` (same resolution, origin on the same lattice).
perception::BinaryMaps cropMaps(const perception::BinaryMaps& maps, const core::GridGeometry& g) {
  perception::BinaryMaps out;
  for (const auto& [name, grid] : maps) {
    core::Grid<std::uint8_t> c(g, 0);
    const auto& src = grid.geometry();
    const int dx = static_cast<int>(std::lround((g.origin.x - src.origin.x) / src.resolution_m));
    const int dy = static_cast<int>(std::lround((g.origin.y - src.origin.y) / src.resolution_m));
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x)
        if (src.contains(x + dx, y + dy)) c(x, y) = grid(x + dx, y + dy);
    out[name] = std::move(c);
  }
  return out;
}

//! Tracks a path on the noise-free unicycle at `rate_hz`, appending its commands as samples.
//! Sample n is at t = n / rate_hz (no drift of the clock over a long stream).
void trackPath(const std::vector<core::Pose2>& path, bool left, bool right, const navstack::PathTrackerParams& params,
               double rate_hz, core::Pose2& pose, std::int64_t& n, std::vector<OperatorEvent>& out) {
  navstack::PathTracker tracker(params);
  if (!tracker.setPath(path)) return;
  double v = 0.0;
  const auto limit = static_cast<std::int64_t>(std::ceil(600.0 * rate_hz));
  for (std::int64_t k = 1; k <= limit; ++k, ++n) {
    const double t = static_cast<double>(n) / rate_hz, next = static_cast<double>(n + 1) / rate_hz;
    const auto c = tracker.update(pose, v, next - t);
    if (c.done) break;
    OperatorEvent e;
    e.t = t;
    e.left = left, e.right = right, e.v = c.v_mps, e.w = c.omega_radps;
    out.push_back(e);
    pose = integrateUnicycle(pose, e.v, e.w, next - t);
    v = e.v;
  }
}

}  // namespace

// ---- event stream ------------------------------------------------------------------------------

core::Expected<EventStream> parseEventStream(const std::string& text, const std::string& source) {
  EventStream s;
  std::istringstream in(text);
  std::string raw;
  std::size_t line = 0;
  bool header = false;
  double last = -std::numeric_limits<double>::infinity();
  std::size_t lastLine = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (raw.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (const auto deep = core::jsonNestingExcess(raw))
      return lineError(source, line, "JSON nested deeper than " + std::to_string(core::kMaxJsonDepth) + " levels (column " +
                                         std::to_string(deep->column) + "); an event nests at most 3");
    json j = json::parse(raw, nullptr, false);
    if (j.is_discarded()) return lineError(source, line, "not a JSON object: " + raw.substr(0, 80));
    if (!j.is_object()) return lineError(source, line, "expected a JSON object, got " + j.dump().substr(0, 80));
    if (!header) {
      if (!j.contains("format") || j.at("format") != "latnav_events")
        return lineError(source, line, "expected the header {\"format\": \"latnav_events\", \"format_version\": 1, ...}");
      if (auto k = onlyKeys(j, {"format", "format_version", "start"}, source, line); !k) return k.error();
      if (!j.contains("format_version") || !j.at("format_version").is_number_integer() ||
          j.at("format_version").get<std::int64_t>() != kEventFormatVersion)
        return lineError(source, line, "format_version: expected " + std::to_string(kEventFormatVersion) + ", got " +
                                           (j.contains("format_version") ? j.at("format_version").dump() : "none"));
      s.formatVersion = kEventFormatVersion;
      if (j.contains("start")) {
        const auto& st = j.at("start");
        if (!st.is_array() || st.size() != 3 || !std::all_of(st.begin(), st.end(), [](const json& x) { return x.is_number(); }))
          return lineError(source, line, "\"start\": expected [x, y, theta], got " + st.dump());
        s.start = {st[0].get<double>(), st[1].get<double>(), st[2].get<double>()};
        if (!std::isfinite(s.start.x) || !std::isfinite(s.start.y) || !std::isfinite(s.start.theta))
          return lineError(source, line, "\"start\": expected finite numbers, got " + st.dump());
      }
      header = true;
      continue;
    }
    OperatorEvent e;
    auto t = number(j, "t", source, line);
    if (!t) return t.error();
    e.t = *t;
    if (e.t < last)
      return lineError(source, line, "time goes backwards: t = " + j.at("t").dump() + " after t = " + std::to_string(last) +
                                         " on line " + std::to_string(lastLine));
    if (j.contains("test")) {
      if (auto k = onlyKeys(j, {"t", "test"}, source, line); !k) return k.error();
      const auto& x = j.at("test");
      if (!x.is_object() || !x.contains("from") || !x.contains("to") || !x.at("from").is_string() || !x.at("to").is_string())
        return lineError(source, line, "\"test\": expected {\"from\": waypoint, \"to\": waypoint}, got " + x.dump());
      e.kind = OperatorEvent::Kind::Test;
      e.from = x.at("from").get<std::string>();
      e.to = x.at("to").get<std::string>();
    } else if (j.contains("intel")) {
      if (auto k = onlyKeys(j, {"t", "intel"}, source, line); !k) return k.error();
      if (j.at("intel") != "zones") return lineError(source, line, "\"intel\": expected \"zones\", got " + j.at("intel").dump());
      e.kind = OperatorEvent::Kind::Intel;
      e.intel = "zones";
    } else {
      if (auto k = onlyKeys(j, {"t", "left", "right", "v", "w"}, source, line); !k) return k.error();
      auto l = trigger(j, "left", source, line);
      if (!l) return l.error();
      auto r = trigger(j, "right", source, line);
      if (!r) return r.error();
      auto v = number(j, "v", source, line);
      if (!v) return v.error();
      auto w = number(j, "w", source, line);
      if (!w) return w.error();
      e.left = *l, e.right = *r, e.v = *v, e.w = *w;
    }
    last = e.t;
    lastLine = line;
    s.events.push_back(std::move(e));
  }
  if (!header) return core::makeError(source + ": empty (expected the latnav_events header line)");
  return s;
}

core::Expected<EventStream> readEventStream(const std::string& path) {
  if (path == "-") {
    std::string text((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
    return parseEventStream(text, "<stdin>");
  }
  auto text = core::readFile(path);
  if (!text) return text.error();
  return parseEventStream(*text, path);
}

std::string formatEventStream(const EventStream& s) {
  std::string out;
  using ordered = nlohmann::ordered_json;
  ordered header;
  header["format"] = "latnav_events";
  header["format_version"] = s.formatVersion;
  header["start"] = {s.start.x, s.start.y, s.start.theta};
  out += header.dump();
  out += '\n';
  for (const auto& e : s.events) {
    ordered j;
    j["t"] = e.t;
    switch (e.kind) {
      case OperatorEvent::Kind::Sample:
        j["left"] = e.left ? 1 : 0;
        j["right"] = e.right ? 1 : 0;
        j["v"] = e.v;
        j["w"] = e.w;
        break;
      case OperatorEvent::Kind::Test:
        j["test"]["from"] = e.from;
        j["test"]["to"] = e.to;
        break;
      case OperatorEvent::Kind::Intel: j["intel"] = e.intel; break;
    }
    out += j.dump();
    out += '\n';
  }
  return out;
}

core::Status writeEventStream(const EventStream& s, const std::string& path) {
  if (path == "-") {
    std::cout << formatEventStream(s);
    return core::Ok{};
  }
  return core::writeFileAtomic(path, formatEventStream(s));
}

core::Pose2 integrateUnicycle(const core::Pose2& p, double v, double w, double dt) {
  const double mid = p.theta + 0.5 * w * dt;
  return {p.x + v * std::cos(mid) * dt, p.y + v * std::sin(mid) * dt, core::normalizeAngle(p.theta + w * dt)};
}

// ---- operator state ----------------------------------------------------------------------------

OperatorState::Change OperatorState::apply(const OperatorEvent& e) {
  if (!started_) {
    started_ = true;
    t_ = e.t;
    driven_.poses.push_back(pose_);
    driven_.times.push_back(t_);
  }
  const double dt = e.t - t_;
  if (dt > 0.0) {
    if (left_ && (v_ != 0.0 || w_ != 0.0)) {
      pose_ = integrateUnicycle(pose_, v_, w_, dt);
      driven_.poses.push_back(pose_);
      driven_.times.push_back(e.t);
    }
    t_ = e.t;
  }
  if (e.kind != OperatorEvent::Kind::Sample) return Change::None;
  Change change = Change::None;
  if (recording_) {
    demo_.poses.push_back(pose_);
    demo_.times.push_back(e.t);
  }
  const bool both = e.left && e.right;
  if (!recording_ && both) {
    recording_ = true;
    demo_ = core::Trajectory{};
    demo_.hasTheta = true;
    demo_.poses.push_back(pose_);
    demo_.times.push_back(e.t);
    change = Change::DemoStarted;
  } else if (recording_ && !both) {
    recording_ = false;
    ++ended_;
    change = Change::DemoEnded;
  }
  left_ = e.left;
  v_ = e.v;
  w_ = e.w;
  return change;
}

core::Trajectory OperatorState::takeDriven() {
  core::Trajectory out = std::move(driven_);
  out.hasTheta = true;
  driven_ = core::Trajectory{};
  driven_.poses.push_back(pose_);
  driven_.times.push_back(t_);
  return out;
}

// ---- scenario ----------------------------------------------------------------------------------

core::Expected<Scenario> chooseScenario(const sim::World& world, const ExperimentSetup& setup, const ScenarioOptions& o) {
  if (!world.trainingArea) return core::makeError("online scenario: the world has no training area");
  std::vector<const sim::Waypoint*> names;
  for (const auto& w : world.waypoints)
    if (world.trainingArea->contains(w.position)) names.push_back(&w);
  if (names.size() < 3)
    return core::makeError("online scenario: the training area has " + std::to_string(names.size()) +
                           " waypoints, expected at least 3");
  auto plain = sim::demonstratorCost(world, sim::DemoBehaviour::EdgeOfRoad, setup.demonstrator);
  if (!plain) return plain.error();
  std::vector<std::pair<std::string, std::string>> all;
  for (const auto* a : names)
    for (const auto* b : names) {
      if (a == b) continue;
      const double d = std::hypot(a->position.x - b->position.x, a->position.y - b->position.y);
      if (d >= o.minDistance_m && d <= o.maxDistance_m) all.push_back({a->name, b->name});
    }
  std::mt19937_64 rng(o.seed);
  for (std::size_t i = all.size(); i > 1; --i) std::swap(all[i - 1], all[static_cast<std::size_t>(rng() % i)]);
  std::vector<std::pair<std::string, std::string>> crossing, clear;
  for (const auto& pr : all) {
    auto p = sim::planOnCost(*plain, world.waypoint(pr.first)->position, world.waypoint(pr.second)->position,
                        setup.demonstrator, &world);
    if (!p) continue;
    bool meets = false;
    for (const auto& q : *p) meets = meets || world.inZone({q.x, q.y});
    (meets ? crossing : clear).push_back(pr);
  }
  auto same = [](const auto& a, const auto& b) {
    return (a.first == b.first && a.second == b.second) || (a.first == b.second && a.second == b.first);
  };
  Scenario s;
  std::vector<std::pair<std::string, std::string>> picked;
  // A pair not picked yet in either direction; failing that, one not picked in this direction
  // (the same road driven the other way).
  auto pick = [&](const std::vector<std::pair<std::string, std::string>>& from) -> std::optional<std::pair<std::string, std::string>> {
    for (const bool reverseOk : {false, true})
      for (const auto& pr : from)
        if (std::none_of(picked.begin(), picked.end(), [&](const auto& x) { return reverseOk ? x == pr : same(x, pr); })) {
          picked.push_back(pr);
          return pr;
        }
    return std::nullopt;
  };
  if (crossing.empty()) return core::makeError("online scenario: no pair of training waypoints whose route meets a zone");
  for (int k = 0; k < 5; ++k) {
    auto pr = pick(clear);
    if (!pr)
      return core::makeError("online scenario: " + std::to_string(clear.size()) + " waypoint pairs " + core::formatG(o.minDistance_m, 3) +
                             "-" + core::formatG(o.maxDistance_m, 3) + " m apart with routes clear of zones, expected 5 different ones");
    if (k < 3) s.edgeDemos.push_back(*pr);
    else if (k == 3) s.test = *pr;
    else s.fourthDemo = *pr;
  }
  // Zone demonstrations and tests: routes that meet a zone; tests prefer pairs not demonstrated,
  // and fall back to a demonstrated pair driven the other way.
  for (int k = 0; k < 2; ++k) {
    auto d = pick(crossing);
    s.zoneDemos.push_back(d ? *d : crossing[static_cast<std::size_t>(k) % crossing.size()]);
  }
  for (int k = 0; k < 2; ++k) {
    auto t = pick(crossing);
    if (t) {
      s.zoneTests.push_back(*t);
    } else {
      const auto& d = s.zoneDemos[static_cast<std::size_t>(k) % s.zoneDemos.size()];
      s.zoneTests.push_back({d.second, d.first});
    }
  }
  return s;
}

core::Expected<EventStream> scriptEvents(const sim::World& world, const ExperimentSetup& setup, const Scenario& sc,
                                         const ScenarioOptions& o) {
  if (!(o.rate_hz > 0.0) || !std::isfinite(o.rate_hz)) return core::makeError("scriptEvents: rate_hz must be > 0");
  auto plain = sim::demonstratorCost(world, sim::DemoBehaviour::EdgeOfRoad, setup.demonstrator);
  if (!plain) return plain.error();
  auto zod = sim::demonstratorCost(world, sim::DemoBehaviour::ZoneAvoidance, setup.demonstrator);
  if (!zod) return zod.error();
  auto wp = [&](const std::string& n) -> core::Expected<core::Point2> {
    const sim::Waypoint* w = world.waypoint(n);
    if (!w) return core::makeError("scriptEvents: unknown waypoint '" + n + "'");
    return w->position;
  };
  EventStream s;
  auto first = wp(sc.edgeDemos.front().first);
  if (!first) return first.error();
  core::Pose2 pose{first->x, first->y, 0.0};
  {
    auto b = wp(sc.edgeDemos.front().second);
    if (!b) return b.error();
    auto p = sim::planOnCost(*plain, *first, *b, setup.demonstrator, &world);
    if (p && p->size() > 1) pose.theta = headingTo(*first, {(*p)[1].x, (*p)[1].y});
  }
  s.start = pose;
  std::int64_t n = 0;  // the next sample's number: t = n / rate_hz
  const auto& tracker = setup.demonstrator.drive.tracker;
  auto idle = [&](double seconds) {
    const auto count = static_cast<int>(std::lround(seconds * o.rate_hz));
    for (int k = 0; k < count; ++k, ++n) {
      OperatorEvent e;
      e.t = static_cast<double>(n) / o.rate_hz;
      s.events.push_back(e);
    }
  };
  auto demo = [&](const std::pair<std::string, std::string>& pr, bool zones) -> core::Status {
    auto a = wp(pr.first);
    if (!a) return a.error();
    auto b = wp(pr.second);
    if (!b) return b.error();
    if (std::hypot(pose.x - a->x, pose.y - a->y) > 1.0) {  // drive there by teleoperation
      auto transit = sim::planOnCost(*plain, {pose.x, pose.y}, *a, setup.demonstrator, &world);
      if (!transit) return core::makeError("scriptEvents: to " + pr.first + ": " + transit.error().message);
      trackPath(*transit, true, false, tracker, o.rate_hz, pose, n, s.events);
      idle(1.0);
    }
    auto plan = sim::planOnCost(zones ? *zod : *plain, {pose.x, pose.y}, *b, setup.demonstrator, &world);
    if (!plan) return core::makeError("scriptEvents: demonstration " + pr.first + "-" + pr.second + ": " + plan.error().message);
    trackPath(*plan, true, true, tracker, o.rate_hz, pose, n, s.events);
    idle(1.0);  // released: triggers up
    return core::Ok{};
  };
  auto test = [&](const std::pair<std::string, std::string>& pr) -> core::Status {
    auto a = wp(pr.first);
    if (!a) return a.error();
    auto b = wp(pr.second);
    if (!b) return b.error();
    OperatorEvent e;
    e.kind = OperatorEvent::Kind::Test;
    e.t = static_cast<double>(n) / o.rate_hz;
    e.from = pr.first;
    e.to = pr.second;
    s.events.push_back(e);
    pose = {b->x, b->y, headingTo(*a, *b)};  // the robot stands at the test's goal
    idle(1.0);
    return core::Ok{};
  };
  for (const auto& d : sc.edgeDemos)
    if (auto st = demo(d, false); !st) return st.error();
  if (auto st = test(sc.test); !st) return st.error();
  if (auto st = demo(sc.fourthDemo, false); !st) return st.error();
  if (auto st = test(sc.test); !st) return st.error();
  OperatorEvent intel;
  intel.kind = OperatorEvent::Kind::Intel;
  intel.t = static_cast<double>(n) / o.rate_hz;
  intel.intel = "zones";
  s.events.push_back(intel);
  idle(1.0);
  for (const auto& d : sc.zoneDemos)
    if (auto st = demo(d, true); !st) return st.error();
  for (const auto& x : sc.zoneTests)
    if (auto st = test(x); !st) return st.error();
  return s;
}

core::Expected<EventStream> scriptScenario(const sim::World& world, const ExperimentSetup& setup, const ScenarioOptions& o) {
  auto sc = chooseScenario(world, setup, o);
  if (!sc) return sc.error();
  return scriptEvents(world, setup, *sc, o);
}

// ---- session -----------------------------------------------------------------------------------

namespace {

// One on-line session: the robot and its background trainer, driven by the operator's events;
// each kind of event is one method.
class OnlineSession {
 public:
  OnlineSession(const sim::World& world, const EventStream& events, const ExperimentSetup& setup, const OnlineConfig& config)
      : world_(world), events_(events), setup_(setup), config_(config), op_(events.start) {}

  core::Expected<OnlineResult> run() {
    result_.waitedForTraining = config_.waitForTraining;
    result_.maxIterations = config_.maxIterations;
    result_.budgetSeconds = config_.budgetSeconds;
    result_.store = config_.store;
    if (auto s = start(); !s) return s.error();
    if (auto s = resume(); !s) return s.error();
    for (std::size_t i = 0; i < events_.events.size(); ++i)
      if (auto s = apply(events_.events[i], i); !s) return s.error();
    if (op_.recording()) {
      OperatorEvent release;
      release.t = op_.time();
      (void)op_.apply(release);
      if (auto s = finishDemo(events_.events.size()); !s) return s.error();
    }
    trainer_->waitIdle();
    result_.runs = trainer_->completedRuns();
    return std::move(result_);
  }

 private:
  // The store, the demonstrator's costs (the tests' ground truth), the robot (the IOC profile's
  // navigator on the whole world, fed by its sensors as the operator and the planner drive) and
  // the trainer.
  core::Status start() {
    const double res = setup_.gridResolution_m;
    const auto& g = world_.geometry();
    const core::GridGeometry whole =
        areaAround(world_, {g.origin, {g.origin.x + g.widthMeters(), g.origin.y + g.heightMeters()}}, 0.0, res);
    auto store = learn::DemonstrationStore::open(config_.store);
    if (!store) return store.error();
    store_.emplace(std::move(*store));
    for (const auto& w : store_->warnings()) core::logWarn("online: demonstration store: " + w);
    auto plainCost = sim::demonstratorCost(world_, sim::DemoBehaviour::EdgeOfRoad, setup_.demonstrator);
    if (!plainCost) return plainCost.error();
    plainCost_.emplace(std::move(*plainCost));
    auto zodCost = sim::demonstratorCost(world_, sim::DemoBehaviour::ZoneAvoidance, setup_.demonstrator);
    if (!zodCost) return zodCost.error();
    zodCost_.emplace(std::move(*zodCost));

    learn::OnlineOptions oo;
    oo.budgetSeconds = config_.budgetSeconds;
    oo.train.maxIterations = config_.maxIterations;
    oo.train.l2 = setup_.l2;
    oo.train.threads = setup_.trainThreads;
    const auto theta0 = learn::randomWeights(config_.featureSet.featureCount(), subSeed(config_.seed, 1000));
    // The zones of danger reach the robot as intel when the operator gives them.
    learn::Behaviour initial;
    initial.name = config_.featureSet.name;
    initial.featureSet = config_.featureSet;
    initial.weights = theta0;
    SiteRobot::Options ro;
    ro.geometry = whole;
    ro.rig = setup_.rig;
    ro.navigator = setup_.navigator;
    ro.sensorSeed = subSeed(config_.seed, 10000);
    auto robot = SiteRobot::create(world_, ro, {config_.profile}, &initial);
    if (!robot) return core::makeError("online: " + robot.error().message);
    robot_.emplace(std::move(*robot));
    auto deploy = robot_->navigator(0).weightDeployer();
    if (!deploy) return core::makeError("online: " + deploy.error().message);
    // Training runs in the background; each finished run's weights go to the planner through the
    // reward layer's atomic swap (never by rebuilding the stack).
    trainer_ = std::make_unique<learn::OnlineTrainer>(
        theta0, oo, [fn = *deploy](const std::vector<double>& w, const learn::TrainResult&) {
          if (auto s = fn(w); !s) core::logWarn("online: deploying weights: " + s.error().message);
        });
    return core::Ok{};
  }

  // Resume: what the store already holds (a session before, or one that crashed) is sensed again
  // along its trajectories and trained on before the first event.
  core::Status resume() {
    if (store_->records().empty()) return core::Ok{};
    core::logInfo("online: resuming: " + std::to_string(store_->records().size()) +
                  " demonstrations found in the store " + config_.store + "; training on them first");
    for (const auto& rec : store_->records())
      if (auto s = sense(rec.trajectory); !s) return core::makeError("online: store: " + rec.file + ": " + s.error().message);
    for (const auto& rec : store_->records()) {
      auto demo = learnerDemo(rec.name, rec.trajectory, "online: store: " + rec.file);
      if (!demo) return demo.error();
      trainer_->addDemonstration(std::move(*demo));
      ++result_.resumed;
    }
    if (config_.waitForTraining) trainer_->waitIdle();
    return core::Ok{};
  }

  core::Status apply(const OperatorEvent& e, std::size_t i) {
    if (e.kind != OperatorEvent::Kind::Sample && op_.recording()) {
      // A scenario event while a demonstration is recorded ends it first.
      OperatorEvent release;
      release.t = e.t;
      (void)op_.apply(release);
      if (auto s = finishDemo(i); !s) return s;
    }
    const auto change = op_.apply(e);
    if (change == OperatorState::Change::DemoEnded)
      if (auto s = finishDemo(i); !s) return s;
    if (e.kind == OperatorEvent::Kind::Test) return runTest(e, i);
    if (e.kind == OperatorEvent::Kind::Intel) return giveIntel(e, i);
    return core::Ok{};
  }

  core::Status sense(const core::Trajectory& t) {
    if (auto s = robot_->senseTrajectory(t); !s) return core::makeError("sensors: " + s.error().message);
    return core::Ok{};
  }

  int demonstrations() const { return result_.resumed + static_cast<int>(result_.demos.size()); }

  // A step of the result, with the training state as it is now.
  OnlineStep newStep(const char* kind, std::string label, double t) const {
    OnlineStep step;
    step.index = static_cast<int>(result_.steps.size()) + 1;
    step.kind = kind;
    step.label = std::move(label);
    step.t = t;
    step.demonstrations = demonstrations();
    step.weights = trainer_->deployedWeights();
    step.trainingRuns = trainer_->runsCompleted();
    step.trainingCancelled = trainer_->runsCancelled();
    const auto runs = trainer_->completedRuns();
    if (!runs.empty()) {
      const auto& r = runs.back();
      step.iterations = r.history.empty() ? 0 : r.history.back().iteration;
      step.trainSeconds = r.history.empty() ? 0.0 : r.history.back().seconds;
      step.trainStatus = learn::toString(r.status);
    }
    return step;
  }

  // A demonstration on the robot's maps as they are now (cropped around it).
  core::Expected<learn::Demonstration> learnerDemo(const std::string& name, const core::Trajectory& traj,
                                                   const std::string& where) {
    if (traj.poses.size() < 2) return core::makeError(where + ": fewer than two poses recorded");
    const auto geometry = areaAround(world_, points(traj.poses), setup_.demoMargin_m, setup_.gridResolution_m);
    auto maps = cropMaps(robot_->features()->maps(), geometry);
    auto site = learn::siteFeaturesFromMaps(config_.featureSet, maps, {.lethalMap = "obstacle"});
    if (!site) return core::makeError(where + ": features: " + site.error().message);
    auto demo = learn::makeDemonstration(name, traj, site->stack, site->lethal);
    if (!demo) return core::makeError(where + ": " + demo.error().message);
    for (const auto& w : demo->warnings) core::logWarn("online: " + name + ": " + w);
    return demo;
  }

  core::Status finishDemo(std::size_t index) {
    if (auto s = sense(op_.takeDriven()); !s) return s;
    const core::Trajectory traj = op_.demo();
    const std::string name = "demo " + std::to_string(demonstrations() + 1);
    const std::string where = "event " + std::to_string(index + 1) + ": " + name;
    auto demo = learnerDemo(name, traj, where);
    if (!demo) return demo.error();
    if (auto s = store_->add({name, "", traj.times.empty() ? 0.0 : traj.times.front(), traj, ""}); !s)
      return core::makeError(where + ": store: " + s.error().message);
    trainer_->addDemonstration(std::move(*demo));
    if (config_.waitForTraining) trainer_->waitIdle();
    result_.demos.push_back({name, traj});
    result_.demoStep.push_back(result_.steps.size());
    result_.steps.push_back(newStep("demo", name, op_.time()));
    return core::Ok{};
  }

  core::Status runTest(const OperatorEvent& e, std::size_t index) {
    const std::string where = "event " + std::to_string(index + 1) + ": test " + e.from + "-" + e.to;
    const sim::Waypoint* a = world_.waypoint(e.from);
    const sim::Waypoint* b = world_.waypoint(e.to);
    if (!a || !b) return core::makeError(where + ": unknown waypoint '" + (a ? e.to : e.from) + "'");
    if (auto s = sense(op_.takeDriven()); !s) return core::makeError(where + ": " + s.error().message);
    if (config_.waitForTraining) trainer_->waitIdle();
    OnlineStep step = newStep("test", e.from + "-" + e.to, e.t);  // the weights this test plans with
    // The demonstrator's drive between the same waypoints: what the test is scored against.
    auto gtPlan = sim::planOnCost(zonesVisible_ ? *zodCost_ : *plainCost_, a->position, b->position,
                                  setup_.demonstrator, &world_);
    if (!gtPlan) return core::makeError(where + ": demonstrator: " + gtPlan.error().message);
    auto gt = sim::drive(world_, *gtPlan, setup_.demonstrator.drive, subSeed(config_.seed, 20000 + stream_++));
    if (!gt) return core::makeError(where + ": demonstrator: " + gt.error().message);
    step.demonstrator = gt->trajectory;
    // The robot's navigator drives the test, closed loop, with the weights deployed so far
    // (the reward layer's: what the planner uses).
    if (auto w = robot_->navigator(0).rewardWeights()) step.weights = *w;
    const double h = headingTo(a->position, b->position);
    auto run = robot_->navigate(0, {a->position.x, a->position.y, h}, {b->position.x, b->position.y, h},
                                setup_.demonstrator.drive, subSeed(config_.seed, 30000 + stream_++));
    if (!run) return core::makeError(where + ": " + run.error().message);
    step.status = run->status;
    step.plan = run->plan;
    if (run->drive) {
      step.trajectory = run->drive->trajectory;
      step.zoneSamples = run->drive->zoneSamples;
      step.ok = run->drive->reachedGoal;
      step.mhd_m = mhd(run->drive->trajectory, gt->trajectory);
    }
    op_.setPose({b->position.x, b->position.y, h});
    (void)op_.takeDriven();
    result_.steps.push_back(std::move(step));
    return core::Ok{};
  }

  core::Status giveIntel(const OperatorEvent& e, std::size_t index) {
    zonesVisible_ = true;
    if (auto st = robot_->navigator(0).setIntel(zoneIntel(world_.zones)); !st)
      return core::makeError("event " + std::to_string(index + 1) + ": intel: " + st.error().message);
    result_.steps.push_back(newStep("intel", "zones of danger (" + std::to_string(world_.zones.size()) + ")", e.t));
    return core::Ok{};
  }

  const sim::World& world_;
  const EventStream& events_;
  const ExperimentSetup& setup_;
  const OnlineConfig& config_;
  OnlineResult result_;
  std::optional<learn::DemonstrationStore> store_;
  std::optional<core::CostGrid> plainCost_, zodCost_;
  std::optional<SiteRobot> robot_;
  std::unique_ptr<learn::OnlineTrainer> trainer_;
  OperatorState op_;
  bool zonesVisible_ = false;
  std::uint64_t stream_ = 0;
};

}  // namespace

core::Expected<OnlineResult> runOnlineSession(const sim::World& world, const EventStream& events, const ExperimentSetup& setup,
                                              const OnlineConfig& config) {
  return OnlineSession(world, events, setup, config).run();
}

// ---- report ------------------------------------------------------------------------------------

std::string onlineMarkdown(const OnlineResult& r) {
  std::ostringstream md;
  md << "# On-line learning (paper §6)\n\n";
  md << "Retraining: " << (r.waitedForTraining ? "the session waits for each run to end (deterministic mode)" : "in the background, tests use the deployed weights")
     << "; each run bounded by " << r.maxIterations << " iterations and " << core::formatG(r.budgetSeconds, 3) << " s.\n\n";
  if (r.resumed > 0)
    md << "Resumed: " << r.resumed << " demonstrations were already in the store (" << r.store
       << "); they were sensed again along their trajectories and trained on before the first event, and the "
          "demonstration counts below include them.\n\n";
  md << "| step | kind | what | demos | runs (cancelled) | last run: iterations, s, status | MHD to demonstrator [m] | zone samples | reached |\n";
  md << "|---:|---|---|---:|---:|---|---:|---:|---|\n";
  for (const auto& s : r.steps) {
    md << "| " << s.index << " | " << s.kind << " | " << s.label << " | " << s.demonstrations << " | " << s.trainingRuns << " ("
       << s.trainingCancelled << ") | ";
    if (s.trainingRuns > 0) md << s.iterations << ", " << core::formatG(s.trainSeconds, 3) << ", " << s.trainStatus;
    else md << "-";
    md << " | ";
    if (s.kind == "test") md << (std::isfinite(s.mhd_m) ? core::formatG(s.mhd_m, 3) : std::string("failed")) << " | " << s.zoneSamples << " | " << (s.ok ? "yes" : "no");
    else md << "- | - | -";
    md << " |\n";
  }
  md << "\nFigures: `step_NN_<kind>.png` (demonstrations so far yellow; the test's demonstrator drive white, its plan cyan, "
        "its executed trajectory blue; zones of danger purple hatched once they appeared; a legend and a scale bar on each).\n";
  return md.str();
}

core::Status writeOnlineReport(const sim::World& world, const OnlineResult& r, const std::string& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return core::makeError("online report: cannot create " + folder + ": " + ec.message());
  sim::World hidden = world;
  hidden.zones.clear();
  const double ppm = 4.0;
  const sim::WorldImage before = renderWorld(hidden, ppm), after = renderWorld(world, ppm);
  bool zones = false;
  std::size_t demos = 0;
  json steps = json::array();
  for (const auto& s : r.steps) {
    if (s.kind == "intel") zones = true;
    while (demos < r.demoStep.size() && r.demoStep[demos] < static_cast<std::size_t>(s.index)) ++demos;
    sim::WorldImage img = zones ? after : before;
    for (std::size_t d = 0; d < demos; ++d) sim::drawPolyline(img, r.demos[d].second.poses, 0, 220, 255, 2);
    if (s.kind == "test") {
      sim::drawGroundTruth(img, s.demonstrator.poses, 3);
      sim::drawPolyline(img, s.plan, 255, 255, 0, 1);
      sim::drawPolyline(img, s.trajectory.poses, 230, 120, 20, 2);
    }
    std::vector<sim::LegendEntry> legend{{"demonstrations so far", 0, 220, 255}};
    if (s.kind == "test") {
      sim::LegendEntry gt = sim::groundTruthLegend();
      gt.label = "demonstrator (ground truth)";
      legend.push_back(gt);
      legend.push_back({"plan", 255, 255, 0});
      legend.push_back({"executed", 230, 120, 20});
    }
    for (auto& e : sim::worldLegend(zones ? world : hidden)) legend.push_back(std::move(e));
    char name[64];
    std::snprintf(name, sizeof name, "step_%02d_%s.png", s.index, s.kind.c_str());
    sim::annotateMap(img, "step " + std::to_string(s.index) + " (" + s.kind + "): " + s.label, legend);
    if (auto st = sim::writeWorldImage(img, (fs::path(folder) / name).string()); !st) return st;
    json j{{"index", s.index}, {"kind", s.kind}, {"label", s.label}, {"t", s.t}, {"demonstrations", s.demonstrations},
           {"weights", s.weights}, {"training_runs", s.trainingRuns}, {"training_cancelled", s.trainingCancelled},
           {"iterations", s.iterations}, {"train_seconds", s.trainSeconds}, {"train_status", s.trainStatus}, {"figure", name}};
    if (s.kind == "test") {
      j["ok"] = s.ok;
      j["mhd_m"] = std::isfinite(s.mhd_m) ? json(s.mhd_m) : json(nullptr);
      j["zone_samples"] = s.zoneSamples;
      j["status"] = s.status;
    }
    steps.push_back(j);
  }
  json runs = json::array();
  for (const auto& run : r.runs)
    runs.push_back({{"status", learn::toString(run.status)},
                    {"iterations", run.history.empty() ? 0 : run.history.back().iteration},
                    {"seconds", run.history.empty() ? 0.0 : run.history.back().seconds},
                    {"log_likelihood", run.logLikelihood},
                    {"initial_log_likelihood", run.initialLogLikelihood}});
  const json doc{{"format", "latnav_online"}, {"format_version", 1}, {"waited_for_training", r.waitedForTraining},
                 {"max_iterations", r.maxIterations}, {"budget_seconds", r.budgetSeconds}, {"store", r.store}, {"resumed_demonstrations", r.resumed},
                 {"steps", steps}, {"training_runs", runs}};
  if (auto st = core::writeFileAtomic((fs::path(folder) / "online.json").string(), doc.dump(2) + "\n"); !st) return st;
  return core::writeFileAtomic((fs::path(folder) / "online.md").string(), onlineMarkdown(r));
}

}  // namespace latnav::experiments
