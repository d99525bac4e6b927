#pragma once
//! Pictures of what a behaviour learned, like the paper's reward maps: the expected visitation
//! of the model from a start to a goal as a heat map over the site's feature overlay (terrain in
//! the paper's colours, pale), and the learned cost per cell on a log scale. Row 0 of a picture is
//! the top of the map; `scale` pixels per cell, more where a grid would give a picture under 600 px
//! (so its labels stay readable); a scale bar bottom-left and a colour bar (range and units)
//! top-right; written atomically.
#include <cstdint>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/perception/Annotations.hpp"
#include "latnav/perception/FeatureStack.hpp"

namespace latnav::learn {

//! Paths drawn on top of a picture (cells), each in its own colour (BGR).
struct DrawnPath {
  std::vector<core::CellIndex> cells;
  perception::Bgr colour{255, 0, 0};
};

//! Heat map of visits (expected visits per cell, >= 0) over the binary maps (all on one
//! geometry): log10 of the visits over four decades, inferno colours, transparent where < 1e-4
//! of the largest.
core::Status writeVisitationPng(const perception::BinaryMaps& overlay, const core::Grid<float>& visits,
                                const std::string& path, int scale = 2, const std::vector<DrawnPath>& paths = {});
//! A picture in memory: BGR, row-major, 3 bytes per pixel, row 0 the top of the map.
struct Picture {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;
};
//! writeCostPng's picture, in memory, at exactly `scale` and without the annotations (see
//! costColourBar). Errors: an empty grid, a scale outside 1 to 64.
core::Expected<Picture> renderCostPicture(const core::Grid<float>& cellCost, int scale = 1,
                                          const std::vector<DrawnPath>& paths = {});
//! The learned cost per cell length (c_min + exp(theta^T phi)) on a log scale (dark = cheap).
core::Status writeCostPng(const core::Grid<float>& cellCost, const std::string& path, int scale = 2,
                          const std::vector<DrawnPath>& paths = {});
//! The colour bar of a cost picture: viridis over three decades below the largest finite cost.
perception::ColourBar costColourBar(const core::Grid<float>& cellCost);

}  // namespace latnav::learn
