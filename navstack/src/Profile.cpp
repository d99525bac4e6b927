#include "latnav/navstack/Profile.hpp"

#include <cmath>
#include <filesystem>

#include "latnav/core/Version.hpp"
#include "latnav/core/YamlParams.hpp"
#include "latnav/costlayers/LayerRegistry.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/costlayers/RosMap.hpp"
#include "latnav/costlayers/StaticLayer.hpp"
#include "latnav/learn/RewardLayer.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"

namespace latnav::navstack {

namespace fs = std::filesystem;

namespace {

std::string dirOf(const std::string& file) {
  const fs::path p = fs::path(file).parent_path();
  return p.empty() ? std::string(".") : p.string();
}

//! The built-in layers and the learned reward.
costlayers::LayerRegistry layerRegistry() {
  auto registry = costlayers::LayerRegistry::withBuiltins();
  learn::registerLearnLayers(registry);
  return registry;
}

std::string resolve(const std::string& base, const std::string& file) {
  const fs::path p(file);
  return p.is_absolute() ? file : (fs::path(base) / p).string();
}

core::Status readFootprint(core::ParamReader& vehicle, core::Polygon& out) {
  const YAML::Node fp = vehicle.child("footprint");
  const YAML::Node box = vehicle.child("footprint_box");
  vehicle.allow("footprint").allow("footprint_box");
  if (fp && box) return core::makeError(vehicle.where(box, "footprint_box") + ": give footprint or footprint_box, not both");
  if (box) {
    std::vector<double> lw;
    try {
      lw = box.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
    }
    // The vehicle bound of primitives::Vehicle (kMaxVehicleExtent_m): 1000 m.
    if (lw.size() != 2 || !(lw[0] > 0 && lw[0] <= 1000.0) || !(lw[1] > 0 && lw[1] <= 1000.0))
      return core::makeError(vehicle.where(box, "footprint_box") + ": expected [length, width] in metres in (0, 1000], got '" +
                             core::ParamReader::text(box) + "'");
    out = core::Polygon::rectangle(-lw[0] / 2, lw[0] / 2, -lw[1] / 2, lw[1] / 2);
  } else if (fp) {
    std::vector<std::vector<double>> pts;
    try {
      pts = fp.as<std::vector<std::vector<double>>>();
    } catch (const YAML::Exception&) {
      pts.clear();
    }
    std::vector<core::Point2> v;
    for (const auto& p : pts) {
      if (p.size() != 2 || !std::isfinite(p[0]) || !std::isfinite(p[1]) || std::abs(p[0]) > 1000.0 ||
          std::abs(p[1]) > 1000.0)
        return core::makeError(vehicle.where(fp, "footprint") +
                               ": expected [[x, y], ...] with finite vertices within 1000 m of the base, got '" +
                               core::ParamReader::text(fp) + "'");
      v.push_back({p[0], p[1]});
    }
    if (v.size() < 3)
      return core::makeError(vehicle.where(fp, "footprint") + ": expected at least 3 vertices [[x, y], ...], got '" +
                             core::ParamReader::text(fp) + "'");
    out = core::Polygon(std::move(v));
  }
  return core::Ok{};
}

}  // namespace

core::Expected<Profile> loadProfile(const std::string& path) {
  auto doc = core::loadYamlFile(path);
  if (!doc) return doc.error();
  Profile p;
  p.file = path;
  const std::string base = dirOf(path);
  core::ParamReader top(*doc, path, "");
  int formatVersion = 0;
  top.require("format_version", formatVersion, "a profile format version (1)",
              [](int v) { return v >= 1 && v <= kFormatVersion; })
      .require("name", p.name, "a profile name")
      .get("description", p.description, "text")
      .allow("vehicle")
      .allow("primitives")
      .allow("layers")
      .allow("cost")
      .allow("planner");
  if (!top.ok()) return top.finish().error();

  // vehicle
  core::ParamReader vehicle(top.child("vehicle"), path, "vehicle");
  if (auto s = readFootprint(vehicle, p.footprint); !s) return s.error();
  if (auto s = vehicle.finish(); !s) return s.error();

  // primitives
  const YAML::Node primNode = top.child("primitives");
  if (!primNode) return core::makeError(path + ": missing key 'primitives' (expected {file: ...} or {generate: {...}})");
  core::ParamReader prim(primNode, path, "primitives");
  prim.get("file", p.primitivesFile, "a .mprim or .json file").allow("generate");
  if (!prim.ok()) return prim.finish().error();
  if (auto s = prim.finish(); !s) return s.error();
  const YAML::Node gen = prim.child("generate");
  if (!p.primitivesFile.empty() == static_cast<bool>(gen))
    return core::makeError(prim.where(primNode) + ": give exactly one of 'file' or 'generate'");
  if (!p.primitivesFile.empty()) {
    p.primitivesFile = resolve(base, p.primitivesFile);
    auto set = primitives::readPrimitiveFile(p.primitivesFile);
    if (!set) return core::makeError(prim.where(prim.child("file"), "file") + ": " + set.error().message);
  } else {
    primitives::GeneratorParams g;
    g.resolution_m = 0.0;  // the map's
    core::ParamReader gr(gen, path, "primitives.generate");
    std::string model = "diff";
    auto positive = [](double v) { return v > 0; };
    gr.get("model", model, "diff, diff_no_turn_in_place, car or reeds_shepp")
        .get("resolution", g.resolution_m, "a resolution in m/cell > 0 (default: the map's)", positive)
        .get("headings", g.headingCount, "a heading count (a multiple of 8 for grid-aligned headings)",
             [](int v) { return v >= 4; })
        .get("grid_aligned_headings", g.gridAlignedHeadings, "true or false")
        .get("turning_radius", g.turningRadius_m, "a radius in metres in (0, 1000]",
             [](double v) { return v > 0 && v <= 1000.0; })
        .get("max_length", g.maxLength_m, "a length in metres >= 0 (0: automatic)", [](double v) { return v >= 0; })
        .get("turn_in_place_cost", g.turnInPlaceCostMultiplier, "a multiplier > 0", positive)
        .get("reverse_cost", g.reverseCostMultiplier, "a multiplier > 0", positive)
        .get("turn_cost", g.turnCostMultiplier, "a multiplier > 0", positive);
    if (auto s = gr.finish(); !s) return s.error();
    auto m = primitives::parseDriveModel(model);
    if (!m) return core::makeError(gr.where(gr.child("model"), "model") + ": " + m.error().message);
    g.model = *m;
    p.generate = g;
  }

  // layers: validated now by creating each one.
  const YAML::Node layers = top.child("layers");
  if (!layers || !layers.IsSequence() || layers.size() == 0)
    return core::makeError(path + ": 'layers' must be a non-empty list of {name, type, ...}");
  const auto registry = layerRegistry();
  const costlayers::LayerContext ctx{p.footprint, base, path};
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const std::string where = "layers[" + std::to_string(i) + "]";
    auto layer = registry.create(layers[i], ctx, where);
    if (!layer) return layer.error();
    for (const auto& other : p.layers)
      if (other.name == (*layer)->name())
        return core::makeError(path + ":" + std::to_string(layers[i].Mark().line + 1) + ": " + where +
                               ": duplicate layer name '" + other.name + "'");
    YAML::Node copy = YAML::Clone(layers[i]);
    if (copy["file"] && (*layer)->type() == "static") copy["file"] = resolve(base, copy["file"].as<std::string>());
    if ((*layer)->type() == "ioc_reward")
      for (const char* key : {"behaviour", "site"})
        if (copy[key]) copy[key] = resolve(base, copy[key].as<std::string>());
    p.layers.push_back({(*layer)->name(), (*layer)->type(), YAML::Dump(copy)});
  }

