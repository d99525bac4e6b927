#include "latnav/sim/WorldGen.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace latnav::sim {

namespace {

using core::Point2;

//! Uniform doubles from the generator's raw output (the bits, not a library distribution, so
//! the worlds are the same with any standard library).
class Rand {
 public:
  explicit Rand(std::uint64_t seed) : rng_(seed) {}
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  int integer(int lo, int hiInclusive) {
    return lo + static_cast<int>(rng_() % static_cast<std::uint64_t>(hiInclusive - lo + 1));
  }

 private:
  std::mt19937_64 rng_;
};

//! Rasterising on the ground-truth grid.
class Canvas {
 public:
  explicit Canvas(core::Grid<std::uint8_t>& grid) : g_(grid) {}

  template <typename Inside, typename Write>
  void forBox(double minX, double minY, double maxX, double maxY, Inside inside, Write write) {
    const auto& geo = g_.geometry();
    const int x0 = std::max(0, static_cast<int>(std::floor((minX - geo.origin.x) / geo.resolution_m)));
    const int y0 = std::max(0, static_cast<int>(std::floor((minY - geo.origin.y) / geo.resolution_m)));
    const int x1 = std::min(geo.width - 1, static_cast<int>(std::floor((maxX - geo.origin.x) / geo.resolution_m)));
    const int y1 = std::min(geo.height - 1, static_cast<int>(std::floor((maxY - geo.origin.y) / geo.resolution_m)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (inside(geo.cellCenter(x, y))) write(g_(x, y));
  }

  //! Cells within halfWidth of the segment ab.
  template <typename Write>
  void capsule(Point2 a, Point2 b, double halfWidth, Write write) {
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len2 = std::max(1e-12, dx * dx + dy * dy);
    forBox(std::min(a.x, b.x) - halfWidth, std::min(a.y, b.y) - halfWidth, std::max(a.x, b.x) + halfWidth,
           std::max(a.y, b.y) + halfWidth,
           [&](Point2 p) {
             const double t = std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / len2, 0.0, 1.0);
             const double ex = p.x - (a.x + t * dx), ey = p.y - (a.y + t * dy);
             return ex * ex + ey * ey <= halfWidth * halfWidth;
           },
           write);
  }

  template <typename Write>
  void disk(Point2 c, double r, Write write) {
    forBox(c.x - r, c.y - r, c.x + r, c.y + r,
           [&](Point2 p) { return (p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y) <= r * r; }, write);
  }

  //! A rectangle of half extents (hx, hy) rotated by yaw about its centre.
  template <typename Write>
  void box(Point2 c, double hx, double hy, double yaw, Write write) {
    const double cs = std::cos(yaw), sn = std::sin(yaw);
    const double ex = std::abs(cs) * hx + std::abs(sn) * hy, ey = std::abs(sn) * hx + std::abs(cs) * hy;
    forBox(c.x - ex, c.y - ey, c.x + ex, c.y + ey,
           [&](Point2 p) {
             const double lx = cs * (p.x - c.x) + sn * (p.y - c.y);
             const double ly = -sn * (p.x - c.x) + cs * (p.y - c.y);
             return std::abs(lx) <= hx && std::abs(ly) <= hy;
           },
           write);
  }

  //! True when every cell of the disk is grass (a free spot for a tree, building, obstacle).
  bool allGrass(Point2 c, double r) {
    bool ok = true;
    disk(c, r, [&](std::uint8_t& v) { ok = ok && v == static_cast<std::uint8_t>(Terrain::Grass); });
    return ok;
  }

 private:
  core::Grid<std::uint8_t>& g_;
};

constexpr auto u8(Terrain t) { return static_cast<std::uint8_t>(t); }

auto setTo(Terrain t) {
  return [v = u8(t)](std::uint8_t& cell) { cell = v; };
}
//! Writes only over grass: roads and buildings already placed stay.
auto onGrass(Terrain t) {
  return [v = u8(t)](std::uint8_t& cell) {
    if (cell == u8(Terrain::Grass)) cell = v;
  };
}

std::string letterName(int i) {
  std::string s;
  do {
    s.insert(s.begin(), static_cast<char>('A' + i % 26));
    i = i / 26 - 1;
  } while (i >= 0);
  return s;
}

//! Drivable connectivity on a coarse grid (cells of `step` fine cells, free when all fine cells
//! are drivable and outside every zone grown by `margin_m`): whether every waypoint reaches the
//! first one. Used to guarantee that zones of danger leave a detour.
bool waypointsConnected(const World& w, double margin_m) {
  const auto& g = w.geometry();
  const int step = std::max(1, static_cast<int>(std::lround(0.5 / g.resolution_m)));
  const int cw = g.width / step, ch = g.height / step;
  std::vector<std::uint8_t> free(static_cast<std::size_t>(cw) * ch, 0);
  for (int cy = 0; cy < ch; ++cy)
    for (int cx = 0; cx < cw; ++cx) {
      bool ok = true;
      for (int y = cy * step; ok && y < (cy + 1) * step; ++y)
        for (int x = cx * step; ok && x < (cx + 1) * step; ++x) ok = isDrivable(w.cell(x, y));
      if (ok) {
        const Point2 c = g.cellCenter(cx * step + step / 2, cy * step + step / 2);
        ok = w.zoneClearance(c) > margin_m;
      }
      free[static_cast<std::size_t>(cy) * cw + cx] = ok ? 1 : 0;
    }
  auto coarse = [&](Point2 p) {
    const auto c = g.worldToCellUnchecked(p);
    return std::pair<int, int>{std::clamp(c.x / step, 0, cw - 1), std::clamp(c.y / step, 0, ch - 1)};
  };
  if (w.waypoints.empty()) return true;
  std::vector<std::uint8_t> seen(free.size(), 0);
  std::vector<int> stack;
  const auto [sx, sy] = coarse(w.waypoints.front().position);
  stack.push_back(sy * cw + sx);
  seen[static_cast<std::size_t>(stack.back())] = 1;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const int x = i % cw, y = i / cw;
    const int nx[4] = {x + 1, x - 1, x, x}, ny[4] = {y, y, y + 1, y - 1};
    for (int k = 0; k < 4; ++k) {
      if (nx[k] < 0 || ny[k] < 0 || nx[k] >= cw || ny[k] >= ch) continue;
      const int j = ny[k] * cw + nx[k];
      if (seen[static_cast<std::size_t>(j)] || !free[static_cast<std::size_t>(j)]) continue;
      seen[static_cast<std::size_t>(j)] = 1;
      stack.push_back(j);
    }
  }
  for (const auto& wp : w.waypoints) {
    const auto [x, y] = coarse(wp.position);
    if (!seen[static_cast<std::size_t>(y) * cw + x]) return false;
  }
  return true;
}

//! Places zones of danger over road cells and road edges (centre on the road, at most its
//! half-width plus half the radius from the centre line), away from waypoints, each kept only
//! when every waypoint still reaches every other with the vehicle's clearance (the detour).
void placeZones(World& w, const std::vector<std::pair<Point2, Point2>>& roads, const std::vector<double>& halfWidths,
                int count, Rand& rnd) {
  if (roads.empty()) return;
  int attempts = 0;
  while (static_cast<int>(w.zones.size()) < count && attempts < 50 * count) {
    ++attempts;
    const std::size_t r = static_cast<std::size_t>(rnd.integer(0, static_cast<int>(roads.size()) - 1));
    const auto [a, b] = roads[r];
    const double t = rnd.uniform(0.2, 0.8);
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 1e-9) continue;
    const double nx = -(b.y - a.y) / len, ny = (b.x - a.x) / len;
    const double radius = rnd.uniform(2.0, 3.0);
    const double side = rnd.chance(0.5) ? 1.0 : -1.0;
    const double offset = side * rnd.uniform(0.0, halfWidths[r]);
    const Point2 c{a.x + t * (b.x - a.x) + offset * nx, a.y + t * (b.y - a.y) + offset * ny};
    bool nearWaypoint = false;
    for (const auto& wp : w.waypoints)
      nearWaypoint = nearWaypoint || std::hypot(wp.position.x - c.x, wp.position.y - c.y) < radius + 6.0;
    bool nearZone = false;
    for (const auto& z : w.zones)
      nearZone = nearZone || std::hypot(z.centre.x - c.x, z.centre.y - c.y) < z.radius_m + radius + 8.0;
    if (nearWaypoint || nearZone || !w.terrainAt(c)) continue;
    w.zones.push_back({c, radius});
    if (!waypointsConnected(w, 0.6)) w.zones.pop_back();
  }
}

