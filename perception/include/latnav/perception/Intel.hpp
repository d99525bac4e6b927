#pragma once
//! Intel: a-priori knowledge given as shapes in the world frame (paper §3.2, §5.3): zones of
//! danger (circles around known threats), regions (polygons) such as a communication range or a
//! mapped building. Each shape marks one binary feature map (default "avoidance"); rasterised by
//! the cell-centre rule: a cell is in the map when its centre is inside the shape.
//!
//!   Intel intel = loadIntel("zones.yaml").value();
//!   BinaryMaps maps = ...;                 // obstacle, road, grass from sensors
//!   addIntel(intel, geometry, maps);       // ORs "avoidance" (and any other named feature) in
//!
//! YAML (strict: unknown keys, repeated keys and bad values are errors naming file, line, key):
//!
//!   description: ZODs for site (Q,U)     # optional, free text
//!   circles:                             # optional list
//!     - center: [12.0, 4.5]              # [m], world frame
//!       radius: 2.5                      # [m], > 0
//!       feature: avoidance               # optional, default avoidance
//!       name: zod_1                      # optional label
//!   polygons:                            # optional list
//!     - vertices: [[0, 0], [8, 0], [8, 5], [0, 5]]   # [m], at least 3, not closed
//!       feature: building
//!
//! A circle contains the centres within `radius` (boundary included); a polygon contains the
//! centres inside it by the even-odd rule of core::Polygon::contains (same crossing test).
#include <cstdint>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/perception/FeatureStack.hpp"

namespace latnav::perception {

//! The feature a shape marks when its entry names none.
inline constexpr const char* kDefaultIntelFeature = "avoidance";

struct IntelCircle {
  core::Point2 center{};  //!< [m]
  double radius_m = 0.0;  //!< [m]
  std::string feature = kDefaultIntelFeature;
  std::string name;
};

struct IntelPolygon {
  core::Polygon polygon;  //!< [m]
  std::string feature = kDefaultIntelFeature;
  std::string name;
};

struct Intel {
  std::string description;
  std::vector<IntelCircle> circles;
  std::vector<IntelPolygon> polygons;

  //! The feature names the shapes mark, sorted, each once.
  std::vector<std::string> features() const;
  bool empty() const { return circles.empty() && polygons.empty(); }
};

core::Expected<Intel> loadIntel(const std::string& path);
//! From YAML text; `file` names it in messages.
core::Expected<Intel> parseIntel(const std::string& yamlText, const std::string& file);

//! Sets (to 1) the cells of `map` whose centres are inside the shape; cells off the grid are
//! skipped. Returns how many cells the shape covers on the grid.
std::size_t rasterise(const IntelCircle& circle, core::Grid<std::uint8_t>& map);
std::size_t rasterise(const IntelPolygon& polygon, core::Grid<std::uint8_t>& map);

//! One binary map per feature the intel names, on `geometry`.
BinaryMaps rasteriseIntel(const Intel& intel, const core::GridGeometry& geometry);
//! ORs the intel into `maps` (creating an all-zero map on `geometry` for a feature not there yet).
//! Error: an existing map of a named feature on another geometry.
core::Status addIntel(const Intel& intel, const core::GridGeometry& geometry, BinaryMaps& maps);

}  // namespace latnav::perception
