// Stored demonstrations, header + CRC-32 + trajectory CSV (learn::DemonstrationStore::decode).
#include "FuzzSupport.hpp"
#include "latnav/learn/DemonstrationStore.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::learn::DemonstrationStore::decode(latnav::fuzz::text(data, size), "fuzz.demo"));
  return 0;
}
