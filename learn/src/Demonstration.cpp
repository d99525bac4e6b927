#include "latnav/learn/Demonstration.hpp"

#include <cmath>
#include <cstdlib>
#include <deque>
#include <sstream>

namespace latnav::learn {

using core::CellIndex;
using core::Expected;
using core::makeError;

double Demonstration::lengthCells() const {
  double l = 0.0;
  for (std::size_t i = 1; i < cells.size(); ++i) {
    const bool diagonal = cells[i].x != cells[i - 1].x && cells[i].y != cells[i - 1].y;
    l += diagonal ? std::sqrt(2.0) : 1.0;
  }
  return l;
}

namespace {

std::string describe(const core::GridGeometry& g) {
  std::ostringstream s;
  s << "[" << g.origin.x << ", " << g.origin.x + g.widthMeters() << "] x [" << g.origin.y << ", "
    << g.origin.y + g.heightMeters() << "] m";
  return s.str();
}

void appendLine(std::vector<CellIndex>& out, CellIndex a, CellIndex b) {
  const int dx = b.x - a.x, dy = b.y - a.y;
  const int n = std::max(std::abs(dx), std::abs(dy));
  for (int i = 1; i <= n; ++i) {
    const CellIndex c{a.x + static_cast<int>(std::lround(static_cast<double>(i) * dx / n)),
                      a.y + static_cast<int>(std::lround(static_cast<double>(i) * dy / n))};
    if (!(out.back() == c)) out.push_back(c);
  }
}

bool reachable(const core::Grid<std::uint8_t>& passable, CellIndex start, CellIndex goal) {
  const auto& g = passable.geometry();
  std::vector<std::uint8_t> seen(g.cellCount(), 0);
  std::deque<CellIndex> queue{start};
  seen[g.index(start.x, start.y)] = 1;
  while (!queue.empty()) {
    const CellIndex c = queue.front();
    queue.pop_front();
    if (c == goal) return true;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = c.x + dx, y = c.y + dy;
        if (!g.contains(x, y) || passable(x, y) == 0) continue;
        auto& s = seen[g.index(x, y)];
        if (s) continue;
        s = 1;
        queue.push_back({x, y});
      }
  }
  return false;
}

}  // namespace

Expected<std::vector<CellIndex>> rasteriseTrajectory(const core::Trajectory& trajectory,
                                                    const core::GridGeometry& geometry, const std::string& name) {
  if (trajectory.poses.empty()) return makeError("demonstration " + name + ": no poses (an empty demonstration)");
  std::vector<CellIndex> cells;
  cells.reserve(trajectory.poses.size());
  for (std::size_t i = 0; i < trajectory.poses.size(); ++i) {
    const auto& p = trajectory.poses[i];
    const auto c = geometry.worldToCell({p.x, p.y});
    if (!c) {
      std::ostringstream s;
      s << "demonstration " << name << ": pose " << i << " at (" << p.x << ", " << p.y
        << ") m is off the map (extent " << describe(geometry) << ")";
      return makeError(s.str());
    }
    if (cells.empty())
      cells.push_back(*c);
    else if (!(cells.back() == *c))
      appendLine(cells, cells.back(), *c);
  }
  return cells;
}

