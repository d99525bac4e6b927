#include "latnav/learn/Behaviour.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "LearnTestSupport.hpp"
#include "latnav/core/AtomicFile.hpp"

namespace latnav::learn {
namespace {

namespace fs = std::filesystem;

Behaviour sample() {
  Behaviour b;
  b.name = "edge";
  b.featureSet = testing::featureSet("edge_set", {{"road", {3.0, 6.0}}, {"grass", {}}});
  b.weights = {-1.25, 0.5, 1.0 / 3.0, 2.0, -0.1};
  TrainingRecord r;
  r.demonstrations = {"a.csv", "b.csv"};
  r.iterations = 12;
  r.evaluations = 15;
  r.status = "converged";
  r.logLikelihood = -123.456789012345;
  r.initialLogLikelihood = -999.5;
  r.heldOutLogLikelihood = -55.5;
  r.seconds = 1.5;
  r.init = "random";
  r.seed = 42;
  b.training = r;
  return b;
}

TEST(Behaviour, RoundTripsExactlyThroughAnAtomicWrite) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_behaviour_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "edge.yaml").string();
  const Behaviour b = sample();
  ASSERT_TRUE(b.save(path));
  const auto back = Behaviour::load(path).value();
  EXPECT_EQ(back.name, "edge");
  EXPECT_EQ(back.featureNames(), (std::vector<std::string>{"road", "road_blur3", "road_blur6", "grass", "bias"}));
  EXPECT_EQ(back.weights, b.weights);  // bit-exact (17 significant digits)
  ASSERT_TRUE(back.training.has_value());
  EXPECT_EQ(back.training->demonstrations, b.training->demonstrations);
  EXPECT_EQ(back.training->logLikelihood, b.training->logLikelihood);
  EXPECT_EQ(back.training->heldOutLogLikelihood, b.training->heldOutLogLikelihood);
  EXPECT_EQ(back.training->seed, 42u);
  EXPECT_EQ(back.toYaml(), b.toYaml());
  // No temporary files are left beside it.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path().filename() == "edge.yaml" ? 1 : 100;
  EXPECT_EQ(files, 1);
}

// A lattice behaviour (train --model lattice) records its model and the learned per-primitive
// terms with their units; grid behaviour files (no kind) load as before.
TEST(Behaviour, ALatticeBehaviourRoundTripsItsPrimitiveTerms) {
  Behaviour b = sample();
  b.model = "lattice";
  b.primitiveTerms = {0.25, 3.5, 7.875, 1e3};
  b.minTurnInPlaceCost = 4.0;
  const std::string text = b.toYaml();
  EXPECT_NE(text.find("kind: lattice"), std::string::npos) << text;
  EXPECT_NE(text.find("turn_in_place: 7.875  # nats per rad"), std::string::npos) << text;
  EXPECT_NE(text.find("length: 0.25  # nats per cell length"), std::string::npos) << text;
  auto back = Behaviour::parse(text, "lat.yaml");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->model, "lattice");
  EXPECT_EQ(back->primitiveTerms, b.primitiveTerms);
  EXPECT_EQ(back->minTurnInPlaceCost, 4.0);
  EXPECT_EQ(back->toYaml(), text);
  EXPECT_EQ(Behaviour::parse(sample().toYaml(), "grid.yaml").value().model, "grid");

  // Errors: a lattice behaviour without its terms; a term out of range; terms on a grid behaviour.
  std::string noTerms = text.substr(0, text.find("primitive_terms:"));
  noTerms += text.substr(text.find("feature_set:"));
  auto missing = Behaviour::parse(noTerms, "lat.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("lat.yaml: missing key 'primitive_terms'"), std::string::npos)
      << missing.error().message;
  std::string negative = text;
  negative.replace(negative.find("reverse: 1000"), 13, "reverse: -1");
  auto bad = Behaviour::parse(negative, "lat.yaml");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("primitive_terms"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("reverse"), std::string::npos) << bad.error().message;
  std::string onGrid = sample().toYaml() + "primitive_terms: {length: 1, turn: 1, turn_in_place: 1, reverse: 1}\n";
  auto grid = Behaviour::parse(onGrid, "g.yaml");
  ASSERT_FALSE(grid);
  EXPECT_NE(grid.error().message.find("only a lattice behaviour (model: {kind: lattice}) has them"), std::string::npos)
      << grid.error().message;
  Behaviour noFloor = b;
  noFloor.minTurnInPlaceCost = 0.0;
  EXPECT_FALSE(noFloor.validate());
}

