// Training under a time budget on a large grid (issue 19: `train --time-limit 2` on an 800 x 800
// site wrote a behaviour whose training.log_likelihood did not load again). What is asserted is
// behaviour, never wall-clock time: the status says the budget ran out, the weights returned are
// the best so far, and the behaviour written from the result loads back.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../navstack/CliRun.hpp"
#include "LearnTestSupport.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/MaxEntIoc.hpp"

namespace latnav::learn {
namespace {

namespace fs = std::filesystem;
using latnav::testing::runLatnav;

constexpr int kSize = 800;  // cells a side, at 0.5 m: the 800 x 800 site

const core::GridGeometry& grid() {
  static const core::GridGeometry g{kSize, kSize, 0.5, {0.0, 0.0}};
  return g;
}

const perception::BinaryMaps& maps() {
  static const perception::BinaryMaps m = [] {
    perception::BinaryMaps out;
    out["road"] = testing::blobs(grid(), 71, 0.35, 3.0);
    out["grass"] = testing::blobs(grid(), 72, 0.4, 2.0);
    return out;
  }();
  return m;
}

const perception::FeatureSet& set() {
  static const perception::FeatureSet s = testing::featureSet("budget", {{"road", {2.0}}, {"grass", {3.0}}});
  return s;
}

//! Straight 8-connected cell lines across the grid (no solve needed to make them).
std::vector<core::CellIndex> line(core::CellIndex a, core::CellIndex b) {
  std::vector<core::CellIndex> cells{a};
  while (!(cells.back() == b)) {
    core::CellIndex c = cells.back();
    c.x += (b.x > c.x) - (b.x < c.x);
    c.y += (b.y > c.y) - (b.y < c.y);
    cells.push_back(c);
  }
  return cells;
}

const std::vector<std::pair<core::CellIndex, core::CellIndex>>& ends() {
  static const std::vector<std::pair<core::CellIndex, core::CellIndex>> e{
      {{5, 5}, {kSize - 6, kSize - 6}}, {{5, kSize / 2}, {kSize - 6, kSize / 2}}, {{kSize - 6, 5}, {5, kSize - 6}}};
  return e;
}

std::vector<Demonstration> demonstrations() {
  const auto stack = testing::makeStack(set(), maps());
  const core::Grid<std::uint8_t> lethal(grid(), 0);
  std::vector<Demonstration> demos;
  for (std::size_t i = 0; i < ends().size(); ++i) {
    auto d = makeDemonstrationFromCells("line" + std::to_string(i), line(ends()[i].first, ends()[i].second), stack, lethal);
    EXPECT_TRUE(d) << (d ? "" : d.error().message);
    if (d) demos.push_back(std::move(*d));
  }
  return demos;
}

//! A scratch folder per test and process (ctest runs the tests of this file in parallel processes),
//! removed by the test when it is done.
fs::path scratch(const std::string& test) {
  auto d = fs::temp_directory_path() / ("latnav_train_budget_" + test + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A budget already spent when training starts: the first evaluation is cut off, the initial
// weights come back with status deadline and no likelihood (NaN: not evaluated, not 0), and the
// behaviour written from them loads again with its status.
TEST(TrainBudget, AnExhaustedBudgetOnALargeGridReturnsTheInitialWeightsAndALoadableBehaviour) {
  const auto demos = demonstrations();
  ASSERT_EQ(demos.size(), ends().size());
  const std::vector<double> theta0 = randomWeights(demos.front().stack->names().size(), 7);
  TrainOptions options;
  options.l2 = 0.1;
  const auto r = trainMaxEnt(demos, theta0, options, core::StopCondition::afterSeconds(0.0));
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->status, TrainStatus::Deadline) << r->message;
  EXPECT_STREQ(toString(r->status), "deadline");
  EXPECT_EQ(r->message, "the time budget ran out during the first evaluation");
  EXPECT_EQ(r->theta, theta0);  // the best weights so far: the only ones there are
  EXPECT_TRUE(std::isnan(r->logLikelihood));
  EXPECT_TRUE(std::isnan(r->initialLogLikelihood)) << r->initialLogLikelihood;

  Behaviour b;
  b.name = "budget";
  b.featureSet = set();
  b.weights = r->theta;
  TrainingRecord rec;
  rec.demonstrations = {"line0", "line1", "line2"};
  EXPECT_TRUE(r->history.empty());  // not even iteration 0 (the initial weights) was evaluated
  rec.iterations = 0;
  rec.evaluations = r->evaluations;
  rec.status = toString(r->status);
  rec.logLikelihood = r->logLikelihood;
  rec.initialLogLikelihood = r->initialLogLikelihood;
  b.training = rec;
  const fs::path dir = scratch("exhausted");
  const std::string path = (dir / "exhausted.yaml").string();
  ASSERT_TRUE(b.save(path));
  const auto text = core::readFile(path);
  ASSERT_TRUE(text);
  EXPECT_EQ(text->find("nan"), std::string::npos) << *text;
  const auto back = Behaviour::load(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->weights, theta0);
  ASSERT_TRUE(back->training.has_value());
  EXPECT_EQ(back->training->status, "deadline");
  EXPECT_TRUE(std::isnan(back->training->logLikelihood));
  EXPECT_TRUE(std::isnan(back->training->initialLogLikelihood));
  fs::remove_all(dir);
}

// The reproducer through the CLI: `train --time-limit` on an 800 x 800 site. 0.05 s
// cannot train a model on 640,000 cells, whatever the machine: the run ends with status deadline
// (exit 3), and the behaviour it wrote loads again, with the weights it reported. Whether the
// budget ran out in the first evaluation (the initial weights, zeros) or later (a likelihood at
// least the initial one) depends on the machine; both are checked.
TEST(TrainBudget, TrainCliWithATinyTimeLimitOnAn800By800SiteWritesALoadableBehaviour) {
  const fs::path dir = scratch("cli");
  const std::string site = (dir / "site").string();
  ASSERT_TRUE(testing::writeBinaryMapsStack(maps(), grid(), site));
  const std::string features = (dir / "set.yaml").string();
  ASSERT_TRUE(core::writeFileAtomic(features, "name: budget\nmaps:\n  - source: road\n    radii: [2]\n"
                                              "  - source: grass\n    radii: [3]\n"));
  std::string demos;
  for (std::size_t i = 0; i < ends().size(); ++i) {
    const std::string csv = (dir / ("line" + std::to_string(i) + ".csv")).string();
    testing::writeTrajectoryCsv(csv, cellsToTrajectory(line(ends()[i].first, ends()[i].second), grid()));
    demos += " " + csv;
  }
  const std::string out = (dir / "b.yaml").string();
  const auto r = runLatnav("--json train --demos" + demos + " --site " + site + " --features " + features +
                           " --lethal none --init zeros --time-limit 0.05 --out " + out);
  EXPECT_EQ(r.code, 3) << r.out;
  const auto jsonStart = r.out.find("{\n");
  ASSERT_NE(jsonStart, std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(jsonStart));
  EXPECT_EQ(j["status"], "deadline") << r.out;

  const auto b = Behaviour::load(out);
  ASSERT_TRUE(b) << b.error().message;
  ASSERT_TRUE(b->training.has_value());
  EXPECT_EQ(b->training->status, "deadline");
  ASSERT_EQ(b->weights.size(), j["weights"].size());
  for (std::size_t f = 0; f < b->weights.size(); ++f) EXPECT_EQ(b->weights[f], j["weights"][f]["weight"].get<double>()) << f;
  // iterations: 0 when the first evaluation was cut off (it was written -1: no history yet).
  EXPECT_GE(b->training->iterations, 0);
  EXPECT_EQ(j["iterations"].get<int>(), b->training->iterations);
  if (b->training->iterations == 0) {
    for (double w : b->weights) EXPECT_EQ(w, 0.0);
  } else {
    EXPECT_GE(b->training->logLikelihood, b->training->initialLogLikelihood);
  }
  const auto text = core::readFile(out);
  ASSERT_TRUE(text);
  EXPECT_EQ(text->find("nan"), std::string::npos) << *text;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace latnav::learn
