#include "latnav/perception/FeatureSources.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../io/PngHeader.hpp"

namespace latnav::perception {
namespace {

namespace fs = std::filesystem;
using core::kPi;

fs::path dir() {
  const fs::path d = fs::temp_directory_path() / "latnav_feature_sources_test";
  fs::create_directories(d);
  return d;
}

const core::GridGeometry kGrid{40, 20, 0.25, {0.0, 0.0}};  // 10 m x 5 m

TEST(FeatureSources, ObstacleFromScansMarksTheWallOnly) {
  // A sensor at (1, 2.5) facing +x, a wall 4 m ahead: every beam of a 60-degree fan ends on it.
  io::ScanLogData log;
  log.source = "wall.csv";
  for (int s = 0; s < 5; ++s) {
    io::LaserScan scan;
    scan.sensorPose = {1.0, 2.5, 0.0};
    scan.angleMin_rad = -kPi / 6;
    scan.angleIncrement_rad = kPi / 180;
    scan.rangeMax_m = 20.0;
    for (int i = 0; i <= 60; ++i) scan.ranges_m.push_back(static_cast<float>(4.1 / std::cos(scan.beamAngle(i))));
    log.scans.push_back(scan);
  }
  auto obstacle = obstacleFromScans(log, kGrid);
  ASSERT_TRUE(obstacle) << obstacle.error().message;
  // x = 5.1 m is in column 20; the fan covers y in 2.5 +- 4.1 tan(30 deg) = [0.13, 4.87].
  int wall = 0, elsewhere = 0;
  for (int y = 0; y < kGrid.height; ++y)
    for (int x = 0; x < kGrid.width; ++x) (x == 20 ? wall : elsewhere) += (*obstacle)(x, y);
  EXPECT_GE(wall, 17);
  EXPECT_EQ(elsewhere, 0);
  EXPECT_EQ((*obstacle)(20, 10), 1);
  EXPECT_EQ((*obstacle)(10, 10), 0);  // crossed by beams: free
}

TEST(FeatureSources, MaskImagesAreReadTopRowFirstAndMustFitTheGrid) {
  cv::Mat m(kGrid.height, kGrid.width, CV_8UC1, cv::Scalar(0));
  m.at<std::uint8_t>(0, 3) = 255;   // top row: y = height - 1
  m.at<std::uint8_t>(19, 7) = 1;    // bottom row: y = 0
  const std::string path = (dir() / "mask.png").string();
  ASSERT_TRUE(cv::imwrite(path, m));
  auto mask = readMaskImage(path, kGrid);
  ASSERT_TRUE(mask) << mask.error().message;
  EXPECT_EQ((*mask)(3, kGrid.height - 1), 1);
  EXPECT_EQ((*mask)(7, 0), 1);
  int total = 0;
  for (auto v : mask->values()) total += v;
  EXPECT_EQ(total, 2);

  const std::string small = (dir() / "small_mask.png").string();
  ASSERT_TRUE(cv::imwrite(small, cv::Mat(10, 30, CV_8UC1, cv::Scalar(0))));
  auto bad = readMaskImage(small, kGrid);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find(small + ": expected a mask of 40 x 20 px (one per cell of the grid), got 30 x 10 px"),
            std::string::npos)
      << bad.error().message;
  auto missing = readMaskImage((dir() / "none.png").string(), kGrid);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("none.png: no such mask image"), std::string::npos);
  std::ofstream(dir() / "garbage.png") << "not a png";
  auto garbage = readMaskImage((dir() / "garbage.png").string(), kGrid);
  ASSERT_FALSE(garbage);
  EXPECT_NE(garbage.error().message.find("garbage.png: cannot read the mask image"), std::string::npos);
}

// A 16 x 12 px camera with 3 m range (fx = fy = 8).
CameraConfig smallCamera() {
  CameraConfig camera;
  camera.file = "camera.yaml";
  camera.intrinsics.width = 16;
  camera.intrinsics.height = 12;
  camera.intrinsics.fx = camera.intrinsics.fy = 8.0;
  camera.intrinsics.cx = 7.5;
  camera.intrinsics.cy = 5.5;
  camera.maxRange_m = 3.0;
  return camera;
}

