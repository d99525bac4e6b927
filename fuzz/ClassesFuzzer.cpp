// Terrain class tables: segmenter labels -> terrain classes (perception::parseTerrainClassTable),
// each input read twice: with labels as ids only (no vocabulary) and with RUGD's colour map
// (../shared/data/segmentation/rugd/RUGD_annotation-colormap.txt) naming the labels.
#include "FuzzSupport.hpp"
#include "latnav/perception/LabelImage.hpp"

namespace {
constexpr const char* kRugdColours =
    "0 void 0 0 0\n"
    "1 dirt 108 64 20\n"
    "2 sand 255 229 204\n"
    "3 grass 0 102 0\n"
    "4 tree 0 255 0\n"
    "5 pole 0 153 153\n"
    "6 water 0 128 255\n"
    "7 sky 0 0 255\n"
    "8 vehicle 255 255 0\n"
    "9 container/generic-object 255 0 127\n"
    "10 asphalt 64 64 64\n"
    "11 gravel 255 128 0\n"
    "12 building 255 0 0\n"
    "13 mulch 153 76 0\n"
    "14 rock-bed 102 102 0\n"
    "15 log 102 0 0\n"
    "16 bicycle 0 255 128\n"
    "17 person 204 153 255\n"
    "18 fence 102 0 204\n"
    "19 bush 255 153 204\n"
    "20 sign 0 102 102\n"
    "21 rock 153 204 255\n"
    "22 bridge 102 255 255\n"
    "23 concrete 101 101 11\n"
    "24 picnic-table 114 85 47\n";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const latnav::perception::ColourTable rugd =
      latnav::perception::parseColourTable(kRugdColours, "RUGD_annotation-colormap.txt").value();
  const std::string yaml = latnav::fuzz::text(data, size);
  latnav::fuzz::check(latnav::perception::parseTerrainClassTable(yaml, "fuzz.yaml", nullptr));
  latnav::fuzz::check(latnav::perception::parseTerrainClassTable(yaml, "fuzz.yaml", &rugd));
  return 0;
}
