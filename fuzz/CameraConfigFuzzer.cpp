// Camera YAML: pinhole intrinsics, distortion, range, mounting (costlayers::parseCameraConfig).
#include "FuzzSupport.hpp"
#include "latnav/perception/CameraConfig.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::costlayers::parseCameraConfig(latnav::fuzz::text(data, size), "fuzz.yaml"));
  return 0;
}
