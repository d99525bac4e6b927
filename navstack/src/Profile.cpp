#include "latnav/navstack/Profile.hpp"

#include "latnav/navstack/PlannerRegistry.hpp"

#include <cmath>
#include <filesystem>

#include "latnav/core/Format.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/core/YamlParams.hpp"
#include "latnav/costlayers/LayerRegistry.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/costlayers/StaticLayer.hpp"
#include "latnav/io/RosMap.hpp"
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

core::Status readFootprint(core::ParamReader& vehicle, core::Polygon& out, std::vector<std::string>& notes) {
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
    // Nav2 writes its footprint parameter as a string, "[[x, y], [x, y], ...]": read the list in it.
    const bool nav2String = fp.IsScalar();
    try {
      pts = (nav2String ? YAML::Load(fp.Scalar()) : fp).as<std::vector<std::vector<double>>>();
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
    if (nav2String)
      notes.push_back(vehicle.where(fp, "footprint") +
                      ": Nav2's string form \"[[x, y], ...]\" is read as the list it holds");
  }
  return core::Ok{};
}

std::string at(const std::string& file, const YAML::Node& n) {
  return file + (n && n.Mark().line >= 0 ? ":" + std::to_string(n.Mark().line + 1) : "");
}

//! The line of `key` in a mapping (its value may start on the next line), else of its value (a key
//! made by applyNav2Aliases has no line); 0 when not known.
int keyLine(const YAML::Node& map, const std::string& key) {
  if (map && map.IsMap())
    for (const auto& kv : map) {
      if (!kv.first.IsScalar() || kv.first.Scalar() != key) continue;
      if (kv.first.Mark().line >= 0) return kv.first.Mark().line + 1;
      return kv.second.Mark().line >= 0 ? kv.second.Mark().line + 1 : 0;
    }
  return 0;
}

std::string keyAt(const std::string& file, const YAML::Node& map, const std::string& key) {
  const int line = keyLine(map, key);
  return file + (line > 0 ? ":" + std::to_string(line) : "");
}

