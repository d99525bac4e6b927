#pragma once
//! Map building from a whole laser log and/or point clouds (PCD files): the grid's bounds from
//! the sensor poses and beam ends, every scan and then every cloud integrated into a
//! LogOddsLayer, then the map written as a ROS map_server YAML + PGM (occupied / free / unknown
//! from the log-odds) and a PNG picture. `latnav map build` is this module on the command line.
//!
//!   auto log = readScanLog("aces-corrected.log.gz").value();
//!   auto layer = buildMap(log, MapBuildParams{.resolution_m = 0.05}).value();
//!   writeMapYaml(*layer, "aces.yaml", {}).value();  writeMapPng(*layer, "aces.png", {}).value();
//!
//! Trinary map, per cell: occupied when observed and log-odds >= the layer's occupiedLogOdds;
//! free when observed and log-odds <= freeLogOdds; unknown otherwise (never observed, or the
//! evidence is between the thresholds).
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/GridLimits.hpp"
#include "latnav/core/StopCondition.hpp"
#include <vector>

#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/io/PcdFile.hpp"
#include "latnav/io/ScanLog.hpp"

namespace latnav::perception {

struct MapBuildParams {
  double resolution_m = 0.05;  //!< [m/cell] > 0
  double padding_m = 1.0;      //!< [m] >= 0, margin around the poses and beam ends
  //! The layer's parameters. Default: as LogOddsLayer's, but no range cap of its own: each
  //! scan's range max decides what is a return.
  costlayers::LogOddsLayer::Params layer{.maxRange_m = std::numeric_limits<double>::infinity()};
  float freeLogOdds = -0.4f;           //!< trinary: observed cells at or below this are free (< 0)
  std::size_t maxCells = core::kMaxGridCells;  //!< a larger grid is an error (runaway bounds from a bad pose)
};

//! The grid that holds every sensor pose and beam end (returns at their range, no-returns at
//! the clearing range) plus the padding, its origin a multiple of the resolution.
core::Expected<core::GridGeometry> mapBounds(const io::ScanLogData& log, const MapBuildParams& params);
//! Also every cloud's sensor position and the ends of the beams it casts (points in the height
//! band, as LogOddsLayer::integratePointCloud casts them). `log` may have no scans when there
//! are clouds.
core::Expected<core::GridGeometry> mapBounds(const io::ScanLogData& log, const std::vector<io::PcdCloud>& clouds,
                                             const MapBuildParams& params);

//! Integrates every scan, in order, into a fresh layer on mapBounds() and updates its costs.
//! The stop condition is polled once per scan; stopping is an error that says how far it got.
core::Expected<std::unique_ptr<costlayers::LogOddsLayer>> buildMap(const io::ScanLogData& log, const MapBuildParams& params,
                                                       core::StopCondition stop = core::StopCondition::never());
//! The scans, then the clouds in order, on mapBounds(log, clouds); the stop condition is polled
//! once per scan and once per cloud.
core::Expected<std::unique_ptr<costlayers::LogOddsLayer>> buildMap(const io::ScanLogData& log, const std::vector<io::PcdCloud>& clouds,
                                                       const MapBuildParams& params,
                                                       core::StopCondition stop = core::StopCondition::never());

//! 1 occupied, 0 free, NaN unknown (the table in the header), as writeRosMap() takes it.
core::Grid<float> trinaryOccupancy(const costlayers::LogOddsLayer& layer, float freeLogOdds);
//! ROS map_server YAML + PGM beside it (same name, .pgm), both written atomically.
core::Status writeMapYaml(const costlayers::LogOddsLayer& layer, const std::string& yamlPath, const MapBuildParams& params);
//! A picture, first row = top of the map: grey = 255 * (1 - p) from the log-odds p of observed
//! cells, a pale blue for cells never observed; one pixel per cell, more for maps under 600 px;
//! a colour bar and legend top-right and a scale bar bottom-left.
core::Status writeMapPng(const costlayers::LogOddsLayer& layer, const std::string& pngPath, const MapBuildParams& params);

//! Numbers that say whether a built map is any good (tests, `latnav map build` output).
struct MapStats {
  std::size_t occupied = 0, free = 0, unknown = 0;  //!< trinary counts
  std::size_t hitCells = 0;                         //!< cells with at least one hit
  //! Hit cells crossed by at least `contradictionPasses` beams and more often crossed than hit:
  //! a wall seen through (bad poses, or glass).
  std::size_t contradictedHitCells = 0;
  std::size_t largestFreeComponent = 0;  //!< cells in the largest 8-connected free region

  double occupiedFraction() const;        //!< occupied / (occupied + free)
  double contradictedFraction() const;    //!< contradictedHitCells / hitCells
  double largestFreeComponentFraction() const;  //!< largestFreeComponent / free
};
MapStats computeMapStats(const costlayers::LogOddsLayer& layer, float freeLogOdds, std::uint32_t contradictionPasses = 10);

}  // namespace latnav::perception
