#pragma once
//! Readers for the movingai.com grid path-finding benchmark (Sturtevant 2012): `.map` files
//! (`type octile`, `height`, `width`, `map`, then rows; `.`, `G`, `S` passable, every other
//! character blocked) and `.scen` files (`version 1`, then `bucket map W H sx sy gx gy optimal`).
//! The file's first row is the top of the map; latnav grids have row 0 at the bottom, so row r
//! becomes y = height - 1 - r (scenarios are converted the same way). Passable cells cost 0,
//! blocked ones +inf, at 1 m per cell and origin (0, 0).
//!
//!   auto grid = readMovingAiMap(dir / "Boston_2_256.map");
//!   auto scen = readMovingAiScenarios(dir / "Boston_2_256.map.scen", grid->geometry());
//!   for (const auto& s : *scen) planner.plan(s.start, s.goal, params);
#include <filesystem>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"

namespace latnav::baselines {

struct MovingAiScenario {
  int bucket = 0;
  std::string mapName;
  core::CellIndex start;  //!< latnav cell (y flipped)
  core::CellIndex goal;
  double optimalLength = 0.0;  //!< [cells]
};

core::Expected<core::CostGrid> readMovingAiMap(const std::filesystem::path& file);
//! `geometry` is the map's (for the flip and the bounds check); a scenario whose map size
//! differs from it, or whose cells lie off it, is an error naming the line.
core::Expected<std::vector<MovingAiScenario>> readMovingAiScenarios(const std::filesystem::path& file,
                                                                    const core::GridGeometry& geometry);

}  // namespace latnav::baselines
