// The latnav tool end to end on raw sources: `features build` from a laser log, label images,
// masks and intel (the example site), and `plan --profile --scans` with an obstacle only the
// scans see.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "CliRun.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/io/PcdFile.hpp"
#include "latnav/io/RosMap.hpp"
#include "latnav/io/ScanLog.hpp"
#include "latnav/perception/FeatureStack.hpp"

namespace latnav::navstack {
namespace {

namespace fs = std::filesystem;
using latnav::testing::CliRun;
using latnav::testing::runLatnav;

const std::string kSource = LATNAV_SOURCE_DIR;
const std::string kSite = kSource + "/examples/site/";

fs::path tmp(const std::string& name) {
  // One folder per test process: ctest runs this file's tests in parallel, and two of them writing
  // the same profile or cloud file under one shared folder made the plan read a half-written file.
  const fs::path dir = fs::temp_directory_path() / ("latnav_sources_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

//! The example site's whole command (examples/site/README.md).
std::string siteCommand(const std::string& out, const std::string& png) {
  return "--json features build --set " + kSource + "/features/standard.yaml --grid 80,80,0.25,0,0 --scans " + kSite +
         "scans.csv --camera " + kSite + "camera.yaml --keyframes " + kSite + "keyframes.yaml --classes " + kSite +
         "classes.yaml --masks " + kSite + "comms.png --intel " + kSource + "/examples/intel/site_zones.yaml --out " +
         out + " --png " + png + " --png-scale 2";
}

//! Fraction of the cells with centres in [x0, x1] x [y0, y1] where `feature` is 1.
double fraction(const perception::FeatureStack& s, const std::string& feature, double x0, double x1, double y0,
                double y1) {
  const std::size_t f = s.indexOf(feature).value();
  std::size_t n = 0, set = 0;
  for (int y = 0; y < s.geometry().height; ++y)
    for (int x = 0; x < s.geometry().width; ++x) {
      const core::Point2 c = s.geometry().cellCenter(x, y);
      if (c.x < x0 || c.x > x1 || c.y < y0 || c.y > y1) continue;
      ++n;
      set += s.value(f, x, y) == 1.0f;
    }
  return n ? static_cast<double>(set) / static_cast<double>(n) : -1.0;
}

TEST(FeaturesBuildCli, BuildsTheExampleSiteFromItsSourcesInOneCommand) {
  const std::string out = tmp("site_stack").string(), png = tmp("site.png").string();
  fs::remove_all(out);
  fs::remove(png);
  const CliRun r = runLatnav(siteCommand(out, png));
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["feature_set"], "standard");
  EXPECT_EQ(j["scans"], 4);
  for (const char* m : {"obstacle", "road", "grass", "avoidance", "comms"}) EXPECT_TRUE(j["maps"].contains(m)) << m;
  EXPECT_NE(j["maps"]["road"]["source"].get<std::string>().find("keyframes.yaml (terrain class 'road')"),
            std::string::npos);

  auto layers = io::readLayerStack(out);
  ASSERT_TRUE(layers) << layers.error().message;
  EXPECT_EQ(layers->geometry(), (core::GridGeometry{80, 80, 0.25, {0.0, 0.0}}));
  auto stack = perception::FeatureStack::fromLayerStack(*layers);
  ASSERT_TRUE(stack) << stack.error().message;
  const std::vector<std::string> expected = {
      "obstacle",  "obstacle_blur1",  "obstacle_blur2",  "obstacle_blur3",  "obstacle_blur4", "road",  "road_blur1",
      "road_blur2", "road_blur3",     "road_blur4",      "grass",           "grass_blur1",    "grass_blur2",
      "grass_blur3", "grass_blur4",   "avoidance",       "avoidance_blur1", "avoidance_blur2", "avoidance_blur3",
      "avoidance_blur4", "bias"};
  EXPECT_EQ(stack->names(), expected);

  // Terrain (examples/site: road 8 < y < 12; gravel, mapped to road, within 1.5 m of (15, 15.5);
  // grass elsewhere), away from the class borders and inside the views.
  EXPECT_GE(fraction(*stack, "road", 3.0, 17.0, 8.5, 11.5), 0.99);
  EXPECT_EQ(fraction(*stack, "grass", 3.0, 17.0, 8.5, 11.5), 0.0);
  EXPECT_GE(fraction(*stack, "grass", 2.0, 12.0, 12.5, 14.5), 0.99);
  EXPECT_GE(fraction(*stack, "grass", 2.0, 18.0, 5.5, 7.5), 0.95);
  EXPECT_EQ(fraction(*stack, "road", 2.0, 18.0, 5.5, 7.5), 0.0);
  EXPECT_GE(fraction(*stack, "road", 14.3, 15.7, 14.8, 16.2), 0.95);  // the gravel disc
  // The obstacle box (14.6..15.4, 5.1..6.9) is what the scans saw, and nothing else.
  const auto& g = stack->geometry();
  const std::size_t obstacle = stack->indexOf("obstacle").value();
  int inBox = 0, outside = 0;
  std::optional<core::CellIndex> obstacleCell;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (stack->value(obstacle, x, y) != 1.0f) continue;
      const core::Point2 c = g.cellCenter(x, y);
      const bool box = c.x > 14.5 && c.x < 15.5 && c.y > 5.0 && c.y < 7.0;
      (box ? inBox : outside)++;
      if (box) obstacleCell = core::CellIndex{x, y};
    }
  EXPECT_GE(inBox, 5);
  EXPECT_EQ(outside, 0);
  // Zones of danger: pi r^2 for r = 2.5 m and 2 m at 0.25 m cells, within a ring of cells.
  const std::size_t avoidance = stack->indexOf("avoidance").value();
  double zodCells = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) zodCells += stack->value(avoidance, x, y);
  const double area = core::kPi * (2.5 * 2.5 + 2.0 * 2.0) / (0.25 * 0.25);
  const double ring = 2 * core::kPi * (2.5 + 2.0) / 0.25;
  EXPECT_NEAR(zodCells, area, ring);
  EXPECT_EQ(stack->value(avoidance, 24, 62), 1.0f);  // (6.125, 15.625), 0.16 m from zod_north's centre
  EXPECT_EQ(fraction(*stack, "bias", 0.0, 20.0, 0.0, 20.0), 1.0);
  EXPECT_EQ(layers->metadata.at("map.comms.source"), kSite + "comms.png");

