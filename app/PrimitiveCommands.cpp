// latnav primitives (generate, check, convert), vehicle show and feasibility: motion primitive
// sets, vehicles from URDF and kinematic feasibility on the command line.
#include "PrimitiveCommands.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <algorithm>
#include <string_view>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "latnav/baselines/OmplPlanner.hpp"
#include "latnav/core/Progress.hpp"
#include "latnav/core/Log.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/perception/CameraConfig.hpp"
#include "latnav/perception/FeatureSources.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/perception/Intel.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/perception/LiveFeatures.hpp"
#include "latnav/perception/MapBuild.hpp"
#include "latnav/io/PcdFile.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/lattice/LatticePlanner.hpp"
#include "latnav/lattice/PlanIO.hpp"
#include "latnav/lattice/SbplEnvironment.hpp"
#include "Bench.hpp"
#include "Demo.hpp"
#include "PlanImage.hpp"
#include "latnav/navstack/PlannerRegistry.hpp"
#include "latnav/navstack/Profile.hpp"
#include "latnav/primitives/CollisionChecker.hpp"
#include "latnav/primitives/Feasibility.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"
#include "latnav/primitives/Vehicle.hpp"
#include "VehicleImage.hpp"
#include "latnav/core/Gps.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/SiteFeatures.hpp"
#ifdef LATNAV_WITH_ROSBAG
#include "latnav/io/RosBag.hpp"
#endif
#include "BagCommands.hpp"
#include "CliSupport.hpp"
#include "CostmapCommands.hpp"
#include "LearnCommands.hpp"
#include "SimCommands.hpp"
#include "SweepCommands.hpp"


