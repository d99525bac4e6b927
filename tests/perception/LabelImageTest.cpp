#include "latnav/perception/LabelImage.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace latnav::perception {
namespace {

namespace fs = std::filesystem;

std::string data() {
  const char* d = std::getenv("LATNAV_DATA");
  return d ? d : "";
}

std::string rugd() { return data() + "/segmentation/rugd"; }

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("latnav_label_image_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

bool contains(const std::string& message, const std::string& part) { return message.find(part) != std::string::npos; }

constexpr const char* kSmallTable =
    "# id name R G B\n"
    "0 void 0 0 0\n"
    "1 dirt 108 64 20\n"
    "3 grass 0 102 0\n"
    "\n"
    "7 sky 0 0 255\n"
    "10 asphalt 64 64 64\r\n";

// The table a test uses to map RUGD labels to terrain classes (RUGD's terms were not verified:
// tests only).
constexpr const char* kRugdClasses =
    "classes:\n"
    "  - name: road\n"
    "    labels: [dirt, sand, asphalt, gravel, concrete, mulch, rock-bed]\n"
    "  - name: grass\n"
    "    labels: [grass]\n"
    "  - name: tree\n"
    "    labels: [tree, bush, log]\n"
    "  - name: building\n"
    "    labels: [building]\n"
    "  - name: water\n"
    "    labels: [water]\n"
    "  - name: obstacle\n"
    "    labels: [pole, vehicle, container/generic-object, bicycle, person, fence, sign, rock, bridge,\n"
    "             picnic-table]\n"
    "ignore: [void, sky]\n";

TEST(ColourTable, ParsesIdNameRgbLinesSkippingCommentsAndBlanks) {
  auto t = parseColourTable(kSmallTable, "small.txt");
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->labels.size(), 5u);
  EXPECT_EQ(t->labels[1].name, "dirt");
  EXPECT_EQ(t->labels[1].id, 1);
  EXPECT_EQ(t->labels[1].red, 108);
  EXPECT_EQ(t->labels[1].green, 64);
  EXPECT_EQ(t->labels[1].blue, 20);
  ASSERT_NE(t->findName("asphalt"), nullptr);
  EXPECT_EQ(t->findName("asphalt")->id, 10);
  EXPECT_EQ(t->findId(7)->name, "sky");
  EXPECT_EQ(t->findName("road"), nullptr);
  EXPECT_EQ(t->findId(2), nullptr);
}

TEST(ColourTable, ErrorsNameTheLineAndTheValue) {
  auto fields = parseColourTable("0 void 0 0 0\n1 dirt 108 64\n", "t.txt");
  ASSERT_FALSE(fields);
  EXPECT_TRUE(contains(fields.error().message, "t.txt:2: expected 'id name R G B' (5 fields), got 4 fields"))
      << fields.error().message;
  auto range = parseColourTable("0 void 0 0 0\n1 dirt 108 256 20\n", "t.txt");
  ASSERT_FALSE(range);
  EXPECT_TRUE(contains(range.error().message, "t.txt:2: expected the green value of 'dirt' in [0, 255], got '256'"))
      << range.error().message;
  auto id = parseColourTable("x void 0 0 0\n", "t.txt");
  ASSERT_FALSE(id);
  EXPECT_TRUE(contains(id.error().message, "t.txt:1: expected a label id in [0, 65534], got 'x'"))
      << id.error().message;
  auto dupId = parseColourTable("0 void 0 0 0\n0 dirt 1 1 1\n", "t.txt");
  ASSERT_FALSE(dupId);
  EXPECT_TRUE(contains(dupId.error().message, "t.txt:2: label id 0 appears twice")) << dupId.error().message;
  auto dupColour = parseColourTable("0 void 0 0 0\n1 dirt 0 0 0\n", "t.txt");
  ASSERT_FALSE(dupColour);
  EXPECT_TRUE(contains(dupColour.error().message, "colour 0 0 0 of 'dirt' is already the colour of 'void'"))
      << dupColour.error().message;
  EXPECT_FALSE(parseColourTable("# nothing\n", "t.txt"));
  auto missing = readColourTable("/nonexistent/colours.txt");
  ASSERT_FALSE(missing);
  EXPECT_TRUE(contains(missing.error().message, "/nonexistent/colours.txt: cannot open")) << missing.error().message;
}

TEST(LabelImage, ColourImagesDecodeByExactRgbMatchAndCountUnknownColours) {
  auto table = parseColourTable(kSmallTable, "small.txt").value();
  // 6 x 4 image: dirt, grass, sky, asphalt, and 3 pixels of a colour in no entry (two colours).
  cv::Mat bgr(4, 6, CV_8UC3, cv::Scalar(20, 64, 108));  // dirt, as OpenCV's BGR
  bgr.at<cv::Vec3b>(0, 1) = {0, 102, 0};                // grass
  bgr.at<cv::Vec3b>(1, 2) = {255, 0, 0};                // sky (R G B 0 0 255)
  bgr.at<cv::Vec3b>(3, 5) = {64, 64, 64};               // asphalt
  bgr.at<cv::Vec3b>(2, 0) = {1, 2, 3};                  // unknown
  bgr.at<cv::Vec3b>(2, 1) = {1, 2, 3};                  // unknown
  bgr.at<cv::Vec3b>(2, 2) = {20, 64, 109};              // off by one from dirt: unknown
  const auto path = (tempDir() / "colour.png").string();
  ASSERT_TRUE(cv::imwrite(path, bgr));
  auto read = readColourLabelImage(path, table);
  ASSERT_TRUE(read) << read.error().message;
  const LabelImage& img = read->image;
  ASSERT_EQ(img.width, 6);
  ASSERT_EQ(img.height, 4);
  EXPECT_EQ(img(0, 0), 1);
  EXPECT_EQ(img(1, 0), 3);
  EXPECT_EQ(img(2, 1), 7);
  EXPECT_EQ(img(5, 3), 10);
  EXPECT_EQ(img(0, 2), LabelImage::kUnlabelled);
  EXPECT_EQ(img(1, 2), LabelImage::kUnlabelled);
  EXPECT_EQ(img(2, 2), LabelImage::kUnlabelled);
  EXPECT_EQ(img(3, 2), 1);
  EXPECT_EQ(read->unknownPixels, 3u);
  EXPECT_EQ(read->unknownColours, 2u);

  // RGBA: alpha is ignored.
  cv::Mat bgra;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  const auto pathA = (tempDir() / "colour_alpha.png").string();
  ASSERT_TRUE(cv::imwrite(pathA, bgra));
  auto readA = readColourLabelImage(pathA, table);
  ASSERT_TRUE(readA) << readA.error().message;
  EXPECT_EQ(readA->image.ids, img.ids);
  EXPECT_EQ(readA->unknownPixels, 3u);

  // A colour image is not a class-id image.
  auto asIds = readClassIdImage(path);
  ASSERT_FALSE(asIds);
  EXPECT_TRUE(
      contains(asIds.error().message, "got 8-bit unsigned, 3 channels: a colour label image needs a colour table"))
      << asIds.error().message;
}

TEST(LabelImage, DecodesInterleavedRgbBuffersWithStride) {
  auto table = parseColourTable(kSmallTable, "small.txt").value();
  // 2 x 2 RGB pixels in rows of 8 bytes (2 bytes padding).
  const std::array<std::uint8_t, 16> buf = {0, 102, 0, 64, 64, 64, 9, 9, 0, 0, 255, 7, 7, 7, 9, 9};
  const LabelImageRead r = decodeColourLabels(buf.data(), 2, 2, 3, 8, table);
  EXPECT_EQ(r.image(0, 0), 3);
  EXPECT_EQ(r.image(1, 0), 10);
  EXPECT_EQ(r.image(0, 1), 7);
  EXPECT_EQ(r.image(1, 1), LabelImage::kUnlabelled);
  EXPECT_EQ(r.unknownPixels, 1u);
  EXPECT_EQ(r.unknownColours, 1u);
}

TEST(LabelImage, ClassIdImagesOf8And16BitsReadBack) {
  cv::Mat ids8(3, 5, CV_8UC1), ids16(3, 5, CV_16UC1);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 5; ++u) {
      ids8.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(10 * v + u);
      ids16.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(1000 * v + u);
    }
  ids16.at<std::uint16_t>(2, 4) = 65535;
  const auto p8 = (tempDir() / "ids8.png").string(), p16 = (tempDir() / "ids16.png").string();
  ASSERT_TRUE(cv::imwrite(p8, ids8));
  ASSERT_TRUE(cv::imwrite(p16, ids16));
  auto r8 = readClassIdImage(p8);
  ASSERT_TRUE(r8) << r8.error().message;
  EXPECT_EQ(r8->image.width, 5);
  EXPECT_EQ(r8->image.height, 3);
  EXPECT_EQ(r8->image(4, 2), 24);
  EXPECT_EQ(r8->image(0, 1), 10);
  EXPECT_EQ(r8->unknownPixels, 0u);
  auto r16 = readClassIdImage(p16);
  ASSERT_TRUE(r16) << r16.error().message;
  EXPECT_EQ(r16->image(3, 2), 2003);
  EXPECT_EQ(r16->image(4, 2), LabelImage::kUnlabelled);

