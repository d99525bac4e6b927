// Training under a time budget on a large grid (issue 19: `train --time-limit 2` on an 800 x 800
// site wrote a behaviour whose training.log_likelihood did not load again). What is asserted is
// behaviour, never wall-clock time: the status says the budget ran out, the weights returned are
// the best so far, and the behaviour written from the result loads back.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "LearnTestSupport.hpp"
#include "TrainBudgetSupport.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/MaxEntIoc.hpp"

namespace latnav::learn {
namespace {

using namespace budget;

namespace fs = std::filesystem;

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

}  // namespace
}  // namespace latnav::learn
