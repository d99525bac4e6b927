// `latnav profile check` end to end: a URDF vehicle's summary, and a note per Nav2 alias (text and
// --json).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "CliRun.hpp"
#include "latnav/primitives/Vehicle.hpp"

namespace latnav::navstack {
namespace {

namespace fs = std::filesystem;
using latnav::testing::runLatnav;

const std::string kProfiles = std::string(LATNAV_SOURCE_DIR) + "/profiles/";
const std::string kVehicles = std::string(LATNAV_SOURCE_DIR) + "/examples/vehicles/";

TEST(ProfileCli, TheRoverProfileChecksWithItsUrdfFootprint) {
  const std::string rover = kProfiles + "rover.yaml";
  const auto check = runLatnav("profile check " + rover);
  ASSERT_EQ(check.code, 0) << check.out;
  const auto v = primitives::loadVehicle(kVehicles + "skid_steer_rover.urdf").value();
  EXPECT_NE(check.out.find("vehicle: " + v.name + " (skid_steer, from " + kProfiles +
                           "../examples/vehicles/skid_steer_rover.urdf): footprint of " +
                           std::to_string(v.footprint.vertices().size()) + " vertices, primitives diff at turning "
                           "radius 0.6 m"),
            std::string::npos)
      << check.out;
  const auto json = runLatnav("--json profile check " + rover);
  ASSERT_EQ(json.code, 0) << json.out;
  EXPECT_NE(json.out.find("\"drive\": \"skid_steer\""), std::string::npos) << json.out;
}

TEST(ProfileCli, ProfileCheckPrintsANotePerNav2Alias) {
  const fs::path dir = fs::temp_directory_path() / ("latnav_profile_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const char* f : {"campus.yaml", "campus.pgm"})
    fs::copy_file(std::string(LATNAV_SOURCE_DIR) + "/examples/maps/" + f, dir / f, fs::copy_options::overwrite_existing);
  const std::string file = (dir / "check.yaml").string();
  std::ofstream(file) << "format_version: 1\n"
                         "name: t\n"
                         "vehicle: {footprint_box: [0.6, 0.4]}\n"
                         "primitives: {generate: {model: car, turning_radius: 0.5}}\n"
                         "layers:\n"
                         "  - {name: static, type: static, file: campus.yaml}\n"
                         "  - {name: inflation, type: inflation, inflation_radius: 0.5}\n"
                         "cost: {unknown_cost: 30}\n"
                         "planner: {algorithm: astar, time_limit_s: 10}\n";
  const auto r = runLatnav("profile check " + file);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(file + ": profile 't' is valid: 2 layers (static, inflation), planner astar\n"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("note: " + file + ":7: layers[1] (inflation): inflation_radius (Nav2) is read as inflation_radius_m\n"),
            std::string::npos)
      << r.out;
  const auto j = runLatnav("--json profile check " + file);
  ASSERT_EQ(j.code, 0) << j.out;
  EXPECT_NE(j.out.find("\"notes\": [\n    \"" + file + ":7: layers[1] (inflation): inflation_radius (Nav2)"),
            std::string::npos)
      << j.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace latnav::navstack
