#include "latnav/io/LayerStack.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "latnav/core/Version.hpp"
#include "latnav/io/RosMap.hpp"

namespace latnav::io {
namespace {

namespace fs = std::filesystem;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::uint32_t bits(float f) {
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

float fromBits(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::set<std::string> listing(const fs::path& folder) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(folder)) out.insert(e.path().filename().string());
  return out;
}

//! Cell-for-cell equality of the float bits; NaN must also read as NaN.
void expectBitExact(const core::Grid<float>& expected, const core::Grid<float>& actual, const std::string& what) {
  ASSERT_EQ(expected.geometry(), actual.geometry()) << what;
  ASSERT_EQ(expected.size(), actual.size()) << what;
  EXPECT_EQ(std::memcmp(expected.data(), actual.data(), expected.size() * sizeof(float)), 0) << what;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    ASSERT_EQ(bits(expected[i]), bits(actual[i])) << what << " cell " << i;
    if (std::isnan(expected[i])) {
      ASSERT_TRUE(std::isnan(actual[i])) << what << " cell " << i;
    }
  }
}

class LayerStackTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() / ("latnav_layerstack_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  //! A 120 x 50 stack with "road" (costs with +inf), "grass" and "label".
  LayerStack sample() const {
    LayerStack s(geometry_);
    core::Grid<float> road(geometry_, 1.0f), grass(geometry_, 0.25f), label(geometry_, 0.0f);
    for (int y = 0; y < geometry_.height; ++y)
      for (int x = 0; x < geometry_.width; ++x) {
        road(x, y) = (x == 7) ? kInf : 0.5f + 0.001f * static_cast<float>(x + 1000 * y);
        label(x, y) = static_cast<float>((x / 10) % 4);
      }
    grass(3, 4) = kNaN;
    EXPECT_TRUE(s.add({"road", "cost", "cost/m"}, road));
    EXPECT_TRUE(s.add({"grass", "feature", "1"}, grass));
    EXPECT_TRUE(s.add({"label", "label", ""}, label));
    s.metadata["source"] = "unit test";
    return s;
  }

  //! Writes sample() to a stack folder, applies `edit` to its index text, and reads it back.
  core::Expected<LayerStack> readEdited(const std::string& from, const std::string& to) {
    const fs::path dir = root_ / "edited";
    EXPECT_TRUE(writeLayerStack(sample(), dir.string()));
    std::string text = slurp(dir / "index.yaml");
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the index:\n" << text;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    spit(dir / "index.yaml", text);
    return readLayerStack(dir.string());
  }

  fs::path root_;
  core::GridGeometry geometry_{120, 50, 0.05, {-12.345678901234567, 3.0000000000000004}};
};

#define EXPECT_ERROR_HAS(result, text)                                                                \
  do {                                                                                                \
    const auto& r_ = (result);                                                                        \
    ASSERT_FALSE(r_) << "expected an error containing: " << (text);                                   \
    EXPECT_NE(r_.error().message.find(text), std::string::npos) << "message: " << r_.error().message; \
  } while (0)

TEST_F(LayerStackTest, RoundTripIsBitExactForEveryFloat) {
  const core::GridGeometry g{37, 23, 0.05, {-12.345678901234567, 1e-300}};
  std::mt19937 rng(20240611);
  core::Grid<float> anyBits(g), uniform(g), specials(g, 0.0f);
  for (std::size_t i = 0; i < anyBits.size(); ++i) anyBits[i] = fromBits(rng());  // every class, NaN payloads too
  std::uniform_real_distribution<float> u(-1000.0f, 1000.0f);
  for (std::size_t i = 0; i < uniform.size(); ++i) uniform[i] = u(rng);
  const float special[] = {kNaN,
                           kInf,
                           -kInf,
                           std::numeric_limits<float>::denorm_min(),
                           -std::numeric_limits<float>::denorm_min(),
                           fromBits(0x007fffffu),  // largest denormal
                           std::numeric_limits<float>::min(),
                           std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::lowest(),
                           -0.0f,
                           0.1f,
                           1.0f / 3.0f,
                           16777217.0f,
                           fromBits(0x7fc12345u) /* NaN with a payload */,
                           -kNaN};
  for (std::size_t i = 0; i < specials.size(); ++i) specials[i] = special[i % std::size(special)];

  LayerStack s(g);
  ASSERT_TRUE(s.add({"any_bits", "feature", "1"}, anyBits));
  ASSERT_TRUE(s.add({"uniform", "cost", "cost/m"}, uniform));
  ASSERT_TRUE(s.add({"specials", "cost", "cost/m"}, specials));
  s.metadata = {{"source", "synthetic"},    {"empty", ""},
                {"looks_null", "~"},        {"looks_bool", "true"},
                {"number", "0.1"},          {"colon", "a: b"},
                {"lines", "one\ntwo"},      {"unicode", "Gelände"},
                {"spaces", "  padded  "},   {"quote", "it's \"quoted\""},
                {"#hash", "#not a comment"}};
  const fs::path dir = root_ / "stack";
  ASSERT_TRUE(writeLayerStack(s, dir.string()));

  auto back = readLayerStack(dir.string());
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->geometry(), g);  // exact doubles, not a rounded print
  EXPECT_EQ(back->geometry().origin.y, 1e-300);
  EXPECT_EQ(back->metadata, s.metadata);
  ASSERT_EQ(back->size(), 3u);
  const char* order[] = {"any_bits", "uniform", "specials"};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(back->layers()[i].name, order[i]);
    EXPECT_EQ(back->layers()[i].type, s.layers()[i].type);
    EXPECT_EQ(back->layers()[i].units, s.layers()[i].units);
    ASSERT_NE(back->find(order[i]), nullptr);
    expectBitExact(*s.find(order[i]), *back->find(order[i]), order[i]);
  }
  EXPECT_TRUE(std::isnan((*back->find("specials"))[0]));
  EXPECT_EQ((*back->find("specials"))[1], kInf);
  EXPECT_EQ((*back->find("specials"))[2], -kInf);
  EXPECT_EQ((*back->find("specials"))[3], std::numeric_limits<float>::denorm_min());
}

