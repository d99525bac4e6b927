#include "latnav/io/RosMap.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

namespace latnav::io {
namespace {

std::string data() {
  const char* d = std::getenv("LATNAV_DATA");
  return d ? d : "";
}

void expectCounts(const std::string& yaml, std::size_t occ, std::size_t fre, std::size_t unk, int w, int h) {
  auto map = readRosMap(data() + "/maps/" + yaml);
  ASSERT_TRUE(map) << map.error().message;
  EXPECT_EQ(map->occupancy.width(), w);
  EXPECT_EQ(map->occupancy.height(), h);
  std::size_t o, f, u;
  map->countTrinary(o, f, u);
  EXPECT_EQ(o, occ);
  EXPECT_EQ(f, fre);
  EXPECT_EQ(u, unk);
}

TEST(RosMap, RealMapsGiveTheirPublishedTrinaryCounts) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset";
  // The office YAML names an absolute path from another machine: the loader falls back to the
  // YAML's own folder.
  expectCounts("map_office_raw.yaml", 4596, 57377, 85483, 384, 384);
  expectCounts("willow-2010-02-18-0.10.yaml", 544, 109207, 234377, 566, 608);
  expectCounts("depot.yaml", 5947, 179481, 0, 604, 307);
}

TEST(RosMap, OriginAndRowOrder) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset";
  auto map = readRosMap(data() + "/maps/map_office_raw.yaml");
  ASSERT_TRUE(map);
  EXPECT_DOUBLE_EQ(map->occupancy.geometry().origin.x, -10.0);
  EXPECT_DOUBLE_EQ(map->occupancy.geometry().resolution_m, 0.05);
  auto costs = map->toCostGrid({});
  std::size_t lethal = 0;
  for (float c : costs.values()) lethal += std::isinf(c) ? 1 : 0;
  EXPECT_EQ(lethal, 4596u);
}

TEST(RosMap, BadFilesNameKeyAndValue) {
  const auto dir = std::filesystem::temp_directory_path() / "latnav_rosmap_test";
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  auto r1 = readRosMap(write("a.yaml", "image: x.pgm\nresolution: -1\norigin: [0, 0, 0]\n"));
  ASSERT_FALSE(r1);
  EXPECT_NE(r1.error().message.find("key 'resolution': expected > 0, got -1"), std::string::npos) << r1.error().message;
  auto r2 = readRosMap(write("b.yaml", "image: x.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfoo: 1\n"));
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.error().message.find(":4: unknown key 'foo'"), std::string::npos) << r2.error().message;
  auto r3 = readRosMap(write("c.yaml", "image: missing.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n"));
  ASSERT_FALSE(r3);
  EXPECT_NE(r3.error().message.find("'missing.pgm' not found"), std::string::npos) << r3.error().message;
  auto r4 = readRosMap(write("d.yaml", "image: x.pgm\nresolution: abc\norigin: [0, 0, 0]\n"));
  ASSERT_FALSE(r4);
  EXPECT_NE(r4.error().message.find(":2: key 'resolution': expected a resolution in m/cell > 0, got 'abc'"),
            std::string::npos)
      << r4.error().message;
  // Issue 19 (scripts/mutate-cli.py): a NaN yaw was taken as 0.
  auto r5 = readRosMap(write("e.yaml", "image: x.pgm\nresolution: 0.1\norigin: [0, 0, .nan]\n"));
  ASSERT_FALSE(r5);
  EXPECT_NE(r5.error().message.find("e.yaml: key 'origin': a rotated map (yaw nan) is not supported; expected yaw 0"),
            std::string::npos)
      << r5.error().message;
}

