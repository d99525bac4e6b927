#pragma once
//! Nav2Codes: Nav2 costmap_2d's 8-bit cost codes and how latnav encodes its float costs in them
//! and decodes them (readRosMap decodes a latnav Nav2 costmap; costlayers/Nav2Costmap.hpp exports
//! a layered cost map in them). The mapping is documented in costlayers/Nav2Costmap.hpp.
#include <cstdint>
#include <limits>

namespace latnav::io {

//! Nav2 costmap_2d's codes (nav2_costmap_2d/cost_values.hpp).
inline constexpr std::uint8_t kNav2FreeSpace = 0;
inline constexpr std::uint8_t kNav2MaxNonObstacle = 252;
inline constexpr std::uint8_t kNav2InscribedInflatedObstacle = 253;
inline constexpr std::uint8_t kNav2LethalObstacle = 254;
inline constexpr std::uint8_t kNav2NoInformation = 255;

//! The value of the YAML key `latnav_costmap` that marks a map_server YAML whose image holds
//! these codes (not occupancy): readRosMap decodes such a map into costs.
inline constexpr const char* kNav2CostmapConvention = "nav2_costmap_2d";

//! How codes decode to latnav costs; recorded in the YAML (latnav_cost_per_level,
//! latnav_inscribed_cost).
struct Nav2CostScale {
  double costPerLevel = 1.0;                                     //!< [cost/level] > 0: v in 1..252 is v * this
  float inscribedCost = std::numeric_limits<float>::infinity();  //!< what 253 decodes to
};

//! The code of a cost that is neither unknown nor inscribed: 254 for +inf, 0 for 0, else the
//! level clamp(round(c / costPerLevel), 1, 252).
std::uint8_t encodeNav2Cost(float cost, double costPerLevel);
//! The latnav cost of a code (NaN for 255).
float decodeNav2Cost(std::uint8_t code, const Nav2CostScale& scale);

}  // namespace latnav::io
