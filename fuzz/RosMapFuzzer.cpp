// ROS map_server YAML + PGM (io::readRosMap, which takes a path). The input is the YAML,
// then a line "#PGM", then the bytes of the image, written as map.pgm beside the YAML (which
// names it with `image: map.pgm`). Without that line the whole input is the YAML and map.pgm is a
// valid 2 x 2 image.
#include "FuzzSupport.hpp"
#include "latnav/io/RosMap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = latnav::fuzz::text(data, size);
  constexpr std::string_view kSeparator = "\n#PGM\n";
  const std::size_t cut = input.find(kSeparator);
  const std::string yaml = cut == std::string::npos ? input : input.substr(0, cut);
  const std::string pgm = cut == std::string::npos ? std::string("P5\n2 2\n255\n\x00\xfe\xcd\x80", 15)
                                                   : input.substr(cut + kSeparator.size());
  latnav::fuzz::writeScratch("map.pgm", pgm);
  latnav::fuzz::check(latnav::io::readRosMap(latnav::fuzz::writeScratch("map.yaml", yaml)));
  return 0;
}