TEST_F(LayerStackTest, IndexNamesFormatVersionAndGeometry) {
  const fs::path dir = root_ / "stack";
  ASSERT_TRUE(writeLayerStack(sample(), dir.string()));
  EXPECT_EQ(listing(dir), (std::set<std::string>{"index.yaml", "road.tiff", "grass.tiff", "label.tiff"}));
  const std::string text = slurp(dir / "index.yaml");
  EXPECT_NE(text.find("format: latnav_layer_stack\n"), std::string::npos) << text;
  EXPECT_NE(text.find("format_version: " + std::to_string(kFormatVersion) + "\n"), std::string::npos) << text;
  EXPECT_NE(text.find(std::string("latnav_version: ") + kVersion), std::string::npos) << text;
  EXPECT_NE(text.find("resolution: 0.05\n"), std::string::npos) << text;  // shortest exact text
  EXPECT_NE(text.find("origin: [-12.345678901234567, 3.0000000000000004]"), std::string::npos) << text;
  EXPECT_NE(text.find("file: road.tiff"), std::string::npos) << text;
}

TEST_F(LayerStackTest, FirstTiffRowIsTheTopOfTheMap) {
  core::Grid<float> g(geometry_, 0.0f);
  g(0, geometry_.height - 1) = 7.5f;  // top-left of the map
  g(5, 0) = -2.25f;                   // bottom row
  g(geometry_.width - 1, geometry_.height - 1) = kInf;
  auto s = LayerStack::fromGrid("road", "cost", "cost/m", g);
  ASSERT_TRUE(s) << s.error().message;
  const fs::path dir = root_ / "stack";
  ASSERT_TRUE(writeLayerStack(*s, dir.string()));

  const cv::Mat img = cv::imread((dir / "road.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.type(), CV_32FC1);
  EXPECT_EQ(img.cols, geometry_.width);
  EXPECT_EQ(img.rows, geometry_.height);
  EXPECT_EQ(img.at<float>(0, 0), 7.5f);
  EXPECT_EQ(img.at<float>(0, geometry_.width - 1), kInf);
  EXPECT_EQ(img.at<float>(geometry_.height - 1, 5), -2.25f);
  EXPECT_EQ(img.at<float>(geometry_.height - 1, 0), 0.0f);
}

TEST_F(LayerStackTest, ReadsFromTheIndexFileAndAcceptsATrailingSlash) {
  ASSERT_TRUE(writeLayerStack(sample(), (root_ / "stack/").string()));
  auto a = readLayerStack((root_ / "stack" / "index.yaml").string());
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a->size(), 3u);
  EXPECT_EQ(a->metadata.at("source"), "unit test");
  expectBitExact(*sample().find("road"), *a->find("road"), "road");
}

TEST_F(LayerStackTest, EmptyStackKeepsGeometryAndMetadata) {
  LayerStack s(geometry_);
  s.metadata["world"] = "depot";
  ASSERT_TRUE(writeLayerStack(s, (root_ / "empty").string()));
  auto back = readLayerStack((root_ / "empty").string());
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->size(), 0u);
  EXPECT_EQ(back->geometry(), geometry_);
  EXPECT_EQ(back->metadata, s.metadata);
}

