// `latnav features build` end to end: a layer stack plus intel, ROS maps; what it writes is read
// back through the perception module (the feature stack and its picture).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "CliRun.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/perception/FeatureStack.hpp"

namespace latnav::perception {
namespace {

namespace fs = std::filesystem;
using latnav::testing::runLatnav;

fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_features_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string shipped(const std::string& name) { return std::string(LATNAV_SOURCE_DIR) + "/features/" + name; }

TEST(FeaturesCli, BuildsFromALayerStackPlusIntel) {
  const char* bin = std::getenv("LATNAV_BIN");
  if (!bin || !fs::exists(bin)) GTEST_SKIP() << "LATNAV_BIN is unset or missing: the latnav tool is not built";
  const core::GridGeometry g{50, 40, 0.5, {0.0, 0.0}};
  io::LayerStack in(g);
  core::Grid<float> road(g, 0.0f), grass(g, 1.0f), obstacle(g, 0.0f);
  for (int y = 0; y < g.height; ++y)
    for (int x = 20; x < 30; ++x) {
      road(x, y) = 1.0f;
      grass(x, y) = 0.0f;
    }
  obstacle(5, 5) = 0.7f;  // >= 0.5: present
  obstacle(6, 5) = 0.4f;  // absent
  ASSERT_TRUE(in.add({"road", "binary", "1"}, road));
  ASSERT_TRUE(in.add({"grass", "binary", "1"}, grass));
  ASSERT_TRUE(in.add({"obstacle", "occupancy", "1"}, obstacle));
  const fs::path inFolder = tmp("cli_in"), outFolder = tmp("cli_out"), png = tmp("cli.png"), zones = tmp("zones.yaml");
  fs::remove_all(inFolder);
  fs::remove_all(outFolder);
  ASSERT_TRUE(io::writeLayerStack(in, inFolder.string()));
  std::ofstream(zones) << "circles:\n  - {center: [10.0, 10.0], radius: 2.0}\n";

  const std::string common = "features build --set " + shipped("standard.yaml") + " --stack " + inFolder.string();
  auto r = runLatnav(common + " --intel " + zones.string() + " --out " + outFolder.string() + " --png " + png.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("21 features"), std::string::npos) << r.out;
  auto read = io::readLayerStack(outFolder.string());
  ASSERT_TRUE(read) << read.error().message;
  auto stack = FeatureStack::fromLayerStack(*read);
  ASSERT_TRUE(stack) << stack.error().message;
  EXPECT_EQ(stack->count(), 21u);
  EXPECT_EQ(stack->setName, "standard");
  const std::size_t avoid = *stack->indexOf("avoidance");
  EXPECT_EQ(stack->value(avoid, 20, 20), 1.0f);  // centre (10.25, 10.25)
  EXPECT_EQ(stack->value(avoid, 24, 20), 0.0f);  // 2.0 m away: centre (12.25, 10.25) is out
  EXPECT_EQ(stack->value(*stack->indexOf("obstacle"), 5, 5), 1.0f);
  EXPECT_EQ(stack->value(*stack->indexOf("obstacle"), 6, 5), 0.0f);
  EXPECT_EQ(stack->value(*stack->indexOf("road"), 25, 3), 1.0f);
  EXPECT_TRUE(fs::exists(png));
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_COLOR);
  // 50 x 40 cells, automatic scale: 12 px per cell, the longer side 600 px.
  EXPECT_EQ(img.cols, 600);
  EXPECT_EQ(img.rows, 480);
  EXPECT_EQ(img.at<cv::Vec3b>((g.height - 1 - 20) * 12 + 6, 20 * 12 + 6), cv::Vec3b(0, 0, 230));  // avoidance red

  // Without intel the standard set lacks "avoidance": exit 2 naming it, unless --missing-empty.
  auto noIntel = runLatnav(common + " --out " + tmp("cli_out2").string());
  EXPECT_EQ(noIntel.code, 2) << noIntel.out;
  EXPECT_NE(noIntel.out.find("avoidance"), std::string::npos) << noIntel.out;
  auto empty = runLatnav(common + " --missing-empty --out " + tmp("cli_out2").string());
  EXPECT_EQ(empty.code, 0) << empty.out;

  // Invalid input: exit 2 with the message.
  std::ofstream(tmp("bad_zones.yaml")) << "circles:\n  - {center: [1, 2], radius: -1}\n";
  auto bad = runLatnav(common + " --intel " + tmp("bad_zones.yaml").string() + " --out " + tmp("cli_out3").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("bad_zones.yaml:2"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("circles[0].radius"), std::string::npos) << bad.out;
  auto noInput = runLatnav("features build --set " + shipped("standard.yaml") + " --out " + tmp("cli_out4").string());
  EXPECT_EQ(noInput.code, 2) << noInput.out;
  EXPECT_FALSE(fs::exists(tmp("cli_out3")));
  fs::remove_all(inFolder);
  fs::remove_all(outFolder);
  fs::remove_all(tmp("cli_out2"));
}

TEST(FeaturesCli, BuildsFromRosMaps) {
  const char* bin = std::getenv("LATNAV_BIN");
  if (!bin || !fs::exists(bin)) GTEST_SKIP() << "LATNAV_BIN is unset or missing: the latnav tool is not built";
  const core::GridGeometry g{30, 20, 0.1, {1.0, 2.0}};
  core::Grid<float> occ(g, 0.0f), roadOcc(g, 0.0f);
  occ(3, 4) = 1.0f;
  occ(4, 4) = std::numeric_limits<float>::quiet_NaN();  // unknown: absent
  for (int x = 0; x < g.width; ++x) roadOcc(x, 10) = 1.0f;
  ASSERT_TRUE(io::writeRosMap(occ, tmp("obstacles.yaml").string()));
  ASSERT_TRUE(io::writeRosMap(roadOcc, tmp("roads.yaml").string()));
  const fs::path set = tmp("two.yaml"), out = tmp("ros_out");
  std::ofstream(set) << "name: two\nmaps:\n  - source: obstacle\n    radii: [2]\n  - source: road\n    radii: [1]\n";
  fs::remove_all(out);
  auto r = runLatnav("features build --set " + set.string() + " --maps " + tmp("obstacles.yaml").string() +
                     ":obstacle " + tmp("roads.yaml").string() + ":road --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto read = io::readLayerStack(out.string());
  ASSERT_TRUE(read) << read.error().message;
  auto stack = FeatureStack::fromLayerStack(*read);
  ASSERT_TRUE(stack) << stack.error().message;
  EXPECT_EQ(stack->names(), (std::vector<std::string>{"obstacle", "obstacle_blur2", "road", "road_blur1", "bias"}));
  EXPECT_EQ(stack->geometry().width, 30);
  EXPECT_NEAR(stack->geometry().origin.x, 1.0, 1e-12);
  EXPECT_EQ(stack->value(0, 3, 4), 1.0f);
  EXPECT_EQ(stack->value(0, 4, 4), 0.0f);
  EXPECT_EQ(stack->value(2, 7, 10), 1.0f);
  EXPECT_EQ(stack->value(2, 7, 11), 0.0f);
  // A map that does not exist: exit 2 naming it.
  auto missing = runLatnav("features build --set " + set.string() + " --maps /nonexistent/m.yaml:obstacle --out " +
                           tmp("ros_out2").string());
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("/nonexistent/m.yaml"), std::string::npos) << missing.out;
  fs::remove_all(out);
}

}  // namespace
}  // namespace latnav::perception
