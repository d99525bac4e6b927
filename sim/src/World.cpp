#include "latnav/sim/World.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace latnav::sim {

namespace {
constexpr const char* kTerrainNames[kTerrainCount] = {"grass", "paved", "gravel", "dirt", "building", "tree", "obstacle"};
}  // namespace

const char* toString(Terrain t) {
  const auto i = static_cast<int>(t);
  return i >= 0 && i < kTerrainCount ? kTerrainNames[i] : "invalid";
}

core::Expected<Terrain> parseTerrain(std::string_view name) {
  for (int i = 0; i < kTerrainCount; ++i)
    if (name == kTerrainNames[i]) return static_cast<Terrain>(i);
  return core::makeError("unknown terrain class '" + std::string(name) +
                         "' (expected grass, paved, gravel, dirt, building, tree or obstacle)");
}

const char* toString(WorldKind k) {
  switch (k) {
    case WorldKind::Intersection: return "intersection";
    case WorldKind::Village: return "village";
    case WorldKind::Imported: return "imported";
  }
  return "invalid";
}

core::Expected<WorldKind> parseWorldKind(std::string_view name) {
  if (name == "intersection" || name == "A") return WorldKind::Intersection;
  if (name == "village" || name == "B") return WorldKind::Village;
  if (name == "imported") return WorldKind::Imported;
  return core::makeError("unknown world kind '" + std::string(name) + "' (expected intersection, village or imported)");
}

std::optional<Terrain> World::terrainAt(core::Point2 p) const {
  const auto c = terrain.geometry().worldToCell(p);
  if (!c) return std::nullopt;
  return cell(c->x, c->y);
}

const Waypoint* World::waypoint(std::string_view name) const {
  for (const auto& w : waypoints)
    if (w.name == name) return &w;
  return nullptr;
}

bool World::inZone(core::Point2 p) const {
  for (const auto& z : zones)
    if (std::hypot(p.x - z.centre.x, p.y - z.centre.y) < z.radius_m) return true;
  return false;
}

double World::zoneClearance(core::Point2 p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& z : zones) best = std::min(best, std::hypot(p.x - z.centre.x, p.y - z.centre.y) - z.radius_m);
  return best;
}

core::Status validateWorld(const World& world) {
  const auto& g = world.geometry();
  if (g.width < 1 || g.height < 1 || !(g.resolution_m > 0.0) || !std::isfinite(g.resolution_m))
    return core::makeError("world: the terrain grid is empty or its resolution is not finite and > 0");
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (world.terrain(x, y) >= kTerrainCount)
        return core::makeError("world: terrain cell (" + std::to_string(x) + ", " + std::to_string(y) + ") has value " +
                               std::to_string(world.terrain(x, y)) + ", expected a class in [0, " +
                               std::to_string(kTerrainCount - 1) + "]");
  std::set<std::string> names;
  for (const auto& w : world.waypoints) {
    if (w.name.empty()) return core::makeError("world: a waypoint has an empty name");
    if (!names.insert(w.name).second) return core::makeError("world: waypoint '" + w.name + "' is defined twice");
    const auto t = world.terrainAt(w.position);
    if (!t)
      return core::makeError("world: waypoint '" + w.name + "' at (" + std::to_string(w.position.x) + ", " +
                             std::to_string(w.position.y) + ") is off the map");
    if (!isDrivable(*t))
      return core::makeError("world: waypoint '" + w.name + "' lies on " + toString(*t) + ", expected a drivable cell");
  }
  for (std::size_t i = 0; i < world.zones.size(); ++i) {
    const auto& z = world.zones[i];
    if (!std::isfinite(z.centre.x) || !std::isfinite(z.centre.y) || !std::isfinite(z.radius_m) || !(z.radius_m > 0.0))
      return core::makeError("world: zone " + std::to_string(i) + " has a centre or radius that is not finite (radius > 0)");
  }
  return core::Ok{};
}

}  // namespace latnav::sim
