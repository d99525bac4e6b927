// `latnav vehicle show` and `latnav primitives generate --vehicle` on the example vehicles.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "CliRun.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"

namespace {

namespace fs = std::filesystem;
using latnav::testing::CliRun;
using latnav::testing::runLatnav;

const std::string kExamples = std::string(LATNAV_SOURCE_DIR) + "/examples/vehicles/";

fs::path tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_vehicle_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

TEST(VehicleCli, HelpNamesTheNewOptions) {
  CliRun show = runLatnav("vehicle show --help");
  EXPECT_EQ(show.code, 0);
  EXPECT_NE(show.out.find("--limits"), std::string::npos) << show.out;
  EXPECT_NE(show.out.find("--png"), std::string::npos) << show.out;
  CliRun gen = runLatnav("primitives generate --help");
  EXPECT_NE(gen.out.find("--vehicle"), std::string::npos) << gen.out;
  CliRun feas = runLatnav("feasibility --help");
  EXPECT_NE(feas.out.find("--map"), std::string::npos) << feas.out;
  EXPECT_NE(feas.out.find("--vehicle"), std::string::npos) << feas.out;
}

TEST(VehicleCli, ShowSkidSteerRoverJsonAndPicture) {
  CliRun r = runLatnav("--json vehicle show " + kExamples + "skid_steer_rover.urdf --png " + tmp("rover.png").string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["drive"], "skid_steer");
  EXPECT_EQ(j["base_frame"], "base_link");
  EXPECT_NEAR(j["length_m"].get<double>(), 0.99, 1e-9);
  EXPECT_NEAR(j["width_m"].get<double>(), 0.67, 1e-9);
  EXPECT_NEAR(j["wheelbase_m"].get<double>(), 0.51, 1e-9);
  EXPECT_NEAR(j["track_m"].get<double>(), 0.56, 1e-9);
  EXPECT_NEAR(j["wheel_radius_m"].get<double>(), 0.165, 1e-12);
  EXPECT_TRUE(j["limits"]["turn_in_place_allowed"].get<bool>());
  ASSERT_EQ(j["sensors"].size(), 2u);
  EXPECT_EQ(j["sensors"][0]["name"], "lidar");
  EXPECT_NEAR(j["sensors"][0]["pose"]["z"].get<double>(), 0.43, 1e-12);
  EXPECT_EQ(j["sensors"][1]["type"], "camera");
  EXPECT_NEAR(j["sensors"][1]["pose"]["pitch"].get<double>(), 0.45, 1e-12);
  EXPECT_GT(fs::file_size(tmp("rover.png")), 1000u);
}

TEST(VehicleCli, ShowCarTextNamesItsTurningRadius) {
  CliRun r = runLatnav("vehicle show " + kExamples + "ackermann_car.urdf");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("drive ackermann"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wheelbase 0.65 m, track 0.44 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("min turning radius 0.771707 m (steering +-0.7 rad)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("turn in place no"), std::string::npos) << r.out;
}

TEST(VehicleCli, BadInputIsExitTwoWithTheProblem) {
  std::ofstream(tmp("macro.urdf")) << "<robot name='r'>\n<xacro:include filename='x.xacro'/>\n</robot>\n";
  CliRun x = runLatnav("vehicle show " + tmp("macro.urdf").string());
  EXPECT_EQ(x.code, 2);
  EXPECT_NE(x.out.find("macro.urdf:2: unexpanded xacro: element <xacro:include>"), std::string::npos) << x.out;
  CliRun missing = runLatnav("vehicle show " + tmp("nothing.urdf").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("nothing.urdf: cannot open"), std::string::npos) << missing.out;
  std::ofstream(tmp("limits.yaml")) << "drive: ackermann\nmax_speed_mps: fast\n";
  CliRun lim = runLatnav("vehicle show " + kExamples + "ackermann_car.urdf --limits " + tmp("limits.yaml").string());
  EXPECT_EQ(lim.code, 2);
  EXPECT_NE(lim.out.find("limits.yaml:2: max_speed_mps: expected a speed in m/s > 0, got 'fast'"), std::string::npos)
      << lim.out;
}

TEST(VehicleCli, GeneratePrimitivesForEachDrive) {
  // Skid steer: turns in place to +-1 bin from every heading.
  CliRun d = runLatnav("--json primitives generate --vehicle " + kExamples + "skid_steer_rover.urdf --out " +
                       tmp("rover.json").string());
  ASSERT_EQ(d.code, 0) << d.out;
  auto dj = nlohmann::json::parse(d.out);
  EXPECT_EQ(dj["turn_in_place"].get<int>(), 32);
  // Ackermann: its own turning radius, no turn in place, Reeds-Shepp reverse primitives.
  CliRun c = runLatnav("--json primitives generate --vehicle " + kExamples + "ackermann_car.urdf --out " +
                       tmp("car.mprim").string());
  ASSERT_EQ(c.code, 0) << c.out;
  auto cj = nlohmann::json::parse(c.out);
  EXPECT_EQ(cj["turn_in_place"].get<int>(), 0);
  EXPECT_GT(cj["reverse"].get<int>(), 0);
  EXPECT_NEAR(cj["min_turning_radius_m"].get<double>(), 0.65 / std::tan(0.7), 1e-6);
  auto set = latnav::primitives::readPrimitiveFile(tmp("car.mprim").string());
  ASSERT_TRUE(set) << set.error().message;
  for (const auto& p : (*set)->all())
    if (p.turningRadius_m > 0) {
      EXPECT_GE(p.turningRadius_m, 0.65 / std::tan(0.7) - 1e-4) << p.id;
    }

  CliRun both = runLatnav("primitives generate --vehicle " + kExamples + "ackermann_car.urdf --model diff --out " +
                          tmp("x.json").string());
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.out.find("--model and --vehicle: give one"), std::string::npos) << both.out;
  CliRun tight = runLatnav("primitives generate --vehicle " + kExamples + "ackermann_car.urdf --turning-radius 0.5 --out " +
                           tmp("x.json").string());
  EXPECT_EQ(tight.code, 2);
  EXPECT_NE(tight.out.find("expected >= the vehicle's minimum turning radius 0.771707 m"), std::string::npos) << tight.out;
}

// A 4 x 4 m map at 0.1 m with a wall x in [2.0, 2.2), y in [1.0, 3.0).
std::string wallMap() {
  const int w = 40, h = 40;
  std::string img(static_cast<std::size_t>(w * h), static_cast<char>(254));
  for (int y = 10; y < 30; ++y)
    for (int x = 20; x < 22; ++x) img[static_cast<std::size_t>((h - 1 - y) * w + x)] = 0;
  std::ofstream(tmp("wall.pgm"), std::ios::binary) << "P5\n40 40\n255\n" << img;
  std::ofstream(tmp("wall.yaml")) << "image: wall.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  return tmp("wall.yaml").string();
}

TEST(VehicleCli, FeasibilityOfPathsOnAMapWithTheFootprint) {
  const std::string map = wallMap();
  const std::string rover = kExamples + "skid_steer_rover.urdf";
  // Straight at the wall (no theta: headings from the travel): the rover's front (x + 0.495)
  // reaches x = 2.0 on the segment 1.5 -> 2.5 (first sample past it: 1.5 + 0.1 / 8), and the
  // segment 2.5 -> 3.2 still overlaps the wall.
  std::ofstream(tmp("through.csv")) << "x,y\n0.8,2.0\n1.5,2.0\n2.5,2.0\n3.2,2.0\n";
  CliRun through = runLatnav("--json feasibility --path " + tmp("through.csv").string() + " --map " + map + " --vehicle " + rover);
  ASSERT_EQ(through.code, 7) << through.out;
  auto j = nlohmann::json::parse(through.out);
  ASSERT_EQ(j["violations"].size(), 2u) << through.out;
  EXPECT_EQ(j["violations"][0]["type"], "collision");
  EXPECT_EQ(j["violations"][0]["pose_index"], 2);
  EXPECT_EQ(j["violations"][0]["message"],
            "collision: path segment 1 -> 2: the footprint at (1.5125, 2, 0) overlaps occupied cell (20, 17)");
  EXPECT_EQ(j["violations"][1]["pose_index"], 3);
  // Beside the wall, 0.6 m above it (half width 0.335): free.
  std::ofstream(tmp("beside.csv")) << "x,y,theta\n0.8,3.6,0\n1.6,3.6,0\n2.4,3.6,0\n3.0,3.6,0\n";
  CliRun beside = runLatnav("feasibility --path " + tmp("beside.csv").string() + " --map " + map + " --vehicle " + rover);
  EXPECT_EQ(beside.code, 0) << beside.out;
  EXPECT_NE(beside.out.find("feasible: no violations"), std::string::npos) << beside.out;
  // The car's base frame is its rear axle: its nose (x + 0.8) leaves the map at x = 3.2 + 0.8.
  std::ofstream(tmp("edge.csv")) << "x,y,theta\n0.8,3.6,0\n2.0,3.6,0\n3.25,3.6,0\n";
  CliRun edge = runLatnav("feasibility --path " + tmp("edge.csv").string() + " --map " + map + " --vehicle " + kExamples +
                          "ackermann_car.urdf");
  EXPECT_EQ(edge.code, 7) << edge.out;
  EXPECT_NE(edge.out.find("leaves the map at cell (40, 33)"), std::string::npos) << edge.out;
  // The car cannot turn in place: its limits come with it.
  std::ofstream(tmp("spin.csv")) << "x,y,theta\n1.0,3.5,0\n1.0,3.5,0.5\n";
  CliRun spin = runLatnav("feasibility --path " + tmp("spin.csv").string() + " --vehicle " + kExamples + "ackermann_car.urdf");
  EXPECT_EQ(spin.code, 7) << spin.out;
  EXPECT_NE(spin.out.find("turn_in_place"), std::string::npos) << spin.out;

  CliRun noVehicle = runLatnav("feasibility --path " + tmp("beside.csv").string() + " --map " + map);
  EXPECT_EQ(noVehicle.code, 2);
  EXPECT_NE(noVehicle.out.find("--map needs --vehicle (the footprint) and --path"), std::string::npos) << noVehicle.out;
  CliRun both = runLatnav("feasibility --path " + tmp("beside.csv").string() + " --vehicle " + rover + " --no-reverse");
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.out.find("--vehicle sets the limits"), std::string::npos) << both.out;
}

}  // namespace