// Issue 19: what readLayerStack would refuse (past core::kMaxGridCells) is not written either. A
// stack without layers has a geometry and no values, so nothing large is allocated here.
TEST_F(LayerStackTest, AStackPastTheCellLimitIsNotWritten) {
  LayerStack huge(core::GridGeometry{32000, 32000, 0.05, {0.0, 0.0}});
  const auto s = writeLayerStack(huge, (root_ / "huge").string());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, (root_ / "huge").string() +
                                   ": stack geometry: 32000 x 32000 cells, more than the limit of 200000000 (762 "
                                   "MiB per layer)");
  EXPECT_FALSE(fs::exists(root_ / "huge"));
}

TEST_F(LayerStackTest, OverwriteLeavesOnlyTheNewContentAndNoTemporaryFolders) {
  const fs::path dir = root_ / "stack";
  ASSERT_TRUE(writeLayerStack(sample(), dir.string()));
  spit(dir / "stray.txt", "left by a user");  // belongs to the old stack: must go with it

  core::Grid<float> c(geometry_, 42.0f);
  c(1, 1) = kNaN;
  auto next = LayerStack::fromGrid("c", "binary", "1", c);
  ASSERT_TRUE(next);
  next->metadata["generation"] = "2";
  ASSERT_TRUE(writeLayerStack(*next, dir.string()));

  EXPECT_EQ(listing(dir), (std::set<std::string>{"index.yaml", "c.tiff"}));
  EXPECT_EQ(listing(root_), (std::set<std::string>{"stack"}));  // no .stack.tmp-* or .stack.old-*
  auto back = readLayerStack(dir.string());
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->size(), 1u);
  EXPECT_FALSE(back->has("road"));
  EXPECT_EQ(back->metadata, next->metadata);
  expectBitExact(c, *back->find("c"), "c");

  // A third write, on top of the second, for the exchange of two existing folders again.
  ASSERT_TRUE(writeLayerStack(sample(), dir.string()));
  EXPECT_EQ(listing(root_), (std::set<std::string>{"stack"}));
  EXPECT_EQ(listing(dir), (std::set<std::string>{"index.yaml", "road.tiff", "grass.tiff", "label.tiff"}));
}