  auto table = parseColourTable(kSmallTable, "small.txt").value();
  auto asColour = readColourLabelImage(p8, table);
  ASSERT_FALSE(asColour);
  EXPECT_TRUE(contains(asColour.error().message, "a class-id image needs no colour table")) << asColour.error().message;
  auto missing = readClassIdImage((tempDir() / "missing.png").string());
  ASSERT_FALSE(missing);
  EXPECT_TRUE(contains(missing.error().message, "missing.png: cannot read the image")) << missing.error().message;
}

TEST(LabelImage, WrittenClassIdImagesReadBackIdForIdIncludingUnlabelled) {
  LabelImage image(7, 4);
  for (int v = 0; v < 4; ++v)
    for (int u = 0; u < 7; ++u) image(u, v) = static_cast<std::uint16_t>(300 * v + u);
  image(6, 3) = LabelImage::kUnlabelled;
  const std::string path = (tempDir() / "written.png").string();
  ASSERT_TRUE(writeClassIdImage(image, path));
  auto back = readClassIdImage(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->image.width, 7);
  EXPECT_EQ(back->image.height, 4);
  EXPECT_EQ(back->image.ids, image.ids);
  EXPECT_EQ(back->image(6, 3), LabelImage::kUnlabelled);
  EXPECT_EQ(back->image(2, 1), 302);
  LabelImage broken(3, 2);
  broken.ids.pop_back();
  const auto bad = writeClassIdImage(broken, (tempDir() / "broken.png").string());
  ASSERT_FALSE(bad);
  EXPECT_TRUE(contains(bad.error().message, "broken.png: expected a label image of at least 1 x 1 px with width * "
                                            "height ids, got 3 x 2 px and 5 ids"))
      << bad.error().message;
}

