#include "latnav/navstack/Profile.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "latnav/core/Format.hpp"
#include "latnav/primitives/Nav2LatticeFormat.hpp"

namespace latnav::navstack {
namespace {

namespace fs = std::filesystem;
const std::string kProfiles = std::string(LATNAV_SOURCE_DIR) + "/profiles/";

std::string writeProfile(const std::string& name, const std::string& text) {
  // One folder per process: ctest runs these tests in parallel, and a map copied over while another
  // test reads it would be torn.
  const fs::path dir = fs::temp_directory_path() / ("latnav_profile_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The example map, so that static layers resolve.
  fs::copy_file(std::string(LATNAV_SOURCE_DIR) + "/examples/maps/campus.yaml", dir / "campus.yaml",
                fs::copy_options::overwrite_existing);
  fs::copy_file(std::string(LATNAV_SOURCE_DIR) + "/examples/maps/campus.pgm", dir / "campus.pgm",
                fs::copy_options::overwrite_existing);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

const char* kGood = R"(format_version: 1
name: t
vehicle: {footprint_box: [0.6, 0.4]}
primitives: {generate: {model: car, turning_radius: 0.5}}
layers:
  - {name: static, type: static, file: campus.yaml}
  - {name: inflation, type: inflation, inflation_radius_m: 0.5}
cost: {unknown_cost: 30}
planner: {algorithm: astar, time_limit_s: 10}
)";

TEST(Profile, BaselineLoadsAndPlansOnItsMap) {
  auto p = loadProfile(kProfiles + "baseline.yaml");
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(p->name, "baseline");
  ASSERT_EQ(p->layers.size(), 4u);
  EXPECT_EQ(p->layers[1].type, "log_odds");
  EXPECT_EQ(p->layers[2].type, "inflation");
  EXPECT_EQ(p->planner.algorithm, lattice::PlannerParams::Algorithm::ARAStar);
  p->planner.timeLimit_s = 0;  // tests never depend on the clock
  auto stack = buildStack(*p, {});
  ASSERT_TRUE(stack) << stack.error().message;
  auto r = stack->plan({3.0, 3.0, 0.0}, {57.0, 37.0, 1.5708});
  ASSERT_EQ(r.status, lattice::PlannerStatus::Solved) << r.message;
  // Inflation keeps the plan off the lethal cells and their inscribed band.
  const auto& grid = stack->environment().grid();
  for (const auto& s : r.plan.states) EXPECT_TRUE(std::isfinite(grid(s.x, s.y)));
  EXPECT_GT(r.plan.cost, std::hypot(54.0, 34.0));  // at least the straight-line base cost
}

TEST(Profile, MapFillsTheStaticLayer) {
  const char* d = std::getenv("LATNAV_DATA");
  if (!d) GTEST_SKIP() << "LATNAV_DATA is unset";
  auto p = loadProfile(kProfiles + "baseline.yaml");
  ASSERT_TRUE(p);
  p->planner.timeLimit_s = 0;  // tests never depend on the clock
  auto stack = buildStack(*p, {std::string(d) + "/maps/depot.yaml"});
  ASSERT_TRUE(stack) << stack.error().message;
  EXPECT_EQ(stack->environment().geometry().width, 604);
  EXPECT_DOUBLE_EQ(stack->environment().geometry().resolution_m, 0.05);
  auto r = stack->plan({2.0, 2.0, 0.0}, {25.0, 12.0, 1.5708});
  ASSERT_EQ(r.status, lattice::PlannerStatus::Solved) << r.message;
  EXPECT_DOUBLE_EQ(r.stats.epsilonReached, 1.0);
}

TEST(Profile, ScansFeedTheBaselinesLogOddsLayer) {
  auto p = loadProfile(kProfiles + "baseline.yaml");
  ASSERT_TRUE(p) << p.error().message;
  // The campus map (60 m x 40 m at 0.1 m) is free along its top; ten scans from (10, 38.5) of a wall 3 m east.
  io::ScanLogData log;
  log.source = "wall";
  for (int s = 0; s < 10; ++s) {
    io::LaserScan scan;
    scan.sensorPose = {10.0, 38.5, 0.0};
    scan.angleMin_rad = -0.3;
    scan.angleIncrement_rad = 0.01;
    scan.rangeMax_m = 20.0;
    for (int i = 0; i <= 60; ++i) scan.ranges_m.push_back(static_cast<float>(3.05 / std::cos(scan.beamAngle(i))));
    log.scans.push_back(scan);
  }
  auto stack = buildStack(*p, {});
  ASSERT_TRUE(stack) << stack.error().message;
  const auto& before = stack->environment().grid();
  const auto wall = before.geometry().worldToCell({13.05, 38.5}).value();
  const auto front = before.geometry().worldToCell({11.5, 38.5}).value();
  ASSERT_TRUE(std::isfinite(before(wall.x, wall.y)));
  const float frontBefore = before(front.x, front.y);
  auto fed = stack->integrateScans(log);
  ASSERT_TRUE(fed) << fed.error().message;
  EXPECT_EQ(*fed, 1u);  // the baseline has one log_odds layer
  const auto& after = stack->environment().grid();
  EXPECT_TRUE(std::isinf(after(wall.x, wall.y)));  // lethal: every beam stopped there
  EXPECT_TRUE(std::isfinite(after(front.x, front.y)));
  EXPECT_GE(after(front.x, front.y), frontBefore);  // seen through: a little evidence cost, never less

  auto noLogOdds = loadProfile(writeProfile("no_log_odds.yaml", kGood));
  ASSERT_TRUE(noLogOdds);
  auto plain = buildStack(*noLogOdds, {});
  ASSERT_TRUE(plain);
  auto none = plain->integrateScans(log);
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no_log_odds.yaml: profile 't' has no log_odds layer to feed wall into"),
            std::string::npos)
      << none.error().message;
}

const std::string kVehicles = std::string(LATNAV_SOURCE_DIR) + "/examples/vehicles/";

std::string vehicleProfile(const std::string& vehicle, const std::string& primitives) {
  return "format_version: 1\nname: v\nvehicle: " + vehicle + "\nprimitives: " + primitives +
         "\nlayers:\n  - {name: static, type: static, file: campus.yaml}\nplanner: {algorithm: astar}\n";
}

// Found by fuzzing: a `generate` that is a string, not a mapping, is an error naming the key (it
// threw from indexing the scalar).
TEST(Profile, AGenerateThatIsNotAMappingIsRefusedNamingTheKey) {
  std::string text = kGood;
  const std::string from = "{generate: {model: car, turning_radius: 0.5}}";
  text.replace(text.find(from), from.size(), "{generate: planner over the lattice}");
  auto p = loadProfile(writeProfile("generate_scalar.yaml", text));
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("primitives.generate: expected a mapping of keys to values, got 'planner over the lattice'"),
            std::string::npos)
      << p.error().message;
}

TEST(ProfileVehicle, FootprintAndPrimitivesFollowFromTheUrdf) {
  const std::string car = kVehicles + "ackermann_car.urdf";
  auto v = primitives::loadVehicle(car);
  ASSERT_TRUE(v) << v.error().message;
  ASSERT_GT(v->limits.minTurningRadius_m, 0.0);
  auto p = loadProfile(writeProfile("car.yaml", vehicleProfile("{urdf: " + car + "}", "{generate: {headings: 16}}")));
  ASSERT_TRUE(p) << p.error().message;
  ASSERT_TRUE(p->vehicle);
  ASSERT_EQ(p->footprint.vertices().size(), v->footprint.vertices().size());
  for (std::size_t i = 0; i < v->footprint.vertices().size(); ++i) {
    EXPECT_EQ(p->footprint.vertices()[i].x, v->footprint.vertices()[i].x) << i;
    EXPECT_EQ(p->footprint.vertices()[i].y, v->footprint.vertices()[i].y) << i;
  }
  ASSERT_TRUE(p->generate);
  // An ackermann car that may reverse: Reeds-Shepp primitives at its own minimum turning radius.
  EXPECT_EQ(p->generate->model, primitives::DriveModel::ReedsShepp);
  EXPECT_DOUBLE_EQ(p->generate->turningRadius_m, v->limits.minTurningRadius_m);
  auto stack = buildStack(*p, {});
  ASSERT_TRUE(stack) << stack.error().message;
  ASSERT_TRUE(stack->primitives()->minTurningRadius_m);
  EXPECT_NEAR(*stack->primitives()->minTurningRadius_m, v->limits.minTurningRadius_m, 1e-9);
  // A wider radius than the vehicle's own is drivable, so it stays.
  auto wide = loadProfile(writeProfile(
      "wide.yaml", vehicleProfile("{urdf: " + car + "}", "{generate: {headings: 16, turning_radius: 2.5}}")));
  ASSERT_TRUE(wide) << wide.error().message;
  EXPECT_DOUBLE_EQ(wide->generate->turningRadius_m, 2.5);

  // The skid-steer rover with an explicit limits file: differential primitives with turn in place.
  auto rover = loadProfile(writeProfile(
      "rover.yaml", vehicleProfile("{urdf: " + kVehicles + "skid_steer_rover.urdf, limits: " + kVehicles +
                                       "skid_steer_rover.limits.yaml}",
                                   "{generate: {headings: 16, turning_radius: 0.5}}")));
  ASSERT_TRUE(rover) << rover.error().message;
  EXPECT_EQ(rover->generate->model, primitives::DriveModel::Differential);
  EXPECT_EQ(rover->vehicle->limitsPath, kVehicles + "skid_steer_rover.limits.yaml");
}

// vehicle.limits as a map: the limits file's keys written inline give the same vehicle; an error
// inside them names the profile, the key and the inline block's line.
TEST(ProfileVehicle, LimitsWrittenInlineGiveTheSameVehicleAsTheFile) {
  const std::string urdf = kVehicles + "skid_steer_rover.urdf";
  auto file = loadProfile(writeProfile(
      "rover_file.yaml", vehicleProfile("{urdf: " + urdf + ", limits: " + kVehicles + "skid_steer_rover.limits.yaml}",
                                        "{generate: {headings: 16, turning_radius: 0.5}}")));
  ASSERT_TRUE(file) << file.error().message;
  const std::string inlineLimits =
      "\n  urdf: " + urdf +
      "\n  limits:\n    drive: skid_steer\n    max_speed_mps: 0.7\n    reverse_allowed: true\n"
      "    turn_in_place_allowed: true\n";
  auto in = loadProfile(writeProfile("rover_inline.yaml", vehicleProfile(inlineLimits, "{generate: {headings: 16, turning_radius: 0.5}}")));
  ASSERT_TRUE(in) << in.error().message;
  ASSERT_TRUE(in->vehicle);
  EXPECT_EQ(in->vehicle->drive, file->vehicle->drive);
  EXPECT_EQ(in->generate->model, primitives::DriveModel::Differential);
  EXPECT_DOUBLE_EQ(in->vehicle->limits.maxSpeed_mps, 0.7);
  EXPECT_EQ(in->vehicle->limits.turnInPlaceAllowed, file->vehicle->limits.turnInPlaceAllowed);
  EXPECT_EQ(in->footprint.vertices().size(), file->footprint.vertices().size());
  EXPECT_NE(in->vehicle->limitsPath.find("vehicle.limits (inline)"), std::string::npos) << in->vehicle->limitsPath;

  std::string bad = inlineLimits;
  bad.replace(bad.find("skid_steer\n"), 11, "hovercraft\n");
  auto refused = loadProfile(writeProfile("rover_bad.yaml", vehicleProfile(bad, "{generate: {headings: 16}}")));
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("rover_bad.yaml:6: vehicle.limits (inline):1: drive: expected one of"), std::string::npos)
      << refused.error().message;
  EXPECT_NE(refused.error().message.find("hovercraft"), std::string::npos) << refused.error().message;
}