//! A quarter of the zones (at least one when there are any) on the training area's roads, so
//! that zone-avoidance demonstrations can show the avoidance; the rest anywhere.
void placeZonesWithTraining(World& w, const std::vector<std::pair<Point2, Point2>>& roads,
                            const std::vector<double>& halfWidths, int count, Rand& rnd) {
  if (count <= 0) return;
  std::vector<std::pair<Point2, Point2>> trainingRoads;
  std::vector<double> trainingWidths;
  for (std::size_t i = 0; i < roads.size(); ++i) {
    const auto& [a, b] = roads[i];
    const Point2 m{(a.x + b.x) / 2, (a.y + b.y) / 2};
    if (w.trainingArea && w.trainingArea->contains(m)) {
      trainingRoads.push_back(roads[i]);
      trainingWidths.push_back(halfWidths[i]);
    }
  }
  placeZones(w, trainingRoads, trainingWidths, std::max(1, count / 4), rnd);
  placeZones(w, roads, halfWidths, count, rnd);
}

void scatterTrees(World& w, Canvas& canvas, Rand& rnd, int count, double minX, double minY, double maxX, double maxY,
                  double minR, double maxR) {
  for (int i = 0; i < count; ++i) {
    const Point2 c{rnd.uniform(minX, maxX), rnd.uniform(minY, maxY)};
    const double r = rnd.uniform(minR, maxR);
    // Trees keep 1.5 m of grass to any road, building or other tree.
    if (!w.terrainAt(c) || !canvas.allGrass(c, r + 1.5)) continue;
    canvas.disk(c, r, onGrass(Terrain::Tree));
  }
}

