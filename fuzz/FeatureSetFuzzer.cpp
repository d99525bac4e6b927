// Feature set YAML: maps, blur radii, bias (perception::FeatureSet::parse).
#include "FuzzSupport.hpp"
#include "latnav/perception/FeatureStack.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  latnav::fuzz::check(latnav::perception::FeatureSet::parse(latnav::fuzz::text(data, size), "fuzz.yaml"));
  return 0;
}