TEST(ProfileVehicle, TheRoverProfilePlansWithItsUrdfFootprint) {
  const std::string rover = kProfiles + "rover.yaml";
  auto p = loadProfile(rover);
  ASSERT_TRUE(p) << p.error().message;
  const auto v = primitives::loadVehicle(kVehicles + "skid_steer_rover.urdf").value();
  ASSERT_TRUE(p->vehicle);
  EXPECT_EQ(p->vehicle->footprint.vertices().size(), v.footprint.vertices().size());
  p->planner.timeLimit_s = 0.0;  // no budget: the outcome does not depend on the machine's speed
  auto stack = buildStack(*p, {});
  ASSERT_TRUE(stack) << stack.error().message;
  const auto result = stack->plan({5.0, 35.0, 0.0}, {50.0, 35.0, 0.0});
  EXPECT_EQ(result.status, lattice::PlannerStatus::Solved) << result.message;
  EXPECT_GT(result.plan.states.size(), 2u);
}

TEST(ProfileVehicle, ContradictionsAndResolutionMismatchesAreRefusedAtLoadWithBothValues) {
  const std::string car = kVehicles + "ackermann_car.urdf";
  const double minimum = primitives::loadVehicle(car).value().limits.minTurningRadius_m;
  struct Case {
    std::string vehicle, primitives, expected;
  };
  const std::vector<Case> cases = {
      {"{urdf: " + car + "}", "{generate: {model: diff}}",
       "v.yaml:4: primitives.generate.model: expected reeds_shepp (the model of vehicle.urdf " + car +
           " (limits " + kVehicles + "ackermann_car.limits.yaml), drive ackermann), got diff"},
      {"{urdf: " + car + "}", "{generate: {turning_radius: 0.3}}",
       "v.yaml:4: primitives.generate.turning_radius: expected at least " + core::formatG(minimum, 6) +
           " m (the minimum turning radius of vehicle.urdf " + car},
      {"{urdf: " + car + ", footprint_box: [1, 1]}", "{generate: {}}",
       "v.yaml:3: vehicle.footprint_box: vehicle.footprint_box and vehicle.urdf are both given"},
      {"{limits: " + kVehicles + "ackermann_car.limits.yaml, footprint_box: [1, 1]}", "{generate: {}}",
       "v.yaml:3: vehicle.limits: vehicle.limits goes with vehicle.urdf"},
      {"{urdf: no_such.urdf}", "{generate: {}}", "v.yaml:3: vehicle.urdf: "},
      {"{footprint_box: [1, 1]}", "{generate: {resolution: 0.05}}",
       "v.yaml:4: primitives.generate.resolution: expected 0.1 m/cell, the resolution of the map of layer 'static' ("},
  };
  for (const auto& c : cases) {
    auto p = loadProfile(writeProfile("v.yaml", vehicleProfile(c.vehicle, c.primitives)));
    ASSERT_FALSE(p) << c.vehicle << " " << c.primitives;
    EXPECT_NE(p.error().message.find(c.expected), std::string::npos) << p.error().message;
  }
  auto mismatch = loadProfile(writeProfile("v.yaml", vehicleProfile("{footprint_box: [1, 1]}", "{generate: {resolution: 0.05}}")));
  ASSERT_FALSE(mismatch);
  EXPECT_NE(mismatch.error().message.find("campus.yaml), got 0.05 m/cell: the primitives must be on the map's grid "
                                          "(leave generate.resolution out: the map's)"),
            std::string::npos)
      << mismatch.error().message;
  // A primitives file at another resolution than the map: both values, at load.
  const std::string prim = (fs::path(writeProfile("unused.yaml", "")).parent_path() / "p05.json").string();
  primitives::GeneratorParams g;
  g.resolution_m = 0.05;
  g.headingCount = 16;
  g.model = primitives::DriveModel::CarForward;
  g.turningRadius_m = 1.0;
  ASSERT_TRUE(primitives::writePrimitiveFile(primitives::generatePrimitives(g).value(), prim));
  auto file = loadProfile(writeProfile("v.yaml", vehicleProfile("{footprint_box: [1, 1]}", "{file: " + prim + "}")));
  ASSERT_FALSE(file);
  EXPECT_NE(file.error().message.find("v.yaml:4: primitives.file: expected 0.1 m/cell, the resolution of the map of "
                                      "layer 'static' ("),
            std::string::npos)
      << file.error().message;
  EXPECT_NE(file.error().message.find("got 0.05 m/cell (" + prim + ")"), std::string::npos) << file.error().message;
  // A primitives file the vehicle cannot drive: turns tighter than the car's minimum radius.
  g.resolution_m = 0.1;
  g.turningRadius_m = std::max(0.2, minimum / 2);
  const std::string tight = (fs::path(prim).parent_path() / "tight.json").string();
  ASSERT_TRUE(primitives::writePrimitiveFile(primitives::generatePrimitives(g).value(), tight));
  auto undrivable = loadProfile(writeProfile("v.yaml", vehicleProfile("{urdf: " + car + "}", "{file: " + tight + "}")));
  ASSERT_FALSE(undrivable);
  EXPECT_NE(undrivable.error().message.find("v.yaml:4: primitives.file: " + tight + " is not drivable by vehicle.urdf " + car),
            std::string::npos)
      << undrivable.error().message;
}

