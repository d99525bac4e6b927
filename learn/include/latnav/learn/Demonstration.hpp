#pragma once
//! Demonstrations for the MaxEnt IOC learner: a driven trajectory (metres) on its own feature
//! stack (its own extent and resolution), rasterised into an 8-connected cell path from its start
//! cell to its goal cell.
//!
//!   auto stack = std::make_shared<const FeatureStack>(buildFeatureStack(set, maps).value());
//!   auto demo = makeDemonstration("d1", readTrajectoryCsv("d1.csv").value(), stack, lethalMask);
//!   if (!demo) std::cerr << demo.error().message;   // names the demonstration, the pose, the cell
//!
//! Rasterisation: every pose falls in the cell that contains it (floor); consecutive cells that are
//! not 8-neighbours are joined by the cells of the straight line between them (cell i of n at
//! a + round(i (b - a) / n), n = max(|dx|, |dy|), so the path never skips a cell); consecutive
//! duplicates are merged. The goal is the last cell, and the path is cut at its first visit of the
//! goal (the model's goal is absorbing). Rejected, with a message saying which demonstration, what
//! and where: no poses; a pose off the map; fewer than two distinct cells; more than
//! `maxLethalFraction` (5 %) of its cells on lethal cells; a goal that cannot be reached from the
//! start over passable cells. A few lethal cells (map noise under a real driver) give a warning
//! and are treated as passable for that demonstration.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/perception/FeatureStack.hpp"

namespace latnav::learn {

struct DemonstrationOptions {
  double maxLethalFraction = 0.05;  //!< more than this fraction of lethal cells rejects the demonstration
};

//! One demonstration, ready for the learner.
struct Demonstration {
  std::string name;                                        //!< e.g. the CSV's file name, for messages
  std::shared_ptr<const perception::FeatureStack> stack;   //!< its feature maps
  //! 1 where the learner's model may go: not lethal, or lethal but on this demonstration's path.
  core::Grid<std::uint8_t> passable;
  std::vector<core::CellIndex> cells;  //!< 8-connected, no consecutive duplicates, start..goal
  std::size_t lethalCellsOnPath = 0;   //!< cells of the path that were lethal (treated as passable)
  std::vector<std::string> warnings;

  core::CellIndex start() const { return cells.front(); }
  core::CellIndex goal() const { return cells.back(); }
  //! Path length in cells (1 per straight step, sqrt 2 per diagonal step).
  double lengthCells() const;
};

//! Cells of a trajectory on a geometry (no checks but the map's extent): 8-connected, gap-free,
//! consecutive duplicates merged. Error: a pose off the map (names its index and position).
core::Expected<std::vector<core::CellIndex>> rasteriseTrajectory(const core::Trajectory& trajectory,
                                                                 const core::GridGeometry& geometry,
                                                                 const std::string& name);

//! Validates and rasterises a demonstration (see the file comment for the rules). `lethal` is
//! empty (no lethal cells) or on the stack's geometry, nonzero = lethal.
core::Expected<Demonstration> makeDemonstration(std::string name, const core::Trajectory& trajectory,
                                                std::shared_ptr<const perception::FeatureStack> stack,
                                                const core::Grid<std::uint8_t>& lethal,
                                                const DemonstrationOptions& options = {});
//! The same from cells already on the stack's grid (the first is the start, the last the goal).
core::Expected<Demonstration> makeDemonstrationFromCells(std::string name, std::vector<core::CellIndex> cells,
                                                         std::shared_ptr<const perception::FeatureStack> stack,
                                                         const core::Grid<std::uint8_t>& lethal,
                                                         const DemonstrationOptions& options = {});

//! World positions of a cell path (cell centres), as a trajectory with headings along the path.
core::Trajectory cellsToTrajectory(const std::vector<core::CellIndex>& cells, const core::GridGeometry& geometry);

}  // namespace latnav::learn