TEST(TerrainClassTable, FormattedTablesParseBackToTheSameClassesIdsAndIgnoredIds) {
  auto table = TerrainClassTable::create({"road", "grass", "building"}, {{1, 0}, {2, 0}, {3, 0}, {0, 1}, {4, 2}},
                                         {7, 9})
                   .value();
  table.setUnlistedIgnored(true);
  const std::string text = formatTerrainClassTable(table, "written by a test\nsecond line");
  EXPECT_EQ(text.rfind("# written by a test\n# second line\nclasses:\n  - name: road\n    labels: [1, 2, 3]\n", 0), 0u)
      << text;
  EXPECT_NE(text.find("ignore: [7, 9]\nunlisted: ignore\n"), std::string::npos) << text;
  auto back = parseTerrainClassTable(text, "formatted.yaml", nullptr);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->classNames(), table.classNames());
  EXPECT_TRUE(back->unlistedIgnored());
  for (unsigned id = 0; id <= LabelImage::kUnlabelled; ++id) {
    const auto i = static_cast<std::uint16_t>(id);
    ASSERT_EQ(back->classOf(i), table.classOf(i)) << id;
    ASSERT_EQ(back->listed(i), table.listed(i)) << id;
  }
}

TEST(TerrainClassTable, MapsSegmenterLabelsToClassesInOrder) {
  auto colours = parseColourTable(kSmallTable, "small.txt").value();
  auto t = parseTerrainClassTable(
      "classes:\n  - name: road\n    labels: [dirt, asphalt]\n  - name: grass\n    labels: [3]\nignore: [void, sky]\n",
      "t.yaml", &colours);
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ(t->classCount(), 2);
  EXPECT_EQ(t->classNames(), (std::vector<std::string>{"road", "grass"}));
  EXPECT_EQ(t->classIndex("grass"), 1);
  EXPECT_EQ(t->classIndex("tree"), -1);
  EXPECT_EQ(t->classOf(1), 0);   // dirt
  EXPECT_EQ(t->classOf(10), 0);  // asphalt
  EXPECT_EQ(t->classOf(3), 1);   // grass
  EXPECT_EQ(t->classOf(0), TerrainClassTable::kNoClass);
  EXPECT_EQ(t->classOf(7), TerrainClassTable::kNoClass);
  EXPECT_EQ(t->classOf(LabelImage::kUnlabelled), TerrainClassTable::kNoClass);

  // Without a colour table: ids only.
  auto ids = parseTerrainClassTable("classes:\n  - {name: road, labels: [4, 5]}\n", "ids.yaml", nullptr);
  ASSERT_TRUE(ids) << ids.error().message;
  EXPECT_EQ(ids->classOf(5), 0);
  EXPECT_EQ(ids->classOf(6), TerrainClassTable::kNoClass);

  // Listed: in a class or in 'ignore' (kUnlabelled is no segmenter's label); the rest is unlisted,
  // an error by default at projection time (latnav features build), unless 'unlisted: ignore'.
  EXPECT_TRUE(t->listed(1));
  EXPECT_TRUE(t->listed(0));  // void, ignored
  EXPECT_TRUE(t->listed(7));   // sky, ignored
  EXPECT_FALSE(t->listed(8));  // in no class, not ignored
  EXPECT_TRUE(t->listed(LabelImage::kUnlabelled));
  EXPECT_FALSE(t->unlistedIgnored());
  EXPECT_EQ(t->source(), "t.yaml");
  EXPECT_FALSE(ids->listed(6));
  auto lenient = parseTerrainClassTable("classes:\n  - {name: road, labels: [4]}\nunlisted: ignore\n", "l.yaml", nullptr);
  ASSERT_TRUE(lenient) << lenient.error().message;
  EXPECT_TRUE(lenient->unlistedIgnored());
}

