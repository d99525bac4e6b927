#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <thread>

#include "LearnTestSupport.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/learn/DemonstrationStore.hpp"
#include "latnav/learn/OnlineTrainer.hpp"
#include "latnav/learn/RewardLayer.hpp"

namespace latnav::learn {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

StoredDemonstration demo(const std::string& name, int n, double dy) {
  StoredDemonstration d;
  d.name = name;
  d.site = "sites/a";
  d.time = 12.5 + dy;
  for (int i = 0; i < n; ++i) {
    d.trajectory.poses.push_back({0.1 * i, dy + 0.01 * i * i, 0.3});
    d.trajectory.times.push_back(0.2 * i);
  }
  return d;
}

TEST(DemonstrationStore, ReloadsEverythingItWrote) {
  const auto dir = freshDir("latnav_store");
  {
    auto store = DemonstrationStore::open(dir.string()).value();
    ASSERT_TRUE(store.add(demo("first", 10, 0.0)));
    ASSERT_TRUE(store.add(demo("second pass", 20, 1.0)));
    ASSERT_TRUE(store.add(demo("third", 5, 2.0)));
    EXPECT_FALSE(store.add(demo("empty", 0, 0.0)));
  }
  const auto back = DemonstrationStore::open(dir.string()).value();
  ASSERT_EQ(back.records().size(), 3u);
  EXPECT_TRUE(back.warnings().empty());
  EXPECT_EQ(back.records()[1].name, "second pass");
  EXPECT_EQ(back.records()[1].site, "sites/a");
  EXPECT_EQ(back.records()[1].time, 13.5);
  ASSERT_EQ(back.records()[1].trajectory.poses.size(), 20u);
  EXPECT_EQ(back.records()[1].trajectory.poses[7].y, 1.0 + 0.01 * 49);  // bit-exact
  // New demonstrations go after the old ones.
  auto again = DemonstrationStore::open(dir.string()).value();
  ASSERT_TRUE(again.add(demo("fourth", 4, 3.0)));
  EXPECT_EQ(DemonstrationStore::open(dir.string()).value().records().back().name, "fourth");
}

// A crash at any byte of a write: every truncation of a demonstration's file is detected and
// skipped with a warning, and every other demonstration loads.
TEST(DemonstrationStore, SurvivesATornFileAtEveryByteOffset) {
  const auto dir = freshDir("latnav_store_torn");
  auto store = DemonstrationStore::open(dir.string()).value();
  ASSERT_TRUE(store.add(demo("a", 6, 0.0)));
  ASSERT_TRUE(store.add(demo("b", 6, 1.0)));
  const std::string full = DemonstrationStore::encode(demo("c", 6, 2.0));
  const fs::path torn = dir / "000003-c.demo";
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    { std::ofstream(torn, std::ios::binary | std::ios::trunc) << full.substr(0, cut); }
    const auto s = DemonstrationStore::open(dir.string()).value();
    ASSERT_EQ(s.records().size(), 2u) << "cut at " << cut;
    ASSERT_EQ(s.warnings().size(), 1u) << "cut at " << cut;
    EXPECT_NE(s.warnings()[0].find("000003-c.demo"), std::string::npos);
  }
  // A flipped byte in the body: the checksum catches it.
  std::string flipped = full;
  flipped[flipped.size() - 3] ^= 0x04;
  { std::ofstream(torn, std::ios::binary | std::ios::trunc) << flipped; }
  const auto s = DemonstrationStore::open(dir.string()).value();
  ASSERT_EQ(s.warnings().size(), 1u);
  EXPECT_NE(s.warnings()[0].find("checksum mismatch"), std::string::npos) << s.warnings()[0];
  // The whole file loads; a temporary file of an interrupted write is ignored.
  { std::ofstream(torn, std::ios::binary | std::ios::trunc) << full; }
  { std::ofstream(dir / ".000004-d.demo.tmp.123", std::ios::binary) << full.substr(0, 40); }
  const auto ok = DemonstrationStore::open(dir.string()).value();
  EXPECT_EQ(ok.records().size(), 3u);
  EXPECT_TRUE(ok.warnings().empty());
}