  // The picture: one 2 x 2 block per cell, row 0 = the top, in the paper's colours (BGR).
  const cv::Mat image = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << png;
  ASSERT_EQ(image.cols, 160);
  ASSERT_EQ(image.rows, 160);
  const auto pixel = [&](int x, int y) {
    const cv::Vec3b p = image.at<cv::Vec3b>((g.height - 1 - y) * 2 + 1, x * 2 + 1);
    return perception::Bgr{p[0], p[1], p[2]};
  };
  EXPECT_EQ(pixel(40, 40), perception::featureColour("road"));       // (10.1, 10.1): road
  EXPECT_EQ(pixel(40, 54), perception::featureColour("grass"));      // (10.1, 13.6): grass
  EXPECT_EQ(pixel(24, 62), perception::featureColour("avoidance"));  // a zone of danger over grass
  ASSERT_TRUE(obstacleCell);
  EXPECT_EQ(pixel(obstacleCell->x, obstacleCell->y), perception::featureColour("obstacle"));
  EXPECT_EQ(pixel(79, 79), (perception::Bgr{255, 255, 255}));  // (19.9, 19.9): nothing known
  EXPECT_EQ(perception::featureColour("road"), (perception::Bgr{0, 215, 255}));  // gold
  EXPECT_EQ(perception::featureColour("obstacle"), (perception::Bgr{0, 0, 0}));  // black
}

TEST(FeaturesBuildCli, ColourLabelImagesThroughAColourTableGiveTheSameTerrain) {
  // The example's class-id images re-coded as colour images with a segmenter colour table.
  const fs::path site = tmp("colour_site");
  fs::remove_all(site);
  fs::create_directories(site / "images");
  std::ofstream(site / "colours.txt") << "# id name R G B\n0 void 0 0 0\n1 asphalt 64 64 64\n2 grass 0 102 0\n"
                                         "3 gravel 255 128 0\n";
  std::ofstream(site / "classes.yaml") << "classes:\n  - {name: road, labels: [asphalt, gravel]}\n"
                                          "  - {name: grass, labels: [grass]}\nignore: [void]\n";
  const cv::Vec3b bgr[] = {{0, 0, 0}, {64, 64, 64}, {0, 102, 0}, {0, 128, 255}};
  for (const auto& entry : fs::directory_iterator(kSite + "images")) {
    const cv::Mat ids = cv::imread(entry.path().string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(ids.type(), CV_8UC1) << entry.path();
    cv::Mat colour(ids.size(), CV_8UC3);
    for (int v = 0; v < ids.rows; ++v)
      for (int u = 0; u < ids.cols; ++u) colour.at<cv::Vec3b>(v, u) = bgr[ids.at<std::uint8_t>(v, u)];
    ASSERT_TRUE(cv::imwrite((site / "images" / entry.path().filename()).string(), colour));
  }
  fs::copy_file(kSite + "keyframes.yaml", site / "keyframes.yaml");
  const std::string common = "features build --set " + kSource + "/features/standard.yaml --grid 80,80,0.25,0,0 "
                             "--missing-empty --camera " + kSite + "camera.yaml ";
  const std::string ids = tmp("ids_stack").string(), colours = tmp("colours_stack").string();
  fs::remove_all(ids);
  fs::remove_all(colours);
  CliRun r = runLatnav(common + "--keyframes " + kSite + "keyframes.yaml --classes " + kSite + "classes.yaml --out " + ids);
  ASSERT_EQ(r.code, 0) << r.out;
  r = runLatnav(common + "--keyframes " + (site / "keyframes.yaml").string() + " --classes " +
                (site / "classes.yaml").string() + " --colours " + (site / "colours.txt").string() + " --out " + colours);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto a = io::readLayerStack(ids).value(), b = io::readLayerStack(colours).value();
  for (const char* layer : {"road", "grass", "road_blur3"}) {
    ASSERT_TRUE(a.find(layer) && b.find(layer)) << layer;
    EXPECT_EQ(a.find(layer)->values(), b.find(layer)->values()) << layer;
  }
  double road = 0;
  for (float v : a.find("road")->values()) road += v;
  EXPECT_GT(road, 1000);  // not two empty maps
}

TEST(FeaturesBuildCli, SolidCameraClassesJoinTheObstacleMapAsOnTheNavigator) {
  // The example's grass pixels relabelled `building`: with the navigator's fusion rule
  // (perception::LiveFeatures) they join the LiDAR's obstacle map; --no-solid-fusion keeps it apart.
  const fs::path site = tmp("solid_site");
  fs::remove_all(site);
  fs::create_directories(site);
  std::ofstream(site / "classes.yaml") << "classes:\n  - {name: road, labels: [1, 3]}\n  - {name: building, labels: [2]}\n"
                                          "ignore: [0]\n";
  const std::string common = "--json features build --set " + kSource + "/features/standard.yaml --grid 80,80,0.25,0,0 "
                             "--missing-empty --scans " + kSite + "scans.csv --camera " + kSite + "camera.yaml --keyframes " +
                             kSite + "keyframes.yaml --classes " + (site / "classes.yaml").string() + " --out ";
  CliRun fused = runLatnav(common + (site / "fused").string());
  ASSERT_EQ(fused.code, 0) << fused.out;
  CliRun apart = runLatnav(common + (site / "apart").string() + " --no-solid-fusion");
  ASSERT_EQ(apart.code, 0) << apart.out;
  const auto jf = nlohmann::json::parse(fused.out.substr(fused.out.find('{')));
  const auto ja = nlohmann::json::parse(apart.out.substr(apart.out.find('{')));
  const std::size_t lidar = ja["maps"]["obstacle"]["cells"].get<std::size_t>();
  const std::size_t building = jf["maps"]["building"]["cells"].get<std::size_t>();
  const std::size_t both = jf["maps"]["obstacle"]["cells"].get<std::size_t>();
  EXPECT_GT(building, 100u);
  EXPECT_GE(both, building);
  EXPECT_GT(both, lidar);
  EXPECT_LE(both, lidar + building);
  EXPECT_NE(jf["maps"]["obstacle"]["source"].get<std::string>().find("solid terrain classes building"), std::string::npos)
      << jf["maps"]["obstacle"]["source"];
  EXPECT_EQ(ja["maps"]["obstacle"]["source"].get<std::string>().find("solid"), std::string::npos);
}

TEST(FeaturesBuildCli, MasksAndTheirOwnSet) {
  std::ofstream(tmp("comms_set.yaml")) << "name: comms\nmaps:\n  - source: comms\n    radii: [2]\n";
  const std::string out = tmp("comms_stack").string();
  fs::remove_all(out);
  const CliRun r = runLatnav("features build --set " + tmp("comms_set.yaml").string() + " --grid 80,80,0.25,0,0 --masks " +
                             kSite + "comms.png:comms --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  auto stack = perception::FeatureStack::fromLayerStack(io::readLayerStack(out).value()).value();
  EXPECT_EQ(stack.names(), (std::vector<std::string>{"comms", "comms_blur2", "bias"}));
  // The relay at (4, 4) with 6 m of range.
  EXPECT_NEAR(fraction(stack, "comms", 0.0, 20.0, 0.0, 20.0) * 6400, [] {
    int n = 0;
    for (int y = 0; y < 80; ++y)
      for (int x = 0; x < 80; ++x) n += std::hypot((x + 0.5) * 0.25 - 4.0, (y + 0.5) * 0.25 - 4.0) <= 6.0;
    return n;
  }(), 1e-6);
  EXPECT_EQ(fraction(stack, "comms", 3.5, 4.5, 3.5, 4.5), 1.0);
  EXPECT_EQ(fraction(stack, "comms", 12.0, 20.0, 12.0, 20.0), 0.0);
}

TEST(FeaturesBuildCli, WarnsOnUnlistedLabelsDegreesAndAGridOutOfViewAndWritesTheLabelLayer) {
  const fs::path site = tmp("warn_site");
  fs::remove_all(site);
  fs::create_directories(site / "images");
  const std::string common = "features build --set " + kSource + "/features/standard.yaml --missing-empty ";
  const std::string views = "--camera " + kSite + "camera.yaml --keyframes " + kSite + "keyframes.yaml ";
  // The example's images hold ids 0 (void), 1, 2, 3: a table without 3 and 0 is an error naming
  // both with their pixel counts (the default 'unlisted: error'), a warning with 'unlisted: ignore'.
  std::ofstream(site / "strict.yaml") << "classes:\n  - {name: road, labels: [1]}\n  - {name: grass, labels: [2]}\n";
  CliRun r = runLatnav(common + "--grid 80,80,0.25,0,0 " + views + "--classes " + (site / "strict.yaml").string() +
                       " --out " + (site / "strict").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("strict.yaml: expected every label id of the images in a class or in 'ignore', got 2 label ids "
                       "in the images (129116 px) in no class and not in 'ignore': 0 (127324 px in 11 images, first "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("3 (1792 px in 4 images, first "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("or set 'unlisted: ignore' to drop them with a warning"), std::string::npos) << r.out;
  std::ofstream(site / "lenient.yaml") << "classes:\n  - {name: road, labels: [1]}\n  - {name: grass, labels: [2]}\n"
                                          "unlisted: ignore\n";
  r = runLatnav(common + "--grid 80,80,0.25,0,0 " + views + "--classes " + (site / "lenient.yaml").string() + " --out " +
                (site / "lenient").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[latnav warn] " + (site / "lenient.yaml").string() +
                       ": 2 label ids in the images (129116 px) in no class and not in 'ignore': 0 (127324 px"),
            std::string::npos)
      << r.out;

  // The label layer: the winning class index per cell, NaN where unseen, beside the features.
  const std::string out = (site / "stack").string();
  r = runLatnav("--json " + common + "--grid 80,80,0.25,0,0 " + views + "--classes " + kSite + "classes.yaml --out " +
                out);
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["label_layer"], "terrain_label");
  EXPECT_EQ(j["keyframes_off_grid"], 0);
  const auto layers = io::readLayerStack(out).value();
  ASSERT_TRUE(layers.find("terrain_label"));
  EXPECT_EQ(layers.metadata.at("terrain_label.classes"), "0:road,1:grass");
  const auto& label = *layers.find("terrain_label");
  const auto& road = *layers.find("road");
  std::size_t roadCells = 0, unseen = 0;
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (std::isnan(label[i])) {
      ++unseen;
      EXPECT_EQ(road[i], 0.0f);
      continue;
    }
    EXPECT_EQ(label[i] == 0.0f, road[i] == 1.0f) << i;
    roadCells += label[i] == 0.0f;
  }
  EXPECT_GT(roadCells, 1000u);
  EXPECT_GT(unseen, 0u);
  EXPECT_TRUE(perception::FeatureStack::fromLayerStack(layers));  // the label layer is no feature

  // A grid that misses every view; one that misses some.
  r = runLatnav(common + "--grid 80,80,0.25,100,100 " + views + "--classes " + kSite + "classes.yaml --out " +
                (site / "far").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[latnav warn] --keyframes: the grid misses the camera's view: no pixel of any of the 11 "
                       "keyframes lands on a cell of the grid ([100, 120] x [100, 120] m, camera range 7 m)"),
            std::string::npos)
      << r.out;
  r = runLatnav(common + "--grid 40,40,0.25,0,0 " + views + "--classes " + kSite + "classes.yaml --out " +
                (site / "part").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[latnav warn] --keyframes: 6 of 11 keyframes put no pixel on the grid ([0, 10] x [0, 10] m), "
                       "first "),
            std::string::npos)
      << r.out;