TEST(Profile, ErrorsNameFileLineAndKey) {
  auto good = loadProfile(writeProfile("good.yaml", kGood));
  ASSERT_TRUE(good) << good.error().message;
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {"name: t\n", "name: t\ncolour: blue\n", "bad.yaml:3: colour: unknown key 'colour'"},
      {"footprint_box: [0.6, 0.4]", "footprint_box: [0.6]", "vehicle.footprint_box: expected [length, width]"},
      {"type: inflation,", "type: inflate,", "unknown layer type 'inflate'"},
      {"inflation_radius_m: 0.5", "inflation_radius_m: -1", "layers[1] (inflation).inflation_radius_m: expected"},
      {"file: campus.yaml", "file: nowhere.yaml", "nowhere.yaml: cannot open map YAML"},
      {"model: car", "model: tank", "bad.yaml:4: primitives.generate.model: unknown drive model 'tank'"},
      {"algorithm: astar", "algorithm: dstar", "planner.algorithm: expected astar, wastar, arastar, grid"},
      {"format_version: 1", "format_version: 9", "format_version: expected a profile format version (1), got '9'"},
      {"unknown_cost: 30", "unknown_cost: lots", "cost.unknown_cost: expected a cost >= 0"},
      // The baselines' planner keys (issue 10).
      {"algorithm: astar", "algorithm: foo",
       "bad.yaml:9: planner.algorithm: expected astar, wastar, arastar, grid, dijkstra, rrtstar, bitstar or prmstar, got 'foo'"},
      {"algorithm: astar", "algorithm: prmstar, space: dubins", "bad.yaml:9: planner.space: prmstar needs the reeds_shepp space"},
      {"algorithm: astar", "algorithm: rrtstar, space: se2", "planner.space: "},
      {"algorithm: astar", "algorithm: rrtstar, turning_radius: -1", "planner.turning_radius: expected a radius in (0, 1000] m"},
      // Issue 19: 1e308 and inf passed `profile check` and failed only when planning.
      {"footprint_box: [0.6, 0.4]", "footprint_box: [1e308, 0.4]",
       "vehicle.footprint_box: expected [length, width] in metres in (0, 1000], got '[1e308, 0.4]'"},
      {"inflation_radius_m: 0.5", "inflation_radius_m: 1e308",
       "layers[1] (inflation).inflation_radius_m: expected a radius in metres in [0, 1000] (default: circumscribed), got '1e308'"},
      {"inflation_radius_m: 0.5", "inflation_radius_m: inf", "inflation_radius_m: expected a radius in metres in [0, 1000]"},
      {"algorithm: astar", "algorithm: rrtstar, turning_radius: 1e308", "planner.turning_radius: expected a radius in (0, 1000] m"},
  };
  for (const auto& c : cases) {
    std::string text = kGood;
    const auto at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    auto p = loadProfile(writeProfile("bad.yaml", text));
    ASSERT_FALSE(p) << "accepted: " << c.to;
    EXPECT_NE(p.error().message.find(c.expected), std::string::npos) << p.error().message;
  }
}