TEST_F(LayerStackTest, ReadersDuringOverwritesSeeOneWholeStack) {
  // Two stacks that differ in every layer and in the metadata; a read must never mix them.
  const auto make = [&](float v, const char* generation) {
    LayerStack s(geometry_);
    EXPECT_TRUE(s.add({"v", "cost", "cost/m"}, core::Grid<float>(geometry_, v)));
    EXPECT_TRUE(s.add({"w", "feature", "1"}, core::Grid<float>(geometry_, -v)));
    s.metadata["generation"] = generation;
    return s;
  };
  const LayerStack a = make(1.0f, "a"), b = make(2.0f, "b");
  const fs::path dir = root_ / "stack";
  ASSERT_TRUE(writeLayerStack(a, dir.string()));
  std::atomic<bool> done{false};
  std::atomic<int> writeFailures{0};
  std::thread writer([&] {
    for (int i = 0; i < 40; ++i)
      if (!writeLayerStack(i % 2 ? a : b, dir.string())) ++writeFailures;
    done = true;
  });
  int reads = 0, consistent = 0;
  std::vector<std::string> failures;
  while (!done || reads == 0) {
    auto r = readLayerStack(dir.string());
    ++reads;
    if (!r) {
      failures.push_back(r.error().message);
      continue;
    }
    const float v = r->metadata.at("generation") == "a" ? 1.0f : 2.0f;
    bool same = r->size() == 2;
    for (std::size_t i = 0; same && i < r->find("v")->size(); ++i)
      same = (*r->find("v"))[i] == v && (*r->find("w"))[i] == -v;
    consistent += same ? 1 : 0;
    EXPECT_TRUE(same) << "read " << reads << " mixed two stacks";
  }
  writer.join();
  EXPECT_EQ(writeFailures, 0);
  EXPECT_GT(consistent, 0);
  // Where the file system cannot exchange two folders atomically, a read can fall in the moment
  // between the two renames; a read that keeps losing the race says so. Nothing else may fail.
  for (const std::string& m : failures)
    EXPECT_TRUE(m.find("was replaced") != std::string::npos || m.find("no such layer stack") != std::string::npos ||
                m.find("cannot open layer stack folder") != std::string::npos)
        << m;
  EXPECT_EQ(listing(root_), (std::set<std::string>{"stack"}));
  EXPECT_TRUE(readLayerStack(dir.string()));
}

TEST_F(LayerStackTest, WriteIntoAnEmptyFolderAndThroughMissingParents) {
  fs::create_directories(root_ / "made");
  EXPECT_TRUE(writeLayerStack(sample(), (root_ / "made").string()));
  EXPECT_TRUE(readLayerStack((root_ / "made").string()));
  EXPECT_TRUE(writeLayerStack(sample(), (root_ / "a" / "b" / "c").string()));
  EXPECT_TRUE(readLayerStack((root_ / "a" / "b" / "c").string()));
}

TEST_F(LayerStackTest, RefusesToReplaceSomethingThatIsNotAStack) {
  fs::create_directories(root_ / "home");
  spit(root_ / "home" / "thesis.tex", "precious");
  EXPECT_ERROR_HAS(writeLayerStack(sample(), (root_ / "home").string()), "is not a layer stack; not replacing it");
  EXPECT_EQ(slurp(root_ / "home" / "thesis.tex"), "precious");
  spit(root_ / "plain_file", "x");
  EXPECT_ERROR_HAS(writeLayerStack(sample(), (root_ / "plain_file").string()), "exists and is not a folder");
  EXPECT_EQ(listing(root_), (std::set<std::string>{"home", "plain_file"}));  // no temporaries left
}

