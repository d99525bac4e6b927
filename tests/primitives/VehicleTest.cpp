// Vehicles from URDF + limits YAML: footprint, wheelbase, track, steering, sensors, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "latnav/primitives/UrdfModel.hpp"
#include "latnav/primitives/Vehicle.hpp"

namespace {

namespace fs = std::filesystem;
using namespace latnav::primitives;
using latnav::core::Polygon;
namespace core = latnav::core;

fs::path tmpDir() {
  const fs::path d = fs::temp_directory_path() / ("latnav_vehicle_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = tmpDir() / name;
  std::ofstream(p) << text;
  return p;
}

void bounds(const Polygon& p, double& x0, double& x1, double& y0, double& y1) { p.bounds(x0, x1, y0, y1); }

// A 4-wheel box robot written for this test: base 0.8 x 0.5 box, wheels radius 0.1, length 0.08,
// at x +-0.25, y +-0.3; a lidar on a mast.
const char* kBoxBot = R"(<?xml version="1.0"?>
<robot name="boxbot" xmlns:xacro="http://ros.org/wiki/xacro">
  <!-- a ${comment} that must not count as xacro -->
  <link name="base_link">
    <collision><origin xyz="0 0 0.2"/><geometry><box size="0.8 0.5 0.2"/></geometry></collision>
  </link>
  <link name="mast"/>
  <joint name="mast_joint" type="fixed"><parent link="base_link"/><child link="mast"/><origin xyz="0.3 0 0.4"/></joint>
  <link name="front_laser"/>
  <joint name="laser_joint" type="fixed"><parent link="mast"/><child link="front_laser"/><origin xyz="0.05 0 0.1" rpy="0 0 0.5"/></joint>
  <link name="fl"><collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry></collision></link>
  <link name="fr"><collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry></collision></link>
  <link name="rl"><collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry></collision></link>
  <link name="rr"><collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.08"/></geometry></collision></link>
  <joint name="fl_joint" type="continuous"><parent link="base_link"/><child link="fl"/><origin xyz="0.25 0.3 0.1"/><axis xyz="0 1 0"/></joint>
  <joint name="fr_joint" type="continuous"><parent link="base_link"/><child link="fr"/><origin xyz="0.25 -0.3 0.1"/><axis xyz="0 1 0"/></joint>
  <joint name="rl_joint" type="continuous"><parent link="base_link"/><child link="rl"/><origin xyz="-0.25 0.3 0.1"/><axis xyz="0 1 0"/></joint>
  <joint name="rr_joint" type="continuous"><parent link="base_link"/><child link="rr"/><origin xyz="-0.25 -0.3 0.1"/><axis xyz="0 1 0"/></joint>
</robot>
)";

// A car: rear axle at x = 0, front wheels on steering knuckles at x = 0.6, steering +-0.5 rad.
const char* kCar = R"(<robot name="car">
  <link name="base_link"><collision><origin xyz="0.3 0 0.2"/><geometry><box size="1.0 0.4 0.2"/></geometry></collision></link>
  <link name="rear_left_wheel"/><link name="rear_right_wheel"/>
  <joint name="rear_left_axle" type="continuous"><parent link="base_link"/><child link="rear_left_wheel"/><origin xyz="0 0.2 0.08" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="rear_right_axle" type="continuous"><parent link="base_link"/><child link="rear_right_wheel"/><origin xyz="0 -0.2 0.08" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/></joint>
  <link name="left_knuckle"/><link name="right_knuckle"/>
  <joint name="left_steer" type="revolute"><parent link="base_link"/><child link="left_knuckle"/><origin xyz="0.6 0.2 0.08"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="right_steer" type="revolute"><parent link="base_link"/><child link="right_knuckle"/><origin xyz="0.6 -0.2 0.08"/><axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <link name="front_left_wheel"/><link name="front_right_wheel"/>
  <joint name="front_left_axle" type="continuous"><parent link="left_knuckle"/><child link="front_left_wheel"/><axis xyz="0 1 0"/></joint>
  <joint name="front_right_axle" type="continuous"><parent link="right_knuckle"/><child link="front_right_wheel"/><axis xyz="0 1 0"/></joint>
</robot>
)";

TEST(ConvexHull, DropsInteriorAndCollinearPoints) {
  const Polygon h = convexHull({{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 0.5}, {0, 1}, {2, 1}});
  ASSERT_EQ(h.size(), 4u);
  EXPECT_DOUBLE_EQ(h.area(), 2.0);  // counter-clockwise
}

