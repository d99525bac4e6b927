// The grid swept-cell model (FootprintCells) against FCL's exact footprint checks on random
// primitive / footprint / obstacle layouts: no collision FCL finds may be missed, and every extra
// cell the grid model flags lies within one cell ring of a cell the footprint really touches.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>
#include <set>
#include <sstream>

#include "latnav/lattice/FootprintCells.hpp"
#include "latnav/primitives/CollisionChecker.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"
#include "latnav/primitives/UrdfModel.hpp"

namespace {

using namespace latnav;
using primitives::CellXY;

core::Polygon randomFootprint(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng) < 0.5) {  // a box, off-centre like a vehicle whose base frame is on the rear axle
    const double len = 0.15 + 0.8 * u(rng), wid = 0.1 + 0.5 * u(rng), off = (u(rng) - 0.5) * 0.4 * len;
    return core::Polygon::rectangle(off - len / 2, off + len / 2, -wid / 2, wid / 2);
  }
  std::vector<core::Point2> pts;  // a random convex polygon about the origin
  for (int i = 0; i < 7; ++i) {
    const double a = core::kTwoPi * u(rng), r = 0.08 + 0.4 * u(rng);
    pts.push_back({r * std::cos(a), r * std::sin(a)});
  }
  pts.push_back({0.05, 0.05});
  pts.push_back({-0.05, -0.05});
  return primitives::convexHull(pts);
}

// Overlap area of a convex polygon and the axis-aligned square [cx +- h] x [cy +- h], by clipping
// (Sutherland-Hodgman): an FCL-independent referee for disagreements.
double overlapArea(const core::Polygon& poly, double cx, double cy, double h) {
  std::vector<core::Point2> pts = poly.vertices(), next;
  auto clip = [&](auto inside, auto cut) {
    next.clear();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const core::Point2 a = pts[i], b = pts[(i + 1) % pts.size()];
      const bool ia = inside(a), ib = inside(b);
      if (ia) next.push_back(a);
      if (ia != ib) next.push_back(cut(a, b));
    }
    pts.swap(next);
  };
  auto cutX = [](double x) {
    return [x](core::Point2 a, core::Point2 b) { return core::Point2{x, a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)}; };
  };
  auto cutY = [](double y) {
    return [y](core::Point2 a, core::Point2 b) { return core::Point2{a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y), y}; };
  };
  clip([&](core::Point2 p) { return p.x >= cx - h; }, cutX(cx - h));
  if (!pts.empty()) clip([&](core::Point2 p) { return p.x <= cx + h; }, cutX(cx + h));
  if (!pts.empty()) clip([&](core::Point2 p) { return p.y >= cy - h; }, cutY(cy - h));
  if (!pts.empty()) clip([&](core::Point2 p) { return p.y <= cy + h; }, cutY(cy + h));
  return pts.size() < 3 ? 0.0 : std::fabs(core::Polygon(pts).area());
}

// Largest overlap of the footprint with cell (cx, cy) over the poses, densified like the checker.
double maxOverlap(const core::Polygon& fp, const std::vector<core::Pose2>& poses, int cx, int cy, double res) {
  double best = 0.0;
  const double radius = fp.circumscribedRadius(), step = res / 16;
  auto at = [&](const core::Pose2& p) { best = std::max(best, overlapArea(fp.transformed(p), cx * res, cy * res, res / 2)); };
  at(poses[0]);
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const core::Pose2 a = poses[i - 1], b = poses[i];
    const double dth = core::normalizeAngle(b.theta - a.theta);
    const int n = std::max(1, static_cast<int>(std::ceil(std::max(std::hypot(b.x - a.x, b.y - a.y), std::fabs(dth) * radius) / step)));
    for (int k = 1; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      at({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.theta + t * dth});
    }
  }
  return best;
}

struct Tally {
  int layouts = 0, fclCells = 0, gridCells = 0, extraCells = 0, missedCells = 0, outsideRing = 0;
  int bothCollide = 0, fclOnly = 0, gridOnly = 0, neither = 0;
  std::vector<std::string> disagreements;
};

