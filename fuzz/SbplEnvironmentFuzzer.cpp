// SBPL x-y-theta environment .cfg files (lattice::parseSbplEnvironment).
#include "FuzzSupport.hpp"
#include "latnav/lattice/SbplEnvironment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::lattice::parseSbplEnvironment(latnav::fuzz::text(data, size), "fuzz.cfg"));
  return 0;
}
