// Navigation-stack profiles (navstack::loadProfile, which takes a path).
#include "FuzzSupport.hpp"
#include "latnav/navstack/Profile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(
      latnav::navstack::loadProfile(latnav::fuzz::writeScratch("profile.yaml", latnav::fuzz::text(data, size))));
  return 0;
}
