#pragma once
//! LayerStack: latnav's own multi-layer map: named float layers (costs, binary masks, features,
//! occupancy, labels) on one GridGeometry, stored as a folder with an index.yaml and one
//! lossless 32-bit float TIFF per layer. Feature stacks, worlds and learned reward maps use it.
//!
//!   LayerStack s(geometry);
//!   if (auto ok = s.add({"road", "cost", "cost/m"}, roadCosts); !ok) return ok.error();
//!   writeLayerStack(s, "maps/site_a").value();  auto back = readLayerStack("maps/site_a");
//!
//! On disk (format_version 1):
//!
//!   site_a/index.yaml   format: latnav_layer_stack, format_version, latnav_version,
//!                       geometry: {width, height, resolution [m/cell], origin: [x, y] [m]},
//!                       layers: [{name, type, units, file}], metadata: {key: value}
//!   site_a/road.tiff    one page, 32-bit IEEE float, 1 channel; row 0 is the TOP of the map
//!                       (y = height - 1), like a ROS PGM; every bit pattern (NaN, +-inf,
//!                       denormals, -0) survives a write and a read.
//!
//! Every key is required except metadata; unknown keys are errors. One layer per file because
//! OpenCV writes 3-channel float TIFFs with lossy SGILOG compression; single-channel float TIFFs
//! are stored raw.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"

namespace latnav::io {

struct RosMap;

struct LayerInfo {
  std::string name;   //!< unique in the stack, not empty
  std::string type;   //!< what the values mean: "cost", "binary", "feature", "occupancy", "label", ...
  std::string units;  //!< e.g. "cost/m", "1" (dimensionless), "m"; may be empty when meaningless
};

class LayerStack {
 public:
  explicit LayerStack(core::GridGeometry geometry);

  //! One-layer stack on the grid's own geometry.
  static core::Expected<LayerStack> fromGrid(std::string name, std::string type, std::string units,
                                             core::Grid<float> values);

  const core::GridGeometry& geometry() const { return geometry_; }

  //! Appends a layer. Errors: empty name or type, a duplicate name, values whose geometry is not
  //! the stack's (the message gives both).
  core::Status add(LayerInfo info, core::Grid<float> values);

  bool has(const std::string& name) const;
  //! nullptr when there is no such layer. The grid may be edited in place; keep its geometry
  //! (writeLayerStack checks it again).
  const core::Grid<float>* find(const std::string& name) const;
  core::Grid<float>* find(const std::string& name);
  //! Layer descriptions in insertion order (the order of the index and of a read stack).
  const std::vector<LayerInfo>& layers() const { return layers_; }
  std::size_t size() const { return layers_.size(); }

  //! Free-form key/values written into the index (provenance, training run, ...).
  std::map<std::string, std::string> metadata;

 private:
  core::GridGeometry geometry_;
  std::vector<LayerInfo> layers_;
  std::vector<core::Grid<float>> grids_;  //!< parallel to layers_
  std::map<std::string, std::size_t> byName_;
};

//! Writes the stack into `folder`, crash-safely: every file goes into a temporary sibling folder
//! (each file and the folder fsync'ed), which is then swapped into place by rename, so a reader
//! or a crash sees the old stack or the new one, never a mix. An existing `folder` must be a
//! layer stack (have an index.yaml) or be empty; anything else is refused rather than replaced.
core::Status writeLayerStack(const LayerStack& stack, const std::string& folder);

//! Reads a stack from its folder or its index.yaml, validating everything: errors name the
//! file, the key (and line) or layer, and the expected and actual value. Limits: at most 200
//! million cells (an index past it is refused before any layer is read), and each TIFF's header
//! must give the index's width and height before it is decoded (no allocation follows from a
//! corrupted size).
core::Expected<LayerStack> readLayerStack(const std::string& folderOrIndex);

//! The file name writeLayerStack gives each layer, in layer order: the name reduced to
//! [A-Za-z0-9_-] (other bytes become '_'), made unique ignoring case, plus ".tiff".
std::vector<std::string> layerFileNames(const LayerStack& stack);

//! A stack with one "occupancy" layer (units "1": probability in [0, 1], NaN unknown) from a ROS
//! map; metadata records the source YAML, mode and thresholds.
core::Expected<LayerStack> layerStackFromRosMap(const RosMap& map);

}  // namespace latnav::io
