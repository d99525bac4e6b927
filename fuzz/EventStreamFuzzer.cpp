// Operator event streams, JSON lines (sim::parseEventStream).
#include "FuzzSupport.hpp"
#include "latnav/experiments/Online.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::sim::parseEventStream(latnav::fuzz::text(data, size), "fuzz.jsonl"));
  return 0;
}