  // cost
  core::ParamReader cost(top.child("cost"), path, "cost");
  std::string mode = "integral";
  lattice::IntegralCostParams ic;
  cost.get("mode", mode, "integral")
      .get("base_cost_per_m", ic.baseCostPerMeter, "a cost per metre > 0", [](double v) { return v > 0; })
      .get("turn_in_place_cost_per_rad", ic.turnInPlaceCostPerRad, "a cost per radian > 0", [](double v) { return v > 0; })
      .get("unknown_cost", p.unknownCost, "a cost >= 0 (.inf: lethal)", [](float v) { return v >= 0; });
  if (auto s = cost.finish(); !s) return s.error();
  if (mode != "integral")
    return core::makeError(cost.where(cost.child("mode"), "mode") +
                           ": expected 'integral' (the SBPL-compatible mode is for SBPL's own .cfg files), got '" + mode + "'");
  p.costMode = lattice::CostMode::integralMode(ic);

  // planner
  core::ParamReader pl(top.child("planner"), path, "planner");
  std::string algorithm = "arastar";
  lattice::PlannerParams& pp = p.planner;
  pp.algorithm = lattice::PlannerParams::Algorithm::ARAStar;
  pp.epsilon = 3.0;
  auto atLeastOne = [](double v) { return v >= 1.0; };
  auto nonNegative = [](double v) { return v >= 0.0; };
  std::string space = "reeds_shepp";
  double turningRadius = p.generate && p.generate->turningRadius_m > 0 ? p.generate->turningRadius_m : 1.0;
  std::uint64_t maxIterations = 0;
  pl.get("algorithm", algorithm, "astar, wastar, arastar (lattice), grid, dijkstra, rrtstar, bitstar or prmstar")
      .get("space", space, "dubins or reeds_shepp (OMPL planners)")
      .get("turning_radius", turningRadius, "a radius in (0, 1000] m (OMPL planners)",
           [](double v) { return v > 0 && v <= 1000.0; })
      .get("max_iterations", maxIterations, "an iteration count (OMPL planners; 0: none)")
      .get("epsilon", pp.epsilon, "an epsilon >= 1", atLeastOne)
      .get("final_epsilon", pp.finalEpsilon, "an epsilon >= 1", atLeastOne)
      .get("epsilon_step", pp.epsilonStep, "a step > 0", [](double v) { return v > 0; })
      .get("time_limit_s", pp.timeLimit_s, "seconds >= 0 (0: none)", nonNegative)
      .get("max_expansions", pp.maxExpansions, "an expansion count (0: none)")
      .get("goal_tolerance_m", pp.goalTolerance_m, "metres >= 0", nonNegative)
      .get("goal_heading_tolerance_rad", pp.goalHeadingTolerance_rad, "radians >= 0", nonNegative)
      .get("backward", pp.backward, "true or false")
      .get("allow_approximate", pp.allowApproximate, "true or false");
  if (auto s = pl.finish(); !s) return s.error();
  p.plannerName = algorithm;
  if (algorithm == "grid" || algorithm == "dijkstra") {
    p.plannerKind = Profile::PlannerKind::Grid;
    p.grid.useHeuristic = algorithm == "grid";
    p.grid.baseCostPerMeter = ic.baseCostPerMeter;
    p.grid.timeLimit_s = pp.timeLimit_s;
    p.grid.maxExpansions = pp.maxExpansions;
  } else if (auto omplAlg = baselines::parseOmplAlgorithm(algorithm)) {
    p.plannerKind = Profile::PlannerKind::Ompl;
    auto sp = baselines::parseOmplSpace(space);
    if (!sp) return core::makeError(pl.where(pl.child("space"), "space") + ": " + sp.error().message);
    if (*omplAlg == baselines::OmplPlannerParams::Algorithm::PRMStar && *sp == baselines::OmplPlannerParams::Space::Dubins)
      return core::makeError(pl.where(pl.child("space"), "space") +
                             ": prmstar needs reeds_shepp (its roadmap is undirected; Dubins motions are not reversible)");
    p.ompl.algorithm = *omplAlg;
    p.ompl.space = *sp;
    p.ompl.turningRadius_m = turningRadius;
    p.ompl.timeLimit_s = pp.timeLimit_s > 0 ? pp.timeLimit_s : 1.0;
    p.ompl.maxIterations = maxIterations;
    p.ompl.baseCostPerMeter = ic.baseCostPerMeter;
  } else {
    auto alg = lattice::parseAlgorithm(algorithm);
    if (!alg)
      return core::makeError(pl.where(pl.child("algorithm"), "algorithm") + ": expected astar, wastar, arastar, grid, "
                             "dijkstra, rrtstar, bitstar or prmstar, got '" + algorithm + "'");
    pp.algorithm = *alg;
  }
  if (auto s = top.finish(); !s) return s.error();
  return p;
}

