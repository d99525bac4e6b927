#include "latnav/core/Grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using latnav::core::CellIndex;
using latnav::core::Grid;
using latnav::core::GridGeometry;

TEST(Grid, CellsAreRowMajorWithRowY) {
  const GridGeometry g{4, 3, 0.5, {0.0, 0.0}};
  EXPECT_EQ(g.cellCount(), 12u);
  EXPECT_EQ(g.index(0, 0), 0u);
  EXPECT_EQ(g.index(3, 0), 3u);
  EXPECT_EQ(g.index(0, 1), 4u);
  EXPECT_EQ(g.index(3, 2), 11u);
  Grid<int> grid(g, 7);
  ASSERT_EQ(grid.size(), 12u);
  EXPECT_EQ(grid(2, 1), 7);
  grid(2, 1) = 5;
  EXPECT_EQ(grid[g.index(2, 1)], 5);
  EXPECT_EQ(grid.width(), 4);
  EXPECT_EQ(grid.height(), 3);
  EXPECT_DOUBLE_EQ(grid.resolution(), 0.5);
  grid.fill(1);
  for (std::size_t i = 0; i < grid.size(); ++i) EXPECT_EQ(grid[i], 1);
}

TEST(Grid, ContainsOnlyCellsInsideTheMap) {
  const GridGeometry g{4, 3, 0.5, {0.0, 0.0}};
  EXPECT_TRUE(g.contains(0, 0));
  EXPECT_TRUE(g.contains(3, 2));
  EXPECT_FALSE(g.contains(4, 0));
  EXPECT_FALSE(g.contains(0, 3));
  EXPECT_FALSE(g.contains(-1, 0));
  EXPECT_FALSE(g.contains(CellIndex{0, -1}));
  EXPECT_DOUBLE_EQ(g.widthMeters(), 2.0);
  EXPECT_DOUBLE_EQ(g.heightMeters(), 1.5);
}

TEST(Grid, WorldToCellAndBackAboutTheOrigin) {
  // Origin: the lower-left corner of cell (0, 0).
  const GridGeometry g{10, 5, 0.2, {-1.0, 2.0}};
  EXPECT_EQ(g.worldToCell({-1.0, 2.0}), (CellIndex{0, 0}));
  EXPECT_EQ(g.worldToCell({-0.81, 2.39}), (CellIndex{0, 1}));
  EXPECT_EQ(g.worldToCell({0.99, 2.99}), (CellIndex{9, 4}));
  EXPECT_FALSE(g.worldToCell({1.05, 2.5}));  // right of the map
  EXPECT_FALSE(g.worldToCell({-1.01, 2.5}));
  EXPECT_FALSE(g.worldToCell({0.0, 1.99}));
  // Outside the map the unchecked conversion still floors.
  EXPECT_EQ(g.worldToCellUnchecked({-1.1, 1.9}), (CellIndex{-1, -1}));
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const auto c = g.cellCenter(x, y);
      EXPECT_NEAR(c.x, -1.0 + (x + 0.5) * 0.2, 1e-12);
      EXPECT_NEAR(c.y, 2.0 + (y + 0.5) * 0.2, 1e-12);
      EXPECT_EQ(g.worldToCell(c), (CellIndex{x, y}));
    }
}

TEST(Grid, WorldToCellRejectsNonFiniteAndHugeCoordinates) {
  const GridGeometry g{10, 10, 0.1, {0.0, 0.0}};
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(g.worldToCell({nan, 0.5}));
  EXPECT_FALSE(g.worldToCell({0.5, inf}));
  EXPECT_FALSE(g.worldToCell({1e300, 0.5}));
  EXPECT_FALSE(g.worldToCell({-1e300, -1e300}));
}

TEST(Grid, EqualityComparesGeometryAndValues) {
  const GridGeometry g{2, 2, 1.0, {0.0, 0.0}};
  Grid<float> a(g, 0.0f), b(g, 0.0f);
  EXPECT_EQ(a, b);
  b(1, 1) = 2.0f;
  EXPECT_FALSE(a == b);
  Grid<float> c(GridGeometry{2, 2, 0.5, {0.0, 0.0}}, 0.0f);
  EXPECT_FALSE(a == c);
}
