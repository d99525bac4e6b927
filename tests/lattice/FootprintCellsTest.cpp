#include "latnav/lattice/FootprintCells.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "latnav/core/Pose2.hpp"

using latnav::core::GridGeometry;
using latnav::core::Polygon;
using latnav::lattice::CellOffset;
using latnav::lattice::checkFootprintFits;
using latnav::lattice::footprintCells;

namespace {

void expectBox(const std::vector<CellOffset>& cells, int x0, int x1, int y0, int y1) {
  ASSERT_EQ(cells.size(), static_cast<std::size_t>((x1 - x0 + 1) * (y1 - y0 + 1)));
  for (int x = x0; x <= x1; ++x)
    for (int y = y0; y <= y1; ++y)
      EXPECT_TRUE(std::binary_search(cells.begin(), cells.end(), CellOffset{x, y})) << x << ", " << y;
}

}  // namespace

TEST(FootprintCells, PointRobotCoversTheCellUnderThePose) {
  const auto cells = footprintCells(Polygon{}, {0.0, 0.0, 0.3}, 0.1);
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0], (CellOffset{0, 0}));
  // A pose 0.12 m ahead of cell (0, 0)'s centre lies in cell (1, 0) (cells span +-0.05 m).
  EXPECT_EQ(footprintCells(Polygon{}, {0.12, -0.07, 0.0}, 0.1), (std::vector<CellOffset>{{1, -1}}));
}

TEST(FootprintCells, RectangleCoversEveryCellItOverlaps) {
  // 0.6 m x 0.4 m on 0.1 m cells: x in [-0.3, 0.3] meets cells -3..3, y in [-0.2, 0.2] cells -2..2.
  const Polygon box = Polygon::rectangle(-0.3, 0.3, -0.2, 0.2);
  expectBox(footprintCells(box, {0.0, 0.0, 0.0}, 0.1), -3, 3, -2, 2);
  // Turned a quarter: the long side lies along y.
  expectBox(footprintCells(box, {0.0, 0.0, latnav::core::kPi / 2}, 0.1), -2, 2, -3, 3);
  // Moved by two cells: the same shape, shifted.
  expectBox(footprintCells(box, {0.2, -0.1, 0.0}, 0.1), -1, 5, -3, 1);
}

TEST(FootprintCells, AFootprintMustBeFiniteAndFitTheMap) {
  const GridGeometry map{100, 50, 0.1, {0.0, 0.0}};  // 10 m x 5 m: diagonal 11.18 m
  EXPECT_TRUE(checkFootprintFits(Polygon{}, map, "planner"));
  EXPECT_TRUE(checkFootprintFits(Polygon::rectangle(-0.5, 0.5, -0.3, 0.3), map, "planner"));
  const auto huge = checkFootprintFits(Polygon::rectangle(-5e5, 5e5, -5e5, 5e5), map, "planner");
  ASSERT_FALSE(huge);
  EXPECT_EQ(huge.error().message,
            "planner: the footprint reaches 707106.781187 m from the vehicle's origin, more than the map's diagonal "
            "(11.180340 m); footprints are in metres");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto bad = checkFootprintFits(Polygon({{nan, 0.0}, {1.0, 1.0}, {0.0, 1.0}}), map, "lattice environment");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "lattice environment: footprint vertex (nan, 0.000000) is not finite");
}