core::Expected<Stack> buildStack(const Profile& profile, const StackOptions& options) {
  Stack stack;
  stack.profile_ = profile;
  // Geometry: the --map, else the first static layer's map.
  std::string geometryFile = options.mapFile;
  if (options.geometry && !options.mapFile.empty())
    return core::makeError(profile.file + ": give a map file or a geometry, not both");
  if (geometryFile.empty() && !options.geometry)
    for (const auto& l : profile.layers)
      if (l.type == "static") {
        geometryFile = YAML::Load(l.yaml)["file"].as<std::string>();
        break;
      }
  if (geometryFile.empty() && !options.geometry)
    return core::makeError(profile.file + ": no map: give --map M.yaml or a static layer with a file");
  core::GridGeometry geometry;
  if (options.geometry) {
    geometry = *options.geometry;
    if (geometry.width < 1 || geometry.height < 1 || !(geometry.resolution_m > 0.0))
      return core::makeError(profile.file + ": the stack's geometry has no cells or a resolution <= 0");
  } else {
    auto map = costlayers::readRosMap(geometryFile);
    if (!map) return map.error();
    geometry = map->occupancy.geometry();
  }
  stack.map_ = std::make_unique<costlayers::LayeredCostMap>(geometry, costlayers::LayeredCostMapParams{profile.unknownCost});

  const auto registry = layerRegistry();
  // File names in the specs were resolved when the profile was loaded.
  const costlayers::LayerContext ctx{profile.footprint, "", profile.file};
  bool haveStatic = false;
  for (std::size_t i = 0; i < profile.layers.size(); ++i) {
    YAML::Node node = YAML::Load(profile.layers[i].yaml);
    if (profile.layers[i].type == "static" && options.geometry) continue;
    if (profile.layers[i].type == "static" && !options.mapFile.empty() && !haveStatic) {
      node["file"] = fs::absolute(options.mapFile).string();
      haveStatic = true;
    }
    auto layer = registry.create(node, ctx, "layers[" + std::to_string(i) + "]");
    if (!layer) return layer.error();
    if (auto* reward = dynamic_cast<learn::IocRewardLayer*>(layer->get())) {
      if (options.features)
        if (auto s = reward->setFeatures(options.features); !s) return core::makeError(profile.file + ": " + s.error().message);
      if (options.behaviour)
        if (auto s = reward->setBehaviour(*options.behaviour); !s) return core::makeError(profile.file + ": " + s.error().message);
      if (!reward->weights())
        return core::makeError(profile.file + ": layers[" + std::to_string(i) + "] (" + profile.layers[i].name +
                               "): an ioc_reward layer without weights: give `behaviour:` in the profile or a behaviour file");
      if (!reward->features())
        return core::makeError(profile.file + ": layers[" + std::to_string(i) + "] (" + profile.layers[i].name +
                               "): an ioc_reward layer without feature maps: give `site:` in the profile or a site folder");
    }
    if (auto s = stack.map_->addLayer(std::move(*layer)); !s) return s.error();
  }
  if (!options.mapFile.empty() && !haveStatic)
    return core::makeError(profile.file + ": --map given but the profile has no static layer to fill");

  if (!profile.primitivesFile.empty()) {
    auto set = primitives::readPrimitiveFile(profile.primitivesFile);
    if (!set) return set.error();
    stack.primitives_ = *set;
  } else {
    primitives::GeneratorParams g = *profile.generate;
    if (g.resolution_m <= 0) g.resolution_m = geometry.resolution_m;
    auto set = primitives::generatePrimitives(g);
    if (!set) return core::makeError(profile.file + ": primitives.generate: " + set.error().message);
    stack.primitives_ = std::make_shared<const primitives::MotionPrimitiveSet>(std::move(*set));
  }
  if (!options.scansFile.empty() || !options.cloudFiles.empty()) {
    costlayers::ScanLogData log;
    if (!options.scansFile.empty()) {
      auto read = costlayers::readScanLog(options.scansFile);
      if (!read) return read.error();
      log = std::move(*read);
    }
    std::vector<costlayers::PcdCloud> clouds;
    for (const std::string& file : options.cloudFiles) {
      auto cloud = costlayers::readPcd(file);
      if (!cloud) return cloud.error();
      clouds.push_back(std::move(*cloud));
    }
    if (auto fed = stack.integrateSensorData(log, clouds); !fed) return fed.error();
    return stack;
  }
  if (auto s = stack.refresh(); !s) return s.error();
  return stack;
}

