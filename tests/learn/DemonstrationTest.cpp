#include "latnav/learn/Demonstration.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

#include "LearnTestSupport.hpp"

namespace latnav::learn {
namespace {

using core::CellIndex;

std::shared_ptr<const perception::FeatureStack> plainStack() {
  const core::GridGeometry g{20, 10, 0.5, {1.0, -2.0}};
  perception::BinaryMaps maps;
  maps["road"] = core::Grid<std::uint8_t>(g, 0);
  return testing::makeStack(testing::featureSet("p", {{"road", {1.0}}}), maps);
}

core::Trajectory traj(std::vector<std::pair<double, double>> xy) {
  core::Trajectory t;
  for (auto [x, y] : xy) t.poses.push_back({x, y, 0.0});
  return t;
}

TEST(Demonstration, RasterisesIntoAnEightConnectedPathWithoutGaps) {
  const auto stack = plainStack();
  // Two poses 4 m apart: the cells between them are filled in; duplicates merge.
  const auto demo = makeDemonstration("d", traj({{1.1, -1.9}, {1.2, -1.8}, {5.1, -0.4}}), stack, {}).value();
  EXPECT_EQ(demo.start(), (CellIndex{0, 0}));
  EXPECT_EQ(demo.goal(), (CellIndex{8, 3}));
  for (std::size_t i = 1; i < demo.cells.size(); ++i) {
    EXPECT_LE(std::abs(demo.cells[i].x - demo.cells[i - 1].x), 1);
    EXPECT_LE(std::abs(demo.cells[i].y - demo.cells[i - 1].y), 1);
    EXPECT_FALSE(demo.cells[i] == demo.cells[i - 1]);
  }
  EXPECT_EQ(demo.cells.size(), 9u);  // max(|dx|, |dy|) + 1
  EXPECT_NEAR(demo.lengthCells(), 5.0 + 3.0 * std::sqrt(2.0), 1e-12);
}

TEST(Demonstration, PathIsCutAtTheFirstVisitOfTheGoal) {
  const auto stack = plainStack();
  std::vector<CellIndex> cells{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {2, 0}, {3, 0}};
  const auto demo = makeDemonstrationFromCells("loop", cells, stack, {}).value();
  EXPECT_EQ(demo.cells.size(), 4u);
}

TEST(Demonstration, RejectionsSayWhichAndWhere) {
  const auto stack = plainStack();
  auto empty = makeDemonstration("e.csv", traj({}), stack, {});
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().message, "demonstration e.csv: no poses (an empty demonstration)");

  auto off = makeDemonstration("off.csv", traj({{1.5, -1.5}, {11.5, -1.5}}), stack, {});
  ASSERT_FALSE(off);
  EXPECT_EQ(off.error().message,
            "demonstration off.csv: pose 1 at (11.5, -1.5) m is off the map (extent [1, 11] x [-2, 3] m)");

  auto single = makeDemonstration("one.csv", traj({{1.1, -1.9}, {1.3, -1.7}}), stack, {});
  ASSERT_FALSE(single);
  EXPECT_NE(single.error().message.find("one.csv: fewer than two distinct cells"), std::string::npos)
      << single.error().message;

  core::Grid<std::uint8_t> lethal(stack->geometry(), 0);
  for (int y = 0; y < 10; ++y) lethal(5, y) = 1;
  std::vector<CellIndex> cells;
  for (int x = 0; x < 10; ++x) cells.push_back({x, 2});
  auto tooMany = makeDemonstrationFromCells("wall.csv", cells, stack, lethal);
  ASSERT_FALSE(tooMany);
  EXPECT_EQ(tooMany.error().message,
            "demonstration wall.csv: 1 of its 10 cells (10 %) are lethal, the first at cell 5 (5, 2) = (3.75, "
            "-0.75) m; more than 5 % is rejected");

  // 1 of 25 cells (4 %): a warning, and passable for this demonstration.
  cells.clear();
  for (int x = 0; x < 20; ++x) cells.push_back({x, 2});
  for (int y = 3; y < 8; ++y) cells.push_back({19, y});
  const auto warned = makeDemonstrationFromCells("noisy.csv", cells, stack, lethal).value();
  ASSERT_EQ(warned.warnings.size(), 1u);
  EXPECT_NE(warned.warnings[0].find("treated as passable"), std::string::npos);
  EXPECT_EQ(warned.lethalCellsOnPath, 1u);
  EXPECT_EQ(warned.passable(5, 2), 1);
  EXPECT_EQ(warned.passable(5, 3), 0);
}

}  // namespace
}  // namespace latnav::learn
