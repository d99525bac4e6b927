// CARMEN laser logs: FLASER, ROBOTLASER1, PARAM lines (io::parseCarmenLog).
#include "FuzzSupport.hpp"
#include "latnav/io/ScanLog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::io::parseCarmenLog(latnav::fuzz::text(data, size), "fuzz.log"));
  return 0;
}