  // Degrees where radians belong: the camera's pitch is refused, a keyframe's yaw warned about.
  std::ifstream in(kSite + "camera.yaml");
  std::stringstream camera;
  camera << in.rdbuf();
  std::string text = camera.str();
  text.replace(text.find("pitch: 0.45"), 11, "pitch: 25");
  std::ofstream(site / "camera.yaml") << text;
  r = runLatnav(common + "--grid 80,80,0.25,0,0 --camera " + (site / "camera.yaml").string() + " --keyframes " + kSite +
                "keyframes.yaml --classes " + kSite + "classes.yaml --out " + (site / "deg").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("camera.yaml:10: mounting.pitch: expected an angle in radians within +-2 pi (6.283), got 25: "
                       "it looks like degrees (25 deg = 0.4363 rad)"),
            std::string::npos)
      << r.out;
  std::ofstream(site / "keyframes.yaml") << "keyframes:\n  - image: " << kSite << "images/kf0.png\n"
                                         << "    robot: {x: 1, y: 10, yaw: 90}\n";
  r = runLatnav(common + "--grid 80,80,0.25,0,0 --camera " + kSite + "camera.yaml --keyframes " +
                (site / "keyframes.yaml").string() + " --classes " + kSite + "classes.yaml --out " +
                (site / "yaw").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("keyframes.yaml:3: keyframes[0].robot.yaw: 90 rad is more than a full turn (|yaw| > 2 pi = "
                       "6.283): expected radians; fine for an unwrapped heading, but if it is in degrees, 90 deg = "
                       "1.571 rad"),
            std::string::npos)
      << r.out;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(FeaturesBuildCli, SeveralKeyframeListsProjectAsOne) {
  // The example's list cut in two (images by absolute path): the same terrain as the whole list.
  std::string text = slurp(kSite + "keyframes.yaml");
  for (std::size_t at = 0; (at = text.find("image: images/", at)) != std::string::npos;)
    text.replace(at, 7, "image: " + kSite), at += 7;
  const std::size_t cut = text.find("  - image:", text.find("kf4.png"));
  ASSERT_NE(cut, std::string::npos);
  const std::string head = text.substr(0, text.find("keyframes:") + 11);
  std::ofstream(tmp("kf_a.yaml")) << text.substr(0, cut);
  std::ofstream(tmp("kf_b.yaml")) << head << text.substr(cut);
  const std::string common = "--json features build --set " + kSource + "/features/standard.yaml --missing-empty "
                             "--grid 80,80,0.25,0,0 --camera " + kSite + "camera.yaml --classes " + kSite + "classes.yaml ";
  CliRun whole = runLatnav(common + "--keyframes " + kSite + "keyframes.yaml --out " + tmp("kf_whole").string());
  ASSERT_EQ(whole.code, 0) << whole.out;
  CliRun parts = runLatnav(common + "--keyframes " + tmp("kf_a.yaml").string() + " " + tmp("kf_b.yaml").string() +
                           " --out " + tmp("kf_parts").string());
  ASSERT_EQ(parts.code, 0) << parts.out;
  const auto w = nlohmann::json::parse(whole.out.substr(whole.out.find('{')));
  const auto p = nlohmann::json::parse(parts.out.substr(parts.out.find('{')));
  EXPECT_EQ(p["labelled_cells"], w["labelled_cells"]);
  EXPECT_GT(p["labelled_cells"].get<int>(), 1000);
  EXPECT_EQ(p["maps"]["road"]["cells"], w["maps"]["road"]["cells"]);
  EXPECT_NE(p["maps"]["road"]["source"].get<std::string>().find("kf_a.yaml + " + tmp("kf_b.yaml").string()),
            std::string::npos)
      << p.dump();
  const auto a = io::readLayerStack(tmp("kf_whole").string()).value();
  const auto b = io::readLayerStack(tmp("kf_parts").string()).value();
  EXPECT_EQ(*a.find("road"), *b.find("road"));
  EXPECT_EQ(*a.find("grass"), *b.find("grass"));
}

TEST(FeaturesBuildCli, WarnsWhenTheCameraRangeCutsTheViewAndOnClassesTheSetLeavesOut) {
  const std::string common = "features build --missing-empty --grid 80,80,0.25,0,0 --keyframes " + kSite +
                             "keyframes.yaml --classes " + kSite + "classes.yaml ";
  const std::string standard = "--set " + kSource + "/features/standard.yaml ";
  // The example camera's own 7 m: no warning about the range.
  CliRun r = runLatnav(common + standard + "--camera " + kSite + "camera.yaml --out " + tmp("range7").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("beyond the camera's range"), std::string::npos) << r.out;
  // 2 m cuts most of what the images label: a warning saying how to raise it.
  std::string camera = slurp(kSite + "camera.yaml");
  camera.replace(camera.find("max_range_m: 7.0"), 16, "max_range_m: 2.0");
  std::ofstream(tmp("short_camera.yaml")) << camera;
  r = runLatnav("--json " + common + standard + "--camera " + tmp("short_camera.yaml").string() + " --out " +
                tmp("range2").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::size_t warn = r.out.find("[latnav warn] --keyframes: ");
  ASSERT_NE(warn, std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" % of the labelled ground pixels see the ground beyond the camera's range of 2 m and vote for "
                       "no cell: the range cuts the view; to use them, raise it with max_range_m in " +
                       tmp("short_camera.yaml").string()),
            std::string::npos)
      << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_GT(j["beyond_range_share"].get<double>(), 0.3);
  EXPECT_LT(j["beyond_range_share"].get<double>(), 1.0);

  // A set of road alone: the class table's grass is in no map of it, and the warning names it.
  std::ofstream(tmp("road_only.yaml")) << "name: road_only\nbias: true\nmaps:\n  - source: road\n    radii: [2]\n";
  r = runLatnav("--json " + common + "--set " + tmp("road_only.yaml").string() + " --camera " + kSite +
                "camera.yaml --out " + tmp("road_only").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[latnav warn] --keyframes: terrain class grass of " + kSite +
                       "classes.yaml is in no map of the feature set " + tmp("road_only.yaml").string() +
                       " (its maps: road), so no feature sees it (the terrain_label layer keeps them); add them to "
                       "the set's maps to use them"),
            std::string::npos)
      << r.out;
  const auto k = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(k["unused_terrain_classes"], nlohmann::json::array({"grass"}));
}

