#include "SimCommands.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>

#include "latnav/core/Version.hpp"
#include "latnav/sim/World.hpp"
#include "latnav/sim/WorldGen.hpp"

namespace latnav::app {

using json = nlohmann::json;
namespace fs = std::filesystem;

namespace {
constexpr int kExitOk = 0;
constexpr int kExitInvalid = 2;

int fail(const std::string& message) {
  std::cerr << "latnav: error: " << message << "\n";
  return kExitInvalid;
}
}  // namespace

struct SimCommands {
  CLI::App* sim = nullptr;
  CLI::App* world = nullptr;
  // sim world
  std::string kind = "village", out, png;
  std::uint64_t seed = 1;
  double size = 200.0, resolution = 0.1, pngScale = 2.0;
  int zones = 6;
};

std::shared_ptr<SimCommands> addSimCommands(CLI::App& app) {
  auto c = std::make_shared<SimCommands>();
  c->sim = app.add_subcommand("sim", "the simulator: procedural worlds, the demonstrator, sensors");
  c->sim->require_subcommand(1);
  c->world = c->sim->add_subcommand("world", "generate a seeded world (environment A or B) and draw it");
  c->world->add_option("--kind", c->kind, "intersection (environment A) or village (environment B)")->capture_default_str();
  c->world->add_option("--seed", c->seed, "generator seed: the same seed gives the same world")->capture_default_str();
  c->world->add_option("--size", c->size, "side of the square world [m]")->capture_default_str();
  c->world->add_option("--resolution", c->resolution, "ground-truth cell size [m]")->capture_default_str();
  c->world->add_option("--zones", c->zones, "zones of danger to place over roads")->capture_default_str();
  c->world->add_option("--out", c->out, "world folder to write (world.yaml + layers/)")->required();
  c->world->add_option("--png", c->png, "aerial-style picture (default: OUT/world.png)");
  c->world->add_option("--png-scale", c->pngScale, "picture pixels per metre")->capture_default_str();
  return c;
}

namespace {

int runWorld(const SimCommands& c, bool jsonOut) {
  auto kind = sim::parseWorldKind(c.kind);
  if (!kind) return fail("--kind: " + kind.error().message);
  sim::WorldGenParams p;
  p.kind = *kind;
  p.seed = c.seed;
  p.size_m = c.size;
  p.resolution_m = c.resolution;
  p.zoneCount = c.zones;
  auto world = sim::generateWorld(p);
  if (!world) return fail(world.error().message);
  if (auto ok = sim::writeWorld(*world, c.out); !ok) return fail(ok.error().message);
  const std::string png = c.png.empty() ? (fs::path(c.out) / "world.png").string() : c.png;
  if (!(c.pngScale > 0.0)) return fail("--png-scale: expected pixels per metre > 0");
  if (auto ok = sim::writeWorldImage(sim::renderWorld(*world, c.pngScale), png); !ok) return fail(ok.error().message);
  const auto& g = world->geometry();
  if (jsonOut) {
    json j{{"latnav_version", kVersion}, {"kind", sim::toString(world->kind)}, {"seed", world->seed},
           {"width", g.width}, {"height", g.height}, {"resolution", g.resolution_m}, {"out", c.out}, {"png", png}};
    for (const auto& w : world->waypoints) j["waypoints"][w.name] = {w.position.x, w.position.y};
    j["zones"] = json::array();
    for (const auto& z : world->zones) j["zones"].push_back({{"x", z.centre.x}, {"y", z.centre.y}, {"radius", z.radius_m}});
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "world: " << sim::toString(world->kind) << " seed " << world->seed << ", " << g.width << " x " << g.height
              << " cells at " << g.resolution_m << " m, " << world->waypoints.size() << " waypoints, " << world->zones.size()
              << " zones of danger\n";
    std::cout << "waypoints:";
    for (const auto& w : world->waypoints) std::cout << " " << w.name << "=(" << w.position.x << ", " << w.position.y << ")";
    std::cout << "\nwrote " << c.out << " and " << png << "\n";
  }
  return kExitOk;
}

}  // namespace

int runSimCommands(const SimCommands& c, bool jsonOut) {
  if (*c.world) return runWorld(c, jsonOut);
  return -1;
}

}  // namespace latnav::app