TEST(FeatureSources, TerrainFromKeyframesVotesEachImageIntoItsCells) {
  const CameraConfig camera = smallCamera();
  // Straight down from 2 m: the image covers 4 m x 3 m of ground around (x, 2.5).
  const auto keyframe = [](const std::string& image, double x, int line) {
    KeyframeEntry k;
    k.image = image;
    k.pose = {x, 2.5, 2.0, 0.0, kPi / 2, 0.0};
    k.line = line;
    k.where = "kf.yaml:" + std::to_string(line) + ": keyframes[" + std::to_string(line - 2) + "]";
    return k;
  };
  const std::string road = (dir() / "road.png").string(), grass = (dir() / "grass.png").string();
  ASSERT_TRUE(cv::imwrite(road, cv::Mat(12, 16, CV_8UC1, cv::Scalar(0))));
  ASSERT_TRUE(cv::imwrite(grass, cv::Mat(12, 16, CV_8UC1, cv::Scalar(1))));
  KeyframeList list;
  list.file = "kf.yaml";
  list.keyframes = {keyframe(road, 2.5, 2), keyframe(grass, 7.5, 3)};
  const TerrainClassTable classes = TerrainClassTable::identity({"road", "grass"}).value();
  auto t = terrainFromKeyframes(kGrid, camera, list, classes, nullptr);
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->maps.size(), 2u);
  const auto& r = t->maps.at("road");
  const auto& g = t->maps.at("grass");
  EXPECT_EQ(r(10, 10), 1);  // (2.6, 2.6) under the first camera
  EXPECT_EQ(g(10, 10), 0);
  EXPECT_EQ(g(30, 10), 1);  // (7.6, 2.6) under the second
  EXPECT_EQ(r(30, 10), 0);
  EXPECT_EQ(r(39, 19) + g(39, 19), 0);  // (9.9, 4.9): beyond both views
  EXPECT_GT(t->labelledCells, 200u);

  // An image of the wrong size names the keyframe and both sizes.
  const std::string wrong = (dir() / "wrong.png").string();
  ASSERT_TRUE(cv::imwrite(wrong, cv::Mat(10, 16, CV_8UC1, cv::Scalar(0))));
  list.keyframes.push_back(keyframe(wrong, 5.0, 4));
  auto bad = terrainFromKeyframes(kGrid, camera, list, classes, nullptr);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("kf.yaml:4: keyframes[2].image: " + wrong +
                                     ": expected the camera's 16 x 12 px (camera.yaml), got 16 x 10 px"),
            std::string::npos)
      << bad.error().message;
  // A colour image where class ids are expected.
  const std::string colour = (dir() / "colour.png").string();
  ASSERT_TRUE(cv::imwrite(colour, cv::Mat(12, 16, CV_8UC3, cv::Scalar(0, 0, 0))));
  list.keyframes.back() = keyframe(colour, 5.0, 4);
  bad = terrainFromKeyframes(kGrid, camera, list, classes, nullptr);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("kf.yaml:4: keyframes[2].image: " + colour + ": expected a class-id image"),
            std::string::npos)
      << bad.error().message;
}