TEST(FeaturesBuildCli, BadSourcesGiveClearErrors) {
  const std::string set = kSource + "/features/standard.yaml";
  const std::string base = "features build --set " + set + " --out " + tmp("bad_stack").string() + " ";
  // A keyframe whose image is missing: the list's file, line and key.
  std::ofstream(tmp("bad_keyframes.yaml")) << "keyframes:\n  - image: " << kSite
                                           << "images/kf0.png\n    robot: {x: 1, y: 10, yaw: 0}\n"
                                              "  - image: no_such.png\n    robot: {x: 2, y: 10, yaw: 0}\n";
  CliRun r = runLatnav(base + "--grid 80,80,0.25,0,0 --camera " + kSite + "camera.yaml --keyframes " +
                       tmp("bad_keyframes.yaml").string() + " --classes " + kSite + "classes.yaml");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bad_keyframes.yaml:4: keyframes[1].image: expected an existing label image file"),
            std::string::npos)
      << r.out;
  // Keyframes without a camera; without a grid.
  r = runLatnav(base + "--grid 80,80,0.25,0,0 --keyframes " + kSite + "keyframes.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--keyframes needs --camera camera.yaml and --classes"), std::string::npos) << r.out;
  r = runLatnav(base + "--camera " + kSite + "camera.yaml --keyframes " + kSite + "keyframes.yaml --classes " + kSite +
                "classes.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--keyframes needs a grid"), std::string::npos) << r.out;
  // A malformed grid; a mask of the wrong size; a bad scan log.
  r = runLatnav(base + "--grid 80,80,0.25 --masks " + kSite + "comms.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--grid: expected width,height,resolution,origin_x,origin_y"), std::string::npos) << r.out;
  r = runLatnav(base + "--grid 40,80,0.25,0,0 --masks " + kSite + "comms.png");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("comms.png: expected a mask of 40 x 80 px (one per cell of the grid), got 80 x 80 px"),
            std::string::npos)
      << r.out;
  std::ofstream(tmp("bad_scans.csv")) << "# latnav scan csv format_version 1\n"
                                         "t,x,y,theta,angle_min,angle_increment,range_max,ranges\n"
                                         "0,1,2,0,0,0.1,10,1;2\n0,1,2\n";
  r = runLatnav(base + "--scans " + tmp("bad_scans.csv").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("bad_scans.csv:4: expected 8 comma-separated fields"), std::string::npos) << r.out;
  // The obstacle map from two sources.
  r = runLatnav(base + "--grid 80,80,0.25,0,0 --scans " + kSite + "scans.csv --masks " + kSite + "comms.png:obstacle");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("map 'obstacle' is given twice"), std::string::npos) << r.out;
}