TEST(Urdf, BoxBotFootprintWheelsAndLinks) {
  auto m = parseUrdf(kBoxBot, "boxbot.urdf");
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->robotName, "boxbot");
  EXPECT_EQ(m->baseFrame, "base_link");
  double x0, x1, y0, y1;
  bounds(m->footprint, x0, x1, y0, y1);
  EXPECT_NEAR(x0, -0.4, 1e-9);
  EXPECT_NEAR(x1, 0.4, 1e-9);
  EXPECT_NEAR(y0, -0.34, 1e-9);  // wheel centre 0.3 + half its length 0.04
  EXPECT_NEAR(y1, 0.34, 1e-9);
  // Box 0.8 x 0.5 plus, on each side, the trapezoid up to the wheels' outer faces (0.09 high,
  // 0.8 wide at the box, 0.7 at the wheels).
  EXPECT_NEAR(m->footprint.area(), 0.8 * 0.5 + 2 * 0.09 * (0.8 + 0.7) / 2, 1e-9);
  ASSERT_EQ(m->wheels.size(), 4u);
  for (const auto& w : m->wheels) {
    EXPECT_NEAR(std::fabs(w.position.x), 0.25, 1e-12) << w.joint;
    EXPECT_NEAR(std::fabs(w.position.y), 0.3, 1e-12) << w.joint;
    EXPECT_DOUBLE_EQ(w.radius_m, 0.1);
    EXPECT_FALSE(w.steered);
  }
  const Pose3* laser = m->linkPose("front_laser");
  ASSERT_NE(laser, nullptr);
  EXPECT_NEAR(laser->x, 0.35, 1e-12);
  EXPECT_NEAR(laser->z, 0.5, 1e-12);
  EXPECT_NEAR(laser->yaw, 0.5, 1e-12);
}

TEST(Urdf, NamedBaseFrameShiftsEverything) {
  auto m = parseUrdf(kBoxBot, "boxbot.urdf", "mast");
  ASSERT_TRUE(m) << m.error().message;
  double x0, x1, y0, y1;
  bounds(m->footprint, x0, x1, y0, y1);
  EXPECT_NEAR(x0, -0.7, 1e-9);
  EXPECT_NEAR(x1, 0.1, 1e-9);
  auto bad = parseUrdf(kBoxBot, "boxbot.urdf", "chassis");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("boxbot.urdf: base frame 'chassis' is not a link of the robot (links: base_link, fl,"),
            std::string::npos)
      << bad.error().message;
}

TEST(Urdf, XacroIsRecognisedButNotTheNamespace) {
  auto macro = parseUrdf("<robot name='r' xmlns:xacro='http://ros.org/wiki/xacro'>\n  <xacro:property name='w' value='1'/>\n"
                         "  <link name='a'/>\n</robot>",
                         "r.urdf");
  ASSERT_FALSE(macro);
  EXPECT_EQ(macro.error().message,
            "r.urdf:2: unexpanded xacro: element <xacro:property>; expand the file first, e.g. `xacro robot.urdf.xacro > "
            "robot.urdf`");
  auto expr = parseUrdf("<robot name='r'>\n<link name='a'>\n<collision><geometry><box size='${w} 1 1'/></geometry></collision>"
                        "</link></robot>",
                        "r.urdf");
  ASSERT_FALSE(expr);
  EXPECT_NE(expr.error().message.find("r.urdf:3: unexpanded xacro: expression '${w}'"), std::string::npos)
      << expr.error().message;
  auto find = parseUrdf("<robot name='r'><link name='a'><visual><geometry><mesh filename='$(find pkg)/m.stl'/></geometry>"
                        "</visual></link></robot>",
                        "r.urdf");
  ASSERT_FALSE(find);
  EXPECT_NE(find.error().message.find("expression '$(find pkg)'"), std::string::npos) << find.error().message;
}

TEST(Urdf, MalformedAndRootlessFilesNameTheProblem) {
  auto broken = parseUrdf("<robot name='r'><link name='a'></robot>", "broken.urdf");
  ASSERT_FALSE(broken);
  EXPECT_EQ(broken.error().message.rfind("broken.urdf: not a valid URDF: ", 0), 0u) << broken.error().message;
  auto noLinks = parseUrdf("<robot name='r'></robot>", "empty.urdf");
  ASSERT_FALSE(noLinks);
  EXPECT_EQ(noLinks.error().message.rfind("empty.urdf: no base link: ", 0), 0u) << noLinks.error().message;
  // Two links and no joint: two roots.
  auto twoRoots = parseUrdf("<robot name='r'><link name='a'/><link name='b'/></robot>", "tworoots.urdf");
  ASSERT_FALSE(twoRoots);
  EXPECT_EQ(twoRoots.error().message.rfind("tworoots.urdf: no base link: ", 0), 0u) << twoRoots.error().message;
  auto notRobot = parseUrdf("<robo name='r'/>", "x.urdf");
  ASSERT_FALSE(notRobot);
  EXPECT_EQ(notRobot.error().message.rfind("x.urdf: not a valid URDF: ", 0), 0u) << notRobot.error().message;
}

TEST(Urdf, MeshesAreReadAsStlOrWarned) {
  // A binary-free ASCII STL triangle reaching x = 1.0 (scaled by 2 from 0.5).
  write("tri.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.5 0 0\nvertex 0 0.25 0\nendloop\nendfacet\nendsolid t\n");
  const std::string urdf = "<robot name='m'><link name='a'><collision><geometry><mesh filename='tri.stl' scale='2 2 2'/>"
                           "</geometry></collision><collision><geometry><mesh filename='package://p/m.dae'/></geometry>"
                           "</collision></link></robot>";
  const fs::path p = write("mesh.urdf", urdf);
  auto m = readUrdfFile(p.string());
  ASSERT_TRUE(m) << m.error().message;
  double x0, x1, y0, y1;
  bounds(m->footprint, x0, x1, y0, y1);
  EXPECT_DOUBLE_EQ(x1, 1.0);
  EXPECT_DOUBLE_EQ(y1, 0.5);
  ASSERT_EQ(m->warnings.size(), 1u);
  EXPECT_EQ(m->warnings[0],
            "link 'a': collision mesh 'package://p/m.dae' not read (package:// paths need ROS to resolve); the footprint "
            "leaves it out");
}

