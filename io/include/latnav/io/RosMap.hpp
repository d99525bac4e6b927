#pragma once
//! ROS map_server maps: YAML (image, resolution, origin, negate, occupied_thresh, free_thresh,
//! mode) plus a PGM/PNG image whose first row is the top of the map. Loaded into latnav's
//! row = y grids. An `image:` path that does not exist is looked up in the YAML's own folder
//! (maps are often copied from another machine with an absolute path). A YAML with
//! `latnav_costmap: nav2_costmap_2d` (writeNav2Costmap, Nav2Costmap.hpp) holds Nav2 costmap codes,
//! not occupancy: it is decoded into costs (RosMap::nav2Costs).
//!
//!   auto map = readRosMap("office.yaml").value();
//!   CostGrid costs = map.toCostGrid({.unknownCost = 50.0f});
#include <cstdint>
#include <optional>
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"

namespace latnav::io {

enum class RosMapMode { Trinary, Scale, Raw };

struct RosMap {
  //! Occupancy probability per cell in [0, 1] (map_server's p = (255 - v) / 255, or v / 255 with
  //! negate), NaN for unknown cells in trinary and scale modes.
  core::Grid<float> occupancy;
  RosMapMode mode = RosMapMode::Trinary;
  double occupiedThreshold = 0.65;
  double freeThreshold = 0.196;
  std::string imagePath;
  std::string yamlPath;
  //! Set for a latnav Nav2 costmap (key latnav_costmap): the decoded costs, >= 0, +inf lethal, NaN
  //! unknown (code 255). `occupancy` is then 1 for lethal (254), NaN for unknown, 0 elsewhere.
  std::optional<core::CostGrid> nav2Costs;

  struct CostParams {
    float unknownCost = 50.0f;     //!< cost of unknown cells (finite: unknown is not lethal)
    float scaleMaxCost = 100.0f;   //!< Scale mode: cost of p = occupied threshold
  };
  //! Trinary: occupied +inf, free 0, unknown `unknownCost`. Scale: p >= occupied +inf,
  //! p <= free 0, linear in between up to scaleMaxCost; unknown `unknownCost`. A Nav2 costmap:
  //! its decoded costs, unknown `unknownCost`.
  core::CostGrid toCostGrid(const CostParams& params) const;
  //! Counts of occupied, free and unknown cells under the trinary thresholds.
  void countTrinary(std::size_t& occupied, std::size_t& freeCells, std::size_t& unknown) const;
  //! The occupied cells as a binary map: 1 where the occupancy is at least the occupied threshold,
  //! 0 elsewhere (free, in between, and unknown: NaN is not occupied).
  core::Grid<std::uint8_t> occupiedMask() const;
};

//! An image of more than core::kMaxGridCells cells (200 M) is an error naming the YAML, the
//! `image:` line, the size and the limit; a PGM's or PNG's header is checked before decoding.
core::Expected<RosMap> readRosMap(const std::string& yamlPath);
//! Writes YAML + PGM (trinary: 0 occupied, 254 free, 205 unknown), atomically.
core::Status writeRosMap(const core::Grid<float>& occupancy, const std::string& yamlPath);
//! Writes an 8-bit image (row = y; the PGM's first row is the map's top) as the PGM beside
//! `yamlPath` (same stem) and the YAML naming it: image, mode, resolution, origin, negate 0,
//! occupied_thresh 0.65, free_thresh 0.196, then `extraYaml` (whole lines), then the image's CRC-32.
//! Each file atomically, image first.
core::Status writeRosMapImage(const core::Grid<std::uint8_t>& pixels, const std::string& yamlPath, RosMapMode mode,
                              const std::string& extraYaml = "");

//! Nearest-neighbour upsampling by an integer factor (a 0.1 m map to 0.025 m: factor 4).
core::CostGrid upsample(const core::CostGrid& grid, int factor);

}  // namespace latnav::io
