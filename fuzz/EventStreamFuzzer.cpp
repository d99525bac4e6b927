// Operator event streams, JSON lines (experiments::parseEventStream).
#include "FuzzSupport.hpp"
#include "latnav/experiments/Online.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::experiments::parseEventStream(latnav::fuzz::text(data, size), "fuzz.jsonl"));
  return 0;
}