TEST_F(LayerStackTest, FileNamesAreSafeAndUniqueIgnoringCase) {
  LayerStack s(geometry_);
  const std::vector<std::string> names = {"road",    "Road",    "../../etc/passwd", "a/b",   "a_b",
                                          ".hidden", "Gelände", "x.tiff",           "index", std::string(200, 'z'),
                                          "road_2"};
  for (std::size_t i = 0; i < names.size(); ++i)
    ASSERT_TRUE(s.add({names[i], "feature", "1"}, core::Grid<float>(geometry_, static_cast<float>(i))));
  const std::vector<std::string> files = layerFileNames(s);
  ASSERT_EQ(files.size(), names.size());
  std::set<std::string> lowered;
  for (const std::string& f : files) {
    EXPECT_EQ(f.find('/'), std::string::npos) << f;
    EXPECT_NE(f.front(), '.') << f;
    EXPECT_EQ(f.substr(f.size() - 5), ".tiff") << f;
    EXPECT_LE(f.size(), 64u + 8u) << f;
    std::string l = f;
    for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    EXPECT_TRUE(lowered.insert(l).second) << "clash: " << f;
  }
  EXPECT_EQ(files[0], "road.tiff");
  EXPECT_EQ(files[1], "Road_2.tiff");
  EXPECT_EQ(files[10], "road_2_2.tiff");

  const fs::path dir = root_ / "stack";
  ASSERT_TRUE(writeLayerStack(s, dir.string()));
  EXPECT_EQ(listing(root_), (std::set<std::string>{"stack"}));  // nothing escaped the folder
  auto back = readLayerStack(dir.string());
  ASSERT_TRUE(back) << back.error().message;
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(back->layers()[i].name, names[i]);
    ASSERT_NE(back->find(names[i]), nullptr) << names[i];
    EXPECT_EQ((*back->find(names[i]))[0], static_cast<float>(i)) << names[i];
  }
}

TEST_F(LayerStackTest, AddRejectsDuplicatesMismatchesAndEmptyNames) {
  LayerStack s = sample();
  EXPECT_ERROR_HAS(s.add({"road", "cost", "cost/m"}, core::Grid<float>(geometry_)),
                   "layer 'road' is already in the stack (layers: road, grass, label)");
  core::GridGeometry other = geometry_;
  other.width = 100;
  EXPECT_ERROR_HAS(s.add({"small", "cost", "cost/m"}, core::Grid<float>(other)),
                   "layer 'small': values are 100 x 50 cells at 0.05 m/cell, origin (-12.345678901234567, "
                   "3.0000000000000004); the stack is 120 x 50 cells at 0.05 m/cell");
  other = geometry_;
  other.resolution_m = 0.1;
  EXPECT_ERROR_HAS(s.add({"coarse", "cost", "cost/m"}, core::Grid<float>(other)), "at 0.1 m/cell");
  EXPECT_ERROR_HAS(s.add({"", "cost", "cost/m"}, core::Grid<float>(geometry_)), "needs a name");
  EXPECT_ERROR_HAS(s.add({"t", "", "cost/m"}, core::Grid<float>(geometry_)), "needs a type");
  EXPECT_EQ(s.size(), 3u);
  EXPECT_TRUE(s.has("grass"));
  EXPECT_FALSE(s.has("small"));
  EXPECT_EQ(s.find("small"), nullptr);
}

TEST_F(LayerStackTest, WriteRejectsAGridResizedInPlaceAndBadGeometry) {
  LayerStack s = sample();
  core::GridGeometry other = geometry_;
  other.height = 10;
  *s.find("grass") = core::Grid<float>(other);
  EXPECT_ERROR_HAS(writeLayerStack(s, (root_ / "stack").string()), "layer 'grass': values are 120 x 10 cells");
  EXPECT_ERROR_HAS(writeLayerStack(LayerStack(core::GridGeometry{0, 5, 0.1, {}}), (root_ / "z").string()),
                   "expected at least 1 x 1 cells");
  EXPECT_ERROR_HAS(writeLayerStack(LayerStack(core::GridGeometry{5, 5, -0.1, {}}), (root_ / "z").string()),
                   "expected a finite resolution > 0 m/cell");
  EXPECT_TRUE(listing(root_).empty());
}