core::Expected<std::size_t> Stack::integrateScans(const costlayers::ScanLogData& log) {
  return integrateSensorData(log, {});
}

core::Expected<std::size_t> Stack::integrateSensorData(const costlayers::ScanLogData& log,
                                                       const std::vector<costlayers::PcdCloud>& clouds) {
  std::size_t fed = 0;
  for (std::size_t i = 0; i < map_->layerCount(); ++i) {
    auto* layer = dynamic_cast<costlayers::LogOddsLayer*>(&map_->layer(i));
    if (!layer) continue;
    map_->withLayer(*layer, [&](costlayers::CostLayer&) {
      for (const costlayers::LaserScan& scan : log.scans) layer->integrateScan(scan);
      for (const costlayers::PcdCloud& cloud : clouds) layer->integratePointCloud(cloud.cloud);
    });
    ++fed;
  }
  if (fed == 0) {
    std::string what = log.source.empty() ? std::string("the scans") : log.source;
    if (log.scans.empty() && !clouds.empty())
      what = clouds.size() == 1 ? clouds[0].source : std::to_string(clouds.size()) + " point clouds";
    return core::makeError(profile_.file + ": profile '" + profile_.name + "' has no log_odds layer to feed " + what +
                           " into");
  }
  if (auto s = refresh(); !s) return s.error();
  return fed;
}

