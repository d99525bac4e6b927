// Vehicles from URDF + limits YAML: footprint, wheelbase, track, steering, sensors, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

}  // namespace