TEST_F(LayerStackTest, IndexErrorsNameFileLineKeyAndValues) {
  const std::string index = (root_ / "edited" / "index.yaml").string();
  // Unknown keys, at the top and in a layer.
  auto r = readEdited("metadata:", "colour: red\nmetadata:");
  EXPECT_ERROR_HAS(r, "unknown key 'colour'");
  EXPECT_ERROR_HAS(r, index + ":");
  EXPECT_ERROR_HAS(readEdited("    file: road.tiff", "    file: road.tiff\n    scale: 2"),
                   "layers[0].scale: unknown key 'scale'");
  EXPECT_ERROR_HAS(readEdited("  width: 120", "  width: 120\n  depth: 3"), "geometry.depth: unknown key 'depth'");
  // Missing keys.
  EXPECT_ERROR_HAS(readEdited(std::string("latnav_version: ") + kVersion + "\n", ""), "missing key 'latnav_version'");
  EXPECT_ERROR_HAS(readEdited("  width: 120\n", ""), "missing key 'width'");
  EXPECT_ERROR_HAS(readEdited("    units: cost/m\n", ""), "layers[0]: missing key 'units'");
  // Format and version.
  EXPECT_ERROR_HAS(readEdited("format: latnav_layer_stack", "format: grid_map"),
                   "format: expected 'latnav_layer_stack', got 'grid_map'");
  EXPECT_ERROR_HAS(readEdited("format_version: 1", "format_version: 2\nnew_key_of_v2: 1"),
                   "format_version: version 2 is newer than this latnav supports (1");
  EXPECT_ERROR_HAS(readEdited("format_version: 1", "format_version: one"),
                   "format_version: expected an integer >= 1, got 'one'");
  // Values.
  EXPECT_ERROR_HAS(readEdited("  width: 120", "  width: abc"),
                   "geometry.width: expected an integer number of cells >= 1, got 'abc'");
  EXPECT_ERROR_HAS(readEdited("  width: 120", "  width: 12.5"), "got '12.5'");
  EXPECT_ERROR_HAS(readEdited("  resolution: 0.05", "  resolution: 0"),
                   "geometry.resolution: expected a resolution in m/cell in (0, 1000], got '0'");
  EXPECT_ERROR_HAS(readEdited("  resolution: 0.05", "  resolution: -0.05"), "got '-0.05'");
  EXPECT_ERROR_HAS(readEdited("  resolution: 0.05", "  resolution: .nan"), "got '.nan'");
  EXPECT_ERROR_HAS(readEdited("  origin: [-12.345678901234567, 3.0000000000000004]", "  origin: [1, 2, 3]"),
                   "geometry.origin: expected [x, y] in metres, 2 finite numbers");
  EXPECT_ERROR_HAS(readEdited("  - name: road", "  - name: grass"), "layer 'grass' appears twice");
  EXPECT_ERROR_HAS(readEdited("    file: road.tiff", "    file: ../road.tiff"),
                   "layers[0].file: expected a file name inside the stack folder, got '../road.tiff'");
  EXPECT_ERROR_HAS(readEdited("    file: grass.tiff", "    file: road.tiff"), "file 'road.tiff' is already used");
  EXPECT_ERROR_HAS(readEdited("  width: 120", "  width: 120\n  width: 121"), "key 'geometry.width' appears twice");
  // Broken YAML.
  EXPECT_ERROR_HAS(readEdited("geometry:", "geometry: {"), "malformed YAML");
}