namespace latnav::app {
namespace {

using json = nlohmann::json;

struct GenerateOptions {
  std::string model = "diff", out, vehicle, limits;
  double resolution = 0.05, turningRadius = 1.0, maxLength = 0.0, reverseCost = 2.0, turnInPlaceCost = 1.0;
  int headings = 16;
  bool uniform = false;
};

void printSetSummary(const primitives::MotionPrimitiveSet& set, bool jsonOut) {
  std::size_t kinds[5] = {0, 0, 0, 0, 0};
  double maxLen = 0;
  for (const auto& p : set.all()) {
    ++kinds[static_cast<int>(p.kind)];
    maxLen = std::max(maxLen, p.length_m);
  }
  if (jsonOut) {
    printJson(json{{"source", set.source},
                      {"resolution_m", set.resolution()},
                      {"headings", set.headingCount()},
                      {"uniform_headings", set.headings().isUniform()},
                      {"primitives", set.size()},
                      {"straight", kinds[0]},
                      {"turn", kinds[1]},
                      {"turn_in_place", kinds[2]},
                      {"reverse", kinds[3]},
                      {"sideways", kinds[4]},
                      {"max_length_m", maxLen},
                      {"min_turning_radius_m", set.minTurningRadius_m.value_or(0.0)}});
    return;
  }
  std::cout << set.source << ": " << set.size() << " primitives, " << set.headingCount() << " headings ("
            << (set.headings().isUniform() ? "uniform" : "non-uniform") << "), resolution " << set.resolution()
            << " m\n  straight " << kinds[0] << ", turn " << kinds[1] << ", turn in place " << kinds[2] << ", reverse "
            << kinds[3] << ", sideways " << kinds[4] << "; longest " << maxLen << " m\n";
}

// Loads a vehicle and prints its warnings (mesh not read, drive inferred) to standard error.
core::Expected<primitives::Vehicle> loadVehicleWarn(const std::string& urdf, const std::string& limits) {
  auto v = primitives::loadVehicle(urdf, limits);
  if (v)
    for (const auto& w : v->warnings) core::logWarn(urdf + ": " + w);
  return v;
}

json poseJson(const primitives::Pose3& p) {
  return {{"x", p.x}, {"y", p.y}, {"z", p.z}, {"roll", p.roll}, {"pitch", p.pitch}, {"yaw", p.yaw}};
}

// latnav vehicle show: footprint, dimensions, wheels, drive, limits and sensors of a URDF vehicle.
int runVehicleShow(const std::string& urdf, const std::string& limitsFile, const std::string& png, bool jsonOut) {
  auto v = loadVehicleWarn(urdf, limitsFile);
  if (!v) return fail(v.error().message);
  if (!png.empty())
    if (auto s = writeVehicleImage(png, *v); !s) return fail(s.error().message);
  double x0, x1, y0, y1;
  v->footprint.bounds(x0, x1, y0, y1);
  const auto& l = v->limits;
  if (jsonOut) {
    json fp = json::array(), wheels = json::array(), sensors = json::array();
    for (const auto& p : v->footprint.vertices()) fp.push_back({p.x, p.y});
    for (const auto& w : v->wheels)
      wheels.push_back({{"joint", w.joint}, {"x", w.position.x}, {"y", w.position.y}, {"radius_m", w.radius_m},
                        {"steered", w.steered}});
    for (const auto& s : v->sensors)
      sensors.push_back({{"name", s.name}, {"type", primitives::toString(s.type)}, {"frame", s.frame}, {"pose", poseJson(s.pose)}});
    printJson(json{{"name", v->name},
                      {"urdf", v->urdfPath},
                      {"limits_file", v->limitsPath.empty() ? json(nullptr) : json(v->limitsPath)},
                      {"base_frame", v->baseFrame},
                      {"drive", primitives::toString(v->drive)},
                      {"footprint", fp},
                      {"length_m", v->length_m()},
                      {"width_m", v->width_m()},
                      {"footprint_area_m2", v->footprint.area()},
                      {"wheelbase_m", v->wheelbase_m},
                      {"track_m", v->track_m},
                      {"wheel_radius_m", v->wheelRadius_m},
                      {"wheels", wheels},
                      {"limits",
                       {{"min_turning_radius_m", l.minTurningRadius_m},
                        {"max_steering_angle_rad", l.maxSteeringAngle_rad},
                        {"max_speed_mps", l.maxSpeed_mps},
                        {"reverse_allowed", l.reverseAllowed},
                        {"turn_in_place_allowed", l.turnInPlaceAllowed}}},
                      {"sensors", sensors},
                      {"warnings", v->warnings}});
    return kExitOk;
  }
  std::cout << v->name << " (" << urdf << "; limits: " << (v->limitsPath.empty() ? "none, defaults" : v->limitsPath) << ")\n"
            << "  base frame " << v->baseFrame << ", drive " << primitives::toString(v->drive) << "\n"
            << "  footprint: " << v->footprint.size() << " vertices, " << v->length_m() << " x " << v->width_m()
            << " m (x " << x0 << " .. " << x1 << ", y " << y0 << " .. " << y1 << "), area " << v->footprint.area()
            << " m^2\n"
            << "  wheels: " << v->wheels.size() << ", wheelbase " << v->wheelbase_m << " m, track " << v->track_m
            << " m, wheel radius " << v->wheelRadius_m << " m\n"
            << "  limits: min turning radius " << l.minTurningRadius_m << " m";
  if (v->drive == primitives::DriveType::Ackermann) std::cout << " (steering +-" << l.maxSteeringAngle_rad << " rad)";
  std::cout << ", max speed " << l.maxSpeed_mps << " m/s, reverse " << (l.reverseAllowed ? "yes" : "no")
            << ", turn in place " << (l.turnInPlaceAllowed ? "yes" : "no") << "\n";
  if (v->sensors.empty()) std::cout << "  sensors: none\n";
  for (const auto& s : v->sensors)
    std::cout << "  sensor " << s.name << " (" << primitives::toString(s.type) << ", frame " << s.frame << "): x " << s.pose.x
              << " y " << s.pose.y << " z " << s.pose.z << ", roll " << s.pose.roll << " pitch " << s.pose.pitch << " yaw "
              << s.pose.yaw << "\n";
  if (!png.empty()) std::cout << "  picture: " << png << "\n";
  return kExitOk;
}

}  // namespace

struct PrimitiveCommands {
  GenerateOptions go;
  std::string checkFile, convertIn, convertOut;
  std::string vehicleUrdf, vehicleLimits, vehiclePng;
  std::string feasPrims, feasPath, feasMap, feasVehicle, feasLimits;
  primitives::VehicleLimits limits;
  bool noReverse = false, noTurnInPlace = false;
  CLI::App *gen = nullptr, *check = nullptr, *convert = nullptr, *vehicleShow = nullptr, *feas = nullptr;
  CLI::Option *genModel = nullptr, *genRadius = nullptr, *feasRadius = nullptr;
};

std::shared_ptr<PrimitiveCommands> addPrimitiveCommands(CLI::App& app) {
  auto c = std::make_shared<PrimitiveCommands>();
  auto& go = c->go;
  auto& checkFile = c->checkFile;
  auto& convertIn = c->convertIn;
  auto& convertOut = c->convertOut;
  auto& vehicleUrdf = c->vehicleUrdf;
  auto& vehicleLimits = c->vehicleLimits;
  auto& vehiclePng = c->vehiclePng;
  auto& feasPrims = c->feasPrims;
  auto& feasPath = c->feasPath;
  auto& feasMap = c->feasMap;
  auto& feasVehicle = c->feasVehicle;
  auto& feasLimits = c->feasLimits;
  auto& limits = c->limits;
  auto& noReverse = c->noReverse;
  auto& noTurnInPlace = c->noTurnInPlace;
  // primitives
  auto* prim = app.add_subcommand("primitives", "generate, check and convert motion primitive sets");
  prim->require_subcommand(1);
  auto* gen = prim->add_subcommand("generate", "generate a primitive set with OMPL Dubins / Reeds-Shepp curves");
  gen->add_option("--model", go.model, "diff, diff_no_turn_in_place, car or reeds_shepp")->capture_default_str();
  gen->add_option("--resolution", go.resolution, "[m/cell]")->capture_default_str();
  gen->add_option("--headings", go.headings, "number of headings")->capture_default_str();
  gen->add_flag("--uniform-headings", go.uniform, "uniform headings instead of the grid-aligned set");
  gen->add_option("--turning-radius", go.turningRadius, "minimum turning radius [m]")->capture_default_str();
  gen->add_option("--max-length", go.maxLength, "longest primitive [m]; 0: automatic")->capture_default_str();
  gen->add_option("--reverse-cost", go.reverseCost, "cost multiplier of reverse primitives")->capture_default_str();
  gen->add_option("--turn-in-place-cost", go.turnInPlaceCost, "cost multiplier of turns in place")->capture_default_str();
  gen->add_option("--out", go.out, "output file: .mprim (SBPL) or .json (Nav2)")->required();
  gen->add_option("--vehicle", go.vehicle,
                  "vehicle URDF: the drive sets the model, its minimum turning radius the radius");
  gen->add_option("--limits", go.limits, "the vehicle's limits YAML (default: ROBOT.limits.yaml beside ROBOT.urdf)");
  c->genModel = gen->get_option("--model");
  c->genRadius = gen->get_option("--turning-radius");
  auto* check = prim->add_subcommand("check", "load and validate a primitive set, print a summary");
  check->add_option("file", checkFile, ".mprim or .json")->required();
  auto* convert = prim->add_subcommand("convert", "convert between SBPL .mprim and Nav2 .json");
  convert->add_option("input", convertIn, "input file")->required();
  convert->add_option("output", convertOut, "output file")->required();

  // vehicle
  auto* vehicleCmd = app.add_subcommand("vehicle", "vehicles from URDF plus a limits YAML");
  vehicleCmd->require_subcommand(1);
  auto* vehicleShow = vehicleCmd->add_subcommand(
      "show", "print footprint, dimensions, wheelbase, track, drive, limits and sensor frames; draw the footprint");
  vehicleShow->add_option("urdf", vehicleUrdf, "robot URDF (expanded: run xacro first)")->required();
  vehicleShow->add_option("--limits", vehicleLimits, "limits YAML (default: ROBOT.limits.yaml beside ROBOT.urdf)");
  vehicleShow->add_option("--png", vehiclePng, "draw the footprint, wheels and sensors to this PNG");

  // feasibility
  auto* feas = app.add_subcommand("feasibility", "check a primitive set or a path against a vehicle's limits");
  feas->add_option("--primitives", feasPrims, "primitive set (.mprim or .json)");
  feas->add_option("--path", feasPath, "path CSV with a header x,y[,theta]");
  feas->add_option("--min-turning-radius", limits.minTurningRadius_m, "[m]; 0: any")->capture_default_str();
  feas->add_flag("--no-reverse", noReverse, "the vehicle cannot reverse");
  feas->add_flag("--no-turn-in-place", noTurnInPlace, "the vehicle cannot turn in place");
  feas->add_option("--heading-tolerance", limits.headingTolerance_rad, "[rad]")->capture_default_str();
  feas->add_option("--vehicle", feasVehicle, "vehicle URDF: its limits replace the limit options; with --map its footprint");
  feas->add_option("--limits", feasLimits, "the vehicle's limits YAML (default: ROBOT.limits.yaml beside ROBOT.urdf)");
  feas->add_option("--map", feasMap,
                   "ROS map YAML: --path is also checked for collisions of the --vehicle footprint (exact, FCL) against "
                   "its occupied cells; outside the map counts as occupied");
  c->feasRadius = feas->get_option("--min-turning-radius");
  c->gen = gen;
  c->check = check;
  c->convert = convert;
  c->vehicleShow = vehicleShow;
  c->feas = feas;
  return c;
}

int runPrimitiveCommands(const PrimitiveCommands& c, bool jsonOut) {
  const auto& go = c.go;
  const auto& checkFile = c.checkFile;
  const auto& convertIn = c.convertIn;
  const auto& convertOut = c.convertOut;
  const auto& feasPrims = c.feasPrims;
  const auto& feasPath = c.feasPath;
  const auto& feasMap = c.feasMap;
  const auto& feasVehicle = c.feasVehicle;
  const auto& feasLimits = c.feasLimits;
  const bool noReverse = c.noReverse, noTurnInPlace = c.noTurnInPlace;
  primitives::VehicleLimits limits = c.limits;
  const CLI::Option *genModel = c.genModel, *genRadius = c.genRadius, *feasRadius = c.feasRadius;
  const CLI::App &gen = *c.gen, &check = *c.check, &convert = *c.convert, &feas = *c.feas;
  if (*c.vehicleShow) return runVehicleShow(c.vehicleUrdf, c.vehicleLimits, c.vehiclePng, jsonOut);
  if (gen) {
    if (!go.limits.empty() && go.vehicle.empty()) return fail("--limits needs --vehicle");
    if (!go.vehicle.empty() && genModel->count() > 0)
      return fail("--model and --vehicle: give one; the vehicle's drive sets the model");
    auto model = primitives::parseDriveModel(go.model);
    if (!model) return fail("--model: " + model.error().message);
    primitives::GeneratorParams gp;
    gp.model = *model;
    gp.resolution_m = go.resolution;
    gp.headingCount = go.headings;
    gp.gridAlignedHeadings = !go.uniform;
    gp.turningRadius_m = go.turningRadius;
    gp.maxLength_m = go.maxLength;
    gp.reverseCostMultiplier = go.reverseCost;
    gp.turnInPlaceCostMultiplier = go.turnInPlaceCost;
    std::optional<primitives::Vehicle> vehicle;
    if (!go.vehicle.empty()) {
      auto v = loadVehicleWarn(go.vehicle, go.limits);
      if (!v) return fail(v.error().message);
      const double r = v->limits.minTurningRadius_m;
      if (genRadius->count() > 0 && r > 0 && go.turningRadius < r)
        return fail("--turning-radius: expected >= the vehicle's minimum turning radius " + std::to_string(r) +
                    " m, got " + std::to_string(go.turningRadius));
      vehicle = std::move(*v);
    }
    auto set = vehicle ? primitives::generateVehiclePrimitives(*vehicle, gp) : primitives::generatePrimitives(gp);
    if (!set) return fail(set.error().message);
    if (vehicle && genRadius->count() > 0 && vehicle->limits.minTurningRadius_m > 0 &&
        go.turningRadius > vehicle->limits.minTurningRadius_m) {
      // A wider radius than the vehicle needs was asked for: regenerate at it.
      primitives::Vehicle wider = *vehicle;
      wider.limits.minTurningRadius_m = go.turningRadius;
      set = primitives::generateVehiclePrimitives(wider, gp);
      if (!set) return fail(set.error().message);
    }
    if (auto s = primitives::writePrimitiveFile(*set, go.out); !s) return fail(s.error().message);
    const auto report = primitives::checkPrimitiveSet(
        *set, vehicle ? vehicle->feasibilityLimits() : primitives::vehicleLimitsFor(gp));
    printSetSummary(*set, jsonOut);
    if (vehicle && !jsonOut)
      std::cout << "  vehicle " << vehicle->name << ": drive " << primitives::toString(vehicle->drive)
                << ", model " << primitives::toString(primitives::generatorParamsFor(*vehicle, gp).model)
                << ", turning radius " << set->minTurningRadius_m.value_or(0.0) << " m\n";
    if (!jsonOut) std::cout << "  feasibility: " << report.summary() << "\n  written to " << go.out << "\n";
    return report.feasible() ? kExitOk : kExitInfeasible;
  }
  if (check) {
    auto set = primitives::readPrimitiveFile(checkFile);
    if (!set) return fail(set.error().message);
    printSetSummary(**set, jsonOut);
    return kExitOk;
  }
  if (convert) {
    auto set = primitives::readPrimitiveFile(convertIn);
    if (!set) return fail(set.error().message);
    if (auto s = primitives::writePrimitiveFile(**set, convertOut); !s) return fail(s.error().message);
    if (!jsonOut) std::cout << convertIn << " -> " << convertOut << ": " << (*set)->size() << " primitives\n";
    return kExitOk;
  }
  if (feas) {
    if (feasPrims.empty() == feasPath.empty()) return fail("feasibility: give exactly one of --primitives or --path");
    limits.reverseAllowed = !noReverse;
    limits.turnInPlaceAllowed = !noTurnInPlace;
    if (!feasLimits.empty() && feasVehicle.empty()) return fail("--limits needs --vehicle");
    if (!feasMap.empty() && (feasVehicle.empty() || feasPath.empty()))
      return fail("--map needs --vehicle (the footprint) and --path");
    std::optional<primitives::Vehicle> vehicle;
    if (!feasVehicle.empty()) {
      if (feasRadius->count() > 0 || noReverse || noTurnInPlace)
        return fail("--vehicle sets the limits: give it or --min-turning-radius / --no-reverse / --no-turn-in-place");
      auto v = loadVehicleWarn(feasVehicle, feasLimits);
      if (!v) return fail(v.error().message);
      const double tolerance = limits.headingTolerance_rad;
      limits = v->feasibilityLimits();
      limits.headingTolerance_rad = tolerance;
      vehicle = std::move(*v);
    }
    primitives::FeasibilityReport report;
    if (!feasPrims.empty()) {
      auto set = primitives::readPrimitiveFile(feasPrims);
      if (!set) return fail(set.error().message);
      report = primitives::checkPrimitiveSet(**set, limits);
    } else {
      auto traj = core::readTrajectoryCsv(feasPath);
      if (!traj) return fail(traj.error().message);
      report = primitives::checkPath(traj->poses, traj->hasTheta, limits);
      if (!feasMap.empty()) {
        auto map = io::readRosMap(feasMap);
        if (!map) return fail(map.error().message);
        const core::Grid<std::uint8_t> occupied = map->occupiedMask();  // unknown is not occupied
        auto checker = primitives::CollisionChecker::create(vehicle->footprint);
        if (!checker) return fail(feasVehicle + ": " + checker.error().message);
        checker->setObstacles(occupied);
        for (const auto& p : traj->poses)
          if (!std::isfinite(p.x) || !std::isfinite(p.y) || (traj->hasTheta && !std::isfinite(p.theta)))
            return fail(feasPath + ": a pose is not finite: the collision check needs finite poses");
        const auto poses = traj->hasTheta ? traj->poses : primitives::headingsFromTravel(traj->poses);
        primitives::appendCollisionViolations(*checker, poses, report);
      }
    }
    if (jsonOut) {
      json v = json::array();
      for (const auto& x : report.violations)
        v.push_back({{"type", primitives::toString(x.type)},
                     {"primitive_id", x.primitiveId},
                     {"start_heading", x.startHeading},
                     {"pose_index", x.poseIndex},
                     {"x", x.pose.x},
                     {"y", x.pose.y},
                     {"value", x.value},
                     {"limit", x.limit},
                     {"message", x.message}});
      printJson(json{{"feasible", report.feasible()}, {"violations", v}});
    } else {
      std::cout << report.summary() << "\n";
    }
    return report.feasible() ? kExitOk : kExitInfeasible;
  }
  return -1;
}

}  // namespace latnav::app
