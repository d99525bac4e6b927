// Demonstration / ground-truth trajectory CSV, t?,x,y,theta? or t?,lat,lon
// (core::readTrajectoryCsvAuto, which takes a path and picks the metric or the GPS reader).
#include "FuzzSupport.hpp"
#include "latnav/core/Gps.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::core::readTrajectoryCsvAuto(
      latnav::fuzz::writeScratch("trajectory.csv", latnav::fuzz::text(data, size))));
  return 0;
}