// A lattice behaviour's own cost floor (train --model lattice --min-step-cost) is written with it
// and read back; a grid behaviour's stays the grid learner's 3; a cost form that does not match
// the floor is an error naming the key and both.
TEST(Behaviour, ALatticeBehavioursCostFloorRoundTripsAndAGridsStaysThree) {
  Behaviour b = sample();
  b.model = "lattice";
  b.primitiveTerms = {0.25, 3.5, 7.875, 1.0};
  b.minTurnInPlaceCost = 4.0;
  b.minStepCost = 1.5;
  const std::string text = b.toYaml();
  EXPECT_NE(text.find("cost_per_cell: 1.5 + exp(theta^T phi), min_step_cost: 1.5"), std::string::npos) << text;
  auto back = Behaviour::parse(text, "lat.yaml");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->minStepCost, 1.5);
  EXPECT_EQ(back->toYaml(), text);
  std::string mismatch = text;
  mismatch.replace(mismatch.find("cost_per_cell: 1.5"), 18, "cost_per_cell: 3");
  auto bad = Behaviour::parse(mismatch, "lat.yaml");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("model.cost_per_cell"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("'1.5 + exp(theta^T phi)'"), std::string::npos) << bad.error().message;
  Behaviour grid = sample();
  grid.minStepCost = 1.5;
  const auto refused = grid.validate();
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("min_step_cost 1.5: a grid behaviour's is 3"), std::string::npos)
      << refused.error().message;
}

TEST(Behaviour, ALikelihoodNotEvaluatedIsWrittenAsNullAndLoadsAgain) {
  // Training stopped by its time limit mid-solve has no likelihood for its best weights (NaN).
  const fs::path dir = fs::temp_directory_path() / ("latnav_behaviour_nan_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "timed_out.yaml").string();
  Behaviour b = sample();
  b.training->logLikelihood = std::numeric_limits<double>::quiet_NaN();
  b.training->heldOutLogLikelihood = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(b.toYaml().find("log_likelihood: ~"), std::string::npos) << b.toYaml();
  ASSERT_TRUE(b.save(path));
  const auto back = Behaviour::load(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(std::isnan(back->training->logLikelihood));
  ASSERT_TRUE(back->training->heldOutLogLikelihood.has_value());
  EXPECT_TRUE(std::isnan(*back->training->heldOutLogLikelihood));
  EXPECT_EQ(back->training->initialLogLikelihood, -999.5);
  EXPECT_EQ(back->weights, b.weights);
  // A number that is not finite is still an error, naming the key.
  std::string text = b.toYaml();
  text.replace(text.find("initial_log_likelihood: -999.5"), 30, "initial_log_likelihood: .nan");
  std::ofstream(path) << text;
  const auto bad = Behaviour::load(path);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("initial_log_likelihood"), std::string::npos) << bad.error().message;
  fs::remove_all(dir);
}

TEST(Behaviour, BadFilesNameTheKey) {
  const std::string good = sample().toYaml();
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  auto nan = Behaviour::parse(replace("road_blur3: 0.5", "road_blur3: .nan"), "b.yaml");
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.error().message.find("b.yaml:"), std::string::npos);
  EXPECT_NE(nan.error().message.find("weights.road_blur3: expected a finite weight within +-1000, got '.nan'"), std::string::npos)
      << nan.error().message;
  // 1e308 passed the finite check and made every cost overflow.
  auto huge = Behaviour::parse(replace("road_blur3: 0.5", "road_blur3: 1e308"), "b.yaml");
  ASSERT_FALSE(huge);
  EXPECT_NE(huge.error().message.find("weights.road_blur3: expected a finite weight within +-1000, got '1e308'"),
            std::string::npos)
      << huge.error().message;
  auto missing = Behaviour::parse(replace("  road_blur6: 0.3333333333333333\n", ""), "b.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("missing key 'road_blur6'"), std::string::npos) << missing.error().message;
  auto extra = Behaviour::parse(replace("  bias: -0.1\n", "  bias: -0.1\n  water: 1\n"), "b.yaml");
  ASSERT_FALSE(extra);
  EXPECT_NE(extra.error().message.find("unknown key 'water'"), std::string::npos) << extra.error().message;
  auto version = Behaviour::parse(replace("format_version: 1", "format_version: 7"), "b.yaml");
  ASSERT_FALSE(version);
  EXPECT_NE(version.error().message.find("format_version: expected format version 1, got '7'"), std::string::npos)
      << version.error().message;
  auto model = Behaviour::parse(replace("min_step_cost: 3", "min_step_cost: 2"), "b.yaml");
  ASSERT_FALSE(model);
  EXPECT_NE(model.error().message.find("model.min_step_cost"), std::string::npos) << model.error().message;
  auto malformed = Behaviour::parse("name: [unclosed", "b.yaml");
  ASSERT_FALSE(malformed);
  EXPECT_NE(malformed.error().message.find("b.yaml:1: malformed YAML"), std::string::npos) << malformed.error().message;
  Behaviour wrongCount = sample();
  wrongCount.weights.pop_back();
  const fs::path never = fs::temp_directory_path() / ("latnav_never_" + std::to_string(::getpid()) + ".yaml");
  EXPECT_FALSE(wrongCount.save(never.string()));
  EXPECT_FALSE(fs::exists(never));
}

}  // namespace
}  // namespace latnav::learn