World generateIntersection(const WorldGenParams& p, core::GridGeometry geo) {
  World w;
  w.kind = WorldKind::Intersection;
  w.seed = p.seed;
  w.terrain = core::Grid<std::uint8_t>(geo, u8(Terrain::Grass));
  w.description = "environment A: a paved road intersection in a grassy, wooded area";
  Rand rnd(p.seed);
  Canvas canvas(w.terrain);
  const double n = p.size_m;
  const double cx = n * rnd.uniform(0.45, 0.55), cy = n * rnd.uniform(0.45, 0.55);
  const double wEW = rnd.uniform(5.5, 7.0), wNS = rnd.uniform(5.0, 6.5);
  // The east-west road bends gently: a polyline whose vertices wander a few metres.
  std::vector<std::pair<Point2, Point2>> roads;
  std::vector<double> halfWidths;
  const double amp = rnd.uniform(1.0, 3.0), phase = rnd.uniform(0.0, core::kTwoPi);
  auto ewY = [&](double x) { return cy + amp * std::sin(phase + x / n * core::kTwoPi) - amp * std::sin(phase + cx / n * core::kTwoPi); };
  for (double x = -5.0; x < n + 5.0; x += 5.0) {
    roads.push_back({{x, ewY(x)}, {x + 5.0, ewY(x + 5.0)}});
    halfWidths.push_back(wEW / 2);
  }
  roads.push_back({{cx, -5.0}, {cx, n + 5.0}});
  halfWidths.push_back(wNS / 2);
  for (std::size_t i = 0; i < roads.size(); ++i)
    canvas.capsule(roads[i].first, roads[i].second, halfWidths[i], setTo(Terrain::Paved));
  // Woods: clusters of trees set back 4-10 m from the road, plus scattered trees and rocks.
  const int clusters = static_cast<int>(n * n / 1500.0);
  for (int k = 0; k < clusters; ++k) {
    const Point2 c{rnd.uniform(0, n), rnd.uniform(0, n)};
    const double spread = rnd.uniform(5.0, 12.0);
    scatterTrees(w, canvas, rnd, 25, c.x - spread, c.y - spread, c.x + spread, c.y + spread, 0.4, 1.2);
  }
  // Set back: re-grass a band along the roads (clearing trees in it), so the verges are grass.
  for (std::size_t i = 0; i < roads.size(); ++i)
    canvas.capsule(roads[i].first, roads[i].second, halfWidths[i] + 4.0, [](std::uint8_t& v) {
      if (v == u8(Terrain::Tree)) v = u8(Terrain::Grass);
    });
  scatterTrees(w, canvas, rnd, static_cast<int>(n * n / 800.0), 0, 0, n, n, 0.3, 0.8);
  for (int k = 0; k < static_cast<int>(n / 20.0); ++k) {
    const Point2 c{rnd.uniform(0, n), rnd.uniform(0, n)};
    if (canvas.allGrass(c, 3.0)) canvas.box(c, rnd.uniform(0.4, 1.0), rnd.uniform(0.4, 1.0), rnd.uniform(0, core::kPi), onGrass(Terrain::Obstacle));
  }
  // Training on the west arm; the test site (A, B) runs from the north arm through the junction
  // to the east arm: about twice the length of a training demonstration.
  const double arm = std::min(cx, n - cx) - 6.0;
  const double train = std::min(30.0, arm - 8.0);
  w.trainingArea = Box{0.0, cy - 15.0, cx - 10.0, cy + 15.0};
  auto onEW = [&](double x) { return Point2{x, ewY(x)}; };
  w.waypoints.push_back({"T1", onEW(cx - 12.0 - train)});
  w.waypoints.push_back({"T2", onEW(cx - 12.0)});
  w.waypoints.push_back({"T3", onEW(std::max(4.0, cx - 12.0 - 2.0 * train))});
  w.waypoints.push_back({"A", {cx, std::min(n - 4.0, cy + train)}});
  w.waypoints.push_back({"B", onEW(std::min(n - 4.0, cx + train))});
  w.waypoints.push_back({"C", {cx, std::max(4.0, cy - train)}});
  w.waypoints.push_back({"D", onEW(std::min(n - 4.0, cx + 2.0 * train))});
  placeZonesWithTraining(w, roads, halfWidths, p.zoneCount, rnd);
  return w;
}

