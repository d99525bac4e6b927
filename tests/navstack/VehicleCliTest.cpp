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

}  // namespace