//! Nav2 costmap parameters whose concept latnav has under another name, and the ones it has not
//! (docs/nav2.md). Rewrites `doc` into latnav's own keys, one note per alias used; refuses Nav2
//! keys without a latnav equivalent, and an alias given beside the key it stands for.
core::Status applyNav2Aliases(YAML::Node& doc, const std::string& file, std::vector<std::string>& notes) {
  if (!doc.IsMap()) return core::Ok{};
  const YAML::Node& top = doc;
  const YAML::Node vehicle = top["vehicle"];
  const bool vehicleMap = vehicle && vehicle.IsMap();
  for (const char* key : {"robot_radius", "footprint_padding"}) {
    const YAML::Node& in = top[key] ? top : vehicle;
    if (!in || !in.IsMap() || !in[key]) continue;
    const std::string name = top[key] ? key : std::string("vehicle.") + key;
    const std::string where = keyAt(file, in, key);
    if (std::string(key) == "robot_radius")
      return core::makeError(where + ": " + name +
                             " (Nav2's circular footprint) has no latnav equivalent: latnav footprints are polygons; "
                             "give vehicle.footprint [[x, y], ...] or vehicle.footprint_box [length, width]");
    return core::makeError(where + ": " + name +
                           " (Nav2 grows the footprint by this margin) has no latnav equivalent: give "
                           "vehicle.footprint with the padding included");
  }
  if (const YAML::Node fp = top["footprint"]) {
    for (const char* key : {"footprint", "footprint_box"})
      if (vehicleMap && vehicle[key])
        return core::makeError(keyAt(file, top, "footprint") +
                               ": footprint (Nav2's name for vehicle.footprint) and vehicle." + key + " (line " +
                               std::to_string(keyLine(vehicle, key)) + ") are both given: give one of them");
    if (!vehicle || vehicle.IsNull() || vehicleMap) {
      notes.push_back(keyAt(file, top, "footprint") + ": footprint (Nav2) is read as vehicle.footprint");
      if (!vehicleMap) doc["vehicle"] = YAML::Node(YAML::NodeType::Map);
      doc["vehicle"]["footprint"] = fp;
      doc.remove("footprint");
    }
  }
  if (const YAML::Node plugins = top["plugins"]) {
    if (top["layers"])
      return core::makeError(keyAt(file, top, "plugins") +
                             ": plugins (Nav2's layer list, read as layers) and layers (line " +
                             std::to_string(keyLine(top, "layers")) + ") are both given: give one of them");
    if (!plugins.IsSequence() || plugins.size() == 0)
      return core::makeError(keyAt(file, top, "plugins") +
                             ": plugins: expected a list of layer names [\"static_layer\", ...], got '" +
                             core::ParamReader::text(plugins) + "'");
    static const std::pair<const char*, const char*> kPlugins[] = {{"nav2_costmap_2d::StaticLayer", "static"},
                                                                   {"nav2_costmap_2d::InflationLayer", "inflation"}};
    static const char* const kTopKeys[] = {"format_version", "name", "description", "vehicle", "primitives",
                                           "layers",         "cost", "planner",     "plugins"};
    YAML::Node layers(YAML::NodeType::Sequence);
    std::string read;
    std::vector<std::string> names;
    for (const YAML::Node& entry : plugins) {
      const std::string name = entry.IsScalar() ? entry.Scalar() : "";
      for (const char* k : kTopKeys)
        if (name == k || name.empty())
          return core::makeError(at(file, entry) + ": plugins: expected layer names other than profile keys, got '" +
                                 core::ParamReader::text(entry) + "'");
      const YAML::Node section = top[name];
      if (!section || !section.IsMap() || !section["plugin"] || !section["plugin"].IsScalar())
        return core::makeError(at(file, entry) + ": plugins: '" + name + "': expected a section '" + name +
                               ":' with plugin: nav2_costmap_2d::StaticLayer or nav2_costmap_2d::InflationLayer");
      const std::string cls = section["plugin"].Scalar();
      const char* type = nullptr;
      for (const auto& [c, t] : kPlugins)
        if (cls == c) type = t;
      if (!type)
        return core::makeError(at(file, section["plugin"]) + ": " + name + ".plugin: '" + cls +
                               "' has no latnav equivalent (expected nav2_costmap_2d::StaticLayer, read as a static "
                               "layer, or nav2_costmap_2d::InflationLayer, read as inflation); give the other layers "
                               "in layers: with a latnav type (e.g. log_odds)");
      YAML::Node layer(YAML::NodeType::Map);
      layer["name"] = name;
      layer["type"] = type;
      bool enabled = true;
      for (const auto& kv : section) {
        const std::string k = kv.first.Scalar();
        if (k == "plugin") continue;
        if (k == "enabled") {
          if (!kv.second.IsScalar() || (kv.second.Scalar() != "true" && kv.second.Scalar() != "True" &&
                                        kv.second.Scalar() != "false" && kv.second.Scalar() != "False"))
            return core::makeError(at(file, kv.second) + ": " + name + ".enabled: expected true or false, got '" +
                                   core::ParamReader::text(kv.second) + "'");
          enabled = kv.second.Scalar() == "true" || kv.second.Scalar() == "True";
          continue;
        }
        if (k == "name" || k == "type")
          return core::makeError(at(file, kv.first) + ": " + name + "." + k +
                                 ": a Nav2 plugin section takes its name from plugins and its type from plugin");
        layer[k] = kv.second;
      }
      read += (read.empty() ? "" : ", ") + name + " -> " + type + (enabled ? "" : " (enabled: false, left out)");
      names.push_back(name);
      if (enabled) layers.push_back(layer);
    }
    if (layers.size() == 0)
      return core::makeError(keyAt(file, top, "plugins") +
                             ": plugins: every layer has enabled: false; expected at least one");
    notes.push_back(keyAt(file, top, "plugins") + ": plugins (Nav2) are read as layers: " + read);
    for (const std::string& name : names) doc.remove(name);
    doc.remove("plugins");
    doc["layers"] = layers;
  }
  // Inflation: Nav2's inflation_radius is latnav's inflation_radius_m (cost_scaling_factor has the
  // same name in both).
  if (const YAML::Node layers = top["layers"]; layers && layers.IsSequence()) {
    for (std::size_t i = 0; i < layers.size(); ++i) {
      YAML::Node layer = doc["layers"][i];
      const YAML::Node& l = layer;
      if (!l.IsMap() || !l["type"] || !l["type"].IsScalar() || l["type"].Scalar() != "inflation" ||
          !l["inflation_radius"])
        continue;
      const std::string where = "layers[" + std::to_string(i) + "]" +
                                (l["name"] && l["name"].IsScalar() ? " (" + l["name"].Scalar() + ")" : "");
      const YAML::Node alias = l["inflation_radius"];
      if (l["inflation_radius_m"])
        return core::makeError(keyAt(file, l, "inflation_radius") + ": " + where +
                               ": inflation_radius (Nav2's name for inflation_radius_m) and inflation_radius_m (line " +
                               std::to_string(keyLine(l, "inflation_radius_m")) + ") are both given: give one of them");
      notes.push_back(keyAt(file, l, "inflation_radius") + ": " + where +
                      ": inflation_radius (Nav2) is read as inflation_radius_m");
      layer["inflation_radius_m"] = alias;
      layer.remove("inflation_radius");
    }
  }
  return core::Ok{};
}

}  // namespace