World generateVillage(const WorldGenParams& p, core::GridGeometry geo) {
  World w;
  w.kind = WorldKind::Village;
  w.seed = p.seed;
  w.terrain = core::Grid<std::uint8_t>(geo, u8(Terrain::Grass));
  w.description = "environment B: a village of small buildings with gravel and dirt roads";
  Rand rnd(p.seed);
  Canvas canvas(w.terrain);
  const double n = p.size_m;
  // Road lines: spacing 35-55 m, junctions jittered by up to 3 m.
  auto lines = [&]() {
    std::vector<double> v{rnd.uniform(8.0, 14.0)};
    while (v.back() + 35.0 < n - 8.0) v.push_back(v.back() + rnd.uniform(35.0, 55.0));
    if (v.back() > n - 8.0) v.pop_back();
    return v;
  };
  const std::vector<double> xs = lines(), ys = lines();
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());
  std::vector<Point2> junction(static_cast<std::size_t>(nx * ny));
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      junction[static_cast<std::size_t>(j * nx + i)] = {xs[static_cast<std::size_t>(i)] + rnd.uniform(-3.0, 3.0),
                                                        ys[static_cast<std::size_t>(j)] + rnd.uniform(-3.0, 3.0)};
  struct Segment {
    int a, b;
    double width;
    Terrain surface;
  };
  std::vector<Segment> segments;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int id = j * nx + i;
      if (i + 1 < nx) segments.push_back({id, id + 1, 0.0, Terrain::Gravel});
      if (j + 1 < ny) segments.push_back({id, id + nx, 0.0, Terrain::Gravel});
    }
  // Drop some segments where the road network stays connected (union-find over the others).
  std::vector<std::uint8_t> keep(segments.size(), 1);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    if (!rnd.chance(0.15)) continue;
    keep[s] = 0;
    std::vector<int> parent(junction.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      return x;
    };
    for (std::size_t t = 0; t < segments.size(); ++t)
      if (keep[t]) parent[static_cast<std::size_t>(find(segments[t].a))] = find(segments[t].b);
    bool connected = true;
    for (std::size_t q = 0; q < junction.size(); ++q) connected = connected && find(static_cast<int>(q)) == find(0);
    if (!connected) keep[s] = 1;
  }
  std::vector<std::pair<Point2, Point2>> roads;
  std::vector<double> halfWidths;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    if (!keep[s]) continue;
    auto& seg = segments[s];
    seg.width = rnd.uniform(3.0, 6.0);
    seg.surface = rnd.chance(0.55) ? Terrain::Gravel : Terrain::Dirt;
    Point2 a = junction[static_cast<std::size_t>(seg.a)], b = junction[static_cast<std::size_t>(seg.b)];
    // Roads at the border run on to the edge of the map.
    if (seg.b == seg.a + 1) {
      if (seg.a % nx == 0) a.x = -3.0;
      if (seg.b % nx == nx - 1) b.x = n + 3.0;
    } else {
      if (seg.a / nx == 0) a.y = -3.0;
      if (seg.b / nx == ny - 1) b.y = n + 3.0;
    }
    roads.push_back({a, b});
    halfWidths.push_back(seg.width / 2);
  }
  for (std::size_t r = 0; r < roads.size(); ++r) {
    std::size_t s = 0;
    for (std::size_t k = 0, kept = 0; k < segments.size(); ++k)
      if (keep[k] && kept++ == r) s = k;
    canvas.capsule(roads[r].first, roads[r].second, halfWidths[r], setTo(segments[s].surface));
  }
  // Blocks between the road lines: built up (small buildings along the roads, set back by a grass
  // verge that is sometimes missing), open grass areas, or wooded.
  std::vector<double> bx{0.0}, by{0.0};
  bx.insert(bx.end(), xs.begin(), xs.end());
  bx.push_back(n);
  by.insert(by.end(), ys.begin(), ys.end());
  by.push_back(n);
  for (std::size_t j = 0; j + 1 < by.size(); ++j)
    for (std::size_t i = 0; i + 1 < bx.size(); ++i) {
      const double x0 = bx[i] + 6.0, x1 = bx[i + 1] - 6.0, y0 = by[j] + 6.0, y1 = by[j + 1] - 6.0;
      if (x1 - x0 < 6.0 || y1 - y0 < 6.0) continue;
      // The training area's blocks are always built up: demonstrations of every behaviour need
      // the features it responds to (buildings for covert); elsewhere the mix is random.
      const double drawn = rnd.uniform();
      const double kind = (i <= 1 && j <= 1) ? std::max(drawn, 0.5) : drawn;
      if (kind < 0.2) {  // open area, a rock or two
        for (int k = 0; k < 2; ++k) {
          const Point2 c{rnd.uniform(x0, x1), rnd.uniform(y0, y1)};
          if (canvas.allGrass(c, 2.5)) canvas.box(c, 0.6, 0.6, rnd.uniform(0, core::kPi), onGrass(Terrain::Obstacle));
        }
        continue;
      }
      if (kind < 0.32) {
        scatterTrees(w, canvas, rnd, static_cast<int>((x1 - x0) * (y1 - y0) / 12.0), x0, y0, x1, y1, 0.4, 1.1);
        continue;
      }
      // Buildings along each of the four sides, walking along the side.
      for (int side = 0; side < 4; ++side) {
        const bool horizontal = side < 2;
        const double from = horizontal ? x0 - 3.0 : y0 - 3.0, to = horizontal ? x1 + 3.0 : y1 + 3.0;
        double s = from + rnd.uniform(0.0, 4.0);
        while (s < to) {
          const double along = rnd.uniform(5.0, 10.0), depth = rnd.uniform(5.0, 9.0);
          if (s + along > to) break;
          const double verge = rnd.chance(0.25) ? -2.0 : rnd.uniform(1.0, 3.0);  // -2: at the road edge
          const double edge = (side == 0 ? by[j] : side == 1 ? by[j + 1] : side == 2 ? bx[i] : bx[i + 1]);
          const double inward = (side == 0 || side == 2) ? 1.0 : -1.0;
          const double c = edge + inward * (3.5 + verge + depth / 2);
          const Point2 centre = horizontal ? Point2{s + along / 2, c} : Point2{c, s + along / 2};
          const double hx = horizontal ? along / 2 : depth / 2, hy = horizontal ? depth / 2 : along / 2;
          canvas.box(centre, hx, hy, rnd.uniform(-0.05, 0.05), onGrass(Terrain::Building));
          s += along + rnd.uniform(3.0, 8.0);
        }
      }
      scatterTrees(w, canvas, rnd, 6, x0, y0, x1, y1, 0.4, 1.0);
    }
  // Junction waypoints A, B, ... in row order; the training area is the lower-left block and its
  // roads, and its waypoints are T1, T2, ... (the test sites use the others).
  const double trainX = (nx > 1 ? xs[1] : n) + 4.0, trainY = (ny > 1 ? ys[1] : n) + 4.0;
  w.trainingArea = Box{0.0, 0.0, trainX, trainY};
  int letter = 0, training = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Point2 c = junction[static_cast<std::size_t>(j * nx + i)];
      if (w.trainingArea->contains(c))
        w.waypoints.push_back({"T" + std::to_string(++training), c});
      else
        w.waypoints.push_back({letterName(letter++), c});
    }
  // Midpoints of the training area's roads are training waypoints too.
  for (const auto& [a, b] : roads) {
    const Point2 m{(a.x + b.x) / 2, (a.y + b.y) / 2};
    if (w.trainingArea->contains(m) && w.terrainAt(m) && isRoad(*w.terrainAt(m)))
      w.waypoints.push_back({"T" + std::to_string(++training), m});
  }
  placeZonesWithTraining(w, roads, halfWidths, p.zoneCount, rnd);
  return w;
}

}  // namespace

