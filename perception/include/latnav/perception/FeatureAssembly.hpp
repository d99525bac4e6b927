#pragma once
//! FeatureAssembly: the binary maps of one feature stack gathered from several sources (ROS maps,
//! layer stacks, laser logs, terrain from label images, masks, intel) on one grid, each map
//! remembered with where it came from; then the feature stack built over them, that provenance
//! written into the layer stack's metadata (`map.<name>.source`) and the terrain class per cell
//! as a layer beside the features. What `latnav features build` does once it has read its inputs.
//!
//!   FeatureAssembly a;
//!   a.add("obstacle", obstacleFromScans(log, g, p).value(), "run.log");   // fixes the grid
//!   a.addTerrain(std::move(terrain), classes.classNames(), set, {{"building"}, "kf.yaml", "--keyframes"});
//!   a.addIntel(loadIntel("zones.yaml").value(), "zones.yaml");
//!   auto built = a.build(set, {}).value();          // built.stack, built.layers (to write)
//!
//! Every error names the map and both sources (a map given twice, two geometries), or what needed
//! a grid that no source had fixed yet.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/perception/FeatureSources.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/perception/Intel.hpp"

namespace latnav::perception {

//! The layer holding the winning terrain class index per cell (NaN where no pixel voted).
inline constexpr const char* kTerrainLabelLayer = "terrain_label";

//! How terrain class maps join the assembly (FeatureAssembly::addTerrain).
struct TerrainJoin {
  //! Classes that are solid: ORed into `obstacle` when the set uses an obstacle map (the camera's
  //! buildings join the LiDAR's walls). Empty: no fusion.
  std::vector<std::string> solidClasses;
  std::string from;  //!< where the label images came from, in sources and messages
  std::string what;  //!< the option or input named in errors, e.g. "--keyframes"
};

class FeatureAssembly {
 public:
  //! Fixes the grid before any map (e.g. `--grid`): every map added must have it.
  void setGeometry(const core::GridGeometry& geometry, std::string from);
  const std::optional<core::GridGeometry>& geometry() const { return geometry_; }
  const std::string& geometryFrom() const { return geometryFrom_; }

  //! Adds map `name` from `from`. The first map fixes the grid when none is set. Errors: the name
  //! is taken (naming both sources), or the grid differs from the fixed one (both geometries).
  core::Status add(const std::string& name, core::Grid<std::uint8_t> grid, const std::string& from);

  //! Adds the terrain class maps of `terrain` (its grid must be the assembly's) and keeps its label
  //! grid for the `terrain_label` layer; the camera's `obstacle` class and the solid classes are
  //! ORed into `obstacle` when the set uses one. Returns the classes of `classNames` that no map of
  //! `set` uses (neither as a map nor fused into its obstacle map): no feature sees them.
  core::Expected<std::vector<std::string>> addTerrain(TerrainMaps terrain, const std::vector<std::string>& classNames,
                                                      const FeatureSet& set, const TerrainJoin& join);

  //! ORs the intel's shapes into their feature maps (creating them), `from` joining their sources;
  //! needs the grid fixed. Returns the feature names the intel marks.
  core::Expected<std::vector<std::string>> addIntel(const Intel& intel, const std::string& from);

  const BinaryMaps& maps() const { return maps_; }
  //! Map name -> where it came from ("run.log", "kf.yaml (terrain class 'road')", ...).
  const std::map<std::string, std::string>& sources() const { return sources_; }
  //! Cells set in map `name` (0 when absent).
  std::size_t cellsSet(const std::string& name) const;

  struct Built {
    FeatureStack stack;
    io::LayerStack layers;  //!< the stack's layers, the terrain label layer, `map.<name>.source` metadata
  };
  //! Builds `set` over the maps. Errors: no maps at all, or buildFeatureStack's (a map the set
  //! needs is missing, unless options.missingMapsEmpty).
  core::Expected<Built> build(const FeatureSet& set, const BuildOptions& options) const;

 private:
  BinaryMaps maps_;
  std::map<std::string, std::string> sources_;
  std::optional<core::GridGeometry> geometry_;
  std::string geometryFrom_;
  std::optional<core::Grid<std::int16_t>> terrainLabels_;
  std::vector<std::string> terrainClassNames_;
};

}  // namespace latnav::perception