TEST(TerrainClassTable, StrictKeysAndLabelsWithFileLineAndKeyPath) {
  auto colours = parseColourTable(kSmallTable, "small.txt").value();
  auto expectError = [&](const std::string& yaml, const std::string& part, const ColourTable* vocabulary) {
    auto t = parseTerrainClassTable(yaml, "t.yaml", vocabulary);
    ASSERT_FALSE(t) << yaml;
    EXPECT_TRUE(contains(t.error().message, part)) << t.error().message;
  };
  const std::string ok = "  - name: road\n    labels: [dirt, asphalt]\n  - name: grass\n    labels: [grass]\n";
  expectError("classes:\n" + ok + "ignore: [void, sky]\ncolour: red\n", "t.yaml:7: colour: unknown key 'colour'",
              &colours);
  expectError("classes:\n  - name: road\n    labels: [dirt]\n    cost: 2\n", "t.yaml:4: classes[0].cost: unknown key",
              &colours);
  expectError("classes:\n  - name: road\n    labels: [dirt, tarmac]\n",
              "t.yaml:3: classes[0].labels[1]: expected a label of the colour table (void, dirt, grass, sky, asphalt) "
              "or its id, got 'tarmac'",
              &colours);
  expectError("classes:\n" + ok + "ignore: [void, sky, dirt]\n",
              "t.yaml:6: ignore[2]: label 'dirt' is already in class 'road'", &colours);
  expectError("classes:\n  - name: road\n    labels: [dirt]\n  - name: road\n    labels: [grass]\n",
              "t.yaml:4: classes[1].name: class 'road' appears twice", &colours);
  expectError("classes:\n" + ok, "every label of the colour table must be in a class or in 'ignore'", &colours);
  expectError("classes:\n" + ok, "not listed: void, sky", &colours);
  EXPECT_TRUE(parseTerrainClassTable("classes:\n" + ok + "unlisted: ignore\n", "t.yaml", &colours));
  expectError("classes:\n" + ok + "unlisted: maybe\n", "t.yaml:6: unlisted: expected 'error' or 'ignore', got 'maybe'",
              &colours);
  expectError("ignore: [void]\n", "missing key 'classes'", &colours);
  expectError("classes: []\n", "classes: expected a non-empty list of {name, labels}", &colours);
  expectError("classes:\n  - name: road\n", "classes[0]: missing key 'labels'", &colours);
  expectError("classes:\n  - name: road\n    labels: []\n", "classes[0].labels: expected a non-empty list", &colours);
  expectError("classes:\n  - name: road\n    labels: [99]\n",
              "classes[0].labels[0]: label id 99 is not in the colour table", &colours);
  expectError("classes:\n  - name: road\n    labels: [dirt]\n", "expected a label id in [0, 65534]", nullptr);
  expectError("classes:\n  - name: road\n    labels: [dirt]\n    labels: [grass]\n", "key 'labels' appears twice",
              &colours);
  expectError("classes: [\n", "t.yaml:2: malformed YAML", &colours);
  auto missing = readTerrainClassTable("/nonexistent/classes.yaml", &colours);
  ASSERT_FALSE(missing);
  EXPECT_TRUE(contains(missing.error().message, "/nonexistent/classes.yaml: cannot open")) << missing.error().message;
}