Expected<Demonstration> makeDemonstrationFromCells(std::string name, std::vector<CellIndex> cells,
                                                   std::shared_ptr<const perception::FeatureStack> stack,
                                                   const core::Grid<std::uint8_t>& lethal,
                                                   const DemonstrationOptions& options) {
  if (!stack) return makeError("demonstration " + name + ": no feature stack");
  const auto& g = stack->geometry();
  if (lethal.size() != 0 && !(lethal.geometry() == g))
    return makeError("demonstration " + name + ": the lethal mask's geometry differs from the feature stack's");
  if (cells.empty()) return makeError("demonstration " + name + ": no poses (an empty demonstration)");
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!g.contains(cells[i])) {
      std::ostringstream s;
      s << "demonstration " << name << ": cell " << i << " (" << cells[i].x << ", " << cells[i].y
        << ") is off the map (" << g.width << " x " << g.height << " cells)";
      return makeError(s.str());
    }
    if (i > 0 && (std::abs(cells[i].x - cells[i - 1].x) > 1 || std::abs(cells[i].y - cells[i - 1].y) > 1)) {
      std::ostringstream s;
      s << "demonstration " << name << ": cells " << i - 1 << " and " << i << " are not 8-neighbours";
      return makeError(s.str());
    }
  }
  // Merge duplicates, cut at the first visit of the goal.
  std::vector<CellIndex> path;
  path.reserve(cells.size());
  for (const auto& c : cells)
    if (path.empty() || !(path.back() == c)) path.push_back(c);
  const CellIndex goal = path.back();
  for (std::size_t i = 0; i < path.size(); ++i)
    if (path[i] == goal) {
      path.resize(i + 1);
      break;
    }
  if (path.size() < 2) {
    std::ostringstream s;
    s << "demonstration " << name << ": fewer than two distinct cells (start = goal = cell (" << goal.x << ", "
      << goal.y << ")); nothing to learn from";
    return makeError(s.str());
  }

  Demonstration demo;
  demo.name = std::move(name);
  demo.stack = std::move(stack);
  demo.passable = core::Grid<std::uint8_t>(g, 1);
  if (lethal.size() != 0)
    for (std::size_t i = 0; i < g.cellCount(); ++i) demo.passable[i] = lethal[i] != 0 ? 0 : 1;
  std::size_t lethalCount = 0;
  std::ptrdiff_t firstLethal = -1;
  for (std::size_t i = 0; i < path.size(); ++i)
    if (demo.passable(path[i].x, path[i].y) == 0 || (lethal.size() != 0 && lethal(path[i].x, path[i].y) != 0)) {
      ++lethalCount;
      if (firstLethal < 0) firstLethal = static_cast<std::ptrdiff_t>(i);
    }
  if (lethalCount > 0) {
    const double fraction = static_cast<double>(lethalCount) / static_cast<double>(path.size());
    const auto c = path[static_cast<std::size_t>(firstLethal)];
    const auto w = g.cellCenter(c.x, c.y);
    std::ostringstream s;
    s << "demonstration " << demo.name << ": " << lethalCount << " of its " << path.size() << " cells ("
      << 100.0 * fraction << " %) are lethal, the first at cell " << firstLethal << " (" << c.x << ", " << c.y
      << ") = (" << w.x << ", " << w.y << ") m";
    if (fraction > options.maxLethalFraction) {
      s << "; more than " << 100.0 * options.maxLethalFraction << " % is rejected";
      return makeError(s.str());
    }
    s << "; treated as passable for this demonstration";
    demo.warnings.push_back(s.str());
    for (const auto& p : path) demo.passable(p.x, p.y) = 1;
  }
  demo.lethalCellsOnPath = lethalCount;
  if (!reachable(demo.passable, path.front(), goal)) {
    // Cannot happen when the path itself is passable, but keep the check explicit.
    return makeError("demonstration " + demo.name + ": the goal cannot be reached from the start");
  }
  demo.cells = std::move(path);
  return demo;
}

Expected<Demonstration> makeDemonstration(std::string name, const core::Trajectory& trajectory,
                                          std::shared_ptr<const perception::FeatureStack> stack,
                                          const core::Grid<std::uint8_t>& lethal, const DemonstrationOptions& options) {
  if (!stack) return makeError("demonstration " + name + ": no feature stack");
  auto cells = rasteriseTrajectory(trajectory, stack->geometry(), name);
  if (!cells) return cells.error();
  return makeDemonstrationFromCells(std::move(name), std::move(*cells), std::move(stack), lethal, options);
}

core::Trajectory cellsToTrajectory(const std::vector<CellIndex>& cells, const core::GridGeometry& geometry) {
  core::Trajectory t;
  t.hasTheta = true;
  t.poses.reserve(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const auto p = geometry.cellCenter(cells[i].x, cells[i].y);
    double theta = 0.0;
    if (cells.size() > 1) {
      const std::size_t a = i + 1 < cells.size() ? i : i - 1, b = a + 1;
      theta = std::atan2(cells[b].y - cells[a].y, cells[b].x - cells[a].x);
    }
    t.poses.push_back({p.x, p.y, theta});
  }
  return t;
}

}  // namespace latnav::learn