// ---------------------------------------------------------------------------------------------
// latnav plan --profile P --scans LOG

//! An open 10 m x 6 m map at 0.1 m and a profile with a log_odds layer, A* and no time limit.
std::string writeOpenSite(bool withLogOdds) {
  core::Grid<float> occupancy(core::GridGeometry{100, 60, 0.1, {0.0, 0.0}}, 0.0f);
  EXPECT_TRUE(io::writeRosMap(occupancy, tmp("open.yaml").string()));
  const std::string name = withLogOdds ? "scans_profile.yaml" : "static_profile.yaml";
  std::ofstream(tmp(name)) << "format_version: 1\nname: scans_test\nvehicle: {footprint_box: [0.4, 0.3]}\n"
                              "primitives: {generate: {model: diff, headings: 16, turning_radius: 0.5}}\n"
                              "layers:\n  - {name: static, type: static, file: open.yaml}\n"
                           << (withLogOdds ? "  - {name: obstacles, type: log_odds, lethal_opacity: 0.8, "
                                             "min_hits_lethal: 3, max_cost: 100}\n"
                                           : "")
                           << "cost: {unknown_cost: 20}\nplanner: {algorithm: astar}\n";
  return tmp(name).string();
}

//! Ten scans from (2, 3) facing +x of a wall at x = 5.05 (the beams of +-30 degrees end on it,
//! y in [1.27, 4.73]); the map itself knows nothing of the wall.
std::string writeWallScans() {
  io::ScanLogData log;
  for (int s = 0; s < 10; ++s) {
    io::LaserScan scan;
    scan.time_s = s;
    scan.sensorPose = {2.0, 3.0, 0.0};
    scan.angleMin_rad = -core::kPi / 6;
    scan.angleIncrement_rad = core::kPi / 360;
    scan.rangeMax_m = 20.0;
    for (int i = 0; i <= 120; ++i) scan.ranges_m.push_back(static_cast<float>(3.05 / std::cos(scan.beamAngle(i))));
    log.scans.push_back(scan);
  }
  EXPECT_TRUE(io::writeScanCsv(log, tmp("wall.csv").string()));
  return tmp("wall.csv").string();
}