TEST_F(LayerStackTest, AcceptsAHandWrittenIndexWithoutMetadata) {
  const fs::path dir = root_ / "hand";
  fs::create_directories(dir);
  cv::Mat top(2, 3, CV_32FC1, cv::Scalar(0.0));
  top.at<float>(0, 2) = 9.0f;  // first row = top: cell (x=2, y=1)
  ASSERT_TRUE(cv::imwrite((dir / "r.tiff").string(), top));
  const std::string head =
      "format: latnav_layer_stack\nformat_version: 1\nlatnav_version: 0.0.1\n"
      "geometry: {width: 3, height: 2, resolution: 0.5, origin: [0, 0]}\n";
  spit(dir / "index.yaml", head + "layers:\n  - {name: road, type: cost, units: cost/m, file: r.tiff}\n");
  auto a = readLayerStack(dir.string());
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_TRUE(a->metadata.empty());
  EXPECT_EQ((*a->find("road"))(2, 1), 9.0f);
  EXPECT_EQ((*a->find("road"))(2, 0), 0.0f);

  spit(dir / "index.yaml", head + "layers: []\nmetadata:\n");
  auto b = readLayerStack(dir.string());
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b->size(), 0u);

  spit(dir / "index.yaml", head + "layers: 3\n");
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "layers: expected a list of {name, type, units, file}, got '3'");
  spit(dir / "index.yaml", head + "layers: []\nmetadata: [a, b]\n");
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "metadata: expected a mapping of keys to text values");
  spit(dir / "index.yaml", head + "layers: []\nmetadata: {a: [1, 2]}\n");
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "metadata: expected text keys and values, got 'a: [1, 2]'");
  spit(dir / "index.yaml", "- just\n- a list\n");
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "expected a YAML mapping with format");
}

TEST_F(LayerStackTest, LayerFileErrorsNameTheLayerAndFile) {
  const fs::path dir = root_ / "stack";
  const auto fresh = [&] {
    fs::remove_all(dir);
    EXPECT_TRUE(writeLayerStack(sample(), dir.string()));
  };
  fresh();
  fs::remove(dir / "road.tiff");
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "layer 'road': file road.tiff is missing");

  fresh();  // a TIFF of another size
  ASSERT_TRUE(cv::imwrite((dir / "road.tiff").string(), cv::Mat(50, 100, CV_32FC1, cv::Scalar(1.0))));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "layer 'road': file road.tiff is 100 x 50, the index says 120 x 50");

  fresh();  // 8-bit
  ASSERT_TRUE(cv::imwrite((dir / "grass.tiff").string(), cv::Mat(50, 120, CV_8UC1, cv::Scalar(3))));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()),
                   "layer 'grass': file grass.tiff holds 8-bit unsigned, 1 channel; expected 32-bit float, 1 channel");

  fresh();  // three channels
  ASSERT_TRUE(cv::imwrite((dir / "label.tiff").string(), cv::Mat(50, 120, CV_32FC3, cv::Scalar(1, 2, 3))));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "file label.tiff holds 32-bit float, 3 channels");

  fresh();  // 64-bit float
  ASSERT_TRUE(cv::imwrite((dir / "label.tiff").string(), cv::Mat(50, 120, CV_64FC1, cv::Scalar(1))));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "file label.tiff holds 64-bit float, 1 channel");

  fresh();  // a PNG under a .tiff name
  std::vector<unsigned char> png;
  ASSERT_TRUE(cv::imencode(".png", cv::Mat(50, 120, CV_8UC1, cv::Scalar(0)), png));
  spit(dir / "road.tiff", std::string(png.begin(), png.end()));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "layer 'road': file road.tiff is not a TIFF");

  fresh();  // truncated
  const std::string whole = slurp(dir / "road.tiff");
  spit(dir / "road.tiff", whole.substr(0, 16));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "layer 'road': file road.tiff: cannot decode the TIFF");

  fresh();
  fs::remove(dir / "index.yaml");
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "cannot read layer stack index");
  EXPECT_ERROR_HAS(readLayerStack((root_ / "nowhere").string()), "no such layer stack");
}

//! A little-endian float TIFF whose header says width x height but which holds 4 pixels: what
//! fuzz/corpus/layer_stack/regression-huge-tiff-header carries.
std::string tiffClaiming(std::uint32_t width, std::uint32_t height) {
  std::string t = std::string("II*\0", 4) + std::string("\x08\0\0\0", 4);
  const auto put = [&](std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) t += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  const std::uint16_t kShort = 3, kLong = 4;
  const std::uint32_t kStrip = 8 + 2 + 10 * 12 + 4;  // the strip follows the directory
  const std::vector<std::array<std::uint32_t, 3>> entries = {
      {256, kLong, width},  {257, kLong, height}, {258, kShort, 32},    {259, kShort, 1}, {262, kShort, 1},
      {273, kLong, kStrip}, {277, kShort, 1},     {278, kLong, height}, {279, kLong, 16}, {339, kShort, 3}};
  put(entries.size(), 2);
  for (const auto& [tag, type, value] : entries) {
    put(tag, 2);
    put(type, 2);
    put(1, 4);  // one value
    put(value, 4);
  }
  put(0, 4);                     // no next directory
  t += std::string(16, '\x3f');  // 4 floats
  return t;
}

