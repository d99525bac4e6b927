#pragma once
//! Nav2Costmap: latnav's float costs in Nav2 costmap_2d's 8-bit convention, at the I/O boundary
//! only, written as a ROS map_server YAML + PGM (`mode: raw`) and read back by readRosMap.
//!
//!   auto nav2 = toNav2Costmap(stack.costMap(), {}).value();        // the master the planner sees
//!   if (auto s = writeNav2Costmap(nav2, "out.yaml"); !s) fail(s.error().message);
//!   core::CostGrid back = readRosMap("out.yaml").value().toCostGrid({});  // decoded (quantised) costs
//!
//! The mapping, cell by cell, of the combined value c of the exported layers (docs/nav2.md):
//!   c unknown (NaN: no exported layer knows the cell)                 -> 255 NO_INFORMATION
//!   the cell lies within an exported inflation layer's inscribed radius of a cell that is lethal
//!   below that layer, and no exported non-inflation layer makes it lethal  -> 253 INSCRIBED
//!     (latnav gives it that layer's max_cost, or +inf with inscribed_lethal)
//!   c = +inf (lethal)                                                  -> 254 LETHAL
//!   c = 0                                                              -> 0 FREE
//!   0 < c finite                        -> clamp(round(c / costPerLevel), 1, 252)
//!     costPerLevel = maxCost / 252; maxCost = the largest such c unless given; c > maxCost saturates.
//! Decoding: 0 -> 0, v in 1..252 -> v * costPerLevel, 253 -> inscribedCost, 254 -> +inf, 255 -> NaN.
//! Finite costs come back within costPerLevel / 2 (below costPerLevel / 2 they round up to level 1).
//! The mapping is monotone in c over the finite cells; 253 is a class (geometry), not a level.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/costlayers/LayeredCostMap.hpp"
#include "latnav/io/Nav2Codes.hpp"

namespace latnav::costlayers {

struct Nav2ExportOptions {
  //! Layer names to export, combined in the map's order by their own rules; empty: the master
  //! (every layer, as the planner sees it).
  std::vector<std::string> layers;
  //! The cost that maps to level 252 (> 0); 0: the largest finite non-inscribed cost exported.
  double maxCost = 0.0;
};

struct Nav2Costmap {
  core::Grid<std::uint8_t> codes;  //!< on the map's geometry, row = y
  io::Nav2CostScale scale;
  double maxCost = 1.0;          //!< the cost of level 252 (1 when no cell has a positive finite cost)
  float unknownCost = 0.0f;      //!< the map's unknown cost: what the planner gives code 255 cells
  std::string source;            //!< "master", or the exported layers: "layers inflation, reward"
  std::size_t saturated = 0;     //!< finite cells above maxCost, written as 252
  std::size_t counts[256] = {};  //!< cells per code
};

//! The map's current costs (after an update) in Nav2 codes. Error: a name in `options.layers`
//! that is not a layer of the map, or a negative or non-finite maxCost.
core::Expected<Nav2Costmap> toNav2Costmap(const LayeredCostMap& map, const Nav2ExportOptions& options);

//! YAML + PGM beside it (same stem), each written atomically, image first (writeRosMapImage):
//! map_server's keys with `mode: raw`, negate 0, plus latnav_costmap, latnav_costmap_source,
//! latnav_cost_per_level, latnav_cost_max, latnav_inscribed_cost, latnav_unknown_cost.
core::Status writeNav2Costmap(const Nav2Costmap& costmap, const std::string& yamlPath);

}  // namespace latnav::costlayers
