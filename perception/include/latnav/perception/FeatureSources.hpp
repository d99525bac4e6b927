#pragma once
//! FeatureSources: the binary feature maps of paper §3.2 made from their raw sources, on one grid:
//! obstacle from a laser log (the log-odds layer's thresholded occupancy), terrain classes from
//! label images projected through a camera and its keyframes, and any binary mask image. Intel
//! (zones of danger) is Intel.hpp's. `latnav features build` puts these together.
//!
//!   auto obstacle = obstacleFromScans(log, geometry, {}).value();
//!   auto terrain = terrainFromKeyframes(geometry, camera, keyframes, classes, nullptr).value();
//!   auto fromBag = terrainFromLabelImages(geometry, camera, labelKeyframes, classes).value();
//!   auto mask = readMaskImage("comms.png", geometry).value();
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/costlayers/LogOddsLayer.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/perception/CameraConfig.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/perception/LabelImage.hpp"

namespace latnav::perception {

struct ObstacleFromScansParams {
  //! The layer's parameters; occupiedLogOdds is the threshold: a cell is an obstacle when it was
  //! observed and its log-odds reach it.
  costlayers::LogOddsLayer::Params layer{};
};

//! Integrates every scan of the log into a log-odds layer on `geometry` (beams clipped to the
//! grid) and returns its thresholded occupancy (1 obstacle, 0 free or never observed).
core::Expected<core::Grid<std::uint8_t>> obstacleFromScans(const io::ScanLogData& log, const core::GridGeometry& geometry,
                                                           const ObstacleFromScansParams& params = {});

//! A segmenter label id found in the images but named nowhere in the class table (in no class
//! and not in `ignore`): its pixels vote for nothing.
struct UnlistedLabel {
  std::size_t pixels = 0;  //!< over all images
  std::size_t images = 0;  //!< images that hold it
  std::string first;       //!< the first keyframe that holds it (its `where`)
};

//! What terrain projection gives: one disjoint binary map per terrain class (named after the
//! class) and how much was seen.
struct TerrainMaps {
  BinaryMaps maps;                  //!< class name -> 1 where the cell's majority label is the class
  //! Per cell the winning class index (GroundProjection::labels()), -1 where no pixel voted.
  core::Grid<std::int16_t> labels;
  std::size_t labelledCells = 0;    //!< cells that got any vote
  std::size_t unknownPixels = 0;    //!< colour pixels in no colour-table entry (over all images)
  std::map<std::uint16_t, UnlistedLabel> unlisted;  //!< label ids the class table does not list
  std::size_t keyframes = 0;        //!< keyframes projected
  std::size_t keyframesOffGrid = 0;  //!< keyframes of which no pixel landed on a cell of the grid
  std::string firstOffGrid;         //!< the first of them (its `where`)
  //! The camera's range against the images, over a sample of pixels (every k-th row and column,
  //! k chosen so that an image gives at most about kRangeSamplesPerImage): pixels whose label has
  //! a class and whose ray meets the ground (below the horizon), and those of them that meet it
  //! farther than the range, whose votes the range cuts. beyondRangeShare() = their ratio.
  std::size_t groundPixelsSampled = 0;
  std::size_t beyondRangePixelsSampled = 0;
  double beyondRangeShare() const {
    return groundPixelsSampled ? static_cast<double>(beyondRangePixelsSampled) / static_cast<double>(groundPixelsSampled)
                               : 0.0;
  }
};

//! Pixels per image at most in TerrainMaps' range sample.
inline constexpr std::size_t kRangeSamplesPerImage = 20000;

//! "7 (1200 px in 2 images, first kf.yaml:3: keyframes[0]), 9 (...)": the unlisted ids for
//! messages, at most `limit` of them (then "and N more").
std::string describeUnlistedLabels(const std::map<std::uint16_t, UnlistedLabel>& unlisted, std::size_t limit = 8);

//! The error (or, with the table's `unlisted: ignore`, the warning) for label ids in the images
//! that the class table does not list; "" when there are none. `Ok` with `warning` set, or an
//! error naming the class table's file, the ids with their pixel counts and what to do.
core::Status checkUnlistedLabels(const TerrainMaps& terrain, const TerrainClassTable& classes, std::string& warning);

//! Projects every keyframe's label image (a class-id image, or a colour image decoded through
//! `colours` when it is not nullptr) into `geometry` through `camera` (its max range, else
//! GroundProjectionParams' default) and takes the majority label per cell. Errors name the
//! keyframe list's file, line and keyframe: an unreadable image, an image of another size than
//! the camera's.
core::Expected<TerrainMaps> terrainFromKeyframes(const core::GridGeometry& geometry, const CameraConfig& camera,
                                                 const KeyframeList& keyframes, const TerrainClassTable& classes,
                                                 const ColourTable* colours);

//! A label image already in memory (decoded from a ROS bag's sensor_msgs/Image, say) with the
//! camera body's world pose: a keyframe whose image is not a file.
struct LabelKeyframe {
  LabelImage image;
  CameraPose pose;                    //!< the camera body's world pose (frames in GroundProjection.hpp)
  std::optional<double> timestamp_s;  //!< [s]
  std::string where;  //!< names the keyframe in messages (e.g. "bag 'b.bag': topic '/labels' message 3")
};

//! terrainFromKeyframes for images in memory: the same projection, vote and majority rule, so the
//! same images at the same poses give the same maps cell for cell. unknownPixels stays 0 (colour
//! images were decoded by whoever made the keyframes). Errors name the keyframe (`where`): an
//! image of another size than the camera's, a pose that is not finite.
core::Expected<TerrainMaps> terrainFromLabelImages(const core::GridGeometry& geometry, const CameraConfig& camera,
                                                   const std::vector<LabelKeyframe>& keyframes,
                                                   const TerrainClassTable& classes);

//! A binary mask image on `geometry`: a single-channel (or colour, any channel counted) 8- or
//! 16-bit image of width x height pixels, one per cell, row 0 = the top of the map (y = height -
//! 1) as in a ROS PGM; a pixel > 0 is present. Errors: unreadable, another size (expected and
//! actual given).
core::Expected<core::Grid<std::uint8_t>> readMaskImage(const std::string& path, const core::GridGeometry& geometry);

}  // namespace latnav::perception