TEST(Vehicle, LimitsYamlStrictErrors) {
  auto ok = parseVehicleConfig("drive: skid_steer\nmax_speed_mps: 1.5\nsensors:\n  - {name: l, type: lidar, pose: {x: 0.1}}\n",
                               "v.yaml");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->drive, DriveType::SkidSteer);
  EXPECT_DOUBLE_EQ(ok->maxSpeed_mps, 1.5);
  ASSERT_TRUE(ok->sensors.has_value());
  EXPECT_DOUBLE_EQ((*ok->sensors)[0].offset.x, 0.1);

  auto badDrive = parseVehicleConfig("drive: tank\n", "v.yaml");
  ASSERT_FALSE(badDrive);
  EXPECT_EQ(badDrive.error().message, "v.yaml:1: drive: expected one of differential, skid_steer, ackermann, got 'tank'");
  auto badSpeed = parseVehicleConfig("drive: differential\nmax_speed_mps: -1\n", "v.yaml");
  ASSERT_FALSE(badSpeed);
  EXPECT_EQ(badSpeed.error().message, "v.yaml:2: max_speed_mps: expected a speed in m/s > 0, got '-1'");
  auto unknown = parseVehicleConfig("drive: differential\nmax_sped: 1\n", "v.yaml");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("v.yaml:2: max_sped: unknown key 'max_sped'"), std::string::npos)
      << unknown.error().message;
  auto missing = parseVehicleConfig("max_speed_mps: 1\n", "v.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("missing key 'drive'"), std::string::npos) << missing.error().message;
  auto carSpin = parseVehicleConfig("drive: ackermann\nturn_in_place_allowed: true\n", "v.yaml");
  ASSERT_FALSE(carSpin);
  EXPECT_EQ(carSpin.error().message,
            "v.yaml:2: turn_in_place_allowed: expected false for drive ackermann (a car cannot turn in place), got 'true'");
  auto badSensor = parseVehicleConfig("drive: differential\nsensors:\n  - {name: c, type: radar}\n", "v.yaml");
  ASSERT_FALSE(badSensor);
  EXPECT_EQ(badSensor.error().message, "v.yaml:3: sensors[0].type: expected lidar or camera, got 'radar'");
  auto badPose = parseVehicleConfig("drive: differential\nsensors:\n  - name: c\n    type: camera\n    pose: {x: 1, pich: 2}\n",
                                    "v.yaml");
  ASSERT_FALSE(badPose);
  EXPECT_NE(badPose.error().message.find("v.yaml:5: sensors[0].pose.pich: unknown key 'pich'"), std::string::npos)
      << badPose.error().message;
}

TEST(Vehicle, SkidSteerFromUrdfAndDefaultLimitsFile) {
  const fs::path urdf = write("boxbot.urdf", kBoxBot);
  EXPECT_EQ(defaultLimitsPath(urdf.string()), (tmpDir() / "boxbot.limits.yaml").string());
  write("boxbot.limits.yaml",
        "drive: skid_steer\nmax_speed_mps: 2.0\nsensors:\n  - name: front_lidar\n    type: lidar\n    frame: front_laser\n"
        "  - name: cam\n    type: camera\n    frame: mast\n    pose: {x: 0.1, z: 0.2, pitch: 0.3}\n");
  auto v = loadVehicle(urdf.string());
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->drive, DriveType::SkidSteer);
  EXPECT_EQ(v->limitsPath, (tmpDir() / "boxbot.limits.yaml").string());
  EXPECT_NEAR(v->wheelbase_m, 0.5, 1e-12);
  EXPECT_NEAR(v->track_m, 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(v->wheelRadius_m, 0.1);
  EXPECT_NEAR(v->length_m(), 0.8, 1e-9);
  EXPECT_NEAR(v->width_m(), 0.68, 1e-9);
  EXPECT_TRUE(v->limits.turnInPlaceAllowed);
  EXPECT_DOUBLE_EQ(v->limits.maxSpeed_mps, 2.0);
  ASSERT_EQ(v->sensors.size(), 2u);
  EXPECT_EQ(v->sensors[0].name, "front_lidar");
  EXPECT_NEAR(v->sensors[0].pose.x, 0.35, 1e-12);
  EXPECT_NEAR(v->sensors[0].pose.yaw, 0.5, 1e-12);
  EXPECT_EQ(v->sensors[1].type, SensorType::Camera);
  EXPECT_NEAR(v->sensors[1].pose.x, 0.4, 1e-12);
  EXPECT_NEAR(v->sensors[1].pose.z, 0.6, 1e-12);
  EXPECT_NEAR(v->sensors[1].pose.pitch, 0.3, 1e-12);

  write("bad_frame.yaml", "drive: skid_steer\nsensors:\n  - {name: l, type: lidar, frame: roof}\n");
  auto bad = loadVehicle(urdf.string(), (tmpDir() / "bad_frame.yaml").string());
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bad_frame.yaml:3: sensors.l.frame: expected a link of"), std::string::npos)
      << bad.error().message;
  EXPECT_NE(bad.error().message.find("got 'roof'"), std::string::npos) << bad.error().message;
}

