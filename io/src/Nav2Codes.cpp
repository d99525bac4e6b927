#include "latnav/io/Nav2Codes.hpp"

#include <cmath>

namespace latnav::io {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace

std::uint8_t encodeNav2Cost(float cost, double costPerLevel) {
  if (std::isnan(cost)) return kNav2NoInformation;
  if (cost == kInf) return kNav2LethalObstacle;
  if (!(cost > 0)) return kNav2FreeSpace;
  const double level = std::round(static_cast<double>(cost) / costPerLevel);
  if (!(level >= 1)) return 1;
  return level >= kNav2MaxNonObstacle ? kNav2MaxNonObstacle : static_cast<std::uint8_t>(level);
}

float decodeNav2Cost(std::uint8_t code, const Nav2CostScale& scale) {
  switch (code) {
    case kNav2FreeSpace:
      return 0.0f;
    case kNav2InscribedInflatedObstacle:
      return scale.inscribedCost;
    case kNav2LethalObstacle:
      return kInf;
    case kNav2NoInformation:
      return std::numeric_limits<float>::quiet_NaN();
    default:
      return static_cast<float>(code * scale.costPerLevel);
  }
}

}  // namespace latnav::io