//! The same wall as point clouds: five PCD files (alternately ascii and binary) from (2, 3),
//! facing +x, sensor 0.5 m up; points on x = 5.05, y in [1.27, 4.73], 0.1 to 1 m high.
std::string writeWallClouds() {
  std::string files;
  for (int s = 0; s < 5; ++s) {
    io::PointCloud c;
    c.frame = io::PointCloud::Frame::Sensor;
    c.sensorPose = {2.0, 3.0, 0.0};
    c.sensorHeight_m = 0.5;
    for (int i = 0; i <= 69; ++i)
      for (int k = 0; k < 4; ++k) c.points.push_back({3.05f, -1.73f + 0.05f * i + 0.01f * s, 0.3f * k - 0.4f});
    const std::string path = tmp("wall_" + std::to_string(s) + ".pcd").string();
    EXPECT_TRUE(io::writePcd(c, path, s % 2 == 0 ? io::PcdData::Binary : io::PcdData::Ascii));
    files += " " + path;
  }
  return files;
}

struct PlanRun {
  CliRun run;
  std::vector<core::Pose2> states;
  double cost = 0;
};

PlanRun plan(const std::string& profile, const std::string& extra) {
  const std::string csv = tmp("plan.csv").string();
  fs::remove(csv);
  PlanRun p{runLatnav("--json plan --profile " + profile + " --start 1,3,0 --goal 9,3,0 --out " + csv + " " + extra), {},
            0};
  if (p.run.code != 0) return p;
  p.cost = nlohmann::json::parse(p.run.out)["cost"].get<double>();
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // version comment
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string x, y, theta;
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    std::getline(ss, theta, ',');
    p.states.push_back({std::stod(x), std::stod(y), std::stod(theta)});
  }
  return p;
}

