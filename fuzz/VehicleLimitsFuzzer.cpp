// A vehicle's limits YAML, ROBOT.limits.yaml beside its URDF (primitives::parseVehicleConfig).
#include "FuzzSupport.hpp"
#include "latnav/primitives/Vehicle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::primitives::parseVehicleConfig(latnav::fuzz::text(data, size), "fuzz.limits.yaml"));
  return 0;
}
