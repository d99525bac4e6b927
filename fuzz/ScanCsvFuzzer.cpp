// latnav's scan CSV (io::parseScanCsv).
#include "FuzzSupport.hpp"
#include "latnav/io/ScanLog.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::io::parseScanCsv(latnav::fuzz::text(data, size), "fuzz.csv"));
  return 0;
}