// Nav2's parameter names (docs/nav2.md): each alias loads the same profile as latnav's own key.
void expectSameProfile(const Profile& a, const Profile& b) {
  ASSERT_EQ(a.footprint.size(), b.footprint.size());
  for (std::size_t i = 0; i < a.footprint.size(); ++i) {
    EXPECT_DOUBLE_EQ(a.footprint.vertices()[i].x, b.footprint.vertices()[i].x);
    EXPECT_DOUBLE_EQ(a.footprint.vertices()[i].y, b.footprint.vertices()[i].y);
  }
  ASSERT_EQ(a.layers.size(), b.layers.size());
  for (std::size_t i = 0; i < a.layers.size(); ++i) {
    EXPECT_EQ(a.layers[i].name, b.layers[i].name);
    EXPECT_EQ(a.layers[i].type, b.layers[i].type);
    const YAML::Node la = YAML::Load(a.layers[i].yaml), lb = YAML::Load(b.layers[i].yaml);
    EXPECT_EQ(la.size(), lb.size()) << a.layers[i].yaml << " vs " << b.layers[i].yaml;
    for (const auto& kv : la) {
      const std::string k = kv.first.Scalar();
      ASSERT_TRUE(lb[k]) << k << " missing in " << b.layers[i].yaml;
      EXPECT_EQ(kv.second.Scalar(), lb[k].Scalar()) << k;
    }
  }
  auto sa = buildStack(a, {});
  auto sb = buildStack(b, {});
  ASSERT_TRUE(sa) << sa.error().message;
  ASSERT_TRUE(sb) << sb.error().message;
  EXPECT_TRUE(*sa->costMap().master() == *sb->costMap().master());
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

const char* kListFootprint = "vehicle: {footprint: [[0.3, 0.2], [-0.3, 0.2], [-0.3, -0.2], [0.3, -0.2]]}";

TEST(ProfileNav2, InflationRadiusIsInflationRadiusM) {
  auto latnav = loadProfile(writeProfile("latnav.yaml", kGood));
  const std::string file = writeProfile("nav2.yaml", replaced(kGood, "inflation_radius_m: 0.5", "inflation_radius: 0.5"));
  auto nav2 = loadProfile(file);
  ASSERT_TRUE(latnav) << latnav.error().message;
  ASSERT_TRUE(nav2) << nav2.error().message;
  expectSameProfile(*latnav, *nav2);
  EXPECT_TRUE(latnav->notes.empty());
  ASSERT_EQ(nav2->notes.size(), 1u);
  EXPECT_EQ(nav2->notes[0], file + ":7: layers[1] (inflation): inflation_radius (Nav2) is read as inflation_radius_m");
}

TEST(ProfileNav2, FootprintStringAndTopLevelFootprintAreVehicleFootprint) {
  const std::string list = replaced(kGood, "vehicle: {footprint_box: [0.6, 0.4]}", kListFootprint);
  auto latnav = loadProfile(writeProfile("latnav.yaml", list));
  ASSERT_TRUE(latnav) << latnav.error().message;
  const std::string stringFile = writeProfile(
      "string.yaml", replaced(list, "[[0.3, 0.2], [-0.3, 0.2], [-0.3, -0.2], [0.3, -0.2]]",
                              "\"[[0.3, 0.2], [-0.3, 0.2], [-0.3, -0.2], [0.3, -0.2]]\""));
  auto asString = loadProfile(stringFile);
  ASSERT_TRUE(asString) << asString.error().message;
  expectSameProfile(*latnav, *asString);
  ASSERT_EQ(asString->notes.size(), 1u);
  EXPECT_EQ(asString->notes[0],
            stringFile + ":3: vehicle.footprint: Nav2's string form \"[[x, y], ...]\" is read as the list it holds");
  const std::string topFile = writeProfile(
      "top.yaml", replaced(kGood, "vehicle: {footprint_box: [0.6, 0.4]}",
                           "footprint: '[[0.3, 0.2], [-0.3, 0.2], [-0.3, -0.2], [0.3, -0.2]]'"));
  auto top = loadProfile(topFile);
  ASSERT_TRUE(top) << top.error().message;
  expectSameProfile(*latnav, *top);
  ASSERT_EQ(top->notes.size(), 2u);
  EXPECT_EQ(top->notes[0], topFile + ":3: footprint (Nav2) is read as vehicle.footprint");
  EXPECT_EQ(top->notes[1],
            topFile + ":3: vehicle.footprint: Nav2's string form \"[[x, y], ...]\" is read as the list it holds");
}

const char* kNav2Layers = R"(plugins: ["static", "inflation"]
static:
  plugin: "nav2_costmap_2d::StaticLayer"
  file: campus.yaml
inflation:
  plugin: nav2_costmap_2d::InflationLayer
  enabled: true
  inflation_radius: 0.5
  cost_scaling_factor: 3.0
)";

