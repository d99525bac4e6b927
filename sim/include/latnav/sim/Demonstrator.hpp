#pragma once
//! Demonstrator: the simulated "human" of ../shared/DESIGN.md "Simulation". Its preferences are
//! NOT a weight vector over latnav's features (binary terrain maps and their Gaussian blurs):
//! they are costs per metre in its own terms, computed at the world's fine resolution from
//! Euclidean distance transforms (distance to the road edge, to the nearest building, to solid
//! cells, to zones of danger). It plans a 16-connected A* path on that cost, smooths it into a
//! drivable path and drives it with the noisy kinematic vehicle of Drive.hpp.
//!
//!   DemonstratorParams p = readDemonstratorParams("sim/demonstrator.yaml").value();
//!   Expected<DriveResult> d = demonstrate(world, DemoBehaviour::EdgeOfRoad, {5, 40}, {180, 42}, p, /*seed=*/3);
//!   if (!d) std::cerr << d.error().message;   // e.g. "to (180, 42) lies on building"
//!
//! Costs per metre (+inf lethal; every behaviour: solid cells, and cells closer than
//! vehicleHalfWidth_m to a solid cell, are lethal):
//!  - EdgeOfRoad: road 1 + edgeWeight * (d_edge - edgeOffset_m)^2, capped at edgeCostCap, where
//!    d_edge is the distance from the cell centre to the nearest non-road cell's edge; grass
//!    grassCost (drivable, avoided).
//!  - Covert: 1 + coverWeight * max(0, d_building - coverDistance_m)^coverExponent, capped at
//!    coverCostCap, on road and grass alike (d_building: distance to the nearest building cell).
//!  - ZoneAvoidance: EdgeOfRoad plus, per zone, lethal within radius + zoneMargin_m and
//!    zoneCost * (1 - c / zoneDecay_m)^2 for a clearance c beyond that within zoneDecay_m.
//!  - KeepRight (issue 23): EdgeOfRoad where the nearest road edge lies on the right of the
//!    direction of travel, and max(that, wrongSideCost) where it lies on the left: the
//!    demonstrator keeps to the right half of the road, edgeOffset_m from its right edge, in
//!    whichever direction it drives. The side of a road cell is the sign of
//!    cross(travel direction, n), n the gradient of d_edge (it points away from the nearest
//!    edge): positive, n points left, so the nearest edge is on the right. Cells where the
//!    gradient vanishes (the exact centre line, grass) have no side. A direction-dependent cost,
//!    so it comes as a DirectionalCost beside the cost grid (demonstratorDirections).
//! Move cost: segment length times the mean cost of the cells the segment touches (its two end
//! cells, plus for the 16-connected "knight" moves the two cells it passes through; any lethal
//! cell blocks the move, and diagonals need both side cells non-lethal).
//! Smoothing: the cell path is resampled every pathSpacing_m and moved smoothingIterations times
//! towards its neighbours' midpoint by smoothingWeight; a move that would land on a lethal cell is
//! not made. Headings are the central-difference directions.
//! Planning runs at planResolution_m (0: the world's resolution; a multiple of it: cells are
//! merged taking the worst, i.e. highest, cost of the block).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Pose2.hpp"
#include "latnav/sim/Drive.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::sim {

enum class DemoBehaviour { EdgeOfRoad, Covert, ZoneAvoidance, KeepRight };
const char* toString(DemoBehaviour b);  //!< "edge_of_road", "covert", "zod", "keep_right"
core::Expected<DemoBehaviour> parseDemoBehaviour(std::string_view name);