TEST_F(LayerStackTest, TiffHeaderSizeIsCheckedAgainstTheIndexBeforeDecoding) {
  // Found by fuzz_layer_stack: a header claiming 32000 x 32000 made OpenCV allocate 4 GB before
  // reading a pixel (libFuzzer: out-of-memory); now the header's size is compared with the index first.
  const fs::path dir = root_ / "stack";
  ASSERT_TRUE(writeLayerStack(sample(), dir.string()));
  spit(dir / "road.tiff", tiffClaiming(32000, 32000));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()),
                   "layer 'road': file road.tiff is 32000 x 32000, the index says 120 x 50");
  // A header without ImageWidth / ImageLength, or with a directory past the end of the file.
  std::string noSize = tiffClaiming(120, 50);
  noSize[11] = '\x02';  // tags 256 and 257 (ImageWidth, ImageLength) become 512 and 513
  noSize[23] = '\x02';
  spit(dir / "road.tiff", noSize);
  EXPECT_ERROR_HAS(readLayerStack(dir.string()),
                   "layer 'road': file road.tiff: cannot decode the TIFF (its header is truncated or gives no "
                   "ImageWidth and ImageLength)");
  spit(dir / "road.tiff", tiffClaiming(120, 50).substr(0, 20));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "layer 'road': file road.tiff: cannot decode the TIFF (its header");
  // An index whose geometry is past the limit of cells (a corrupted width or height) is refused
  // before any TIFF is read.
  EXPECT_ERROR_HAS(readEdited("  width: 120", "  width: 5000000"),
                   "geometry: 5000000 x 50 cells, more than the limit of 200000000 (762 MiB per layer)");
  // A header that agrees with the index is decoded as before (here: too few pixels for 120 x 50).
  spit(dir / "road.tiff", tiffClaiming(120, 50));
  EXPECT_ERROR_HAS(readLayerStack(dir.string()), "layer 'road': file road.tiff: cannot decode the TIFF");
}

TEST_F(LayerStackTest, FromRosMapKeepsUnknownAsNaN) {
  RosMap m;
  m.occupancy = core::Grid<float>(core::GridGeometry{4, 3, 0.1, {-1.0, -0.5}}, 0.0f);
  m.occupancy(0, 0) = 1.0f;
  m.occupancy(1, 2) = kNaN;
  m.yamlPath = "maps/office.yaml";
  auto s = layerStackFromRosMap(m);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_EQ(s->size(), 1u);
  EXPECT_EQ(s->layers()[0].name, "occupancy");
  EXPECT_EQ(s->layers()[0].type, "occupancy");
  EXPECT_EQ(s->layers()[0].units, "1");
  EXPECT_EQ(s->geometry(), m.occupancy.geometry());
  EXPECT_EQ(s->metadata.at("source"), "maps/office.yaml");
  EXPECT_EQ(s->metadata.at("ros_mode"), "trinary");
  EXPECT_EQ(s->metadata.at("occupied_thresh"), "0.65");

  ASSERT_TRUE(writeLayerStack(*s, (root_ / "office").string()));
  auto back = readLayerStack((root_ / "office").string());
  ASSERT_TRUE(back) << back.error().message;
  expectBitExact(m.occupancy, *back->find("occupancy"), "occupancy");
  EXPECT_TRUE(std::isnan((*back->find("occupancy"))(1, 2)));
}

}  // namespace
}  // namespace latnav::io
