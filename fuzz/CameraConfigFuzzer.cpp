// Camera YAML: pinhole intrinsics, distortion, range, mounting (perception::parseCameraConfig).
#include "FuzzSupport.hpp"
#include "latnav/perception/CameraConfig.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::perception::parseCameraConfig(latnav::fuzz::text(data, size), "fuzz.yaml"));
  return 0;
}