TEST(ProfileNav2, PluginsAreLayers) {
  std::string latnavText = replaced(kGood, "inflation_radius_m: 0.5", "inflation_radius_m: 0.5, cost_scaling_factor: 3.0");
  auto latnav = loadProfile(writeProfile("latnav.yaml", latnavText));
  ASSERT_TRUE(latnav) << latnav.error().message;
  const std::string nav2Text = replaced(kGood,
                                       "layers:\n  - {name: static, type: static, file: campus.yaml}\n"
                                       "  - {name: inflation, type: inflation, inflation_radius_m: 0.5}\n",
                                       kNav2Layers);
  const std::string file = writeProfile("plugins.yaml", nav2Text);
  auto nav2 = loadProfile(file);
  ASSERT_TRUE(nav2) << nav2.error().message;
  expectSameProfile(*latnav, *nav2);
  ASSERT_EQ(nav2->notes.size(), 2u);
  EXPECT_EQ(nav2->notes[0], file + ":5: plugins (Nav2) are read as layers: static -> static, inflation -> inflation");
  EXPECT_EQ(nav2->notes[1], file + ":12: layers[1] (inflation): inflation_radius (Nav2) is read as inflation_radius_m");
  // A disabled plugin is left out, as Nav2 leaves it out of the master.
  auto disabled = loadProfile(writeProfile("disabled.yaml", replaced(nav2Text, "enabled: true", "enabled: false")));
  ASSERT_TRUE(disabled) << disabled.error().message;
  ASSERT_EQ(disabled->layers.size(), 1u);
  EXPECT_EQ(disabled->layers[0].name, "static");
}

