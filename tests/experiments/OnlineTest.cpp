#include "latnav/experiments/Online.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include "latnav/learn/DemonstrationStore.hpp"
#include "latnav/sim/WorldGen.hpp"

namespace latnav::experiments {
namespace {

namespace fs = std::filesystem;

OperatorEvent sample(double t, bool left, bool right, double v, double w) {
  OperatorEvent e;
  e.t = t, e.left = left, e.right = right, e.v = v, e.w = w;
  return e;
}

TEST(OnlineEvents, RoundTrip) {
  EventStream s;
  s.start = {1.25, -3.5, 0.1};
  s.events.push_back(sample(0.0, true, false, 0.8, -0.2));
  s.events.push_back(sample(0.1, true, true, 1.0 / 3.0, 0.123456789012345));
  OperatorEvent test;
  test.kind = OperatorEvent::Kind::Test, test.t = 0.2, test.from = "T1", test.to = "T3";
  s.events.push_back(test);
  OperatorEvent intel;
  intel.kind = OperatorEvent::Kind::Intel, intel.t = 0.2, intel.intel = "zones";
  s.events.push_back(intel);
  s.events.push_back(sample(0.3, false, true, 0.0, 0.0));
  const std::string text = formatEventStream(s);
  EXPECT_EQ(text.substr(0, text.find('\n')).find("\"format\":\"latnav_events\""), 1u) << text;
  auto back = parseEventStream(text, "s.jsonl");
  ASSERT_TRUE(back.hasValue()) << back.error().message;
  EXPECT_EQ(back->formatVersion, 1);
  EXPECT_EQ(back->start.x, s.start.x);
  EXPECT_EQ(back->start.theta, s.start.theta);
  ASSERT_EQ(back->events.size(), s.events.size());
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const auto& a = s.events[i];
    const auto& b = back->events[i];
    EXPECT_EQ(a.kind, b.kind) << i;
    EXPECT_EQ(a.t, b.t) << i;
    EXPECT_EQ(a.left, b.left) << i;
    EXPECT_EQ(a.right, b.right) << i;
    EXPECT_EQ(a.v, b.v) << i;  // round-trip precision: bit for bit
    EXPECT_EQ(a.w, b.w) << i;
    EXPECT_EQ(a.from, b.from) << i;
    EXPECT_EQ(a.to, b.to) << i;
    EXPECT_EQ(a.intel, b.intel) << i;
  }
  EXPECT_EQ(formatEventStream(*back), text);
  // The example line, booleans as triggers, blank lines.
  auto ex = parseEventStream("{\"format\": \"latnav_events\", \"format_version\": 1}\n\n"
                             "{\"t\": 12.3, \"left\": 1, \"right\": 0, \"v\": 0.8, \"w\": -0.2}\n"
                             "{\"t\": 12.4, \"left\": true, \"right\": true, \"v\": 0, \"w\": 0}\n",
                             "ex");
  ASSERT_TRUE(ex.hasValue()) << ex.error().message;
  ASSERT_EQ(ex->events.size(), 2u);
  EXPECT_TRUE(ex->events[0].left);
  EXPECT_FALSE(ex->events[0].right);
  EXPECT_DOUBLE_EQ(ex->events[0].w, -0.2);
  EXPECT_TRUE(ex->events[1].right);
}

TEST(OnlineEvents, MalformedLinesNameTheLine) {
  const std::string header = "{\"format\": \"latnav_events\", \"format_version\": 1}\n";
  const std::string good = "{\"t\": 1.0, \"left\": 1, \"right\": 0, \"v\": 0.5, \"w\": 0}\n";
  auto expectError = [&](const std::string& body, const std::string& needle) {
    auto r = parseEventStream(header + good + body, "E.jsonl");
    ASSERT_FALSE(r.hasValue()) << body;
    EXPECT_NE(r.error().message.find("E.jsonl:3:"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
  };
  expectError("{\"t\": 2.0, \"left\": 1,\n", "not a JSON object");
  expectError("{\"left\": 1, \"right\": 0, \"v\": 0.5, \"w\": 0}\n", "missing \"t\"");
  expectError("{\"t\": NaN, \"left\": 1, \"right\": 0, \"v\": 0.5, \"w\": 0}\n", "not a JSON object");
  expectError("{\"t\": 2.0, \"left\": 1, \"right\": 0, \"v\": NaN, \"w\": 0}\n", "not a JSON object");
  expectError("{\"t\": 2.0, \"left\": 1, \"right\": 0, \"v\": 1e999, \"w\": 0}\n", "\"v\"");
  expectError("{\"t\": 0.5, \"left\": 1, \"right\": 0, \"v\": 0.5, \"w\": 0}\n", "time goes backwards");
  expectError("{\"t\": 2.0, \"left\": 2, \"right\": 0, \"v\": 0.5, \"w\": 0}\n", "\"left\": expected 0 or 1");
  // 2^32 + 1 is not 1 (a 32-bit read narrowed it; found by fuzzing).
  expectError("{\"t\": 2.0, \"left\": 4294967297, \"right\": 0, \"v\": 0.5, \"w\": 0}\n", "\"left\": expected 0 or 1");
  expectError("{\"t\": 2.0, \"left\": 1, \"right\": 0, \"v\": 0.5}\n", "missing \"w\"");
  expectError("{\"t\": 2.0, \"left\": 1, \"right\": 0, \"v\": 0.5, \"w\": 0, \"x\": 1}\n", "unknown key \"x\"");
  expectError("{\"t\": 2.0, \"test\": {\"from\": \"A\"}}\n", "\"test\"");
  // 10^5 levels of nesting: rejected before parsing, not printed (printing it would recurse per level).
  expectError(std::string(100000, '[') + std::string(100000, ']') + "\n", "JSON nested deeper than 64 levels (column 65)");
  // The header: missing, wrong version.
  auto noHeader = parseEventStream(good, "E.jsonl");
  ASSERT_FALSE(noHeader.hasValue());
  EXPECT_NE(noHeader.error().message.find("E.jsonl:1:"), std::string::npos) << noHeader.error().message;
  auto v2 = parseEventStream("{\"format\": \"latnav_events\", \"format_version\": 2}\n", "E.jsonl");
  ASSERT_FALSE(v2.hasValue());
  EXPECT_NE(v2.error().message.find("format_version: expected 1, got 2"), std::string::npos) << v2.error().message;
  auto wrapped = parseEventStream("{\"format\": \"latnav_events\", \"format_version\": 4294967297}\n", "E.jsonl");
  ASSERT_FALSE(wrapped.hasValue());
  EXPECT_NE(wrapped.error().message.find("format_version: expected 1, got 4294967297"), std::string::npos)
      << wrapped.error().message;
}

TEST(OnlineEvents, LeftAloneMovesTheRobotAndRecordsNothing) {
  OperatorState op({0.0, 0.0, 0.0});
  for (int k = 0; k <= 20; ++k) EXPECT_EQ(op.apply(sample(0.1 * k, true, false, 1.0, 0.0)), OperatorState::Change::None);
  EXPECT_NEAR(op.pose().x, 2.0, 1e-9);  // 2 s at 1 m/s
  EXPECT_FALSE(op.recording());
  EXPECT_EQ(op.demosEnded(), 0);
  // Right alone: no effect, the robot stands.
  const core::Pose2 before = op.pose();
  for (int k = 21; k <= 30; ++k) EXPECT_EQ(op.apply(sample(0.1 * k, false, true, 1.0, 0.5)), OperatorState::Change::None);
  EXPECT_NEAR(op.pose().x, before.x + 0.1, 1e-9);  // the last left-held command ran until the first right-only event
  const core::Pose2 stood = op.pose();
  (void)op.apply(sample(3.5, false, false, 0.0, 0.0));
  EXPECT_EQ(op.pose().x, stood.x);
  EXPECT_EQ(op.pose().theta, stood.theta);
  EXPECT_FALSE(op.recording());
  EXPECT_EQ(op.demosEnded(), 0);
}

TEST(OnlineEvents, BothTriggersRecordOneDemonstrationPerPressAndRelease) {
  OperatorState op({0.0, 0.0, 0.0});
  double t = 0.0;
  auto run = [&](int n, bool left, bool right, double v, double w) {
    int started = 0, ended = 0;
    for (int k = 0; k < n; ++k, t += 0.1) {
      const auto c = op.apply(sample(t, left, right, v, w));
      started += c == OperatorState::Change::DemoStarted;
      ended += c == OperatorState::Change::DemoEnded;
    }
    return std::pair{started, ended};
  };
  EXPECT_EQ(run(5, true, false, 1.0, 0.0), (std::pair{0, 0}));
  EXPECT_EQ(run(10, true, true, 1.0, 0.2), (std::pair{1, 0}));
  EXPECT_TRUE(op.recording());
  EXPECT_EQ(run(3, true, false, 1.0, 0.0), (std::pair{0, 1}));  // releasing the right trigger ends it
  EXPECT_EQ(op.demosEnded(), 1);
  // The demonstration: the poses from the press to the release, moving along the turn.
  const auto first = op.demo();
  EXPECT_EQ(first.poses.size(), 11u);
  EXPECT_NEAR(first.poses.front().x, 0.5, 1e-9);
  EXPECT_GT(first.poses.back().theta, 0.1);
  EXPECT_EQ(run(8, true, true, 0.5, 0.0), (std::pair{1, 0}));
  EXPECT_EQ(run(2, false, false, 0.0, 0.0), (std::pair{0, 1}));
  EXPECT_EQ(op.demosEnded(), 2);
  EXPECT_EQ(op.demo().poses.size(), 9u);
  EXPECT_NE(op.demo().poses.front().x, first.poses.front().x);
}

// The scenario (paper §6) in a seeded village: random weights; three edge-of-road
// demonstrations; a test; a fourth demonstration; the same test; the zones appear; two
// demonstrations around them; two tests. The session waits for retraining (iteration-capped)
// before each test, so the result does not depend on the machine's speed.
TEST(OnlineScenario, LearnsOnlineAndAvoidsTheZonesOnceShown) {
  auto world = sim::generateWorld({.kind = sim::WorldKind::Village, .seed = 3, .size_m = 130.0, .resolution_m = 0.2});
  ASSERT_TRUE(world.hasValue()) << world.error().message;
  auto setup = loadExperimentSetup(LATNAV_SOURCE_DIR);
  ASSERT_TRUE(setup.hasValue()) << setup.error().message;
  auto scenario = chooseScenario(*world, *setup, {});
  ASSERT_TRUE(scenario.hasValue()) << scenario.error().message;
  // The zone tests are not vacuous: the edge-of-road demonstrator's route between their waypoints
  // meets a zone of danger.
  auto plain = demonstratorCost(*world, sim::DemoBehaviour::EdgeOfRoad, setup->demonstrator);
  ASSERT_TRUE(plain.hasValue());
  ASSERT_EQ(scenario->zoneTests.size(), 2u);
  for (const auto& [a, b] : scenario->zoneTests) {
    auto route = planOnCost(*plain, world->waypoint(a)->position, world->waypoint(b)->position, setup->demonstrator, &*world);
    ASSERT_TRUE(route.hasValue()) << a << "-" << b;
    bool meets = false;
    for (const auto& q : *route) meets = meets || world->inZone({q.x, q.y});
    EXPECT_TRUE(meets) << a << "-" << b;
  }
  auto events = scriptEvents(*world, *setup, *scenario, {});
  ASSERT_TRUE(events.hasValue()) << events.error().message;
  // The scenario runs from its file form.
  auto parsed = parseEventStream(formatEventStream(*events), "scenario.jsonl");
  ASSERT_TRUE(parsed.hasValue()) << parsed.error().message;

  OnlineConfig config;
  auto set = perception::FeatureSet::load(std::string(LATNAV_SOURCE_DIR) + "/features/standard.yaml");
  ASSERT_TRUE(set.hasValue()) << set.error().message;
  config.featureSet = *set;
  config.profile = setup->ioc;
  const fs::path dir = fs::temp_directory_path() / ("latnav_online_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  config.store = (dir / "demos").string();
  auto result = runOnlineSession(*world, *parsed, *setup, config);
  ASSERT_TRUE(result.hasValue()) << result.error().message;
  ASSERT_TRUE(writeOnlineReport(*world, *result, (dir / "report").string()));
  std::printf("%s", onlineMarkdown(*result).c_str());

  std::vector<std::string> kinds;
  for (const auto& s : result->steps) kinds.push_back(s.kind);
  const std::vector<std::string> expected{"demo", "demo", "demo", "test", "demo", "test", "intel", "demo", "demo", "test", "test"};
  ASSERT_EQ(kinds, expected);
  EXPECT_EQ(result->demos.size(), 6u);
  // Every demonstration is in the store, and reloads.
  auto store = learn::DemonstrationStore::open(config.store);
  ASSERT_TRUE(store.hasValue());
  EXPECT_EQ(store->records().size(), 6u);
  EXPECT_TRUE(store->warnings().empty());
  // Each demonstration started a run; the runs were bounded by iterations (or converged).
  for (const auto& s : result->steps) {
    if (s.kind != "demo") continue;
    EXPECT_EQ(s.trainingRuns, s.demonstrations) << s.label;
    EXPECT_LE(s.iterations, config.maxIterations) << s.label;
  }
  const auto& t3 = result->steps[3];
  const auto& t4 = result->steps[5];
  ASSERT_TRUE(t3.ok) << t3.status;
  ASSERT_TRUE(t4.ok) << t4.status;
  EXPECT_LT(t4.mhd_m, t3.mhd_m) << "MHD after the fourth demonstration " << t4.mhd_m << " m, after the third " << t3.mhd_m << " m";
  for (std::size_t i : {9u, 10u}) {
    const auto& t = result->steps[i];
    EXPECT_TRUE(t.ok) << t.label << ": " << t.status;
    EXPECT_FALSE(t.trajectory.poses.empty()) << t.label;
    EXPECT_EQ(t.zoneSamples, 0u) << t.label << " enters a zone of danger";
  }
  for (std::size_t i = 1; i <= result->steps.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "step_%02zu_%s.png", i, result->steps[i - 1].kind.c_str());
    EXPECT_TRUE(fs::exists(dir / "report" / name)) << name;
  }
  EXPECT_TRUE(fs::exists(dir / "report" / "online.md"));
  EXPECT_TRUE(fs::exists(dir / "report" / "online.json"));

  // Recovery (issue 19): a session that opens the store again, as after a crash, trains on the
  // six demonstrations already in it before its first event; its one test plans with them.
  EventStream again;
  again.start = parsed->start;
  OperatorEvent test;
  test.kind = OperatorEvent::Kind::Test;
  test.t = 1.0;
  test.from = scenario->zoneTests[0].first;
  test.to = scenario->zoneTests[0].second;
  again.events.push_back(test);
  auto resumed = runOnlineSession(*world, again, *setup, config);
  ASSERT_TRUE(resumed.hasValue()) << resumed.error().message;
  EXPECT_EQ(resumed->resumed, 6);
  ASSERT_EQ(resumed->steps.size(), 1u);
  EXPECT_EQ(resumed->steps[0].demonstrations, 6);
  EXPECT_GE(resumed->steps[0].trainingRuns, 1) << "the stored demonstrations were trained on";
  EXPECT_TRUE(resumed->steps[0].ok) << resumed->steps[0].status;
  EXPECT_NE(onlineMarkdown(*resumed).find("Resumed: 6 demonstrations"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace latnav::experiments
