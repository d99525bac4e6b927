// `latnav map build` end to end: the CARMEN fixture, point clouds alone and beside the scans, bad
// clouds; the maps it writes read back through io.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "CliRun.hpp"
#include "latnav/io/PcdFile.hpp"
#include "latnav/io/RosMap.hpp"
#include "../perception/WallCloud.hpp"

namespace latnav::perception {
namespace {

namespace fs = std::filesystem;
using latnav::testing::CliRun;

CliRun latnav(const std::string& args) { return latnav::testing::runLatnav(args); }

fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_mapbuild_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

using latnav::testing::wallCloud;

TEST(MapBuild, CommandLine) {
  const char* bin = std::getenv("LATNAV_BIN");
  if (!bin || !fs::exists(bin)) GTEST_SKIP() << "LATNAV_BIN is unset or missing: the latnav tool is not built";
  const std::string fixture = std::string(LATNAV_SOURCE_DIR) + "/tests/data/carmen/flaser_small.log";
  const fs::path yaml = tmp("cli_map.yaml"), png = tmp("cli_map.png");
  fs::remove(yaml);
  fs::remove(png);
  CliRun ok = latnav("map build --scans " + fixture + " --resolution 0.1 --out " + yaml.string() + " --png " + png.string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_TRUE(fs::exists(yaml));
  EXPECT_TRUE(fs::exists(tmp("cli_map.pgm")));
  EXPECT_TRUE(fs::exists(png));
  auto back = io::readRosMap(yaml.string());
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_DOUBLE_EQ(back->occupancy.geometry().resolution_m, 0.1);
  CliRun json = latnav("--json map build --scans " + fixture + " --resolution 0.1 --max-range 2.6 --out " + yaml.string());
  EXPECT_EQ(json.code, 0) << json.out;
  EXPECT_NE(json.out.find("\"scans\": 2"), std::string::npos) << json.out;
  CliRun badRes = latnav("map build --scans " + fixture + " --resolution 0 --out " + yaml.string());
  EXPECT_EQ(badRes.code, 2) << badRes.out;
  EXPECT_NE(badRes.out.find("resolution"), std::string::npos) << badRes.out;
  CliRun missing = latnav("map build --scans /nonexistent/log.gz --resolution 0.1 --out " + yaml.string());
  EXPECT_EQ(missing.code, 2) << missing.out;
  EXPECT_NE(missing.out.find("/nonexistent/log.gz: cannot open"), std::string::npos) << missing.out;
  CliRun help = latnav("map build --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--scans"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--clouds"), std::string::npos) << help.out;

  // Point clouds, alone and beside the scans.
  io::PointCloud wall = wallCloud();
  const fs::path a = tmp("cli_a.pcd"), b = tmp("cli_b.pcd");
  ASSERT_TRUE(io::writePcd(wall, a.string(), io::PcdData::Binary));
  wall.points.push_back({std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f});
  ASSERT_TRUE(io::writePcd(wall, b.string(), io::PcdData::Ascii));
  CliRun clouds = latnav("--json map build --clouds " + a.string() + " " + b.string() + " --resolution 0.05 --out " +
                         yaml.string());
  EXPECT_EQ(clouds.code, 0) << clouds.out;
  EXPECT_NE(clouds.out.find("\"clouds\": 2"), std::string::npos) << clouds.out;
  EXPECT_NE(clouds.out.find("\"cloud_points_skipped\": 1"), std::string::npos) << clouds.out;
  EXPECT_NE(clouds.out.find("\"scans\": 0"), std::string::npos) << clouds.out;
  auto cloudMap = io::readRosMap(yaml.string());
  ASSERT_TRUE(cloudMap) << cloudMap.error().message;
  CliRun mixed = latnav("map build --scans " + fixture + " --clouds " + a.string() + " --resolution 0.1 --out " + yaml.string());
  EXPECT_EQ(mixed.code, 0) << mixed.out;
  EXPECT_NE(mixed.out.find("2 scans, 1 point clouds"), std::string::npos) << mixed.out;
  std::ofstream(tmp("cli_bad.pcd")) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"
                                       "DATA ascii\n1 2 3\n";
  CliRun bad = latnav("map build --clouds " + tmp("cli_bad.pcd").string() + " --out " + yaml.string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("cli_bad.pcd: DATA ascii: expected 2 points (POINTS), the file ends after 1"), std::string::npos)
      << bad.out;
  CliRun nothing = latnav("map build --out " + yaml.string());
  EXPECT_EQ(nothing.code, 2);
  EXPECT_NE(nothing.out.find("expected a laser log (--scans LOG or --bag B.bag) and/or point clouds (--clouds A.pcd ...)"),
            std::string::npos)
      << nothing.out;
}

}  // namespace
}  // namespace latnav::perception
