// SBPL .mprim motion primitives (primitives::parseMprim).
#include "FuzzSupport.hpp"
#include "latnav/primitives/MprimFormat.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::primitives::parseMprim(latnav::fuzz::text(data, size), "fuzz.mprim"));
  return 0;
}
