#include "latnav/lattice/FootprintCells.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "latnav/core/Pose2.hpp"

using latnav::core::GridGeometry;
using latnav::core::Polygon;
using latnav::lattice::CellOffset;
using latnav::lattice::checkFootprintFits;
using latnav::lattice::footprintCells;
using latnav::lattice::sweptCells;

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

// ---- Brute force: the exact area each cell shares with the placed polygon (Sutherland-Hodgman
// clipping of the polygon to the cell square; correct for non-convex polygons too, whose clipped
// result may hold zero-area slivers), written independently of footprintCells.
namespace {

using latnav::core::Point2;
using latnav::core::Pose2;

std::vector<Point2> clipHalfPlane(const std::vector<Point2>& poly, int axis, double bound, bool keepBelow) {
  std::vector<Point2> out;
  auto coord = [axis](const Point2& p) { return axis == 0 ? p.x : p.y; };
  auto inside = [&](const Point2& p) { return keepBelow ? coord(p) <= bound : coord(p) >= bound; };
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point2& a = poly[i];
    const Point2& b = poly[(i + 1) % poly.size()];
    const bool ia = inside(a), ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double t = (bound - coord(a)) / (coord(b) - coord(a));
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    }
  }
  return out;
}

double shoelace(const std::vector<Point2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) a += p[i].x * p[(i + 1) % p.size()].y - p[(i + 1) % p.size()].x * p[i].y;
  return std::abs(0.5 * a);
}

//! Area of `placed` inside cell (cx, cy) of size `res` centred at (cx * res, cy * res).
double overlapArea(const std::vector<Point2>& placed, int cx, int cy, double res) {
  std::vector<Point2> p = placed;
  p = clipHalfPlane(p, 0, (cx - 0.5) * res, false);
  p = clipHalfPlane(p, 0, (cx + 0.5) * res, true);
  p = clipHalfPlane(p, 1, (cy - 0.5) * res, false);
  p = clipHalfPlane(p, 1, (cy + 0.5) * res, true);
  return p.size() < 3 ? 0.0 : shoelace(p);
}

//! Cells whose overlap with the footprint at `pose` exceeds `minFraction` of a cell.
std::set<CellOffset> bruteCells(const Polygon& footprint, const Pose2& pose, double res, double minFraction) {
  const Polygon placed = footprint.transformed(pose);
  double x0, x1, y0, y1;
  placed.bounds(x0, x1, y0, y1);
  std::set<CellOffset> cells;
  for (int cx = static_cast<int>(std::floor(x0 / res)) - 1; cx <= static_cast<int>(std::ceil(x1 / res)) + 1; ++cx)
    for (int cy = static_cast<int>(std::floor(y0 / res)) - 1; cy <= static_cast<int>(std::ceil(y1 / res)) + 1; ++cy)
      if (overlapArea(placed.vertices(), cx, cy, res) > minFraction * res * res) cells.insert({cx, cy});
  return cells;
}

//! A random footprint about the vehicle's origin (which it contains): a rectangle, a convex
//! polygon or a star-shaped (non-convex) one.
Polygon randomFootprint(std::mt19937& rng, double res) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int kind = static_cast<int>(rng() % 3);
  if (kind == 0)
    return Polygon::rectangle(-res * (0.3 + 4 * u(rng)), res * (0.3 + 5 * u(rng)), -res * (0.3 + 3 * u(rng)),
                              res * (0.3 + 3 * u(rng)));
  const int n = 3 + static_cast<int>(rng() % 7);
  std::vector<double> angles;
  for (int i = 0; i < n; ++i) angles.push_back(2 * latnav::core::kPi * u(rng));
  std::sort(angles.begin(), angles.end());
  const double a = res * (1.0 + 4 * u(rng)), b = res * (1.0 + 3 * u(rng));
  std::vector<Point2> v;
  for (double t : angles) {
    const double r = kind == 1 ? 1.0 : 0.35 + 0.65 * u(rng);  // 1: on an ellipse (convex)
    v.push_back({r * a * std::cos(t), r * b * std::sin(t)});
  }
  const Polygon p(v);
  // A triangle of nearly collinear angles may miss the origin; the suite wants it inside.
  return p.contains({0.0, 0.0}) ? p : Polygon::rectangle(-a, a, -b, b);
}

}  // namespace

