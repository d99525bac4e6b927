// CARMEN laser logs: FLASER, ROBOTLASER1, PARAM lines (costlayers::parseCarmenLog).
#include "FuzzSupport.hpp"
#include "latnav/io/ScanLog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::costlayers::parseCarmenLog(latnav::fuzz::text(data, size), "fuzz.log"));
  return 0;
}