// Issue 19 (fuzzing): the header's time took "nan" and "inf" (std::stod) and both numbers took
// trailing junk ("12abc"); a non-finite time is not written either.
TEST(DemonstrationStore, HeaderNumbersAreWholeAndFinite) {
  const std::string full = DemonstrationStore::encode(demo("c", 4, 2.0));
  ASSERT_TRUE(DemonstrationStore::decode(full, "c.demo"));
  // The header line starting with `key` replaced by `line`.
  auto replaced = [&](const std::string& key, const std::string& line) {
    std::string t = full;
    const std::size_t b = t.find(key);
    t.replace(b, t.find('\n', b) - b, line);
    return DemonstrationStore::decode(t, "c.demo");
  };
  auto expectError = [](const core::Expected<StoredDemonstration>& r, const std::string& text) {
    ASSERT_FALSE(r) << "expected: " << text;
    EXPECT_EQ(r.error().message, text);
  };
  expectError(replaced("time: ", "time: nan"), "c.demo: line 4: time: expected a finite number of seconds, got 'nan'");
  expectError(replaced("time: ", "time: -inf"),
              "c.demo: line 4: time: expected a finite number of seconds, got '-inf'");
  expectError(replaced("time: ", "time: 14.5s"),
              "c.demo: line 4: time: expected a finite number of seconds, got '14.5s'");
  expectError(replaced("time: ", "time: "), "c.demo: line 4: time: expected a finite number of seconds, got ''");
  expectError(replaced("bytes: ", "bytes: 12abc"),
              "c.demo: line 5: bytes: expected the body's length, a whole number >= 0, got '12abc'");
  expectError(replaced("bytes: ", "bytes: -3"),
              "c.demo: line 5: bytes: expected the body's length, a whole number >= 0, got '-3'");
  StoredDemonstration nan = demo("late", 3, 0.0);
  nan.time = std::numeric_limits<double>::quiet_NaN();
  auto store = DemonstrationStore::open(freshDir("latnav_store_nan").string()).value();
  const auto added = store.add(nan);
  ASSERT_FALSE(added);
  EXPECT_EQ(added.error().message, "demonstration late: time: expected a finite number of seconds, got nan");
  EXPECT_TRUE(store.records().empty());
}

TEST(OnlineTrainer, RetrainsInTheBackgroundAndDeploysWholeWeightVectors) {
  const auto w = testing::smallWorld(32, 77);
  const std::vector<double> thetaStar{-1.0, 0.5, 1.0, 0.3, 0.2};
  const auto sampled = testing::sampleDemos(w, thetaStar, 6, 3);
  const std::vector<double> theta0(5, 0.0);

  IocRewardLayer layer("reward");
  ASSERT_TRUE(layer.configure(w.stack->geometry()));
  ASSERT_TRUE(layer.setFeatures(w.stack));
  ASSERT_TRUE(layer.setWeights(theta0));
  std::mutex seenMutex;
  std::vector<std::vector<double>> deployed{theta0};
  OnlineOptions options;
  options.budgetSeconds = 30.0;
  options.train.threads = 1;
  OnlineTrainer trainer(theta0, options, [&](const std::vector<double>& weights, const TrainResult&) {
    std::lock_guard<std::mutex> lock(seenMutex);
    deployed.push_back(weights);
    (void)layer.setWeights(weights);
  });

  // A planner reading the layer's weights all along: every vector it sees is a deployed one.
  std::atomic<bool> stop{false};
  std::atomic<int> reads{0};
  std::vector<std::vector<double>> seen;
  std::thread planner([&] {
    while (!stop) {
      const auto weights = layer.weights();
      seen.push_back(*weights);
      ++reads;
    }
  });
  for (const auto& d : sampled.demos) trainer.addDemonstration(d);  // in quick succession
  trainer.waitIdle();
  stop = true;
  planner.join();

  EXPECT_EQ(trainer.demonstrationCount(), 6u);
  ASSERT_GE(trainer.runsCompleted(), 1);
  const auto runs = trainer.completedRuns();
  // The last run trained on all six and raised their likelihood above the initial weights'.
  std::vector<IocWorkspace> ws;
  const double before = evaluateAll(theta0, sampled.demos, ws, {}, nullptr, 1).logLikelihood;
  const double after = evaluateAll(trainer.deployedWeights(), sampled.demos, ws, {}, nullptr, 1).logLikelihood;
  EXPECT_GT(after, before);
  EXPECT_EQ(trainer.deployedWeights(), runs.back().theta);
  EXPECT_EQ(*layer.weights(), runs.back().theta);
  EXPECT_GT(reads.load(), 0);
  for (const auto& v : seen) {
    bool known = false;
    for (const auto& d : deployed) known = known || d == v;
    EXPECT_TRUE(known) << "a weight vector that was never deployed";
  }
  std::printf("online: %d runs completed, %d cancelled by newer demonstrations, %d reads by the planner\n",
              trainer.runsCompleted(), trainer.runsCancelled(), reads.load());
}