core::Expected<primitives::MotionPrimitiveSetPtr> profilePrimitives(const Profile& profile, double resolution_m) {
  if (!profile.primitivesFile.empty()) {
    auto set = primitives::readPrimitiveFile(profile.primitivesFile);
    if (!set) return set.error();
    return primitives::MotionPrimitiveSetPtr(*set);
  }
  primitives::GeneratorParams g = *profile.generate;
  if (g.resolution_m <= 0) g.resolution_m = resolution_m;
  if (profile.vehicle) {
    // generateVehiclePrimitives drops what the vehicle may not drive (reverse); the radius is the
    // profile's (at least the vehicle's own, checked at load).
    primitives::Vehicle planned = *profile.vehicle;
    planned.limits.minTurningRadius_m = g.turningRadius_m;
    auto set = primitives::generateVehiclePrimitives(planned, g);
    if (!set) return core::makeError(profile.file + ": primitives.generate: " + set.error().message);
    return primitives::MotionPrimitiveSetPtr(std::make_shared<const primitives::MotionPrimitiveSet>(std::move(*set)));
  }
  auto set = primitives::generatePrimitives(g);
  if (!set) return core::makeError(profile.file + ": primitives.generate: " + set.error().message);
  return primitives::MotionPrimitiveSetPtr(std::make_shared<const primitives::MotionPrimitiveSet>(std::move(*set)));
}

