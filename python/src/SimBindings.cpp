// Bindings of latnav::sim: procedural and stored worlds (terrain as a numpy view), their ground
// truth as binary maps for feature stacks, the demonstrator (its cost, plan and drive) and the
// kinematic executor, with trajectories as numpy arrays.
#include "latnav/experiments/SiteRobot.hpp"
#include "latnav/perception/Intel.hpp"
#include "latnav/sim/Demonstrator.hpp"
#include "latnav/sim/Drive.hpp"
#include "latnav/sim/WorldGen.hpp"

#include "Bindings.hpp"
#include "Convert.hpp"

namespace latnav::python {

namespace {

//! A world kind or demonstrator behaviour given as the enum or as latnav's name for it.
sim::WorldKind worldKind(const py::object& kind) {
  if (py::isinstance<py::str>(kind)) return unwrap(sim::parseWorldKind(kind.cast<std::string>()));
  return kind.cast<sim::WorldKind>();
}
sim::DemoBehaviour demoBehaviour(const py::object& behaviour) {
  if (py::isinstance<py::str>(behaviour)) return unwrap(sim::parseDemoBehaviour(behaviour.cast<std::string>()));
  return behaviour.cast<sim::DemoBehaviour>();
}

//! The world's ground truth as the binary maps latnav's feature sets read (the sensors' class
//! names, sim/Sensors.hpp simTerrainClasses): road (paved, gravel, dirt), grass, building, tree;
//! obstacle = every solid cell (what the LiDAR would see: buildings, trees, other obstacles);
//! avoidance = the zones of danger (experiments::zoneIntel).
perception::BinaryMaps groundTruthMaps(const sim::World& world) {
  const core::GridGeometry& g = world.geometry();
  perception::BinaryMaps maps;
  for (const char* name : {"road", "grass", "building", "tree", "obstacle"})
    maps.emplace(name, core::Grid<std::uint8_t>(g, 0));
  auto& road = maps.at("road");
  auto& grass = maps.at("grass");
  auto& building = maps.at("building");
  auto& tree = maps.at("tree");
  auto& obstacle = maps.at("obstacle");
  for (std::size_t i = 0; i < world.terrain.size(); ++i) {
    const auto t = static_cast<sim::Terrain>(world.terrain[i]);
    road[i] = sim::isRoad(t) ? 1 : 0;
    grass[i] = t == sim::Terrain::Grass ? 1 : 0;
    building[i] = t == sim::Terrain::Building ? 1 : 0;
    tree[i] = t == sim::Terrain::Tree ? 1 : 0;
    obstacle[i] = sim::isSolid(t) ? 1 : 0;
  }
  perception::BinaryMaps zones = perception::rasteriseIntel(experiments::zoneIntel(world.zones), g);
  auto it = zones.find("avoidance");
  maps.emplace("avoidance", it != zones.end() ? std::move(it->second) : core::Grid<std::uint8_t>(g, 0));
  return maps;
}

py::tuple pointTuple(core::Point2 p) { return py::make_tuple(p.x, p.y); }

}  // namespace

void bindSim(py::module_& m) {
  py::enum_<sim::WorldKind> kindEnum(m, "WorldKind");
  kindEnum.value("INTERSECTION", sim::WorldKind::Intersection)
      .value("VILLAGE", sim::WorldKind::Village)
      .value("IMPORTED", sim::WorldKind::Imported);
  setEnumStr(kindEnum, [](auto v) { return sim::toString(v); });
  py::enum_<sim::Terrain> terrainEnum(m, "Terrain", "Ground-truth classes; World.terrain holds their values.");
  terrainEnum.value("GRASS", sim::Terrain::Grass)
      .value("PAVED", sim::Terrain::Paved)
      .value("GRAVEL", sim::Terrain::Gravel)
      .value("DIRT", sim::Terrain::Dirt)
      .value("BUILDING", sim::Terrain::Building)
      .value("TREE", sim::Terrain::Tree)
      .value("OBSTACLE", sim::Terrain::Obstacle);
  setEnumStr(terrainEnum, [](auto v) { return sim::toString(v); });
  py::enum_<sim::DemoBehaviour> behaviourEnum(m, "DemoBehaviour",
                                              "The demonstrator's behaviours; functions also take their names.");
  behaviourEnum.value("EDGE_OF_ROAD", sim::DemoBehaviour::EdgeOfRoad)
      .value("COVERT", sim::DemoBehaviour::Covert)
      .value("ZONE_AVOIDANCE", sim::DemoBehaviour::ZoneAvoidance)
      .value("KEEP_RIGHT", sim::DemoBehaviour::KeepRight);
  setEnumStr(behaviourEnum, [](auto v) { return sim::toString(v); });

  py::class_<sim::World, std::shared_ptr<sim::World>>(m, "World",
                                                      "The simulator's ground truth (sim/World.hpp): terrain raster, "
                                                      "waypoints, zones of danger, training area.")
      .def_readonly("kind", &sim::World::kind)
      .def_readonly("seed", &sim::World::seed)
      .def_readonly("description", &sim::World::description)
      .def_property_readonly("geometry", &sim::World::geometry)
      .def_property_readonly(
          "terrain", [](py::object self) { return gridView(self.cast<const sim::World&>().terrain, self); },
          "Terrain value per cell: a read-only (height, width) uint8 view, row 0 the bottom of the map.")
      .def_property_readonly(
          "waypoints",
          [](const sim::World& w) {
            py::dict out;
            for (const auto& wp : w.waypoints) out[py::str(wp.name)] = pointTuple(wp.position);
            return out;
          },
          "{name: (x, y)} [m].")
      .def_property_readonly(
          "zones",
          [](const sim::World& w) {
            py::list out;
            for (const auto& z : w.zones) out.append(py::make_tuple(z.centre.x, z.centre.y, z.radius_m));
            return out;
          },
          "[(x, y, radius)] [m].")
      .def_property_readonly(
          "training_area",
          [](const sim::World& w) -> py::object {
            if (!w.trainingArea) return py::none();
            const auto& b = *w.trainingArea;
            return py::make_tuple(b.minX, b.minY, b.maxX, b.maxY);
          },
          "(min_x, min_y, max_x, max_y) [m] where demonstrations are taken, or None.")
      .def(
          "waypoint",
          [](const sim::World& w, const std::string& name) {
            const sim::Waypoint* wp = w.waypoint(name);
            if (wp == nullptr) throw py::key_error("world: no waypoint '" + name + "'");
            return pointTuple(wp->position);
          },
          py::arg("name"))
      .def(
          "terrain_at",
          [](const sim::World& w, double x, double y) {
            return w.terrainAt({x, y});
          },
          py::arg("x"), py::arg("y"), "The Terrain of the cell containing (x, y), None off the map.")
      .def(
          "in_zone",
          [](const sim::World& w, double x, double y) {
            return w.inZone({x, y});
          },
          py::arg("x"), py::arg("y"))
      .def(
          "ground_truth_maps",
          [](const sim::World& w) {
            py::dict out;
            for (auto& [name, grid] : groundTruthMaps(w)) out[py::str(name)] = gridToArray(std::move(grid));
            return out;
          },
          "The ground truth as binary maps for build_feature_stack: {road, grass, building, tree, obstacle (every "
          "solid "
          "cell), avoidance (zones)} -> (height, width) uint8, on the world's geometry.")
      .def(
          "save", [](const sim::World& w, const std::string& folder) { check(sim::writeWorld(w, folder)); },
          py::arg("folder"))
      .def("__repr__", [](const sim::World& w) {
        return std::string("World(") + sim::toString(w.kind) + ", seed " + std::to_string(w.seed) + ", " +
               std::to_string(w.geometry().width) + " x " + std::to_string(w.geometry().height) + " cells)";
      });

  m.def(
      "generate_world",
      [](const py::object& kind, std::uint64_t seed, double size_m, double resolution_m, int zoneCount) {
        sim::WorldGenParams p;
        p.kind = worldKind(kind);
        p.seed = seed;
        p.size_m = size_m;
        p.resolution_m = resolution_m;
        p.zoneCount = zoneCount;
        core::Expected<sim::World> world = core::makeError("");
        {
          py::gil_scoped_release release;
          world = sim::generateWorld(p);
        }
        return std::make_shared<sim::World>(unwrap(std::move(world)));
      },
      py::arg("kind") = "village", py::arg("seed") = 1, py::arg("size_m") = 200.0, py::arg("resolution_m") = 0.1,
      py::arg("zone_count") = 6,
      "A seeded procedural world (sim/WorldGen.hpp): kind 'intersection' (environment A) or 'village' (B); the same "
      "arguments give the same world bit for bit.");
  m.def(
      "read_world",
      [](const std::string& folder) { return std::make_shared<sim::World>(unwrap(sim::readWorld(folder))); },
      py::arg("folder"), "Reads a world folder (or its world.yaml).");

  py::class_<navstack::PathTrackerParams>(m, "PathTrackerParams",
                                          "The pure-pursuit tracker (core/PathTracker.hpp).")
      .def(py::init<>())
      .def_readwrite("lookahead_m", &navstack::PathTrackerParams::lookahead_m)
      .def_readwrite("lookahead_gain_s", &navstack::PathTrackerParams::lookaheadGain_s)
      .def_readwrite("max_lookahead_m", &navstack::PathTrackerParams::maxLookahead_m)
      .def_readwrite("max_speed_mps", &navstack::PathTrackerParams::maxSpeed_mps)
      .def_readwrite("min_speed_mps", &navstack::PathTrackerParams::minSpeed_mps)
      .def_readwrite("max_accel_mps2", &navstack::PathTrackerParams::maxAccel_mps2)
      .def_readwrite("max_decel_mps2", &navstack::PathTrackerParams::maxDecel_mps2)
      .def_readwrite("max_yaw_rate_radps", &navstack::PathTrackerParams::maxYawRate_radps)
      .def_readwrite("max_lateral_accel_mps2", &navstack::PathTrackerParams::maxLateralAccel_mps2)
      .def_readwrite("goal_tolerance_m", &navstack::PathTrackerParams::goalTolerance_m)
      .def_readwrite("stop_speed_mps", &navstack::PathTrackerParams::stopSpeed_mps);

  py::class_<sim::DriveParams>(m, "DriveParams", "The kinematic executor and its noise (sim/Drive.hpp).")
      .def(py::init<>())
      .def_readwrite("dt_s", &sim::DriveParams::dt_s)
      .def_readwrite("log_rate_hz", &sim::DriveParams::logRate_hz)
      .def_readwrite("steering_noise_radps", &sim::DriveParams::steeringNoise_radps)
      .def_readwrite("speed_noise_mps", &sim::DriveParams::speedNoise_mps)
      .def_readwrite("noise_correlation_s", &sim::DriveParams::noiseCorrelation_s)
      .def_readwrite("time_limit_s", &sim::DriveParams::timeLimit_s)
      .def_readwrite("tracker", &sim::DriveParams::tracker)
      .def("validate", [](const sim::DriveParams& p) { check(p.validate()); });

  py::class_<sim::DemonstratorParams>(
      m, "DemonstratorParams", "The demonstrator's own preferences (sim/Demonstrator.hpp, sim/demonstrator.yaml).")
      .def(py::init<>())
      .def_static(
          "load", [](const std::string& path) { return unwrap(sim::readDemonstratorParams(path)); }, py::arg("path"),
          "Reads a strict latnav_demonstrator YAML (e.g. share_dir()/sim/demonstrator.yaml).")
      .def_readwrite("plan_resolution_m", &sim::DemonstratorParams::planResolution_m)
      .def_readwrite("vehicle_half_width_m", &sim::DemonstratorParams::vehicleHalfWidth_m)
      .def_readwrite("edge_offset_m", &sim::DemonstratorParams::edgeOffset_m)
      .def_readwrite("edge_weight", &sim::DemonstratorParams::edgeWeight)
      .def_readwrite("edge_cost_cap", &sim::DemonstratorParams::edgeCostCap)
      .def_readwrite("grass_cost", &sim::DemonstratorParams::grassCost)
      .def_readwrite("cover_distance_m", &sim::DemonstratorParams::coverDistance_m)
      .def_readwrite("cover_weight", &sim::DemonstratorParams::coverWeight)
      .def_readwrite("cover_exponent", &sim::DemonstratorParams::coverExponent)
      .def_readwrite("cover_cost_cap", &sim::DemonstratorParams::coverCostCap)
      .def_readwrite("zone_margin_m", &sim::DemonstratorParams::zoneMargin_m)
      .def_readwrite("zone_decay_m", &sim::DemonstratorParams::zoneDecay_m)
      .def_readwrite("zone_cost", &sim::DemonstratorParams::zoneCost)
      .def_readwrite("path_spacing_m", &sim::DemonstratorParams::pathSpacing_m)
      .def_readwrite("smoothing_iterations", &sim::DemonstratorParams::smoothingIterations)
      .def_readwrite("smoothing_weight", &sim::DemonstratorParams::smoothingWeight)
      .def_readwrite("drive", &sim::DemonstratorParams::drive)
      .def("validate", [](const sim::DemonstratorParams& p) { check(p.validate()); });

  py::class_<sim::DriveResult>(m, "DriveResult", "An executed drive (sim/Drive.hpp), logged like GPS.")
      .def_property_readonly(
          "trajectory",
          [](py::object self) { return posesView(self.cast<const sim::DriveResult&>().trajectory.poses, self); },
          "(N, 3) [x, y, theta] at the log rate.")
      .def_property_readonly(
          "times",
          [](py::object self) { return doublesView(self.cast<const sim::DriveResult&>().trajectory.times, self); },
          "(N,) [s] from 0.")
      .def_readonly("reached_goal", &sim::DriveResult::reachedGoal)
      .def_readonly("length_m", &sim::DriveResult::length_m)
      .def_readonly("duration_s", &sim::DriveResult::duration_s)
      .def_readonly("zone_samples", &sim::DriveResult::zoneSamples)
      .def_readonly("collision_samples", &sim::DriveResult::collisionSamples)
      .def_readonly("status", &sim::DriveResult::status)
      .def("__repr__", [](const sim::DriveResult& r) {
        return "DriveResult(" + std::to_string(r.trajectory.poses.size()) +
               " poses, reached_goal=" + (r.reachedGoal ? "True" : "False") + ")";
      });

  m.def(
      "demonstrator_cost",
      [](const sim::World& world, const py::object& behaviour, const sim::DemonstratorParams& params) {
        const sim::DemoBehaviour b = demoBehaviour(behaviour);
        core::Expected<core::CostGrid> cost = core::makeError("");
        {
          py::gil_scoped_release release;
          cost = sim::demonstratorCost(world, b, params);
        }
        return gridToArray(unwrap(std::move(cost)));
      },
      py::arg("world"), py::arg("behaviour"), py::arg("params") = sim::DemonstratorParams{},
      "The demonstrator's cost per metre at its planning resolution (+inf lethal), (height, width) float32.");
  m.def(
      "demonstrator_plan",
      [](const sim::World& world, const py::object& behaviour, std::array<double, 2> from, std::array<double, 2> to,
         const sim::DemonstratorParams& params) {
        const sim::DemoBehaviour b = demoBehaviour(behaviour);
        core::Expected<std::vector<core::Pose2>> path = core::makeError("");
        {
          py::gil_scoped_release release;
          path = sim::demonstratorPlan(world, b, toPoint(from), toPoint(to), params);
        }
        return posesToArray(unwrap(std::move(path)));
      },
      py::arg("world"), py::arg("behaviour"), py::arg("start"), py::arg("goal"),
      py::arg("params") = sim::DemonstratorParams{},
      "The demonstrator's smoothed plan between two points (x, y) [m] as (N, 3) poses. Errors (latnav.Error) name "
      "an endpoint off the map or on a lethal cell (and why), or an unreachable goal.");
  m.def(
      "drive",
      [](const sim::World& world, const DoubleArray& path, const sim::DriveParams& params, std::uint64_t seed) {
        const auto poses = arrayToPoses(path, "drive: path");
        core::Expected<sim::DriveResult> r = core::makeError("");
        {
          py::gil_scoped_release release;
          r = sim::drive(world, poses, params, seed);
        }
        return unwrap(std::move(r));
      },
      py::arg("world"), py::arg("path"), py::arg("params") = sim::DriveParams{}, py::arg("seed") = 1,
      "Drives an (N, 3) path with the pure-pursuit tracker on the noisy kinematic model (seeded: the same seed, the "
      "same trajectory). A time limit is not an error: reached_goal is False.");
  m.def(
      "demonstrate",
      [](const sim::World& world, const py::object& behaviour, std::array<double, 2> from, std::array<double, 2> to,
         const sim::DemonstratorParams& params, std::uint64_t seed) {
        const sim::DemoBehaviour b = demoBehaviour(behaviour);
        core::Expected<sim::DriveResult> r = core::makeError("");
        {
          py::gil_scoped_release release;
          r = sim::demonstrate(world, b, toPoint(from), toPoint(to), params, seed);
        }
        return unwrap(std::move(r));
      },
      py::arg("world"), py::arg("behaviour"), py::arg("start"), py::arg("goal"),
      py::arg("params") = sim::DemonstratorParams{}, py::arg("seed") = 1,
      "demonstrator_plan, then drive with params.drive and the seed: the demonstration as driven.");
}

}  // namespace latnav::python