// A demonstration during a run cancels it; the next run starts warm from the cancelled run's best
// weights, and only runs that end deploy.
TEST(OnlineTrainer, ANewDemonstrationRestartsARunWarm) {
  const auto w = testing::smallWorld(40, 78);
  const auto sampled = testing::sampleDemos(w, {-1.0, 0.5, 1.0, 0.3, 0.2}, 7, 4);
  OnlineOptions options;
  options.budgetSeconds = 20.0;
  options.train.threads = 1;
  options.train.maxIterations = 100000;
  options.train.tolerance = 0.0;          // runs until the budget or a failed line search:
  options.train.gradientTolerance = 0.0;  // long enough to be interrupted
  std::atomic<int> deploys{0}, iterations{0};
  std::atomic<bool> added{false};
  options.train.onIteration = [&](int, double, double, double) {
    if (++iterations == 3)  // hold the first run here until the next demonstration has arrived
      while (!added) std::this_thread::yield();
  };
  OnlineTrainer trainer(std::vector<double>(5, 0.0), options,
                        [&](const std::vector<double>&, const TrainResult&) { ++deploys; });
  for (int i = 0; i < 6; ++i) trainer.addDemonstration(sampled.demos[static_cast<std::size_t>(i)]);
  while (iterations.load() < 3) std::this_thread::yield();  // the first run is under way
  trainer.addDemonstration(sampled.demos[6]);              // and is interrupted now
  added = true;
  trainer.waitIdle();
  EXPECT_GE(trainer.runsCancelled(), 1);
  EXPECT_EQ(trainer.runsCompleted(), 1);
  EXPECT_EQ(deploys.load(), 1);
  const auto runs = trainer.completedRuns();
  // The completed run started warm: its initial likelihood beats that of the zero weights.
  std::vector<IocWorkspace> ws;
  const double zeros = evaluateAll(std::vector<double>(5, 0.0), sampled.demos, ws, {}, nullptr, 1).logLikelihood;
  EXPECT_GT(runs.back().initialLogLikelihood, zeros);
}


// What a planner does with the weights while retraining runs: the reward layer's update (the
// master cost map's recompute before a plan) on a planner thread, against the trainer's deploys
// on its own thread. Every cost grid an update produced is the grid of exactly one deployed weight
// vector, all its cells from the same vector (run it under ThreadSanitizer: scripts/tsan.sh).
TEST(OnlineTrainer, LayerUpdatesDuringRetrainingUseOneWholeWeightVector) {
  const auto w = testing::smallWorld(24, 91);
  const std::vector<double> thetaStar{-1.0, 0.5, 1.0, 0.3, 0.2};
  const auto sampled = testing::sampleDemos(w, thetaStar, 4, 5);
  const std::vector<double> theta0(5, 0.0);
  const core::GridGeometry master = w.stack->geometry();
  IocRewardLayer layer("reward");
  ASSERT_TRUE(layer.configure(master));
  ASSERT_TRUE(layer.setFeatures(w.stack));
  ASSERT_TRUE(layer.setWeights(theta0));
  std::mutex deployedMutex;
  std::vector<std::vector<double>> deployed{theta0};
  OnlineOptions options;
  options.train.threads = 1;
  options.train.maxIterations = 4;
  OnlineTrainer trainer(theta0, options, [&](const std::vector<double>& weights, const TrainResult&) {
    {
      std::lock_guard<std::mutex> lock(deployedMutex);
      deployed.push_back(weights);
    }
    (void)layer.setWeights(weights);
  });
  std::atomic<bool> stop{false};
  std::atomic<int> updates{0};
  std::vector<std::vector<float>> grids;  // owned by the planner thread until it is joined
  std::thread planner([&] {
    const core::CostGrid m(master, 0.0f);
    while (!stop) {
      layer.update(m, costlayers::CellWindow::all(master));
      // Every grid that differs from the last one kept (a mixed one would differ from all).
      if (grids.size() < 400 && (grids.empty() || grids.back() != layer.costs().values()))
        grids.push_back(layer.costs().values());
      ++updates;
    }
  });
  for (const auto& d : sampled.demos) {
    trainer.addDemonstration(d);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // some arrive during a run, some after
  }
  trainer.waitIdle();
  // The planner runs one more whole update after the last deploy before it stops.
  for (const int n = updates.load(); updates.load() < n + 2;) std::this_thread::yield();
  stop = true;
  planner.join();
  ASSERT_FALSE(grids.empty());
  // The grid of each deployed vector, from a layer nobody else touches.
  std::vector<std::vector<float>> expected;
  IocRewardLayer reference("reference");
  ASSERT_TRUE(reference.configure(master));
  ASSERT_TRUE(reference.setFeatures(w.stack));
  for (const auto& v : deployed) {
    ASSERT_TRUE(reference.setWeights(v));
    reference.update(core::CostGrid(master, 0.0f), costlayers::CellWindow::all(master));
    expected.push_back(reference.costs().values());
  }
  for (std::size_t i = 0; i < grids.size(); ++i) {
    const bool whole = std::any_of(expected.begin(), expected.end(), [&](const auto& e) { return e == grids[i]; });
    EXPECT_TRUE(whole) << "update " << i << " mixed weight vectors or used one never deployed";
  }
  EXPECT_GE(trainer.runsCompleted(), 1);
  std::printf("online: %zu distinct cost grids seen by the planner, %zu weight vectors deployed, %d runs cancelled\n",
              grids.size(), deployed.size(), trainer.runsCancelled());
}

}  // namespace
}  // namespace latnav::learn