//! Where the plan (its states joined by straight segments) crosses x = 5.05, the wall's line.
std::vector<double> wallLineCrossings(const std::vector<core::Pose2>& states) {
  std::vector<double> ys;
  for (std::size_t i = 1; i < states.size(); ++i) {
    const core::Pose2 &a = states[i - 1], &b = states[i];
    if (!(a.x < 5.05 && b.x >= 5.05) && !(a.x >= 5.05 && b.x < 5.05)) continue;  // half-open: a state on the line counts once
    ys.push_back(a.y + (b.y - a.y) * (5.05 - a.x) / (b.x - a.x));
  }
  return ys;
}

double maxOffset(const std::vector<core::Pose2>& states) {
  double offset = 0;
  for (const auto& s : states) offset = std::max(offset, std::fabs(s.y - 3.0));
  return offset;
}

TEST(PlanScansCli, AnObstacleOnlyTheScansSeeMakesThePlanGoAroundIt) {
  const std::string profile = writeOpenSite(true);
  const std::string scans = writeWallScans();
  const PlanRun without = plan(profile, "");
  ASSERT_EQ(without.run.code, 0) << without.run.out;
  EXPECT_LT(maxOffset(without.states), 0.3);  // straight along y = 3, through where the wall will be
  const std::vector<double> before = wallLineCrossings(without.states);
  ASSERT_EQ(before.size(), 1u);
  EXPECT_NEAR(before[0], 3.0, 0.3);

  const PlanRun with = plan(profile, "--scans " + scans);
  ASSERT_EQ(with.run.code, 0) << with.run.out;
  const std::vector<double> after = wallLineCrossings(with.states);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_TRUE(after[0] < 1.27 || after[0] > 4.73) << "crosses the wall at y = " << after[0];
  EXPECT_GT(maxOffset(with.states), 1.5);  // around an end of the wall
  EXPECT_GT(with.cost, without.cost + 0.5);
}

TEST(PlanScansCli, SeveralLogsFuseInOrderAsTheirConcatenationDoes) {
  const std::string profile = writeOpenSite(true);
  const std::string whole = writeWallScans();
  auto log = io::readScanCsv(whole).value();
  io::ScanLogData first = log, second = log;
  first.scans.resize(4);
  second.scans.erase(second.scans.begin(), second.scans.begin() + 4);
  ASSERT_TRUE(io::writeScanCsv(first, tmp("wall_a.csv").string()));
  ASSERT_TRUE(io::writeScanCsv(second, tmp("wall_b.csv").string()));
  const std::string a = tmp("wall_a.csv").string(), b = tmp("wall_b.csv").string();
  const PlanRun one = plan(profile, "--scans " + whole);
  const PlanRun repeated = plan(profile, "--scans " + a + " --scans " + b);
  const PlanRun listed = plan(profile, "--scans " + a + " " + b);
  ASSERT_EQ(one.run.code, 0) << one.run.out;
  ASSERT_EQ(repeated.run.code, 0) << repeated.run.out;
  ASSERT_EQ(listed.run.code, 0) << listed.run.out;
  EXPECT_DOUBLE_EQ(repeated.cost, one.cost);
  EXPECT_DOUBLE_EQ(listed.cost, one.cost);
  EXPECT_GT(maxOffset(repeated.states), 1.5);  // around the wall
  // map build: the same map cell for cell from the two logs as from their concatenation.
  const std::string mapArgs = " --resolution 0.1 --out ";
  CliRun m1 = runLatnav("map build --scans " + whole + mapArgs + tmp("m_whole.yaml").string());
  CliRun m2 = runLatnav("--json map build --scans " + a + " --scans " + b + mapArgs + tmp("m_parts.yaml").string());
  ASSERT_EQ(m1.code, 0) << m1.out;
  ASSERT_EQ(m2.code, 0) << m2.out;
  const auto j = nlohmann::json::parse(m2.out);
  EXPECT_EQ(j["scans"], 10);
  EXPECT_EQ(j["source"], a + " + " + b);
  EXPECT_EQ(slurp(tmp("m_whole.pgm")), slurp(tmp("m_parts.pgm")));
  EXPECT_FALSE(slurp(tmp("m_parts.pgm")).empty());
  CliRun missing = runLatnav("map build --scans " + a + " --scans " + tmp("no_such_log.csv").string() + mapArgs +
                             tmp("m_bad.yaml").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("no_such_log.csv"), std::string::npos) << missing.out;
}

