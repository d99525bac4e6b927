// `latnav train --time-limit` on the 800 x 800 site of TrainBudgetTest (issue 19's reproducer):
// the deadline status, and a behaviour that loads again with the weights the run reported.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "../learn/TrainBudgetSupport.hpp"
#include "CliRun.hpp"
#include "latnav/core/AtomicFile.hpp"
#include "latnav/learn/Behaviour.hpp"

namespace latnav::learn {
namespace {

namespace fs = std::filesystem;
using namespace budget;
using latnav::testing::runLatnav;

// The reproducer through the CLI: `train --time-limit` on an 800 x 800 site. 0.05 s
// cannot train a model on 640,000 cells, whatever the machine: the run ends with status deadline
// (exit 3), and the behaviour it wrote loads again, with the weights it reported. Whether the
// budget ran out in the first evaluation (the initial weights, zeros) or later (a likelihood at
// least the initial one) depends on the machine; both are checked.
TEST(TrainBudgetCli, TrainCliWithATinyTimeLimitOnAn800By800SiteWritesALoadableBehaviour) {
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