// Found by CI's fuzzing stage (fuzz/corpus/ros_map/regression-*.yaml): a key that is not a name
// (`~`, a null; `? [a, b]`, a list; `!tag: [...]`, whose tag swallows the colon, a list) threw YAML::TypedBadConversion out of readRosMap; now it is an error naming the line.
TEST(RosMap, AKeyThatIsNotANameIsAnError) {
  const auto dir = std::filesystem::temp_directory_path() / ("latnav_rosmap_keys_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  auto nullKey = readRosMap(write("null.yaml", "image: map.pgm\nresolution: 0.1\n~: [0, 0, 0]\n"));
  ASSERT_FALSE(nullKey);
  EXPECT_NE(nullKey.error().message.find("null.yaml:3: expected a key name (image, resolution, origin, ...), got a null"),
            std::string::npos)
      << nullKey.error().message;
  auto listKey = readRosMap(write("list.yaml", "image: map.pgm\nresolution: 0.1\n? [a, b]\n: 1\norigin: [0, 0, 0]\n"));
  ASSERT_FALSE(listKey);
  EXPECT_NE(listKey.error().message.find("list.yaml:3: expected a key name (image, resolution, origin, ...), got a list"),
            std::string::npos)
      << listKey.error().message;
  std::filesystem::remove_all(dir);
}

// Issue 19 (fuzzing): an `image:` that is a folder (here one ending in '/', whose fallback is the
// YAML's own folder) threw std::ios_base::failure out of readRosMap; now it is an error naming
// the key.
TEST(RosMap, AnImageThatIsAFolderIsAnError) {
  const auto dir = std::filesystem::temp_directory_path() / ("latnav_rosmap_folder_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "maps");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::string a = write("a.yaml", "image: maps\nresolution: 0.1\norigin: [0, 0, 0]\n");
  auto folder = readRosMap(a);
  ASSERT_FALSE(folder);
  EXPECT_EQ(folder.error().message, a + ": key 'image': 'maps' is " + (dir / "maps").string() +
                                        ", which is not a file (expected a PGM or PNG image file)");
  const std::string b = write("b.yaml", "image: elsewhere/\nresolution: 0.1\norigin: [0, 0, 0]\n");
  auto fallback = readRosMap(b);
  ASSERT_FALSE(fallback);
  EXPECT_NE(fallback.error().message.find(b + ": key 'image': 'elsewhere/' is "), std::string::npos)
      << fallback.error().message;
  EXPECT_NE(fallback.error().message.find(", which is not a file (expected a PGM or PNG image file)"),
            std::string::npos)
      << fallback.error().message;
  std::filesystem::remove_all(dir);
}

TEST(RosMap, WriteReadRoundTrip) {
  core::Grid<float> occ(core::GridGeometry{5, 3, 0.2, {1.0, -2.0}}, 0.0f);
  occ(1, 0) = 1.0f;
  occ(4, 2) = std::nanf("");
  const auto path = (std::filesystem::temp_directory_path() / "latnav_rt.yaml").string();
  ASSERT_TRUE(writeRosMap(occ, path));
  auto back = readRosMap(path);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->occupancy.geometry(), occ.geometry());
  EXPECT_EQ(back->occupancy(1, 0), 1.0f);
  EXPECT_TRUE(std::isnan(back->occupancy(4, 2)));
  EXPECT_EQ(back->occupancy(0, 0), 0.0f);
}

TEST(RosMap, AYamlAndAnImageWrittenApartAreRefused) {
  // writeRosMap renames the image first, then the YAML: a crash between the two leaves the old YAML
  // naming the new image. The YAML's CRC-32 of its image catches that.
  const auto dir = std::filesystem::temp_directory_path() / ("latnav_rosmap_pair_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  core::Grid<float> before(core::GridGeometry{6, 4, 0.25, {0.0, 0.0}}, 0.0f);
  core::Grid<float> after(core::GridGeometry{6, 4, 0.25, {0.0, 0.0}}, 0.0f);
  after(2, 2) = 1.0f;
  const std::string map = (dir / "map.yaml").string(), other = (dir / "other.yaml").string();
  ASSERT_TRUE(writeRosMap(before, map));
  ASSERT_TRUE(writeRosMap(after, other));
  ASSERT_TRUE(readRosMap(map));
  // The new image in place, the old YAML beside it.
  std::filesystem::copy_file(dir / "other.pgm", dir / "map.pgm", std::filesystem::copy_options::overwrite_existing);
  const auto torn = readRosMap(map);
  ASSERT_FALSE(torn);
  EXPECT_NE(torn.error().message.find(map + ": key 'latnav_image_crc32': the image "), std::string::npos)
      << torn.error().message;
  EXPECT_NE(torn.error().message.find("the pair is inconsistent"), std::string::npos) << torn.error().message;
  // Maps written by other tools have no such key and load as before (the real ones above too).
  std::ofstream(dir / "plain.yaml") << "image: other.pgm\nresolution: 0.25\norigin: [0, 0, 0]\n";
  const auto plain = readRosMap((dir / "plain.yaml").string());
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_EQ(plain->occupancy(2, 2), 1.0f);
  std::filesystem::remove_all(dir);
}

// Issue 19: an image whose header claims more cells than core::kMaxGridCells is refused before it
// is decoded (OpenCV allocates the whole image first): PGM's text header and PNG's IHDR are read
// from the bytes. The headers here are hand-made and a few bytes long; nothing large is allocated.
TEST(RosMap, AnImageHeaderPastTheCellLimitIsRefusedBeforeDecoding) {
  const auto dir = std::filesystem::temp_directory_path() / ("latnav_rosmap_limit_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  const auto mapFor = [&](const std::string& image) {
    return write(image + ".yaml", "resolution: 0.05\norigin: [0, 0, 0]\nimage: " + image + "\n");
  };
  // The map YAML's error for an image of these bytes: "<yaml>:3: image <name>" and then `rest`.
  const auto expectRefused = [&](const std::string& name, const std::string& bytes, const std::string& rest) {
    write(name, bytes);
    const std::string yaml = mapFor(name);
    const auto m = readRosMap(yaml);
    ASSERT_FALSE(m) << name;
    EXPECT_EQ(m.error().message, yaml + ":3: image " + name + rest);
  };
  expectRefused("big.pgm", "P5\n# a comment\n32000 32000\n255\n\x01\x02",
                " is 32000 x 32000 cells, more than the limit of 200000000");
  // Plain (P2) too, and a width past int's range.
  expectRefused("wide.pgm", "P2 4294967296 1 255 0", " is 4294967296 x 1 cells, more than the limit of 200000000");
  // PNG: signature, IHDR length 13, "IHDR", width 20000, height 20000 (big-endian).
  expectRefused("big.png", std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\x4e\x20\0\0\x4e\x20\x08\0\0\0\0", 29),
                " is 20000 x 20000 cells, more than the limit of 200000000");
  // A size that is not a whole number (OpenCV read "1e308" as 1 and went on: mutate-cli.py).
  expectRefused("sci.pgm", "P5\n600 1e308\n255\n\x01\x02",
                ": malformed PGM header (expected the width and the height as whole numbers)");
  // A header within the limit is decoded as before.
  write("small.pgm", std::string("P5\n3 2\n255\n\xfe\xfe\x00\xfe\xfe\xfe", 17));
  auto small = readRosMap(mapFor("small.pgm"));
  ASSERT_TRUE(small) << small.error().message;
  EXPECT_EQ(small->occupancy.width(), 3);
  EXPECT_EQ(small->occupancy(2, 1), 1.0f);
  std::filesystem::remove_all(dir);
}

TEST(RosMap, OccupiedMaskIsTheCellsAtOrAboveTheOccupiedThreshold) {
  RosMap map;
  map.occupancy = core::Grid<float>(core::GridGeometry{6, 1, 0.1, {0.0, 0.0}}, 0.0f);
  const float values[] = {0.7f, 0.5f, 0.4f, std::numeric_limits<float>::quiet_NaN(), 1.0f, 0.0f};
  for (std::size_t i = 0; i < 6; ++i) map.occupancy[i] = values[i];
  map.occupiedThreshold = 0.5;  // exact in float and double: "at the threshold" is occupied
  const auto mask = map.occupiedMask();
  ASSERT_EQ(mask.size(), 6u);
  EXPECT_TRUE(mask.geometry() == map.occupancy.geometry());
  const std::uint8_t expected[] = {1, 1, 0, 0, 1, 0};  // unknown (NaN) is not occupied
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(mask[i], expected[i]) << i;
}

// Found by fuzz_profile: a static layer's `file:` naming a folder let the stream's read error escape
// as an exception. A folder as the YAML or as its image is an error naming it.
TEST(RosMap, AFolderAsTheYamlOrItsImageIsAnErrorNamingIt) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("latnav_rosmap_dir_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "folder.yaml");
  auto asYaml = readRosMap((dir / "folder.yaml").string());
  ASSERT_FALSE(asYaml);
  EXPECT_NE(asYaml.error().message.find("folder.yaml: cannot open map YAML"), std::string::npos) << asYaml.error().message;
  EXPECT_NE(asYaml.error().message.find("it is a directory"), std::string::npos) << asYaml.error().message;
  std::ofstream(dir / "map.yaml") << "image: folder.yaml\nresolution: 0.1\norigin: [0, 0, 0]\n";
  auto asImage = readRosMap((dir / "map.yaml").string());
  ASSERT_FALSE(asImage);
  EXPECT_NE(asImage.error().message.find("folder.yaml, which is not a file"), std::string::npos) << asImage.error().message;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace latnav::io
