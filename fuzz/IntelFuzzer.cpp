// Intel YAML: zones of danger (circles) and regions (polygons) (perception::parseIntel).
#include "FuzzSupport.hpp"
#include "latnav/perception/Intel.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::perception::parseIntel(latnav::fuzz::text(data, size), "fuzz.yaml"));
  return 0;
}