TEST(Vehicle, AFootprintKilometresWideIsRefused) {
  // 1e9 m (millimetres read as metres, or a corrupted number) once made `vehicle show --png` run without end.
  for (const char* size : {"1e9 0.5 0.2", "1e308 0.5 0.2"}) {
    std::string text = kBoxBot;
    text.replace(text.find("0.8 0.5 0.2"), 11, size);
    const fs::path urdf = write("huge.urdf", text);
    write("huge.limits.yaml", "drive: skid_steer\n");
    const auto v = loadVehicle(urdf.string());
    ASSERT_FALSE(v) << size;
    EXPECT_NE(v.error().message.find(urdf.string() + ": the collision geometry spans x "), std::string::npos)
        << v.error().message;
    EXPECT_NE(v.error().message.find("expected a footprint within 1000 m of the base frame"), std::string::npos)
        << v.error().message;
  }
}

TEST(Vehicle, AckermannTurningRadiusFromSteeringJoints) {
  const fs::path urdf = write("car.urdf", kCar);
  fs::remove(tmpDir() / "car.limits.yaml");
  auto inferred = loadVehicle(urdf.string());
  ASSERT_TRUE(inferred) << inferred.error().message;
  EXPECT_EQ(inferred->drive, DriveType::Ackermann);
  ASSERT_EQ(inferred->wheels.size(), 4u);
  EXPECT_NEAR(inferred->wheelbase_m, 0.6, 1e-12);
  EXPECT_NEAR(inferred->track_m, 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(inferred->limits.maxSteeringAngle_rad, 0.5);
  EXPECT_NEAR(inferred->limits.minTurningRadius_m, 0.6 / std::tan(0.5), 1e-12);
  EXPECT_FALSE(inferred->limits.turnInPlaceAllowed);
  ASSERT_FALSE(inferred->warnings.empty());
  EXPECT_NE(inferred->warnings.back().find("drive 'ackermann' inferred from 4 wheels and 2 steering joints"),
            std::string::npos);

  write("car.limits.yaml", "drive: ackermann\nmax_steering_angle_rad: 0.4\nreverse_allowed: false\n");
  auto v = loadVehicle(urdf.string());
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_NEAR(v->limits.minTurningRadius_m, 0.6 / std::tan(0.4), 1e-12);
  EXPECT_FALSE(v->limits.reverseAllowed);
  EXPECT_EQ(generatorParamsFor(*v, GeneratorParams{}).model, DriveModel::CarForward);
  EXPECT_NEAR(generatorParamsFor(*v, GeneratorParams{}).turningRadius_m, 0.6 / std::tan(0.4), 1e-12);
}

TEST(Vehicle, DifferentialPrimitivesTurnInPlaceAndHonourNoReverse) {
  const fs::path urdf = write("diffbot.urdf", kBoxBot);
  write("diffbot.limits.yaml", "drive: differential\nreverse_allowed: false\n");
  auto v = loadVehicle(urdf.string());
  ASSERT_TRUE(v) << v.error().message;
  GeneratorParams base;
  base.turningRadius_m = 0.5;
  base.resolution_m = 0.05;
  auto set = generateVehiclePrimitives(*v, base);
  ASSERT_TRUE(set) << set.error().message;
  int inPlace = 0, reverse = 0;
  for (const auto& p : set->all()) {
    inPlace += p.kind == PrimitiveKind::TurnInPlace;
    reverse += p.kind == PrimitiveKind::Reverse;
  }
  EXPECT_EQ(inPlace, 2 * 16);
  EXPECT_EQ(reverse, 0);
  EXPECT_TRUE(set->validate());
  EXPECT_TRUE(checkPrimitiveSet(*set, v->feasibilityLimits()).feasible());
}

TEST(Vehicle, NoCollisionGeometryIsAnError) {
  const fs::path urdf = write("ghost.urdf", "<robot name='g'><link name='base'/></robot>");
  auto v = loadVehicle(urdf.string());
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("ghost.urdf: no collision geometry"), std::string::npos) << v.error().message;
}

// The real URDFs from ../shared/data (numbers from its README).
std::string data() {
  const char* d = std::getenv("LATNAV_DATA");
  return d ? d : "";
}

TEST(VehicleData, HuskyUrdf) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the Husky URDF check needs ../shared/data";
  auto v = loadVehicle(data() + "/urdf/husky.urdf");
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->name, "husky");
  EXPECT_EQ(v->baseFrame, "base_link");
  EXPECT_EQ(v->drive, DriveType::SkidSteer);
  ASSERT_EQ(v->wheels.size(), 4u);
  EXPECT_NEAR(v->wheelbase_m, 0.512, 1e-9);
  EXPECT_NEAR(v->track_m, 0.5708, 1e-9);
  EXPECT_NEAR(v->wheelRadius_m, 0.1651, 1e-12);
  // Length: the lower collision box, 0.9874; width: the wheels' outer faces, 2 * (0.2854 + 0.1143 / 2).
  EXPECT_NEAR(v->length_m(), 0.9874, 1e-9);
  EXPECT_NEAR(v->width_m(), 2 * (0.2854 + 0.1143 / 2), 1e-5);
  bool meshWarned = false;
  for (const auto& w : v->warnings) meshWarned |= w.find("link 'top_plate_link': collision mesh") != std::string::npos;
  EXPECT_TRUE(meshWarned);
  EXPECT_TRUE(v->sensors.empty());
}

