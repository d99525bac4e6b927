// Nav2 Smac lattice primitive JSON (primitives::parseNav2Lattice).
#include "FuzzSupport.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::primitives::parseNav2Lattice(latnav::fuzz::text(data, size), "fuzz.json"));
  return 0;
}
