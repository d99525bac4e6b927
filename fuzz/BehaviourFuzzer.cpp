// Learned behaviours: feature set and weights YAML (learn::Behaviour::parse).
#include "FuzzSupport.hpp"
#include "latnav/learn/Behaviour.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::learn::Behaviour::parse(latnav::fuzz::text(data, size), "fuzz.yaml"));
  return 0;
}