TEST(ProfileNav2, AnAliasBesideItsKeyIsAnError) {
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {"inflation_radius_m: 0.5", "inflation_radius_m: 0.5, inflation_radius: 0.5",
       "bad.yaml:7: layers[1] (inflation): inflation_radius (Nav2's name for inflation_radius_m) and inflation_radius_m "
       "(line 7) are both given: give one of them"},
      {"vehicle: {footprint_box: [0.6, 0.4]}", "vehicle: {footprint_box: [0.6, 0.4]}\nfootprint: [[1, 1], [-1, 1], [0, -1]]",
       "bad.yaml:4: footprint (Nav2's name for vehicle.footprint) and vehicle.footprint_box (line 3) are both given: "
       "give one of them"},
      {"cost: {unknown_cost: 30}", std::string(kNav2Layers) + "cost: {unknown_cost: 30}",
       "bad.yaml:8: plugins (Nav2's layer list, read as layers) and layers (line 5) are both given: give one of them"},
  };
  for (const auto& c : cases) {
    auto p = loadProfile(writeProfile("bad.yaml", replaced(kGood, c.from, c.to)));
    ASSERT_FALSE(p) << "accepted: " << c.to;
    EXPECT_NE(p.error().message.find(c.expected), std::string::npos) << p.error().message;
  }
}

