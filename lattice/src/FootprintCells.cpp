#include "latnav/lattice/FootprintCells.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <string>

namespace latnav::lattice {

CellOffset cellOf(double x, double y, double res) {
  // Offsets are relative to the centre of cell (0, 0): shift by half a cell and floor.
  return {static_cast<int>(std::floor(x / res + 0.5)), static_cast<int>(std::floor(y / res + 0.5))};
}

namespace {

// Visits the cells crossed by segment a-b (cell coordinates: cell (i, j) spans [i-0.5, i+0.5)),
// calling f(cell, lengthInCell) in order.
template <typename F>
void traverseSegment(double ax, double ay, double bx, double by, double res, F&& f) {
  const double x0 = ax / res + 0.5, y0 = ay / res + 0.5;
  const double x1 = bx / res + 0.5, y1 = by / res + 0.5;
  const double dx = x1 - x0, dy = y1 - y0;
  const double segLen = std::hypot(bx - ax, by - ay);
  int cx = static_cast<int>(std::floor(x0));
  int cy = static_cast<int>(std::floor(y0));
  const int ex = static_cast<int>(std::floor(x1));
  const int ey = static_cast<int>(std::floor(y1));
  const int stepX = dx > 0 ? 1 : (dx < 0 ? -1 : 0);
  const int stepY = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  const double inf = std::numeric_limits<double>::infinity();
  double tMaxX = stepX > 0 ? (std::floor(x0) + 1 - x0) / dx : (stepX < 0 ? (x0 - std::floor(x0)) / -dx : inf);
  double tMaxY = stepY > 0 ? (std::floor(y0) + 1 - y0) / dy : (stepY < 0 ? (y0 - std::floor(y0)) / -dy : inf);
  const double tDeltaX = stepX != 0 ? 1.0 / std::fabs(dx) : inf;
  const double tDeltaY = stepY != 0 ? 1.0 / std::fabs(dy) : inf;
  double t = 0.0;
  // Bounded loop: at most |ex-cx| + |ey-cy| + 1 cells.
  const int maxSteps = std::abs(ex - cx) + std::abs(ey - cy) + 2;
  for (int i = 0; i < maxSteps; ++i) {
    const double tNext = std::min({tMaxX, tMaxY, 1.0});
    if (tNext > t) f(CellOffset{cx, cy}, (tNext - t) * segLen);
    t = tNext;
    if (t >= 1.0 || (cx == ex && cy == ey)) break;
    if (tMaxX < tMaxY) {
      cx += stepX;
      tMaxX += tDeltaX;
    } else {
      cy += stepY;
      tMaxY += tDeltaY;
    }
  }
  if (t < 1.0) f(CellOffset{ex, ey}, (1.0 - t) * segLen);
}

// Adds the polygon's cells to `out`: anything with push_back(CellOffset).
template <typename Out>
void addPolygonCells(const core::Polygon& fp, double res, Out& out, double margin = 0.0, bool fillInterior = true) {
  const auto& v = fp.vertices();
  const std::size_t n = v.size();
  // Outward normals point right of each edge for a counter-clockwise polygon.
  const double orientation = fp.area() >= 0 ? 1.0 : -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % n];
    out.push_back(cellOf(a.x, a.y, res));
    traverseSegment(a.x, a.y, b.x, b.y, res, [&](CellOffset c, double) { out.push_back(c); });
    if (margin > 0) {
      // The boundary of the polygon grown by `margin`: each edge shifted outwards, and around each
      // vertex the square of half-side `margin` that holds its rounded corner.
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      if (len > 0) {
        const double nx = orientation * (b.y - a.y) / len * margin, ny = -orientation * (b.x - a.x) / len * margin;
        traverseSegment(a.x + nx, a.y + ny, b.x + nx, b.y + ny, res, [&](CellOffset c, double) { out.push_back(c); });
      }
      for (double sx : {-margin, margin})
        for (double sy : {-margin, margin}) out.push_back(cellOf(a.x + sx, a.y + sy, res));
    }
  }
  if (!fillInterior) return;
  double minX, maxX, minY, maxY;
  fp.bounds(minX, maxX, minY, maxY);
  const CellOffset lo = cellOf(minX, minY, res);
  const CellOffset hi = cellOf(maxX, maxY, res);
  for (int y = lo.dy; y <= hi.dy; ++y)
    for (int x = lo.dx; x <= hi.dx; ++x)
      if (fp.contains({x * res, y * res})) out.push_back({x, y});
}