TEST(VehicleData, TurtlebotUrdf) {
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the TurtleBot3 URDF check needs ../shared/data";
  auto v = loadVehicle(data() + "/urdf/turtlebot3_burger.urdf");
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->baseFrame, "base_footprint");
  EXPECT_EQ(v->drive, DriveType::Differential);
  ASSERT_EQ(v->wheels.size(), 2u);
  EXPECT_NEAR(v->track_m, 0.16, 1e-9);
  EXPECT_NEAR(v->wheelbase_m, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(v->wheelRadius_m, 0.033);
  double x0, x1, y0, y1;
  v->footprint.bounds(x0, x1, y0, y1);
  EXPECT_NEAR(x0, -0.032 - 0.070, 1e-9);  // the base box, 0.140 long at x -0.032
  EXPECT_NEAR(x1, -0.032 + 0.070, 1e-9);
  // The wheels' outer faces; their rpy -1.57 tilts the axis by 0.0008 rad, adding 0.033 * sin(0.0008).
  EXPECT_NEAR(y1, 0.08 + 0.009 + 0.033 * std::sin(core::kPi / 2 - 1.57), 1e-8);
  EXPECT_NEAR(y0, -0.08 - 0.009 - 0.033 * std::sin(core::kPi / 2 - 1.57), 1e-8);
  ASSERT_EQ(v->sensors.size(), 1u);
  EXPECT_EQ(v->sensors[0].name, "base_scan");
  EXPECT_NEAR(v->sensors[0].pose.x, -0.032, 1e-12);
  EXPECT_NEAR(v->sensors[0].pose.z, 0.182, 1e-12);
}

// --- Numbers in the URDF and the limits file (from the input fuzz, /tmp/fuzz/repro) ----------------