TEST(FootprintCells, MatchesTheExactOverlapAreaOfRandomFootprints) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double res = trial % 2 == 0 ? 0.1 : 0.05;
    const Polygon fp = randomFootprint(rng, res);
    const Pose2 pose{u(rng) * res, u(rng) * res, latnav::core::kPi * u(rng)};
    const auto cells = footprintCells(fp, pose, res);
    const std::set<CellOffset> got(cells.begin(), cells.end());
    ASSERT_EQ(got.size(), cells.size()) << "sorted, unique";
    ASSERT_TRUE(std::is_sorted(cells.begin(), cells.end()));
    // Every cell with a clear share of the area is covered; every covered cell shares some area
    // (cells the polygon merely grazes, below 1e-9 of a cell, may go either way).
    for (const auto& c : bruteCells(fp, pose, res, 1e-9))
      EXPECT_TRUE(got.count(c)) << "trial " << trial << ": cell (" << c.dx << ", " << c.dy << ") missed";
    const auto touched = bruteCells(fp, pose, res, 0.0);
    for (const auto& c : got)
      EXPECT_TRUE(touched.count(c)) << "trial " << trial << ": cell (" << c.dx << ", " << c.dy << ") has no overlap";
    compared += static_cast<int>(got.size());
  }
  EXPECT_GT(compared, 3000);
}

TEST(SweptCells, CoverTheDenselySampledSweepWithinOneRingOfCells) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const double res = 0.1;
    const Polygon fp = randomFootprint(rng, res);
    // A primitive: an arc (or a straight line, or a turn in place) from the centre of cell (0, 0).
    const double theta0 = 2 * latnav::core::kPi * u(rng);
    const double length = trial % 5 == 4 ? 0.0 : res * (1 + 6 * u(rng));
    const double turn = (u(rng) - 0.5) * (trial % 5 == 4 ? 3.0 : 1.6);
    const int n = 2 + static_cast<int>(rng() % 9);
    std::vector<Pose2> poses;
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      const double th = theta0 + turn * t;
      if (std::abs(turn) < 1e-9 || length == 0.0) {
        poses.push_back({length * t * std::cos(theta0), length * t * std::sin(theta0), latnav::core::normalizeAngle(th)});
      } else {
        const double r = length / turn;
        poses.push_back({r * (std::sin(th) - std::sin(theta0)), -r * (std::cos(th) - std::cos(theta0)),
                         latnav::core::normalizeAngle(th)});
      }
    }
    const auto swept = sweptCells(fp, poses, res);
    const std::set<CellOffset> got(swept.begin(), swept.end());
    ASSERT_EQ(got.size(), swept.size());
    // The exact sweep, approximated from inside: the footprint every 1/80 of each step.
    std::set<CellOffset> dense, touched;
    for (std::size_t i = 0; i + 1 < poses.size(); ++i)
      for (int k = 0; k <= 80; ++k) {
        const double t = k / 80.0;
        const double dth = latnav::core::normalizeAngle(poses[i + 1].theta - poses[i].theta);
        const Pose2 p{poses[i].x + t * (poses[i + 1].x - poses[i].x), poses[i].y + t * (poses[i + 1].y - poses[i].y),
                      poses[i].theta + t * dth};
        for (const auto& c : bruteCells(fp, p, res, 1e-9)) dense.insert(c);
        for (const auto& c : bruteCells(fp, p, res, 0.0)) touched.insert(c);
      }
    for (const auto& c : dense)
      EXPECT_TRUE(got.count(c)) << "trial " << trial << ": swept cell (" << c.dx << ", " << c.dy << ") missed";
    // Conservative, not loose: every extra cell neighbours a cell the footprint really enters.
    for (const auto& c : got) {
      bool near = false;
      for (int dx = -1; dx <= 1 && !near; ++dx)
        for (int dy = -1; dy <= 1 && !near; ++dy) near = touched.count({c.dx + dx, c.dy + dy}) > 0;
      EXPECT_TRUE(near) << "trial " << trial << ": cell (" << c.dx << ", " << c.dy << ") is beyond the ring";
    }
  }
}