namespace {

//! The top-level keys: the format version, the name and the description; the sections are
//! allowed here and read by the readers below.
core::Status readHeader(core::ParamReader& top, Profile& p) {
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
  return core::Ok{};
}

//! vehicle: a footprint, or a URDF (and its limits) the footprint and primitives follow from.
core::Status readVehicle(const core::ParamReader& top, const std::string& base, Profile& p) {
  core::ParamReader vehicle(top.child("vehicle"), p.file, "vehicle");
  std::string urdf, limits;
  const auto nonEmpty = [](const std::string& v) { return !v.empty(); };
  vehicle.get("urdf", urdf, "a URDF file (relative to the profile)", nonEmpty);
  // vehicle.limits: a limits YAML file, or the same keys written inline (a map).
  std::optional<primitives::VehicleConfig> inlineLimits;
  if (const YAML::Node node = vehicle.child("limits"); node && node.IsMap()) {
    vehicle.allow("limits");
    auto c = primitives::parseVehicleConfig(YAML::Dump(node), vehicle.where(node, "limits") + " (inline)");
    if (!c) return c.error();
    inlineLimits = std::move(*c);
    limits = "(inline)";
  } else {
    vehicle.get("limits", limits,
                "a vehicle limits YAML (relative to the profile; default: ROBOT.limits.yaml beside the URDF), or its "
                "keys inline",
                nonEmpty);
  }
  if (auto s = readFootprint(vehicle, p.footprint, p.notes); !s) return s.error();
  if (auto s = vehicle.finish(); !s) return s.error();
  if (!limits.empty() && urdf.empty())
    return core::makeError(vehicle.where(vehicle.child("limits"), "limits") +
                           ": vehicle.limits goes with vehicle.urdf (the limits of that URDF's robot)");
  if (!urdf.empty()) {
    for (const char* key : {"footprint", "footprint_box"})
      if (vehicle.child(key))
        return core::makeError(vehicle.where(vehicle.child(key), key) + ": vehicle." + key +
                               " and vehicle.urdf are both given: the footprint follows from the URDF (the convex "
                               "hull of its collision geometry); give one of them");
    auto v = inlineLimits ? primitives::loadVehicle(resolve(base, urdf), *inlineLimits)
                          : primitives::loadVehicle(resolve(base, urdf), limits.empty() ? "" : resolve(base, limits));
    if (!v) return core::makeError(vehicle.where(vehicle.child("urdf"), "urdf") + ": " + v.error().message);
    p.footprint = v->footprint;
    for (const std::string& w : v->warnings) p.notes.push_back(vehicle.where(vehicle.child("urdf"), "urdf") + ": " + w);
    p.vehicle = std::move(*v);
  }
  return core::Ok{};
}

//! The vehicle named, for messages: "vehicle.urdf R.urdf (limits L)"; empty without a vehicle.
std::string vehicleName(const Profile& p) {
  return p.vehicle ? "vehicle.urdf " + p.vehicle->urdfPath +
                         (p.vehicle->limitsPath.empty() ? std::string() : " (limits " + p.vehicle->limitsPath + ")")
                   : std::string();
}

//! The resolution the profile fixes for its primitives [m/cell] (a file's, or generate.resolution),
//! and the node a mismatch with a map is reported at (copy-constructed, never assigned: assigning
//! a YAML::Node rebinds or throws).
struct PrimitivesResolution {
  std::optional<double> value;
  std::optional<YAML::Node> node;
};

//! primitives.file: read now (relative to the profile); drivable by the profile's vehicle, if any.
core::Status readPrimitivesFile(const core::ParamReader& prim, const std::string& base, Profile& p,
                                PrimitivesResolution& resolution) {
  p.primitivesFile = resolve(base, p.primitivesFile);
  auto set = primitives::readPrimitiveFile(p.primitivesFile);
  if (!set) return core::makeError(prim.where(prim.child("file"), "file") + ": " + set.error().message);
  resolution.value = (*set)->resolution();
  if (p.vehicle) {  // a file must be drivable by the vehicle the profile names
    const primitives::FeasibilityReport report = primitives::checkPrimitiveSet(**set, p.vehicle->feasibilityLimits());
    if (!report.feasible())
      return core::makeError(prim.where(prim.child("file"), "file") + ": " + p.primitivesFile +
                             " is not drivable by " + vehicleName(p) + ": " + report.summary());
  }
  return core::Ok{};
}

//! With a vehicle, primitives.generate follows from it: the drive model is the vehicle's (a model
//! given must be that one), and a turning radius given may only be wider than its own.
core::Status fitGeneratorToVehicle(const core::ParamReader& gr, const Profile& p, primitives::GeneratorParams& g) {
  const std::string name = vehicleName(p);
  const primitives::GeneratorParams forVehicle = primitives::generatorParamsFor(*p.vehicle, g);
  if (gr.child("model") && forVehicle.model != g.model)
    return core::makeError(gr.where(gr.child("model"), "model") + ": expected " + toString(forVehicle.model) +
                           " (the model of " + name + ", drive " + toString(p.vehicle->drive) + "), got " +
                           toString(g.model) + "; leave model out: it follows from the vehicle");
  const double minimum = p.vehicle->limits.minTurningRadius_m;
  if (gr.child("turning_radius") && minimum > 0 && g.turningRadius_m < minimum - 1e-9)
    return core::makeError(gr.where(gr.child("turning_radius"), "turning_radius") + ": expected at least " +
                           core::formatG(minimum, 6) + " m (the minimum turning radius of " + name + "), got " +
                           core::formatG(g.turningRadius_m, 6) + " m");
  const double radius = gr.child("turning_radius") ? g.turningRadius_m : forVehicle.turningRadius_m;
  g = forVehicle;
  g.turningRadius_m = radius;
  return core::Ok{};
}

//! primitives.generate: the generator's parameters (resolution 0: the map's).
core::Status readGenerate(const YAML::Node& gen, Profile& p, PrimitivesResolution& resolution) {
  primitives::GeneratorParams g;
  g.resolution_m = 0.0;  // the map's
  core::ParamReader gr(gen, p.file, "primitives.generate");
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
  if (p.vehicle)
    if (auto s = fitGeneratorToVehicle(gr, p, g); !s) return s.error();
  if (g.resolution_m > 0) resolution.value = g.resolution_m;
  p.generate = g;
  return core::Ok{};
}

//! primitives: exactly one of a file and generator parameters.
core::Status readPrimitives(const core::ParamReader& top, const std::string& base, Profile& p,
                            PrimitivesResolution& resolution) {
  const YAML::Node primNode = top.child("primitives");
  if (!primNode) return core::makeError(p.file + ": missing key 'primitives' (expected {file: ...} or {generate: {...}})");
  core::ParamReader prim(primNode, p.file, "primitives");
  prim.get("file", p.primitivesFile, "a .mprim or .json file").allow("generate");
  if (!prim.ok()) return prim.finish().error();
  if (auto s = prim.finish(); !s) return s.error();
  const YAML::Node gen = prim.child("generate");
  if (!p.primitivesFile.empty() == static_cast<bool>(gen))
    return core::makeError(prim.where(primNode) + ": give exactly one of 'file' or 'generate'");
  // (A `generate` that is not a mapping is refused where it is read; indexing a scalar throws.)
  resolution.node.emplace(gen && gen.IsMap() ? gen["resolution"] : prim.child("file"));
  if (!p.primitivesFile.empty()) return readPrimitivesFile(prim, base, p, resolution);
  return readGenerate(gen, p, resolution);
}

//! layers: validated now by creating each one; file names resolved relative to the profile.
core::Status readLayers(const core::ParamReader& top, const std::string& base, Profile& p) {
  const std::string& path = p.file;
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
  return core::Ok{};
}

//! The primitives' resolution against the static layers' maps: a mismatch is refused here, at
//! load, with both values (the lattice needs primitives on the map's grid).
core::Status checkPrimitivesOnMapGrid(const Profile& p, const PrimitivesResolution& resolution) {
  if (!resolution.value) return core::Ok{};
  const double primitivesResolution = *resolution.value;
  for (std::size_t i = 0; i < p.layers.size(); ++i) {
    if (p.layers[i].type != "static") continue;
    const YAML::Node fileNode = YAML::Load(p.layers[i].yaml)["file"];
    if (!fileNode) continue;
    const std::string mapFile = fileNode.as<std::string>();
    auto map = core::loadYamlFile(mapFile);
    if (!map || !(*map)["resolution"]) continue;  // the layer reports an unreadable map itself
    double mapResolution = 0.0;
    try {
      mapResolution = (*map)["resolution"].as<double>();
    } catch (const YAML::Exception&) {
      continue;
    }
    if (std::abs(mapResolution - primitivesResolution) > 1e-9 * std::max(1.0, mapResolution)) {
      const bool fromFile = !p.primitivesFile.empty();
      return core::makeError(
          at(p.file, *resolution.node) + ": " + (fromFile ? "primitives.file" : "primitives.generate.resolution") +
          ": expected " + core::formatG(mapResolution, 6) + " m/cell, the resolution of the map of layer '" +
          p.layers[i].name + "' (" + mapFile + "), got " + core::formatG(primitivesResolution, 6) + " m/cell" +
          (fromFile ? " (" + p.primitivesFile + ")" : std::string()) + ": the primitives must be on the map's grid (" +
          (fromFile ? "a primitive set at the map's resolution" : "leave generate.resolution out: the map's") + ")");
    }
  }
  return core::Ok{};
}

//! cost: the integral cost mode's parameters and the cost of unknown cells.
core::Status readCost(const core::ParamReader& top, Profile& p, lattice::IntegralCostParams& ic) {
  core::ParamReader cost(top.child("cost"), p.file, "cost");
  std::string mode = "integral";
  cost.get("mode", mode, "integral")
      .get("base_cost_per_m", ic.baseCostPerMeter, "a cost per metre > 0", [](double v) { return v > 0; })
      .get("turn_in_place_cost_per_rad", ic.turnInPlaceCostPerRad, "a cost per radian > 0", [](double v) { return v > 0; })
      .get("unknown_cost", p.unknownCost, "a cost >= 0 (.inf: lethal)", [](float v) { return v >= 0; });
  if (auto s = cost.finish(); !s) return s.error();
  if (mode != "integral")
    return core::makeError(cost.where(cost.child("mode"), "mode") +
                           ": expected 'integral' (the SBPL-compatible mode is for SBPL's own .cfg files), got '" + mode + "'");
  p.costMode = lattice::CostMode::integralMode(ic);
  return core::Ok{};
}

//! The planner keys of the OMPL planners, read beside the lattice planner's.
struct OmplKeys {
  std::string space = "reeds_shepp";
  double turningRadius = 1.0;
  std::uint64_t maxIterations = 0;
};

//! Which planner `algorithm` names, and its parameters: the grid search, an OMPL planner or the
//! lattice planner (whose parameters p.planner already holds).
core::Status choosePlanner(const core::ParamReader& pl, const std::string& algorithm, const OmplKeys& ompl,
                           const lattice::IntegralCostParams& ic, Profile& p) {
  lattice::PlannerParams& pp = p.planner;
  p.plannerName = algorithm;
  const auto kind = builtinPlannerKind(algorithm);
  if (kind == PlannerKind::Grid) {
    p.plannerKind = Profile::PlannerKind::Grid;
    p.grid.useHeuristic = algorithm == "grid";
    p.grid.baseCostPerMeter = ic.baseCostPerMeter;
    p.grid.timeLimit_s = pp.timeLimit_s;
    p.grid.maxExpansions = pp.maxExpansions;
  } else if (kind == PlannerKind::Ompl) {
    p.plannerKind = Profile::PlannerKind::Ompl;
    const auto omplAlg = baselines::parseOmplAlgorithm(algorithm);
    auto sp = baselines::parseOmplSpace(ompl.space);
    if (!sp) return core::makeError(pl.where(pl.child("space"), "space") + ": " + sp.error().message);
    if (const std::string why = baselines::omplSpaceConflict(*omplAlg, *sp); !why.empty())
      return core::makeError(pl.where(pl.child("space"), "space") + ": " + why);
    p.ompl.algorithm = *omplAlg;
    p.ompl.space = *sp;
    p.ompl.turningRadius_m = ompl.turningRadius;
    p.ompl.timeLimit_s = pp.timeLimit_s > 0 ? pp.timeLimit_s : 1.0;
    p.ompl.maxIterations = ompl.maxIterations;
    p.ompl.baseCostPerMeter = ic.baseCostPerMeter;
  } else {
    auto alg = lattice::parseAlgorithm(algorithm);
    if (!alg)
      return core::makeError(pl.where(pl.child("algorithm"), "algorithm") + ": expected astar, wastar, arastar, grid, "
                             "dijkstra, rrtstar, bitstar or prmstar, got '" + algorithm + "'");
    pp.algorithm = *alg;
  }
  return core::Ok{};
}

//! planner: the algorithm and its stop conditions (ARA* from epsilon 3 when not given).
core::Status readPlanner(const core::ParamReader& top, const lattice::IntegralCostParams& ic, Profile& p) {
  core::ParamReader pl(top.child("planner"), p.file, "planner");
  std::string algorithm = "arastar";
  lattice::PlannerParams& pp = p.planner;
  pp.algorithm = lattice::PlannerParams::Algorithm::ARAStar;
  pp.epsilon = 3.0;
  auto atLeastOne = [](double v) { return v >= 1.0; };
  auto nonNegative = [](double v) { return v >= 0.0; };
  OmplKeys ompl;
  ompl.turningRadius = p.generate && p.generate->turningRadius_m > 0 ? p.generate->turningRadius_m : 1.0;
  pl.get("algorithm", algorithm, "astar, wastar, arastar (lattice), grid, dijkstra, rrtstar, bitstar or prmstar")
      .get("space", ompl.space, "dubins or reeds_shepp (OMPL planners)")
      .get("turning_radius", ompl.turningRadius, "a radius in (0, 1000] m (OMPL planners)",
           [](double v) { return v > 0 && v <= 1000.0; })
      .get("max_iterations", ompl.maxIterations, "an iteration count (OMPL planners; 0: none)")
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
  return choosePlanner(pl, algorithm, ompl, ic, p);
}

}  // namespace