struct DemonstratorParams {
  double planResolution_m = 0.0;   //!< 0: the world's resolution; else an integer multiple of it
  double vehicleHalfWidth_m = 0.4; //!< clearance from solid cells [m], >= 0
  // Edge of road.
  double edgeOffset_m = 1.0;       //!< preferred distance from the road edge [m], >= 0
  double edgeWeight = 1.0;         //!< [1/m^2], >= 0
  double edgeCostCap = 6.0;        //!< >= 1
  double grassCost = 8.0;          //!< >= 1
  // Covert.
  double coverDistance_m = 2.5;    //!< preferred maximum distance from building walls [m], >= 0
  double coverWeight = 1.0;        //!< >= 0
  double coverExponent = 2.0;      //!< > 0
  double coverCostCap = 10.0;      //!< >= 1
  // Zone-of-danger avoidance.
  double zoneMargin_m = 1.0;       //!< lethal margin beyond a zone's radius [m], >= 0
  double zoneDecay_m = 3.0;        //!< the smooth penalty's reach beyond the margin [m], > 0
  double zoneCost = 5.0;           //!< the penalty at the margin, >= 0
  // Keep right (edge of road on the right of travel).
  double wrongSideCost = 6.0;      //!< per metre on the left half of the road, >= 1
  // Smoothing.
  double pathSpacing_m = 0.25;     //!< > 0
  int smoothingIterations = 30;    //!< >= 0
  double smoothingWeight = 0.5;    //!< in [0, 1]
  DriveParams drive;

  //! Names the offending field, what was expected and the value.
  core::Status validate() const;
};

//! A strict YAML file (format: latnav_demonstrator); unknown keys and bad values name the file,
//! line and key. Keys absent keep their defaults. See sim/demonstrator.yaml.
core::Expected<DemonstratorParams> readDemonstratorParams(const std::string& path);
core::Expected<DemonstratorParams> parseDemonstratorParams(const std::string& text, const std::string& sourceName);

//! The cost per metre at the planning resolution (+inf lethal).
core::Expected<core::CostGrid> demonstratorCost(const World& world, DemoBehaviour behaviour,
                                                const DemonstratorParams& params);

//! The direction-dependent part of a behaviour's cost (KeepRight), on the cost grid's geometry:
//! per cell the unit vector away from the nearest road edge (0, 0: no side) and the cost per
//! metre when that edge lies on the left of travel (>= the cell's cost grid value).
struct DirectionalCost {
  core::Grid<float> awayX, awayY;
  core::CostGrid wrongSide;
  //! The cost per metre of cell i driven in direction (ux, uy) (a unit vector).
  float at(std::size_t i, float ux, float uy, float base) const {
    const float cross = ux * awayY[i] - uy * awayX[i];
    return cross < 0.0f ? wrongSide[i] : base;
  }
  //! Whether a position is on the right half of the road for travel in direction `heading`
  //! [rad]; std::nullopt off the grid or where the cell has no side (off road, the centre line).
  std::optional<bool> rightSide(core::Point2 p, double heading) const;
};

//! KeepRight's directional cost at the planning resolution; std::nullopt for the other
//! behaviours (their costs do not depend on the direction).
core::Expected<std::optional<DirectionalCost>> demonstratorDirections(const World& world, DemoBehaviour behaviour,
                                                                      const DemonstratorParams& params);
//! The same from the behaviour's cost grid already computed (demonstratorCost), so it is not
//! computed again.
core::Expected<std::optional<DirectionalCost>> demonstratorDirections(const World& world, DemoBehaviour behaviour,
                                                                      const DemonstratorParams& params,
                                                                      const core::CostGrid& cost);


//! A* from `from` to `to` on any cost grid (costs per metre >= 0 or +inf; the heuristic is the
//! straight-line distance times the grid's smallest cost, so it stays admissible), then smoothing
//! as above. Errors: from/to off the grid or on a lethal cell (named, with the
//! cost's reason when `world` is given), goal unreachable.
//! With `directions`, a move's cells cost DirectionalCost::at for the move's direction.
core::Expected<std::vector<core::Pose2>> planOnCost(const core::CostGrid& cost, core::Point2 from, core::Point2 to,
                                                    const DemonstratorParams& params, const World* world = nullptr,
                                                    const DirectionalCost* directions = nullptr);

//! demonstratorCost + planOnCost.
core::Expected<std::vector<core::Pose2>> demonstratorPlan(const World& world, DemoBehaviour behaviour, core::Point2 from,
                                                          core::Point2 to, const DemonstratorParams& params);

//! demonstratorPlan, then drive() with params.drive and the seed.
core::Expected<DriveResult> demonstrate(const World& world, DemoBehaviour behaviour, core::Point2 from, core::Point2 to,
                                        const DemonstratorParams& params, std::uint64_t seed);

}  // namespace latnav::sim