TEST(TerrainClassTable, CreateAndIdentityCheckTheirInput) {
  auto id = TerrainClassTable::identity({"road", "grass", "building"});
  ASSERT_TRUE(id);
  EXPECT_EQ(id->classOf(2), 2);
  EXPECT_EQ(id->classOf(3), TerrainClassTable::kNoClass);
  EXPECT_FALSE(TerrainClassTable::create({}, {}));
  EXPECT_FALSE(TerrainClassTable::create({"a", "a"}, {}));
  EXPECT_FALSE(TerrainClassTable::create({"a"}, {{1, 1}}));
  auto twice = TerrainClassTable::create({"a", "b"}, {{1, 0}, {1, 1}});
  ASSERT_FALSE(twice);
  EXPECT_TRUE(contains(twice.error().message, "label id 1 is mapped to both 'a' and 'b'")) << twice.error().message;
  EXPECT_FALSE(TerrainClassTable::create({"a"}, {{LabelImage::kUnlabelled, 0}}));
}

TEST(Rugd, ColourTableHas25Classes) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the RUGD label images are not available";
  auto t = readColourTable(rugd() + "/RUGD_annotation-colormap.txt");
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->labels.size(), 25u);
  EXPECT_EQ(t->labels.front().name, "void");
  EXPECT_EQ(t->labels.back().name, "picnic-table");
  EXPECT_EQ(t->findId(9)->name, "container/generic-object");
  EXPECT_EQ(t->findName("gravel")->red, 255);
  EXPECT_EQ(t->findName("gravel")->green, 128);
  EXPECT_EQ(t->findName("gravel")->blue, 0);
  auto classes = parseTerrainClassTable(kRugdClasses, "rugd_classes.yaml", &*t);
  ASSERT_TRUE(classes) << classes.error().message;
  EXPECT_EQ(classes->classCount(), 6);
}

// What the three 688 x 550 sample images hold, as this loader counts it (lossless PNGs: exact).
struct RugdExpectation {
  const char* file;
  std::vector<std::pair<const char*, std::size_t>> labels;  //!< the largest labels, pixels
  std::vector<std::size_t> classes;                         //!< pixels per terrain class of kRugdClasses
};

TEST(Rugd, AllThreeImagesDecodeWithUnderOnePercentUnknownPixels) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the RUGD label images are not available";
  auto colours = readColourTable(rugd() + "/RUGD_annotation-colormap.txt").value();
  auto classes = parseTerrainClassTable(kRugdClasses, "rugd_classes.yaml", &colours).value();
  //                                                road    grass  tree    building water obstacle
  const std::vector<RugdExpectation> expected = {
      {"creek_00001.png",
       {{"rock-bed", 119630}, {"tree", 117950}, {"bush", 65155}, {"sky", 34487}, {"grass", 21364}},
       {134459, 21364, 183105, 0, 746, 4239}},
      {"park-1_00001.png",
       {{"concrete", 163863}, {"tree", 115904}, {"sky", 29123}, {"fence", 25007}, {"grass", 19061}},
       {166497, 19061, 115904, 6732, 0, 41083}},
      {"trail-5_00001.png",
       {{"tree", 194984}, {"mulch", 141455}, {"sky", 31636}, {"log", 7545}, {"void", 1}},
       {142218, 2016, 202529, 0, 0, 0}},
  };
  for (const auto& e : expected) {
    SCOPED_TRACE(e.file);
    auto read = readColourLabelImage(rugd() + "/" + e.file, colours);
    ASSERT_TRUE(read) << read.error().message;
    const LabelImage& img = read->image;
    ASSERT_EQ(img.width, 688);
    ASSERT_EQ(img.height, 550);
    // Every pixel's colour is in the colour map (0 unknown found; the bound leaves the margin).
    const double unknownFraction = static_cast<double>(read->unknownPixels) / static_cast<double>(img.ids.size());
    EXPECT_LT(unknownFraction, 0.01);
    EXPECT_EQ(read->unknownPixels, 0u);
    EXPECT_EQ(read->unknownColours, 0u);
    std::map<std::uint16_t, std::size_t> histogram;
    for (std::uint16_t id : img.ids) ++histogram[id];
    std::size_t total = 0;
    for (const auto& [id, n] : histogram) total += n;
    EXPECT_EQ(total, 688u * 550u);
    for (const auto& [name, n] : e.labels) EXPECT_EQ(histogram[colours.findName(name)->id], n) << name;
    std::vector<std::size_t> perClass(static_cast<std::size_t>(classes.classCount()), 0);
    for (const auto& [id, n] : histogram)
      if (classes.classOf(id) != TerrainClassTable::kNoClass) perClass[classes.classOf(id)] += n;
    EXPECT_EQ(perClass, e.classes);
  }
}

}  // namespace
}  // namespace latnav::perception