core::Expected<Profile> loadProfile(const std::string& path) {
  auto doc = core::loadYamlFile(path);
  if (!doc) return doc.error();
  Profile p;
  p.file = path;
  if (auto s = applyNav2Aliases(*doc, path, p.notes); !s) return s.error();
  const std::string base = dirOf(path);
  core::ParamReader top(*doc, path, "");
  if (auto s = readHeader(top, p); !s) return s.error();
  if (auto s = readVehicle(top, base, p); !s) return s.error();
  PrimitivesResolution primitivesResolution;
  if (auto s = readPrimitives(top, base, p, primitivesResolution); !s) return s.error();
  if (auto s = readLayers(top, base, p); !s) return s.error();
  if (auto s = checkPrimitivesOnMapGrid(p, primitivesResolution); !s) return s.error();
  lattice::IntegralCostParams ic;
  if (auto s = readCost(top, p, ic); !s) return s.error();
  if (auto s = readPlanner(top, ic, p); !s) return s.error();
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
    auto map = io::readRosMap(geometryFile);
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

  auto prims = profilePrimitives(profile, geometry.resolution_m);
  if (!prims) return prims.error();
  if (const double r = (*prims)->resolution();
      std::abs(r - geometry.resolution_m) > 1e-9 * std::max(1.0, geometry.resolution_m))
    return core::makeError(profile.file + ": the primitives (" +
                           (profile.primitivesFile.empty() ? std::string("primitives.generate.resolution")
                                                           : profile.primitivesFile) +
                           ") are at " + core::formatG(r, 6) + " m/cell but the map" +
                           (geometryFile.empty() ? std::string() : " " + geometryFile) + " is at " +
                           core::formatG(geometry.resolution_m, 6) +
                           " m/cell: the primitives must be on the map's grid (generate them at the map's resolution)");
  stack.primitives_ = std::move(*prims);
  if (!options.scanFiles.empty() || !options.cloudFiles.empty()) {
    auto read = io::readScanLogs(options.scanFiles);
    if (!read) return read.error();
    io::ScanLogData log = std::move(*read);
    std::vector<io::PcdCloud> clouds;
    for (const std::string& file : options.cloudFiles) {
      auto cloud = io::readPcd(file);
      if (!cloud) return cloud.error();
      clouds.push_back(std::move(*cloud));
    }
    if (auto fed = stack.integrateSensorData(log, clouds); !fed) return fed.error();
    return stack;
  }
  if (auto s = stack.refresh(); !s) return s.error();
  return stack;
}