TEST(ProfileNav2, KeysWithoutALatnavEquivalentAreRefused) {
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {"vehicle: {footprint_box: [0.6, 0.4]}", "robot_radius: 0.3",
       "bad.yaml:3: robot_radius (Nav2's circular footprint) has no latnav equivalent: latnav footprints are polygons; "
       "give vehicle.footprint [[x, y], ...] or vehicle.footprint_box [length, width]"},
      {"footprint_box: [0.6, 0.4]", "footprint_box: [0.6, 0.4], footprint_padding: 0.01",
       "bad.yaml:3: vehicle.footprint_padding (Nav2 grows the footprint by this margin) has no latnav equivalent: give "
       "vehicle.footprint with the padding included"},
      {"layers:\n  - {name: static, type: static, file: campus.yaml}\n"
       "  - {name: inflation, type: inflation, inflation_radius_m: 0.5}\n",
       "plugins: [obstacle_layer]\nobstacle_layer: {plugin: nav2_costmap_2d::ObstacleLayer}\n",
       "bad.yaml:6: obstacle_layer.plugin: 'nav2_costmap_2d::ObstacleLayer' has no latnav equivalent (expected "
       "nav2_costmap_2d::StaticLayer, read as a static layer, or nav2_costmap_2d::InflationLayer, read as inflation)"},
      {"inflation_radius_m: 0.5", "inflation_radius_m: 0.5, inflate_unknown: true",
       "layers[1] (inflation).inflate_unknown: unknown key 'inflate_unknown'"},
  };
  for (const auto& c : cases) {
    auto p = loadProfile(writeProfile("bad.yaml", replaced(kGood, c.from, c.to)));
    ASSERT_FALSE(p) << "accepted: " << c.to;
    EXPECT_NE(p.error().message.find(c.expected), std::string::npos) << p.error().message;
  }
}

}  // namespace
}  // namespace latnav::navstack
