// URDF robot descriptions (primitives::parseUrdf: urdfdom, tinyxml2 and latnav's own checks).
#include "FuzzSupport.hpp"
#include "latnav/primitives/UrdfModel.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::primitives::parseUrdf(latnav::fuzz::text(data, size), "fuzz.urdf", "",
                                                    latnav::fuzz::scratchFolder().string()));
  return 0;
}