// `text` with the first `from` after `after` replaced by `to`.
std::string replaced(std::string text, const std::string& from, const std::string& to, const std::string& after = "") {
  const std::size_t start = after.empty() ? 0 : text.find(after);
  const std::size_t at = start == std::string::npos ? std::string::npos : text.find(from, start);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in the text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string readText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string errorOf(const core::Expected<UrdfModel>& m) { return m ? "<parsed>" : m.error().message; }
std::string errorOf(const core::Expected<Vehicle>& v) { return v ? "<loaded>" : v.error().message; }

// A mutation of a valid file: `from` replaced by `to`, and the error it must give.
struct Mutation {
  const char* from;
  const char* to;
  const char* message;
};

TEST(Urdf, CollisionAndJointNumbersAreCheckedNotDropped) {
  // urdfdom leaves out every collision of a link with a number it cannot read (the footprint
  // shrank without a word) and takes negative sizes; each case names file:line, link and
  // collision (or joint), the attribute, what is expected and what was written.
  const Mutation cases[] = {
      {"xyz=\"0 0 0.2\"", "xyz=\"nan 0 0.2\"",
       "boxbot.urdf:5: link 'base_link' collision 1: origin xyz: expected 3 finite numbers (metres), got 'nan 0 0.2'"},
      {"xyz=\"0 0 0.2\"", "xyz=\"abc 0 0.2\"",
       "boxbot.urdf:5: link 'base_link' collision 1: origin xyz: expected 3 finite numbers (metres), got 'abc 0 0.2'"},
      {"xyz=\"0 0 0.2\"", "xyz=\"0 0\"",
       "boxbot.urdf:5: link 'base_link' collision 1: origin xyz: expected 3 finite numbers (metres), got '0 0'"},
      {"xyz=\"0 0 0.2\"", "xyz=\"0 0 0.2\" rpy=\"0 inf 0\"",
       "boxbot.urdf:5: link 'base_link' collision 1: origin rpy: expected 3 finite numbers (radians), got '0 inf 0'"},
      {"0.8 0.5 0.2", "0.8 0.5 nan",
       "boxbot.urdf:5: link 'base_link' collision 1: box size: expected 3 finite numbers > 0, got '0.8 0.5 nan'"},
      {"0.8 0.5 0.2", "0.8 0.5 1e400",
       "boxbot.urdf:5: link 'base_link' collision 1: box size: expected 3 finite numbers > 0, got '0.8 0.5 1e400'"},
      {"0.8 0.5 0.2", "0.8 -0.5 0.2",
       "boxbot.urdf:5: link 'base_link' collision 1: box size: expected 3 finite numbers > 0, got '0.8 -0.5 0.2'"},
      {"0.8 0.5 0.2", "0x1p-1 0.5 0.2",
       "boxbot.urdf:5: link 'base_link' collision 1: box size: expected 3 finite numbers > 0, got '0x1p-1 0.5 0.2'"},
      {"<box size=\"0.8 0.5 0.2\"/>", "<box/>",
       "boxbot.urdf:5: link 'base_link' collision 1: box size: missing attribute 'size' (expected 3 finite numbers > 0)"},
      {"<box size=\"0.8 0.5 0.2\"/>", "",
       "boxbot.urdf:5: link 'base_link' collision 1: empty <geometry> (expected one of box, cylinder, sphere, mesh)"},
      {"<geometry><box size=\"0.8 0.5 0.2\"/></geometry>", "",
       "boxbot.urdf:5: link 'base_link' collision 1: no <geometry> (expected one of box, cylinder, sphere, mesh)"},
      {"<box size=\"0.8 0.5 0.2\"/>", "<capsule radius=\"0.1\" length=\"0.8\"/>",
       "boxbot.urdf:5: link 'base_link' collision 1: geometry: expected one of box, cylinder, sphere, mesh, got <capsule>"},
      // The first wheel, fl, on line 11, and its joint on line 15.
      {"radius=\"0.1\"", "radius=\"nan\"",
       "boxbot.urdf:11: link 'fl' collision 1: cylinder radius: expected a finite number > 0, got 'nan'"},
      {"radius=\"0.1\"", "radius=\"0\"",
       "boxbot.urdf:11: link 'fl' collision 1: cylinder radius: expected a finite number > 0, got '0'"},
      {"radius=\"0.1\"", "radius=\" 0.1 \"",
       "boxbot.urdf:11: link 'fl' collision 1: cylinder radius: expected a finite number > 0, got ' 0.1 '"},
      {"length=\"0.08\"", "length=\"inf\"",
       "boxbot.urdf:11: link 'fl' collision 1: cylinder length: expected a finite number > 0, got 'inf'"},
      {"<cylinder radius=\"0.1\" length=\"0.08\"/>", "<cylinder radius=\"0.1\"/>",
       "boxbot.urdf:11: link 'fl' collision 1: cylinder length: missing attribute 'length' (expected a finite number > 0)"},
      {"rpy=\"1.5707963267948966 0 0\"", "rpy=\"1.5707963267948966 0 -nan\"",
       "boxbot.urdf:11: link 'fl' collision 1: origin rpy: expected 3 finite numbers (radians), got '1.5707963267948966 0 -nan'"},
      {"<origin xyz=\"0.3 0 0.4\"/>", "<origin xyz=\"0.3 0 nan\"/>",
       "boxbot.urdf:8: joint 'mast_joint' origin xyz: expected 3 finite numbers (metres), got '0.3 0 nan'"},
      {"rpy=\"0 0 0.5\"", "rpy=\"0 0 inf\"",
       "boxbot.urdf:10: joint 'laser_joint' origin rpy: expected 3 finite numbers (radians), got '0 0 inf'"},
      {"<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 1e999 0\"/>",
       "boxbot.urdf:15: joint 'fl_joint' axis xyz: expected 3 finite numbers, got '0 1e999 0'"},
  };
  for (const Mutation& c : cases) {
    const auto m = parseUrdf(replaced(kBoxBot, c.from, c.to), "boxbot.urdf");
    EXPECT_EQ(errorOf(m), c.message) << c.to;
  }
  // Spheres and meshes; the collision count names the second collision of a link.
  const auto sphere = parseUrdf("<robot name='s'>\n<link name='ball'>\n<collision><geometry><sphere radius='0.2'/></geometry>"
                                "</collision>\n<collision><geometry><sphere radius='-1'/></geometry></collision>\n</link></robot>",
                                "s.urdf");
  EXPECT_EQ(errorOf(sphere), "s.urdf:4: link 'ball' collision 2: sphere radius: expected a finite number > 0, got '-1'");
  const auto scale = parseUrdf("<robot name='m'><link name='a'><collision><geometry><mesh filename='m.stl' scale='1 nan 1'/>"
                               "</geometry></collision></link></robot>",
                               "m.urdf");
  EXPECT_EQ(errorOf(scale), "m.urdf:1: link 'a' collision 1: mesh scale: expected 3 finite numbers, got '1 nan 1'");
  const auto noFile = parseUrdf("<robot name='m'><link name='a'><collision><geometry><mesh/></geometry></collision></link></robot>",
                                "m.urdf");
  EXPECT_EQ(errorOf(noFile), "m.urdf:1: link 'a' collision 1: mesh filename: expected a file name, got ''");
}

TEST(Urdf, AnOutlineThatOverflowsIsAnErrorNotAHullOfInfinities) {
  // Every number finite, the corner at 1.7e308 + 0.85e308 is not.
  std::string text = replaced(kBoxBot, "xyz=\"0 0 0.2\"", "xyz=\"1.7e308 0 0.2\"");
  text = replaced(text, "0.8 0.5 0.2", "1.7e308 0.5 0.2");
  const std::string message = errorOf(parseUrdf(text, "boxbot.urdf"));
  EXPECT_EQ(message.rfind("boxbot.urdf: link 'base_link' collision 1: its outline in the base frame 'base_link' is not "
                          "finite (x inf, y -0.25); expected finite numbers in its <origin>, its geometry and the joints "
                          "above it",
                          0),
            0u)
      << message;
}

TEST(Urdf, NumberChecksLeaveValidFilesAlone) {
  // Signs, leading points and exponents are numbers; entities are decoded; a <gazebo> block's
  // <collision> (surface parameters) and <visual> are not link collisions.
  std::string text = replaced(kBoxBot, "0.8 0.5 0.2", "+0.8 .5 2E-1");
  text = replaced(text, "<link name=\"mast\"/>", "<link name=\"mast\"><visual><geometry><box size=\"1 1 1\"/></geometry></visual></link>");
  text = replaced(text, "</robot>",
                  "  <gazebo reference=\"base_link\"><collision><surface><friction/></surface></collision></gazebo>\n"
                  "  <![CDATA[ <link name=\"x\"> ]]>\n</robot>");
  text = replaced(text, "radius=\"0.1\"", "radius=\"0&#46;1\"");
  const auto m = parseUrdf(text, "ok.urdf");
  ASSERT_TRUE(m) << m.error().message;
  double x0, x1, y0, y1;
  bounds(m->footprint, x0, x1, y0, y1);
  EXPECT_NEAR(x0, -0.4, 1e-9);
  EXPECT_NEAR(y1, 0.34, 1e-9);
  ASSERT_EQ(m->joints.size(), 6u);
  const UrdfJoint* laser = m->parentJoint("front_laser");
  ASSERT_NE(laser, nullptr);
  EXPECT_EQ(laser->name, "laser_joint");
  EXPECT_EQ(laser->parentLink, "mast");
  EXPECT_EQ(laser->xyz, "0.05 0 0.1");
  EXPECT_EQ(laser->rpy, "0 0 0.5");
  EXPECT_EQ(laser->line, 10);
  EXPECT_NEAR(laser->origin.yaw, 0.5, 1e-12);
  EXPECT_EQ(m->parentJoint("base_link"), nullptr);
}

TEST(Vehicle, FuzzedRoverAndTurtlebotCollisionsAreRefused) {
  // D3a-c: examples/vehicles/skid_steer_rover.urdf (= /tmp/fuzz/repro/rover.urdf) with a NaN or
  // "abc" collision origin or a NaN box size lost its chassis box (footprint 0.99 -> 0.84 m).
  const std::string dir = std::string(LATNAV_SOURCE_DIR) + "/examples/vehicles/";
  const std::string rover = readText(dir + "skid_steer_rover.urdf");
  ASSERT_FALSE(rover.empty());
  const std::string limits = dir + "skid_steer_rover.limits.yaml";
  const Mutation cases[] = {
      {"xyz=\"0 0 0.2\"", "xyz=\"nan 0 0.2\"",
       ":8: link 'base_link' collision 1: origin xyz: expected 3 finite numbers (metres), got 'nan 0 0.2'"},
      {"xyz=\"0 0 0.2\"", "xyz=\"abc 0 0.2\"",
       ":8: link 'base_link' collision 1: origin xyz: expected 3 finite numbers (metres), got 'abc 0 0.2'"},
      {"0.99 0.54 0.2", "0.99 0.54 nan",
       ":9: link 'base_link' collision 1: box size: expected 3 finite numbers > 0, got '0.99 0.54 nan'"},
  };
  for (const Mutation& c : cases) {
    const fs::path urdf = write("fuzzed_rover.urdf", replaced(rover, c.from, c.to));
    EXPECT_EQ(errorOf(loadVehicle(urdf.string(), limits)), urdf.string() + c.message);
  }
}

TEST(VehicleData, FuzzedTurtlebotWheelRadiusIsRefused) {
  // D3d: the TurtleBot3's right wheel with radius nan dropped out of the footprint (0.178 -> 0.159 m).
  if (data().empty()) GTEST_SKIP() << "LATNAV_DATA is unset: the TurtleBot3 case needs ../shared/data";
  const std::string tb = readText(data() + "/urdf/turtlebot3_burger.urdf");
  ASSERT_FALSE(tb.empty());
  const fs::path urdf = write("fuzzed_turtlebot.urdf", replaced(tb, "radius=\"0.033\"", "radius=\"nan\"", "wheel_right_link\">"));
  EXPECT_EQ(errorOf(loadVehicle(urdf.string())),
            urdf.string() + ":127: link 'wheel_right_link' collision 1: cylinder radius: expected a finite number > 0, got 'nan'");
}

TEST(Vehicle, SensorMountsFarFromTheBaseAreRefused) {
  // D2a: the rover's camera joint at x 1e308 made `vehicle show --png` run without end (1e6 m:
  // 5 s). A mount must lie within 1000 m of the base frame on each axis; the joint is named.
  const std::string dir = std::string(LATNAV_SOURCE_DIR) + "/examples/vehicles/";
  const std::string rover = readText(dir + "skid_steer_rover.urdf");
  const std::string limits = dir + "skid_steer_rover.limits.yaml";
  for (const std::string x : {"1e308", "1e6", "1000.5"}) {
    const fs::path urdf = write("far_camera.urdf", replaced(rover, "0.42 0 0.55", x + " 0 0.55"));
    const auto v = loadVehicle(urdf.string(), limits);
    std::ostringstream at;
    at << std::stod(x);
    EXPECT_EQ(errorOf(v), urdf.string() + ":79: joint 'front_camera_joint' origin: expected sensor 'front_camera' (link "
                                          "'front_camera_optical') within 1000 m of the base frame 'base_link' on each axis "
                                          "(URDF lengths are in metres), got xyz '" +
                              x + " 0 0.55' rpy '0 0.45 0', which puts it at x " + at.str() + " y 0 z 0.55 m");
  }
  {
    const fs::path urdf = write("near_camera.urdf", replaced(rover, "0.42 0 0.55", "-999 0 0.55"));
    const auto v = loadVehicle(urdf.string(), limits);
    ASSERT_TRUE(v) << v.error().message;
    EXPECT_DOUBLE_EQ(v->sensors[1].pose.x, -999.0);
  }
  // Sensors found by link name (no sensors in the limits file); the joint that takes the chain
  // out of bounds is named, not the sensor's own.
  const fs::path urdf = write("farbot.urdf", replaced(kBoxBot, "0.3 0 0.4", "5000 0 0.4"));
  write("farbot.limits.yaml", "drive: skid_steer\n");
  EXPECT_EQ(errorOf(loadVehicle(urdf.string())),
            urdf.string() + ":8: joint 'mast_joint' origin: expected sensor 'front_laser' (link 'front_laser') within 1000 m of "
                            "the base frame 'base_link' on each axis (URDF lengths are in metres), got xyz '5000 0 0.4', which "
                            "puts it at x 5000.05 y 0 z 0.5 m");
  // A wheel without collision geometry (the footprint check does not see it) far out.
  const fs::path car = write("farcar.urdf", replaced(kCar, "0 0.2 0.08", "0 2000 0.08"));
  write("farcar.limits.yaml", "drive: ackermann\n");
  EXPECT_EQ(errorOf(loadVehicle(car.string())),
            car.string() + ":4: joint 'rear_left_axle' origin: expected wheel 'rear_left_axle' (link 'rear_left_wheel') within "
                           "1000 m of the base frame 'base_link' on each axis (URDF lengths are in metres), got xyz '0 2000 "
                           "0.08' rpy '-1.5707963267948966 0 0', which puts it at x 0 y 2000 z 0.08 m");
}

TEST(Vehicle, LimitsSensorPosesAndLengthsHaveRanges) {
  // D2b, D4: sensors[].pose.x 1e308 hung `vehicle show --png`; pose.z inf printed "x -nan".
  const std::string dir = std::string(LATNAV_SOURCE_DIR) + "/examples/vehicles/";
  const std::string urdf = dir + "skid_steer_rover.urdf";
  const std::string limits = readText(dir + "skid_steer_rover.limits.yaml");
  ASSERT_FALSE(limits.empty());
  struct Case {
    const char* pose;
    const char* message;
  };
  const Case cases[] = {
      {"{x: 1e308, z: 0.05}", ":10: sensors[0].pose.x: expected a number in metres in [-1000, 1000], got '1e308'"},
      {"{z: inf}", ":10: sensors[0].pose.z: expected a number in metres in [-1000, 1000], got 'inf'"},
      {"{z: -.inf}", ":10: sensors[0].pose.z: expected a number in metres in [-1000, 1000], got '-.inf'"},
      {"{y: .nan}", ":10: sensors[0].pose.y: expected a number in metres in [-1000, 1000], got '.nan'"},
      {"{x: -1000.5}", ":10: sensors[0].pose.x: expected a number in metres in [-1000, 1000], got '-1000.5'"},
      {"{yaw: .inf}", ":10: sensors[0].pose.yaw: expected a finite angle in radians, got '.inf'"},
      {"{roll: .nan}", ":10: sensors[0].pose.roll: expected a finite angle in radians, got '.nan'"},
      // In range on its own, out of range once added to the frame (lidar_mount at x 0.3, z 0.38).
      {"{x: 1000}",
       ":7: sensors.lidar.pose: expected a sensor mount within 1000 m of the base frame 'base_link' on each axis, got x "
       "1000.3 y 0 z 0.38 m (frame 'lidar_mount' at x 0.3 y 0 z 0.38 m, plus the pose)"},
  };
  for (const Case& c : cases) {
    const fs::path path = write("fuzzed.limits.yaml", replaced(limits, "{z: 0.05}", c.pose));
    EXPECT_EQ(errorOf(loadVehicle(urdf, path.string())), path.string() + c.message) << c.pose;
  }
  const fs::path near = write("near.limits.yaml", replaced(limits, "{z: 0.05}", "{x: 999.5, yaw: 100}"));
  const auto v = loadVehicle(urdf, near.string());
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_NEAR(v->sensors[0].pose.x, 999.8, 1e-9);

  // wheelbase_m, track_m: (0, 1000]; min_turning_radius_m: [0, 1000].
  struct Key {
    const char* text;
    const char* message;
  };
  const Key keys[] = {
      {"wheelbase_m: 1e308", "v.yaml:2: wheelbase_m: expected a length in metres in (0, 1000], got '1e308'"},
      {"wheelbase_m: 0", "v.yaml:2: wheelbase_m: expected a length in metres in (0, 1000], got '0'"},
      {"track_m: 1e308", "v.yaml:2: track_m: expected a length in metres in (0, 1000], got '1e308'"},
      {"track_m: .nan", "v.yaml:2: track_m: expected a length in metres in (0, 1000], got '.nan'"},
      {"min_turning_radius_m: 1e308", "v.yaml:2: min_turning_radius_m: expected a radius in metres in [0, 1000], got '1e308'"},
      {"min_turning_radius_m: 1000.01",
       "v.yaml:2: min_turning_radius_m: expected a radius in metres in [0, 1000], got '1000.01'"},
  };
  for (const Key& k : keys) {
    const auto c = parseVehicleConfig(std::string("drive: skid_steer\n") + k.text + "\n", "v.yaml");
    ASSERT_FALSE(c) << k.text;
    EXPECT_EQ(c.error().message, k.message);
  }
  const auto edge =
      parseVehicleConfig("drive: skid_steer\nwheelbase_m: 1000\ntrack_m: 1000\nmin_turning_radius_m: 1000\n", "v.yaml");
  ASSERT_TRUE(edge) << edge.error().message;
  EXPECT_DOUBLE_EQ(*edge->wheelbase_m, 1000.0);
  EXPECT_DOUBLE_EQ(*edge->minTurningRadius_m, 1000.0);
}

}  // namespace