core::Expected<World> generateWorld(const WorldGenParams& p) {
  if (p.kind == WorldKind::Imported) return core::makeError("generateWorld: kind 'imported' is not procedural (use readWorld or importWorld)");
  if (!std::isfinite(p.size_m) || p.size_m < 40.0)
    return core::makeError("generateWorld: size_m must be finite and >= 40 m, got " + std::to_string(p.size_m));
  if (!std::isfinite(p.resolution_m) || !(p.resolution_m > 0.0))
    return core::makeError("generateWorld: resolution_m must be finite and > 0, got " + std::to_string(p.resolution_m));
  const double cells = std::ceil(p.size_m / p.resolution_m);
  if (cells > 60000.0)
    return core::makeError("generateWorld: " + std::to_string(cells) + " cells per side, at most 60000 (raise resolution_m)");
  if (p.zoneCount < 0 || p.zoneCount > 100)
    return core::makeError("generateWorld: zone count must be in [0, 100], got " + std::to_string(p.zoneCount));
  const int side = static_cast<int>(cells);
  const core::GridGeometry geo{side, side, p.resolution_m, {0.0, 0.0}};
  World w = p.kind == WorldKind::Intersection ? generateIntersection(p, geo) : generateVillage(p, geo);
  // Waypoints must sit on road; nudge any that landed off it (jitter) to the nearest road cell.
  for (auto& wp : w.waypoints) {
    const auto c = geo.worldToCellUnchecked(wp.position);
    int best = -1;
    double bestD = 1e18;
    const int reach = static_cast<int>(std::ceil(6.0 / p.resolution_m));
    for (int y = std::max(0, c.y - reach); y <= std::min(geo.height - 1, c.y + reach); ++y)
      for (int x = std::max(0, c.x - reach); x <= std::min(geo.width - 1, c.x + reach); ++x) {
        if (!isRoad(w.cell(x, y))) continue;
        const double d = std::hypot(x - c.x, y - c.y);
        if (d < bestD) bestD = d, best = static_cast<int>(geo.index(x, y));
      }
    if (best >= 0) wp.position = geo.cellCenter(best % geo.width, best / geo.width);
  }
  if (auto ok = validateWorld(w); !ok) return ok.error();
  return w;
}

}  // namespace latnav::sim