TEST(FeatureSources, LabelIdsTheClassTableDoesNotListAreAnErrorOrAWarningNamingIdsAndCounts) {
  const CameraConfig camera = smallCamera();
  // Left half road (1), right half id 7 (in no class); one row of id 9; one pixel ignored (0).
  cv::Mat image(12, 16, CV_8UC1, cv::Scalar(1));
  image(cv::Rect(8, 0, 8, 12)).setTo(7);
  image.row(11).setTo(9);
  image.at<std::uint8_t>(0, 0) = 0;
  const std::string path = (dir() / "unlisted.png").string();
  ASSERT_TRUE(cv::imwrite(path, image));
  KeyframeList list;
  list.file = "kf.yaml";
  for (int i = 0; i < 2; ++i) {
    KeyframeEntry k;
    k.image = path;
    k.pose = {2.5 + 5.0 * i, 2.5, 2.0, 0.0, kPi / 2, 0.0};
    k.where = "kf.yaml:" + std::to_string(2 + i) + ": keyframes[" + std::to_string(i) + "]";
    list.keyframes.push_back(k);
  }
  auto classes = parseTerrainClassTable("classes:\n  - {name: road, labels: [1]}\nignore: [0]\n", "classes.yaml",
                                        nullptr)
                     .value();
  auto t = terrainFromKeyframes(kGrid, camera, list, classes, nullptr);
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->unlisted.size(), 2u);
  EXPECT_EQ(t->unlisted.at(7).pixels, 2u * 8u * 11u);
  EXPECT_EQ(t->unlisted.at(7).images, 2u);
  EXPECT_EQ(t->unlisted.at(7).first, "kf.yaml:2: keyframes[0]");
  EXPECT_EQ(t->unlisted.at(9).pixels, 2u * 16u);
  std::string warning;
  auto s = checkUnlistedLabels(*t, classes, warning);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message,
            "classes.yaml: expected every label id of the images in a class or in 'ignore', got 2 label ids in the "
            "images (208 px) in no class and not in 'ignore': 7 (176 px in 2 images, first kf.yaml:2: keyframes[0]), "
            "9 (32 px in 2 images, first kf.yaml:2: keyframes[0]) (add them to a class or to 'ignore', or set "
            "'unlisted: ignore' to drop them with a warning)");
  classes.setUnlistedIgnored(true);
  ASSERT_TRUE(checkUnlistedLabels(*t, classes, warning));
  EXPECT_NE(warning.find("classes.yaml: 2 label ids in the images (208 px) in no class and not in 'ignore': 7 (176 px"),
            std::string::npos)
      << warning;
  EXPECT_NE(warning.find("their pixels vote for no class ('unlisted: ignore')"), std::string::npos) << warning;
  // The per-cell label: the winning class index, -1 where no pixel voted.
  EXPECT_EQ(t->labels.geometry(), kGrid);
  EXPECT_EQ(t->labels(6, 10), 0);   // (1.6, 2.6): the road half under the first camera
  EXPECT_EQ(t->labels(39, 19), -1);  // beyond both views
  EXPECT_EQ(t->keyframes, 2u);
  EXPECT_EQ(t->keyframesOffGrid, 0u);

  // A keyframe whose view misses the grid is counted; one that sees it only through ignored
  // pixels is not.
  list.keyframes[1].pose.x = 50.0;
  cv::Mat ignored(12, 16, CV_8UC1, cv::Scalar(0));
  const std::string ignoredPath = (dir() / "ignored.png").string();
  ASSERT_TRUE(cv::imwrite(ignoredPath, ignored));
  list.keyframes[0].image = ignoredPath;
  t = terrainFromKeyframes(kGrid, camera, list, classes, nullptr);
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ(t->keyframesOffGrid, 1u);
  EXPECT_EQ(t->firstOffGrid, "kf.yaml:3: keyframes[1]");
  EXPECT_EQ(t->labelledCells, 0u);
}

TEST(FeatureSources, TheShippedRugdClassTableCoversEveryRugdLabel) {
  const char* data = std::getenv("LATNAV_DATA");
  if (!data) GTEST_SKIP() << "LATNAV_DATA is unset: RUGD's colour table is not available";
  auto colours = readColourTable(std::string(data) + "/segmentation/rugd/RUGD_annotation-colormap.txt");
  ASSERT_TRUE(colours) << colours.error().message;
  // unlisted: error, so this fails if a RUGD label is in neither the classes nor the ignore list.
  auto classes = readTerrainClassTable(std::string(LATNAV_SOURCE_DIR) + "/features/rugd_terrain.yaml", &*colours);
  ASSERT_TRUE(classes) << classes.error().message;
  EXPECT_EQ(classes->classNames(), (std::vector<std::string>{"road", "grass", "tree", "building", "water"}));
  EXPECT_EQ(classes->classOf(colours->findName("asphalt")->id), classes->classIndex("road"));
  EXPECT_EQ(classes->classOf(colours->findName("gravel")->id), classes->classIndex("road"));
  EXPECT_EQ(classes->classOf(colours->findName("grass")->id), classes->classIndex("grass"));
  EXPECT_EQ(classes->classOf(colours->findName("person")->id), TerrainClassTable::kNoClass);
  EXPECT_EQ(classes->classOf(colours->findName("sky")->id), TerrainClassTable::kNoClass);
}

// The mask reader refuses an image too large for the grid limit by its header, with the size
// check's message, instead of asking OpenCV to allocate it (issue 19).
TEST(FeatureSources, AHugeMaskImageIsRefusedBySizeBeforeDecoding) {
  const std::string huge = testing::writeTempFile("huge_mask.png", testing::pngHeader(100000, 100000));
  auto mask = readMaskImage(huge, core::GridGeometry{10, 10, 1.0, {0, 0}});
  ASSERT_FALSE(mask);
  EXPECT_NE(mask.error().message.find(huge + ": the image is "), std::string::npos) << mask.error().message;
  EXPECT_NE(mask.error().message.find("100000 x 100000"), std::string::npos) << mask.error().message;
  fs::remove(huge);
}

}  // namespace
}  // namespace latnav::perception