// Collects cells once each through a dense bitmap over a known window (sweptCells pushes the
// same cells from hundreds of samples).
class CellSet {
 public:
  CellSet(CellOffset lo, CellOffset hi)
      : lo_(lo), width_(hi.dx - lo.dx + 1), seen_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(hi.dy - lo.dy + 1), 0) {}
  void push_back(CellOffset c) {
    const int x = c.dx - lo_.dx, y = c.dy - lo_.dy;
    std::uint8_t& s = seen_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)];
    if (!s) {
      s = 1;
      cells.push_back(c);
    }
  }
  std::vector<CellOffset> cells;

 private:
  CellOffset lo_;
  int width_;
  std::vector<std::uint8_t> seen_;
};

void sortUnique(std::vector<CellOffset>& cells) {
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
}

}  // namespace

core::Status checkFootprintFits(const core::Polygon& footprint, const core::GridGeometry& geometry, const char* who) {
  const double diagonal = std::hypot(geometry.width, geometry.height) * geometry.resolution_m;
  double reach = 0.0;
  for (const auto& v : footprint.vertices()) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y))
      return core::makeError(std::string(who) + ": footprint vertex (" + std::to_string(v.x) + ", " +
                             std::to_string(v.y) + ") is not finite");
    reach = std::max(reach, std::hypot(v.x, v.y));
  }
  if (reach > diagonal)
    return core::makeError(std::string(who) + ": the footprint reaches " + std::to_string(reach) +
                           " m from the vehicle's origin, more than the map's diagonal (" + std::to_string(diagonal) +
                           " m); footprints are in metres");
  return core::Ok{};
}

std::vector<CellOffset> footprintCells(const core::Polygon& footprint, const core::Pose2& pose, double res) {
  std::vector<CellOffset> out;
  out.push_back(cellOf(pose.x, pose.y, res));
  if (footprint.size() >= 3) addPolygonCells(footprint.transformed(pose), res, out);
  sortUnique(out);
  return out;
}

std::vector<CellOffset> sweptCells(const core::Polygon& footprint, const std::vector<core::Pose2>& poses, double res) {
  if (poses.empty()) return {};
  const bool hasFootprint = footprint.size() >= 3;
  const double radius = hasFootprint ? footprint.circumscribedRadius() : 0.0;
  double x0 = poses[0].x, x1 = x0, y0 = poses[0].y, y1 = y0;
  for (const auto& p : poses) x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  const double reach = radius + res;  // footprint, margin and rounding
  CellSet out(cellOf(x0 - reach, y0 - reach, res), cellOf(x1 + reach, y1 + reach, res));
  const double step = kSweepStep * res;
  const double margin = 0.5 * step + 1e-9 * res;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const core::Pose2& a = poses[i];
    if (hasFootprint) addPolygonCells(footprint.transformed(a), res, out, margin);
    out.push_back(cellOf(a.x, a.y, res));
    if (i + 1 == poses.size()) break;
    const core::Pose2& b = poses[i + 1];
    const double dTheta = core::normalizeAngle(b.theta - a.theta);
    const double dist = std::hypot(b.x - a.x, b.y - a.y);
    // No footprint point moves more than `step` between samples (translation plus rotation about
    // the pose), so each intermediate footprint lies within step / 2 of a sampled one.
    const int steps = std::max(1, static_cast<int>(std::ceil((dist + std::fabs(dTheta) * radius) / step)));
    // Between the given poses only the boundaries: a cell wholly inside an intermediate footprint
    // was inside the one at pose i or was crossed by a boundary on the way, since no boundary moves
    // more than `step` (under a cell) between samples.
    for (int k = 1; hasFootprint && k < steps; ++k) {
      const double t = static_cast<double>(k) / steps;
      const core::Pose2 p{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.theta + t * dTheta};
      addPolygonCells(footprint.transformed(p), res, out, margin, false);
    }
    traverseSegment(a.x, a.y, b.x, b.y, res, [&](CellOffset c, double) { out.push_back(c); });
  }
  std::sort(out.cells.begin(), out.cells.end());
  return std::move(out.cells);
}

std::vector<CellLength> centerlineCells(const std::vector<core::Pose2>& poses, double res) {
  std::vector<CellLength> out;
  if (poses.empty()) return out;
  out.push_back({cellOf(poses[0].x, poses[0].y, res), 0.0});
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const double sx = poses[i].x - poses[i - 1].x, sy = poses[i].y - poses[i - 1].y;
    const double n = std::hypot(sx, sy);
    const double ux = n > 0.0 ? sx / n : 0.0, uy = n > 0.0 ? sy / n : 0.0;
    traverseSegment(poses[i - 1].x, poses[i - 1].y, poses[i].x, poses[i].y, res, [&](CellOffset c, double len) {
      for (auto& e : out) {
        if (e.cell == c) {
          e.length_m += len;
          e.direction.x += ux * len;
          e.direction.y += uy * len;
          return;
        }
      }
      out.push_back({c, len, {ux * len, uy * len}});
    });
  }
  return out;
}

}  // namespace latnav::lattice