core::Status Stack::refresh() {
  map_->update();
  auto env = lattice::LatticeEnvironment::create(map_->master(), primitives_, profile_.footprint, profile_.costMode);
  if (!env) return env.error();
  env_ = std::make_unique<lattice::LatticeEnvironment>(std::move(*env));
  return core::Ok{};
}

core::Status Stack::refreshDirty() {
  map_->updateDirty();
  return env_->setCostGrid(map_->master());
}

lattice::PlanResult Stack::plan(const core::Pose2& start, const core::Pose2& goal, const std::atomic<bool>* cancel) const {
  return plan(start, goal, profile_.planner, cancel);
}

lattice::PlanResult Stack::plan(const core::Pose2& start, const core::Pose2& goal, const lattice::PlannerParams& params,
                                const std::atomic<bool>* cancel) const {
  if (profile_.plannerKind == Profile::PlannerKind::Lattice) {
    lattice::LatticePlanner planner(*env_);
    return planner.plan(start, goal, params, cancel);
  }
  // The baselines search the same master grid; their paths come back in the lattice planner's
  // result type (poses and dense poses; no lattice states).
  lattice::PlanResult out;
  const auto masterSnapshot = map_->master();
  const core::CostGrid& master = *masterSnapshot;
  if (profile_.plannerKind == Profile::PlannerKind::Grid) {
    const auto r = baselines::GridPlanner(master).plan(core::Point2{start.x, start.y}, core::Point2{goal.x, goal.y},
                                                       profile_.grid, cancel);
    out.status = r.status;
    out.message = r.message;
    out.stats.expansions = r.expansions;
    out.stats.seconds = r.seconds;
    const auto& pts = r.path.points;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::size_t j = i + 1 < pts.size() ? i + 1 : i;
      const std::size_t k = i + 1 < pts.size() ? i : (i > 0 ? i - 1 : i);
      const double theta = (j == k) ? start.theta : std::atan2(pts[j].y - pts[k].y, pts[j].x - pts[k].x);
      out.plan.poses.push_back({pts[i].x, pts[i].y, theta});
    }
    if (!out.plan.poses.empty()) {
      out.plan.poses.front().theta = start.theta;
      out.plan.densePoses = out.plan.poses;
      out.plan.cost = r.path.cost;
      out.plan.cumulativeCost = r.path.cumulativeCost;
    }
    return out;
  }
  const auto r = baselines::OmplPlanner(master, profile_.footprint).plan(start, goal, profile_.ompl, cancel);
  out.status = r.status;
  out.message = r.message;
  out.stats.seconds = r.seconds;
  out.plan.poses = r.poses;
  out.plan.densePoses = r.densePoses;
  out.plan.cost = r.cost;
  return out;
}

}  // namespace latnav::navstack
