#pragma once
//! Procedural worlds of the paper's two kinds, seeded: the same parameters and seed give the
//! same world bit for bit (one std::mt19937_64, no unordered containers, no floating-point
//! library calls whose results differ between libm versions on the decision paths).
//!
//!   World a = generateWorld({.kind = WorldKind::Intersection, .seed = 1}).value();
//!   World b = generateWorld({.kind = WorldKind::Village, .seed = 2, .size_m = 240}).value();
//!
//! Intersection (environment A): two paved roads crossing (widths 5-7 m), grass on either side
//! with scattered trees and wooded patches set back from the road, a few other obstacles;
//! waypoints along the roads; the training area is one arm, the test sites the others.
//! Village (environment B): a jittered grid of gravel and dirt roads of varying width (3-6 m),
//! blocks with small buildings whose grass verges are sometimes missing (buildings right at the
//! road edge), open grass areas, trees; waypoints named "A", "B", ... at junctions and along
//! roads, far enough apart for sites of 60-250 m; the training area is one corner block.
//! Zones of danger: circles of radius 2-3 m over roads and road edges.
#include <cstdint>

#include "latnav/core/Expected.hpp"
#include "latnav/sim/World.hpp"

namespace latnav::sim {

struct WorldGenParams {
  WorldKind kind = WorldKind::Village;
  std::uint64_t seed = 1;
  double size_m = 200.0;       //!< side of the square world [m]
  double resolution_m = 0.1;   //!< ground-truth cell size [m]
  int zoneCount = 6;           //!< zones of danger placed on roads and road edges
};

//! Errors: kind Imported, size or resolution not finite and > 0, fewer than 40 m or more than
//! 60000 x 60000 cells.
core::Expected<World> generateWorld(const WorldGenParams& params);

}  // namespace latnav::sim