TEST(PlanProfileCli, SearchOptionsOverrideTheProfileAndProfileKeysAreRefused) {
  const std::string profile = writeOpenSite(false);  // planner: {algorithm: astar}
  const std::string base = "--json plan --profile " + profile + " --start 1,3,0 --goal 9,3,0 ";
  const CliRun astar = runLatnav(base);
  ASSERT_EQ(astar.code, 0) << astar.out;
  const auto a = nlohmann::json::parse(astar.out);
  // --algorithm and --epsilon reach the search: weighted A* at 5 expands fewer states and costs no less.
  const CliRun weighted = runLatnav(base + "--algorithm wastar --epsilon 5");
  ASSERT_EQ(weighted.code, 0) << weighted.out;
  const auto w = nlohmann::json::parse(weighted.out);
  EXPECT_LT(w["expansions"].get<long>(), a["expansions"].get<long>());
  EXPECT_GE(w["cost"].get<double>(), a["cost"].get<double>() - 1e-9);
  EXPECT_DOUBLE_EQ(w["epsilon"].get<double>(), 5.0);
  // --max-expansions 1 reaches it too: the search stops (timeout) after one expansion.
  const CliRun capped = runLatnav(base + "--max-expansions 1");
  EXPECT_EQ(capped.code, 3) << capped.out;
  // Options the profile sets in its own keys are refused, naming the key, instead of being ignored.
  const CliRun box = runLatnav(base + "--footprint-box 2,1");
  EXPECT_EQ(box.code, 2);
  EXPECT_NE(box.out.find("--footprint-box: the profile sets this (vehicle.footprint_box in " + profile + ")"),
            std::string::npos)
      << box.out;
  const CliRun unknown = runLatnav(base + "--unknown-cost 5");
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.out.find("--unknown-cost: the profile sets this (cost.unknown_cost"), std::string::npos)
      << unknown.out;
}

TEST(PlanScansCli, PointCloudsOfTheObstacleMakeThePlanGoAroundItToo) {
  const std::string profile = writeOpenSite(true);
  const PlanRun without = plan(profile, "");
  ASSERT_EQ(without.run.code, 0) << without.run.out;
  const PlanRun with = plan(profile, "--clouds" + writeWallClouds());
  ASSERT_EQ(with.run.code, 0) << with.run.out;
  const std::vector<double> after = wallLineCrossings(with.states);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_TRUE(after[0] < 1.27 || after[0] > 4.73) << "crosses the wall at y = " << after[0];
  EXPECT_GT(with.cost, without.cost + 0.5);
  // Scans and clouds together.
  const PlanRun both = plan(profile, "--scans " + writeWallScans() + " --clouds" + writeWallClouds());
  ASSERT_EQ(both.run.code, 0) << both.run.out;
  EXPECT_EQ(wallLineCrossings(both.states).size(), 1u);

  std::ofstream(tmp("bad_cloud.pcd")) << "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n";
  PlanRun bad = plan(profile, "--clouds " + tmp("bad_cloud.pcd").string());
  EXPECT_EQ(bad.run.code, 2);
  EXPECT_NE(bad.run.out.find("bad_cloud.pcd:2: FIELDS: expected x y z among the fields, found 'x y'"), std::string::npos)
      << bad.run.out;
  bad = plan(writeOpenSite(false), "--clouds" + writeWallClouds());
  EXPECT_EQ(bad.run.code, 2);
  EXPECT_NE(bad.run.out.find("static_profile.yaml: profile 'scans_test' has no log_odds layer to feed"), std::string::npos)
      << bad.run.out;
  const CliRun noProfile = runLatnav("plan --map " + tmp("open.yaml").string() + " --clouds" + writeWallClouds());
  EXPECT_EQ(noProfile.code, 2);
  EXPECT_NE(noProfile.out.find("--clouds feeds the log_odds layer of a profile"), std::string::npos) << noProfile.out;
}

TEST(PlanScansCli, BadLogsAndProfilesWithoutALogOddsLayerAreClearErrors) {
  const std::string profile = writeOpenSite(true);
  std::ofstream(tmp("bad_plan_scans.csv")) << "# latnav scan csv format_version 1\n"
                                              "t,x,y,theta,angle_min,angle_increment,range_max,ranges\n"
                                              "0,2,3,0,0,0.1,10,1;2\n"
                                              "1,2,3,0,0,0.1,10,1;x\n";
  PlanRun r = plan(profile, "--scans " + tmp("bad_plan_scans.csv").string());
  EXPECT_EQ(r.run.code, 2) << r.run.out;
  EXPECT_NE(r.run.out.find("bad_plan_scans.csv:4: field 'ranges' (column 8), range 2"), std::string::npos)
      << r.run.out;
  r = plan(profile, "--scans " + tmp("no_such_log.csv").string());
  EXPECT_EQ(r.run.code, 2);
  EXPECT_NE(r.run.out.find("no_such_log.csv: cannot open"), std::string::npos) << r.run.out;
  r = plan(writeOpenSite(false), "--scans " + writeWallScans());
  EXPECT_EQ(r.run.code, 2);
  EXPECT_NE(r.run.out.find("static_profile.yaml: profile 'scans_test' has no log_odds layer to feed"),
            std::string::npos)
      << r.run.out;
  const CliRun noProfile = runLatnav("plan --map " + tmp("open.yaml").string() + " --scans " + writeWallScans());
  EXPECT_EQ(noProfile.code, 2);
  EXPECT_NE(noProfile.out.find("--scans feeds the log_odds layer of a profile"), std::string::npos) << noProfile.out;
}

}  // namespace
}  // namespace latnav::navstack