core::Expected<std::size_t> Stack::integrateScans(const io::ScanLogData& log) {
  return integrateSensorData(log, {});
}

core::Expected<std::size_t> Stack::integrateSensorData(const io::ScanLogData& log,
                                                       const std::vector<io::PcdCloud>& clouds) {
  std::size_t fed = 0;
  for (std::size_t i = 0; i < map_->layerCount(); ++i) {
    auto* layer = dynamic_cast<costlayers::LogOddsLayer*>(&map_->layer(i));
    if (!layer) continue;
    map_->withLayer(*layer, [&](costlayers::CostLayer&) {
      for (const io::LaserScan& scan : log.scans) layer->integrateScan(scan);
      for (const io::PcdCloud& cloud : clouds) layer->integratePointCloud(cloud.cloud);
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
  return applyLearnedActionCosts();
}

core::Status Stack::refreshDirty() {
  map_->updateDirty();
  if (auto s = env_->setCostGrid(map_->master()); !s) return s;
  return applyLearnedActionCosts();
}

core::Status Stack::applyLearnedActionCosts() {
  // Each reward layer's lattice behaviour: per-primitive costs and, with heading features,
  // direction-dependent extra cell costs; summed over the layers.
  std::vector<double> total;
  std::shared_ptr<std::vector<float>> heading;
  for (std::size_t i = 0; i < map_->layerCount(); ++i) {
    const auto* reward = dynamic_cast<const learn::IocRewardLayer*>(&map_->layer(i));
    if (reward == nullptr) continue;
    const auto costs = reward->primitiveCosts(*primitives_);
    const auto extra = reward->headingCosts(primitives_->headings());
    if (costs.empty() && !extra) continue;
    if (profile_.costMode.kind != lattice::CostMode::Kind::Integral)
      return core::makeError(profile_.file + ": layer " + reward->name() +
                             " has a lattice behaviour, whose per-primitive costs need the integral cost mode");
    if (!costs.empty()) total.resize(costs.size(), 0.0);
    for (std::size_t k = 0; k < costs.size(); ++k) total[k] += costs[k];
    if (!extra) continue;
    if (!heading) {
      heading = std::make_shared<std::vector<float>>(*extra);
    } else {
      for (std::size_t k = 0; k < heading->size(); ++k) (*heading)[k] += (*extra)[k];
    }
  }
  if (total.empty() && !heading && profile_.costMode.kind != lattice::CostMode::Kind::Integral) return core::Ok{};
  if (auto s = env_->setLearnedActionCosts(total); !s) return s;
  if (!heading && !env_->headingCosts()) return core::Ok{};
  return env_->setHeadingCosts(std::move(heading));
}

lattice::PlanResult Stack::plan(const core::Pose2& start, const core::Pose2& goal, const std::atomic<bool>* cancel) const {
  return plan(start, goal, profile_.planner, cancel);
}

lattice::PlanResult Stack::plan(const core::Pose2& start, const core::Pose2& goal, const lattice::PlannerParams& params,
                                const std::atomic<bool>* cancel) const {
  // One dispatch for every planner kind; the baselines search the same master grid, and their
  // paths come back in the same result type (poses and dense poses; no lattice states).
  PlannerConfig config;
  config.lattice = params;
  config.grid = profile_.grid;
  config.ompl = profile_.ompl;
  const std::string name = profile_.plannerKind == Profile::PlannerKind::Lattice ? "lattice" : profile_.plannerName;
  auto planner = PlannerRegistry::builtins().create(name, {map_->master(), env_.get(), profile_.footprint}, config);
  if (!planner) {
    lattice::PlanResult bad;
    bad.status = lattice::PlannerStatus::InvalidInput;
    bad.message = profile_.file + ": " + planner.error().message;
    return bad;
  }
  return (*planner)->plan(start, goal, core::StopCondition{}.withCancel(cancel));
}

}  // namespace latnav::navstack
