// Keyframe lists: label image + camera or robot pose (perception::parseKeyframeList). Images
// resolve against the scratch folder, which holds empty files images/kf0.png .. kf10.png (the
// names of examples/site/keyframes.yaml: the reader checks only that they exist); the camera has
// the example site's mounting, so robot poses compose.
#include "FuzzSupport.hpp"
#include "latnav/perception/CameraConfig.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const latnav::perception::CameraConfig camera = [] {
    std::filesystem::create_directories(latnav::fuzz::scratchFolder() / "images");
    for (int i = 0; i <= 10; ++i) latnav::fuzz::writeScratch("images/kf" + std::to_string(i) + ".png", "");
    latnav::perception::CameraConfig c;
    c.file = "camera.yaml";
    c.mounting = latnav::perception::CameraPose{0.2, 0.0, 1.2, 0.0, 0.45, 0.0};
    return c;
  }();
  latnav::fuzz::check(latnav::perception::parseKeyframeList(latnav::fuzz::text(data, size), "fuzz.yaml",
                                                            latnav::fuzz::scratchFolder().string(), camera));
  return 0;
}
