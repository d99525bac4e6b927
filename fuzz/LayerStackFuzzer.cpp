// Layer stacks: index.yaml naming one float TIFF per layer (io::readLayerStack, which
// takes a path). The input is the index, then for each layer a line "#TIFF" and the TIFF's bytes,
// written as layer0.tiff, layer1.tiff, ... (at most 4) beside the index in a folder emptied per
// input. Without such a line the whole input is the index and layer0.tiff is a valid 2 x 2 layer
// (written once by writeLayerStack).
#include <iterator>

#include "FuzzSupport.hpp"
#include "latnav/io/LayerStack.hpp"

namespace {
std::string validTiff() {
  const std::filesystem::path dir = latnav::fuzz::scratchFolder() / "valid";
  latnav::io::LayerStack s(latnav::core::GridGeometry{2, 2, 0.5, {0.0, 0.0}});
  latnav::core::Grid<float> g(s.geometry(), 0.25f);
  if (!s.add({"road", "cost", "cost/m"}, std::move(g)) || !latnav::io::writeLayerStack(s, dir.string()))
    std::abort();
  std::ifstream in(dir / latnav::io::layerFileNames(s)[0], std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string kValidTiff = validTiff();
  const std::string input = latnav::fuzz::text(data, size);
  constexpr std::string_view kSeparator = "\n#TIFF\n";
  const std::filesystem::path dir = latnav::fuzz::scratchFolder() / "stack";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::size_t cut = input.find(kSeparator);
  latnav::fuzz::writeScratch("stack/index.yaml", input.substr(0, cut));
  if (cut == std::string::npos) latnav::fuzz::writeScratch("stack/layer0.tiff", kValidTiff);
  for (int i = 0; cut != std::string::npos && i < 4; ++i) {
    const std::size_t begin = cut + kSeparator.size();
    cut = input.find(kSeparator, begin);
    latnav::fuzz::writeScratch("stack/layer" + std::to_string(i) + ".tiff", input.substr(begin, cut - begin));
  }
  latnav::fuzz::check(latnav::io::readLayerStack(dir.string()));
  return 0;
}