TEST(SweptCellsVsFcl, GridModelIsConservativeWithinOneRing) {
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double res = 0.05;
  std::vector<primitives::MotionPrimitiveSet> sets;
  for (auto model : {primitives::DriveModel::Differential, primitives::DriveModel::ReedsShepp}) {
    for (double radius : {0.4, 1.0}) {
      primitives::GeneratorParams p;
      p.model = model;
      p.resolution_m = res;
      p.turningRadius_m = radius;
      sets.push_back(primitives::generatePrimitives(p).value());
    }
  }
  Tally t;
  for (int layout = 0; layout < 120; ++layout) {
    const core::Polygon fp = randomFootprint(rng);
    const auto& set = sets[static_cast<std::size_t>(layout) % sets.size()];
    const auto& prim = set.all()[static_cast<std::size_t>(rng() % set.size())];
    auto checker = primitives::CollisionChecker::create(fp);
    ASSERT_TRUE(checker) << checker.error().message;
    const std::vector<lattice::CellOffset> grid = lattice::sweptCells(fp, prim.poses, res);
    const std::vector<CellXY> exact = checker->sweptCells(prim.poses, res);
    std::set<std::pair<int, int>> gridSet, exactSet;
    for (const auto& c : grid) gridSet.insert({c.dx, c.dy});
    for (const auto& c : exact) exactSet.insert({c.x, c.y});
    ++t.layouts;
    t.fclCells += static_cast<int>(exact.size());
    t.gridCells += static_cast<int>(grid.size());
    std::ostringstream where;
    where << "layout " << layout << " (primitive " << prim.id << " from heading " << prim.startHeading << ", "
          << toString(prim.kind) << ", footprint " << fp.size() << " vertices, area " << fp.area() << ")";
    for (const auto& c : exactSet)
      if (!gridSet.count(c)) {
        ++t.missedCells;
        t.disagreements.push_back(where.str() + ": FCL cell (" + std::to_string(c.first) + ", " +
                                  std::to_string(c.second) + ") missing from the grid model; overlap by clipping " +
                                  std::to_string(maxOverlap(fp, prim.poses, c.first, c.second, res) / (res * res)) +
                                  " of the cell");
      }
    for (const auto& c : gridSet) {
      if (exactSet.count(c)) continue;
      ++t.extraCells;
      bool near = false;
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx) near = exactSet.count({c.first + dx, c.second + dy}) > 0;
      if (!near) {
        ++t.outsideRing;
        t.disagreements.push_back(where.str() + ": grid cell (" + std::to_string(c.first) + ", " +
                                  std::to_string(c.second) + ") is more than one ring from every FCL cell");
      }
    }
    // Random obstacles (1 % of the cells around the primitive): collide or not, by each model.
    // FCL's verdict comes from CollisionChecker::checkPath on an occupancy grid (the path check
    // latnav feasibility uses), sampled as finely as the exact swept cells above.
    const int half = 40;
    core::Grid<std::uint8_t> occ(core::GridGeometry{2 * half + 1, 2 * half + 1, res, {-(half + 0.5) * res, -(half + 0.5) * res}}, 0);
    bool gridHit = false, exactHit = false;
    for (int y = 0; y < occ.height(); ++y)
      for (int x = 0; x < occ.width(); ++x)
        if (u(rng) < 0.01) {
          occ(x, y) = 1;
          gridHit |= gridSet.count({x - half, y - half}) > 0;
          exactHit |= exactSet.count({x - half, y - half}) > 0;
        }
    checker->setObstacles(occ);
    const bool pathHit = !checker->checkPath(prim.poses, res / 16).empty();
    EXPECT_EQ(pathHit, exactHit) << where.str();
    t.bothCollide += gridHit && pathHit;
    t.fclOnly += pathHit && !gridHit;
    t.gridOnly += gridHit && !pathHit;
    t.neither += !gridHit && !pathHit;
    if (pathHit && !gridHit) t.disagreements.push_back(where.str() + ": FCL finds a collision the grid model misses");
  }
  std::cout << "swept cells vs FCL: " << t.layouts << " layouts; cells: FCL " << t.fclCells << ", grid " << t.gridCells
            << ", grid-only " << t.extraCells << " (" << (100.0 * t.extraCells / std::max(1, t.gridCells))
            << " %), missed " << t.missedCells << ", beyond one ring " << t.outsideRing << "\n"
            << "obstacle layouts: both collide " << t.bothCollide << ", neither " << t.neither << ", grid only "
            << t.gridOnly << ", FCL only (missed) " << t.fclOnly << "\n";
  for (const auto& d : t.disagreements) std::cout << "  disagreement: " << d << "\n";
  EXPECT_EQ(t.missedCells, 0);
  EXPECT_EQ(t.outsideRing, 0);
  EXPECT_EQ(t.fclOnly, 0);
  EXPECT_GT(t.bothCollide, 0);  // the layouts do exercise collisions
  EXPECT_GT(t.neither, 0);
}

}  // namespace
