#include "latnav/perception/FeatureAssembly.hpp"

#include <algorithm>
#include <limits>
#include <sstream>

#include "latnav/perception/LiveFeatures.hpp"

namespace latnav::perception {

namespace {

std::string describe(const core::GridGeometry& g) {
  std::ostringstream ss;
  ss << g.width << " x " << g.height << " cells at " << g.resolution_m << " m/cell, origin (" << g.origin.x << ", "
     << g.origin.y << ")";
  return ss.str();
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string joined(const std::vector<std::string>& names, const char* separator) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : separator) + n;
  return out;
}

}  // namespace

void FeatureAssembly::setGeometry(const core::GridGeometry& geometry, std::string from) {
  geometry_ = geometry;
  geometryFrom_ = std::move(from);
}

core::Status FeatureAssembly::add(const std::string& name, core::Grid<std::uint8_t> grid, const std::string& from) {
  if (auto it = sources_.find(name); it != sources_.end())
    return core::makeError("map '" + name + "' is given twice: by " + it->second + " and by " + from);
  if (!geometry_) {
    geometry_ = grid.geometry();
    geometryFrom_ = from;
  } else if (!(grid.geometry() == *geometry_)) {
    return core::makeError(from + " is " + describe(grid.geometry()) + " but " + geometryFrom_ + " is " +
                           describe(*geometry_) + ": all maps need one geometry");
  }
  sources_[name] = from;
  maps_.emplace(name, std::move(grid));
  return core::Ok{};
}

core::Expected<std::vector<std::string>> FeatureAssembly::addTerrain(TerrainMaps terrain,
                                                                     const std::vector<std::string>& classNames,
                                                                     const FeatureSet& set, const TerrainJoin& join) {
  const auto isSolid = [&](const std::string& n) { return contains(join.solidClasses, n); };
  for (auto& [name, grid] : terrain.maps) {
    if (name == "obstacle" && isSolid(name) && maps_.count("obstacle")) {
      // The camera's obstacle class joins the obstacle map already there (the LiDAR's).
      BinaryMaps one{{"obstacle_camera", std::move(grid)}};
      one.emplace("obstacle", std::move(maps_.at("obstacle")));
      fuseSolidClasses(one, {"obstacle_camera"});
      maps_.at("obstacle") = std::move(one.at("obstacle"));
      sources_["obstacle"] += " + " + join.from + " (terrain class 'obstacle')";
      continue;
    }
    if (auto s = add(name, std::move(grid), join.from + " (terrain class '" + name + "')"); !s)
      return core::prefixed(join.what + ": ", s.error());
  }
  const std::vector<std::string> used = set.sources();
  const bool obstacleUsed = contains(used, "obstacle");
  const bool hadObstacle = maps_.count("obstacle") > 0;
  if (hadObstacle || obstacleUsed) {
    if (!hadObstacle && geometry_) maps_.emplace("obstacle", core::Grid<std::uint8_t>(*geometry_, 0));
    const auto fused = fuseSolidClasses(maps_, join.solidClasses);
    if (!fused.empty()) {
      sources_["obstacle"] = (hadObstacle ? sources_["obstacle"] + " + " : std::string()) + join.from +
                             " (solid terrain classes " + joined(fused, ", ") + ")";
    } else if (!hadObstacle) {
      maps_.erase("obstacle");
    }
  }
  terrainLabels_ = std::move(terrain.labels);
  terrainClassNames_ = classNames;
  std::vector<std::string> unused;
  for (const std::string& name : classNames)
    if (!contains(used, name) && !(obstacleUsed && isSolid(name))) unused.push_back(name);
  return unused;
}

core::Expected<std::vector<std::string>> FeatureAssembly::addIntel(const Intel& intel, const std::string& from) {
  if (!geometry_)
    return core::makeError(from + ": intel needs a grid: add a map first (or set the geometry) to rasterise it on");
  std::vector<std::string> features = intel.features();
  if (auto s = perception::addIntel(intel, *geometry_, maps_); !s) return core::prefixed(from + ": ", s.error());
  for (const auto& f : features) {
    auto it = sources_.find(f);
    sources_[f] = it != sources_.end() ? it->second + " + " + from : from;
  }
  return features;
}

std::size_t FeatureAssembly::cellsSet(const std::string& name) const {
  auto it = maps_.find(name);
  if (it == maps_.end()) return 0;
  std::size_t cells = 0;
  for (const std::uint8_t v : it->second.values()) cells += v != 0;
  return cells;
}

core::Expected<FeatureAssembly::Built> FeatureAssembly::build(const FeatureSet& set, const BuildOptions& options) const {
  if (maps_.empty()) return core::makeError("feature set '" + set.name + "': no binary maps to build it from");
  auto stack = buildFeatureStack(set, maps_, options);
  if (!stack) return stack.error();
  auto layers = stack->toLayerStack();
  if (!layers) return layers.error();
  if (terrainLabels_ && !layers->has(kTerrainLabelLayer)) {
    core::Grid<float> label(terrainLabels_->geometry(), std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < label.size(); ++i)
      if ((*terrainLabels_)[i] >= 0) label[i] = static_cast<float>((*terrainLabels_)[i]);
    if (auto s = layers->add({kTerrainLabelLayer, "label", "1"}, std::move(label)); !s) return s.error();
    std::string names;
    for (std::size_t i = 0; i < terrainClassNames_.size(); ++i)
      names += (i ? "," : "") + std::to_string(i) + ":" + terrainClassNames_[i];
    layers->metadata[std::string(kTerrainLabelLayer) + ".classes"] = names;
  }
  for (const auto& [name, from] : sources_) layers->metadata["map." + name + ".source"] = from;
  return Built{std::move(*stack), std::move(*layers)};
}

}  // namespace latnav::perception
