// PCL point-cloud files, ascii and binary (io::parsePcd).
#include "FuzzSupport.hpp"
#include "latnav/io/PcdFile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::io::parsePcd(latnav::fuzz::text(data, size), "fuzz.pcd"));
  return 0;
}
